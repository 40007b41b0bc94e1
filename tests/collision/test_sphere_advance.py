"""The sphere kernel's edge test by conservative advancement (bound (3) of
:mod:`manip.collision._sphere_kernel`): every segment ``motion_count`` calls free is free at every
configuration between its ends, and it never checks more configurations than the uniform grid.

The reference is independent of the kernel: Pinocchio's forward kinematics places the world's
spheres (the sphere model's centres and radii in their joints' frames, the kernel's input), numpy
computes their signed distances to the benchmark's boxes (closed form, from the boxes' recorded
sizes and poses) and between the spheres of every checked self pair, at t = 0, 1e-4, ..., 1 along
the segment. Random segments (those the kernel calls free, the closest to an obstacle first), and
crafted ones that pass through a shallow collision between their samples, far from their ends.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from manip.collision import _sphere_kernel as K
from tests.collision.edge_rounds_oracle import advance_one_by_one
from tests.support.recheck import BENCH_BOXES

STEP = 1e-4  # the reference's spacing in t


@pytest.fixture(scope="module")
def panda(bench_panda):
    s, checker = bench_panda
    return s, checker.world


def _placements(model, Q):
    """(R [N x J x 3 x 3], p [N x J x 3]): every joint's pose in the world at each row of Q, from
    Pinocchio's model (placements, axes) in numpy, for all rows at once (the Panda's revolute and
    prismatic joints; checked against ``pin.forwardKinematics``)."""
    N = len(Q)
    R, p = np.empty((N, model.njoints, 3, 3)), np.zeros((N, model.njoints, 3))
    R[:, 0] = np.eye(3)
    for k in range(1, model.njoints):
        jm = model.joints[k]
        name = jm.shortname()
        axis = np.eye(3)["XYZ".index(name[-1])] if name[-1] in "XYZ" else np.asarray(jm.extract().axis, float)
        M = model.jointPlacements[k]
        Rk = R[:, model.parents[k]] @ M.rotation
        p[:, k] = p[:, model.parents[k]] + R[:, model.parents[k]] @ M.translation
        x = Q[:, jm.idx_q]
        if "Prismatic" in name or name.startswith("JointModelP"):
            p[:, k] += x[:, None] * (Rk @ axis)
            R[:, k] = Rk
        else:  # Rodrigues: exp([axis] x)
            Kx = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            E = np.eye(3) + np.sin(x)[:, None, None] * Kx + (1 - np.cos(x))[:, None, None] * (Kx @ Kx)
            R[:, k] = Rk @ E
    return R, p


def _centres(model, w, Q):
    """[N x S x 3]: the world's sphere centres at each row of Q (the sphere model's centres in their
    joints' frames, placed by :func:`_placements`)."""
    R, p = _placements(model, Q)
    return np.einsum("nsab,sb->nsa", R[:, w.sjoint], w.scentre) + p[:, w.sjoint]


def _box_distance(X, size, T):
    """Signed distance [...] of the points X [... x 3] to the box of full ``size`` at the pose T."""
    T = np.asarray(T, dtype=float)
    e = np.abs((X - T[:3, 3]) @ T[:3, :3]) - 0.5 * np.asarray(size, dtype=float)
    return np.sqrt((np.maximum(e, 0.0) ** 2).sum(axis=-1)) + np.minimum(e.max(axis=-1), 0.0)


def _reference(model, w, qa, qb):
    """:func:`_distances` at t = 0, STEP, ..., 1 of the segment qa -> qb."""
    t = np.linspace(0.0, 1.0, round(1.0 / STEP) + 1)
    return _distances(model, w, qa + t[:, None] * (qb - qa))


