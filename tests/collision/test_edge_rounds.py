"""The sphere kernel's edges from known clearances and in rounds (bound (4) and the rounds of
:mod:`manip.collision._sphere_kernel`'s module doc): ``motion_from`` follows the documented schedule
(tests/collision/edge_rounds_oracle.py, every sample checked alone), the clearances it returns are
lower bounds of the ends' sphere clearances (``clearance_batch``), and every segment it calls free is
free at t = 0, 1e-4, ..., 1 on an independent reference (Pinocchio's kinematics and numpy's distances:
tests/collision/test_sphere_advance.py), shallow collisions between two known ends included."""

from __future__ import annotations

import numpy as np
import pytest

import tests.collision.test_sphere_advance as reference
from manip.collision import _sphere_kernel as K
from tests.collision.edge_rounds_oracle import advance_one_by_one

UNKNOWN = K.UNKNOWN


@pytest.fixture(scope="module")
def panda(bench_panda):
    s, checker = bench_panda
    return s, checker.world


def _clearance(w, *Q):
    out = np.empty(len(Q))
    K.clearance_batch(np.stack(Q), w, out)
    return out


def _edges(s, w, seed, count, scales):
    """(qa, qb, exact clearance of qa, of qb): segments from free configurations, random directions."""
    robot = s.robot
    rng = np.random.default_rng(seed)
    A = robot.random_q(rng, 4 * count)
    A = A[[K.config_free(a, w) for a in A]][:count]
    out = []
    for a in A:
        b = np.clip(a + rng.normal(0.0, rng.choice(scales), a.size), robot.lower, robot.upper)
        ca, cb = _clearance(w, a, b)
        out.append((a, b, ca, cb))
    return out


def _known(ca, cb, k):
    """The ends' clearances as a caller may know them: none, the start's, the end's, both, or lower
    bounds (capped) of both."""
    cap = min(ca, cb, K._BIG) * 0.5
    return [(UNKNOWN, UNKNOWN), (ca, UNKNOWN), (UNKNOWN, cb), (ca, cb), (min(ca, cap), min(cb, cap))][k % 5]


def test_motion_from_is_the_documented_advancement(panda):
    s, w = panda
    scratch, work = K.new_scratch(w), K.new_edge_work(w)
    seen = {"no check": 0, "first round without the start": 0, "several rounds": 0, "refused": 0}
    for k, (a, b, ca, cb) in enumerate(_edges(s, w, 3, 100, [0.01, 0.05, 0.3, 1.0, 3.0])):
        ka, kb = _known(ca, cb, k)
        got = K.motion_from(a, b, ka, kb, w, scratch, work)
        want = advance_one_by_one(a, b, w, scratch, ka, kb)
        scratch[5][:] = 0.0
        scratch[6][:] = 0.0
        assert got[:2] == want[:2]
        assert np.allclose(got[2:], want[2:], rtol=1e-12, atol=1e-12)
        n, R = K._inflate(a, b, w, scratch, K.edge_tables(w))
        scratch[5][:] = 0.0
        scratch[6][:] = 0.0
        assert got[1] <= n + 1  # never more than the uniform grid's samples
        seen["no check"] += got[1] == 0 and got[0]
        seen["first round without the start"] += ka > w.threshold and got[1] > 0
        seen["several rounds"] += got[1] > 1 + K.FIRST_TEETH + 1
        seen["refused"] += not got[0]
    assert min(seen.values()) >= 2, seen


def test_the_clearances_returned_are_lower_bounds(panda):
    s, w = panda
    scratch, work = K.new_scratch(w), K.new_edge_work(w)
    found = 0
    for k, (a, b, ca, cb) in enumerate(_edges(s, w, 8, 60, [0.1, 0.5, 2.0])):
        ka, kb = _known(ca, cb, k)
        free, _, ga, gb = K.motion_from(a, b, ka, kb, w, scratch, work)
        assert ga <= ca + 1e-12 and gb <= cb + 1e-12  # never above the exact clearance
        assert ga >= ka and gb >= kb  # what was given, kept
        if free:
            assert ga > w.threshold and gb > w.threshold
            found += ka == UNKNOWN and kb == UNKNOWN
    assert found >= 3  # the check itself found both ends' clearances


def test_free_from_known_ends_is_free_between(panda):
    """Segments called free with their ends' exact clearances given (the closest to an obstacle on 101
    samples, and some certified by their ends alone) are free on the dense reference."""
    s, w = panda
    model, thr = s.robot.model, w.threshold
    scratch, work = K.new_scratch(w), K.new_edge_work(w)
    found, by_ends = [], []
    for a, b, ca, cb in _edges(s, w, 21, 300, [0.02, 0.1, 0.4, 1.2]):
        free, checks, _, _ = K.motion_from(a, b, ca, cb, w, scratch, work)
        if not free:
            continue
        d = np.empty(101)
        K.clearance_batch(a + np.linspace(0, 1, 101)[:, None] * (b - a), w, d)
        (by_ends if checks == 0 else found).append((d.min(), a, b))
    found.sort(key=lambda f: f[0])
    by_ends.sort(key=lambda f: f[0])
    near = [f for f in found if f[0] < 0.03]
    assert len(near) >= 6 and len(by_ends) >= 2
    for _, a, b in near[:6] + by_ends[:2]:
        assert reference._reference(model, w, a, b).min() > thr


def test_shallow_collisions_between_known_ends_are_refused(panda):
    """test_sphere_advance's segments through a shallow collision (less than 4 mm, both ends clear by
    2 cm or more, the collision far from them), now with both ends' clearances given: still refused."""
    s, w = panda
    model, robot, thr = s.robot.model, s.robot, w.threshold
    rng = np.random.default_rng(17)
    P = robot.random_q(rng, 6000)
    d = reference._distances(model, w, P)
    shallow = P[(d > -0.004) & (d <= thr)]
    assert len(shallow) >= 8
    scratch, work = K.new_scratch(w), K.new_edge_work(w)
    tried = 0
    for p in shallow:
        for _ in range(20):
            v = rng.normal(size=p.size)
            v *= rng.uniform(0.5, 2.0) / np.linalg.norm(v)
            tau = rng.uniform(0.1, 0.9)
            a, b = p - tau * v, p + (1.0 - tau) * v
            ca, cb = _clearance(w, a, b)
            if min(ca, cb) < 0.02:
                continue
            tried += 1
            assert not K.motion_from(a, b, ca, cb, w, scratch, work)[0]
            break
    assert tried >= 8


def test_a_path_checked_from_its_previous_ends_is_free(panda):
    """first_unsafe starts each segment from the clearance found at the previous one's end: the
    polylines it certifies are free at every 1e-4 of each segment on the reference."""
    s, w = panda
    model, robot, thr = s.robot.model, s.robot, w.threshold
    rng = np.random.default_rng(9)
    certified = 0
    while certified < 3:
        q = robot.random_q(rng)
        if not K.config_free(q, w):
            continue
        P = [q]
        for _ in range(3):
            P.append(np.clip(P[-1] + rng.normal(0.0, 0.25, q.size), robot.lower, robot.upper))
        P = np.array(P)
        if K.first_unsafe(P, w)[0] < 0:
            certified += 1
            for i in range(len(P) - 1):
                assert reference._reference(model, w, P[i], P[i + 1]).min() > thr