def _distances(model, w, Q):
    """The smallest distance over the world's checked pairs (the boxes and the self pairs, on the
    spheres) at each row of Q. A self pair is measured sphere by sphere only on the rows where the
    balls holding its two sets of spheres (about their mean centres) come closer than that smallest
    distance so far (elsewhere it cannot lower it)."""
    C = _centres(model, w, Q)
    best = np.full(len(Q), np.inf)
    sets = [np.arange(w.gstart[g], w.gstart[g + 1]) for g in range(len(w.gradius))]
    for g, o in w.obs_pairs:
        _, size, T = BENCH_BOXES[o]
        best = np.minimum(best, (_box_distance(C[:, sets[g]], size, T) - w.sradius[sets[g]]).min(axis=1))
    mid = [C[:, A].mean(axis=1) for A in sets]
    ball = [(np.linalg.norm(C[:, A] - m[:, None], axis=-1) + w.sradius[A]).max(axis=1) for A, m in zip(sets, mid)]
    for a, b in w.self_pairs:
        rows = np.linalg.norm(mid[a] - mid[b], axis=1) - ball[a] - ball[b] < best
        A, B = sets[a], sets[b]
        d = np.linalg.norm(C[rows][:, A, None, :] - C[rows][:, None, B, :], axis=-1)
        d = (d - w.sradius[A][:, None] - w.sradius[B][None, :]).min(axis=(1, 2))
        best[rows] = np.minimum(best[rows], d)
    return best


def test_the_reference_agrees_with_pinocchio_and_the_kernel_at_configurations(panda):
    s, w = panda
    model, data = s.robot.model, s.robot.model.createData()
    Q = s.robot.random_q(np.random.default_rng(5), 40)
    R, p = _placements(model, Q)
    for i, q in enumerate(Q):
        pin.forwardKinematics(model, data, q)
        for j in range(1, model.njoints):
            assert np.allclose(R[i, j], data.oMi[j].rotation, atol=1e-12)
            assert np.allclose(p[i, j], data.oMi[j].translation, atol=1e-12)
    got = _distances(s.robot.model, w, Q)
    clear = np.empty(len(Q))
    K.clearance_batch(Q, w, clear)
    assert np.allclose(np.minimum(got, 1e3), clear, atol=1e-9)  # the same pairs, the same distances


def test_free_segments_are_free_between_their_samples(panda):
    s, w = panda
    model, robot, thr = s.robot.model, s.robot, w.threshold
    rng = np.random.default_rng(11)
    A = robot.random_q(rng, 400)
    A = A[[K.config_free(a, w) for a in A]]
    found = []  # (smallest kernel clearance on 101 samples, qa, qb) of the segments called free
    scratch = K.new_scratch(w)
    for a in A:
        b = np.clip(a + rng.normal(0.0, rng.choice([0.1, 0.4, 1.2]), a.size), robot.lower, robot.upper)
        ok, count = K.motion_count(a, b, w, scratch)
        n, _ = K._inflate(a, b, w, scratch, K.edge_tables(w))
        scratch[5][:] = 0.0
        scratch[6][:] = 0.0
        assert 1 <= count <= n + 1  # never more than the uniform grid's samples
        if ok:
            d = np.empty(101)
            K.clearance_batch(a + np.linspace(0, 1, 101)[:, None] * (b - a), w, d)
            found.append((d.min(), a, b))
    assert len(found) >= 60
    found.sort(key=lambda f: f[0])
    near = [f for f in found if f[0] < 0.03]
    assert len(near) >= 6  # segments that come within 3 cm of something: the bound is tested, not the margin
    for _, a, b in near[:6] + found[-1:]:
        assert _reference(model, w, a, b).min() > thr


def test_segments_through_a_shallow_collision_are_refused(panda):
    """Segments through a configuration p that collides by less than 4 mm (less than the edge
    inflation), far from their ends (both clear by 2 cm or more), along a random direction or a sweep
    of joint 1 (the hand passing an obstacle sideways: a short colliding stretch between samples)."""
    s, w = panda
    model, robot, thr = s.robot.model, s.robot, w.threshold
    rng = np.random.default_rng(7)
    P = robot.random_q(rng, 6000)
    d = _distances(model, w, P)
    shallow = P[(d > -0.004) & (d <= thr)]
    assert len(shallow) >= 8
    tried = {"random": 0, "sweep": 0}
    for p in shallow:
        for kind in tried:
            for _ in range(20):
                v = rng.normal(size=p.size) if kind == "random" else np.eye(p.size)[0]
                v *= rng.uniform(0.5, 2.0) / np.linalg.norm(v)
                tau = rng.uniform(0.1, 0.9)
                a, b = p - tau * v, p + (1.0 - tau) * v
                ends = np.empty(2)
                K.clearance_batch(np.stack([a, b]), w, ends)
                if ends.min() < 0.02:
                    continue
                tried[kind] += 1
                assert not K.motion_count(a, b, w, K.new_scratch(w))[0]
                break
    assert min(tried.values()) >= 8


def _advance_one_by_one(a, b, w, scratch):
    """(free, checks) of the documented advancement with every sample checked alone by ``check``
    (tests/collision/edge_rounds_oracle.py: the module doc's rounds and bounds (3) and (4))."""
    return advance_one_by_one(a, b, w, scratch)[:2]


def test_chunked_advancement_is_the_documented_one(panda):
    s, w = panda
    robot = s.robot
    rng = np.random.default_rng(2)
    A = robot.random_q(rng, 200)
    A = A[[K.config_free(a, w) for a in A]][:60]
    scratch = K.new_scratch(w)
    verdicts = []
    for a in A:
        b = np.clip(a + rng.normal(0.0, rng.choice([0.2, 1.0, 3.0]), a.size), robot.lower, robot.upper)
        got = K.motion_count(a, b, w, scratch)
        want = _advance_one_by_one(a, b, w, scratch)
        scratch[5][:] = 0.0
        scratch[6][:] = 0.0
        assert got == want
        verdicts.append(got)
    assert any(ok for ok, _ in verdicts) and not all(ok for ok, _ in verdicts)
    assert max(c for _, c in verdicts) > K.CHUNK  # some segment took more than one chunk


def _pair_distances(model, w, Q):
    """[N x pairs]: each checked pair's distance (a geometry of the robot to a box, then the self
    pairs) at each row of Q, on the spheres."""
    C = _centres(model, w, Q)
    sets = [np.arange(w.gstart[g], w.gstart[g + 1]) for g in range(len(w.gradius))]
    out = []
    for g, o in w.obs_pairs:
        _, size, T = BENCH_BOXES[o]
        out.append((_box_distance(C[:, sets[g]], size, T) - w.sradius[sets[g]]).min(axis=1))
    for a, b in w.self_pairs:
        A, B = sets[a], sets[b]
        d = np.linalg.norm(C[:, A, None, :] - C[:, None, B, :], axis=-1)
        out.append((d - w.sradius[A][:, None] - w.sradius[B][None, :]).min(axis=(1, 2)))
    return np.stack(out, axis=1)


def test_no_pair_approaches_faster_than_the_bound(panda):
    """Bound (2): along a segment every checked pair's distance changes by at most R |t - t'|. On
    random segments, and on shoulder (joint 2) motions of the reaching arm toward the table, where
    the hand's approach comes within a factor 2 of R (so that a bound too small by that would show)."""
    s, w = panda
    model, robot = s.robot.model, s.robot
    rng = np.random.default_rng(4)
    t = np.linspace(0.0, 1.0, 2001)
    scratch = K.new_scratch(w)
    fastest = 0.0
    edges = [(a, np.clip(a + rng.normal(0.0, 0.8, a.size), robot.lower, robot.upper)) for a in robot.random_q(rng, 6)]
    for q1 in (2.0, -2.0):
        a = np.array([q1, 0.5, 0.0, -0.07, 0.0, 1.6, 0.0, 0.04, 0.04])
        edges.append((a, a + 0.5 * np.eye(a.size)[1]))
    for k, (a, b) in enumerate(edges):
        _, R = K._inflate(a, b, w, scratch, K.edge_tables(w))
        D = _pair_distances(model, w, a + t[:, None] * (b - a))
        rate = np.abs(np.diff(D, axis=0)).max() / (t[1] - t[0])
        assert rate <= R * (1 + 1e-9)
        if k >= 6:
            fastest = max(fastest, rate / R)
    scratch[5][:] = 0.0
    scratch[6][:] = 0.0
    assert fastest > 0.45
