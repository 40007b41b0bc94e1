"""The sphere kernel's lane-parallel batch check (``rows`` on 4 or more rows) against a reference
written here: Pinocchio's forward kinematics of every sphere centre and the closed-form distances of a
sphere to a box, sphere, cylinder, capsule, half-space and to a set of spheres (brute force), over
thousands of random configurations, with NaN and inf rows, continuous, unaligned and prismatic joints,
a mesh and a point cloud (sets of spheres) and every primitive kind. Batch sizes cover the rows
checked one by one (fewer than 4 in a block), a partial block and several blocks."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.collision import Scene
from manip.collision import _sphere_kernel as K
from manip.errors import ShapeError
from manip.spatial import transform
from tests.collision.shapes import convex_mesh, write_obj
from tests.collision.test_sphere_kernel import ODD_URDF
from tests.support.recheck import BENCH_BOXES


def _quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*args, **kwargs)


def _panda():
    s = _quiet(Scene, _quiet(Robot.load, "panda"))
    for name, size, T in BENCH_BOXES:
        s.add_box(name, size, T)
    return s


def _odd(tmp_path):
    rng = np.random.default_rng(5)
    s = _quiet(Scene, _quiet(Robot.from_urdf, ODD_URDF), margin=0.01)
    s.add_box("box", [0.2, 0.3, 0.2], transform(R=pin.utils.rotate("z", 0.4), p=[0.4, 0.2, 0.4]))
    s.add_sphere("ball", 0.12, transform(p=[-0.4, 0.3, 0.5]))
    s.add_cylinder("post", 0.05, 1.0, transform(R=pin.utils.rotate("y", 0.3), p=[0.3, -0.5, 0.5]))
    s.add_capsule("bar", 0.04, 0.6, transform(R=pin.utils.rotate("x", 1.2), p=[-0.3, -0.4, 0.7]))
    s.add_plane("floor", [0, 0, 1], -0.3)
    v, f, _ = convex_mesh(rng, 40)
    inward = np.einsum("ij,ij->i", np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), v[f].mean(axis=1)) < 0
    f[inward] = f[inward][:, ::-1]
    write_obj(tmp_path / "rock.obj", v * 2, f)
    s.add_mesh("rock", tmp_path / "rock.obj", transform(p=[0.0, 0.75, 0.5]))
    cloud = rng.normal(size=(300, 3)) * [0.08, 0.08, 0.3] + [0.55, -0.1, 0.3]
    s.add_point_cloud("cloud", cloud, radius=0.01)
    return s


def _centres(s, w, Q):
    """[N x S x 3] every robot sphere's centre at each row of Q, by Pinocchio."""
    model, data = s.robot.model, s.robot.model.createData()
    out = np.empty((len(Q), len(w.sradius), 3))
    for i, q in enumerate(Q):
        pin.forwardKinematics(model, data, q)
        R = np.array([data.oMi[j].rotation for j in range(model.njoints)])
        p = np.array([data.oMi[j].translation for j in range(model.njoints)])
        out[i] = np.einsum("sij,sj->si", R[w.sjoint], w.scentre) + p[w.sjoint]
    return out


def _set_spheres(w, k):
    """Set k's spheres (centres, radii): the items of its cells."""
    cells = int(np.prod(w.set_dims[k]))
    a, b = w.cstart[w.set_coff[k]], w.cstart[w.set_coff[k] + cells]
    return w.items_c[a:b], w.items_r[a:b]


def _obstacle_distance(ob, w, o, X, r):
    """[...] signed distance of the spheres (X [... x 3], r [...]) to obstacle ``ob`` (closed forms)."""
    if ob.kind in ("mesh", "point_cloud"):
        c, rr = _set_spheres(w, int(w.osize[o, 0]))
        d = np.linalg.norm(X[..., None, :] - c, axis=-1) - rr
        return d.min(axis=-1) - r
    T = np.asarray(ob.T)
    L = (X - T[:3, 3]) @ T[:3, :3]  # R^T (x - p)
    if ob.kind == "plane":
        return L[..., 2] - r
    if ob.kind == "box":
        e = np.abs(L) - np.asarray(ob.size) / 2
        return np.linalg.norm(np.maximum(e, 0), axis=-1) + np.minimum(e.max(axis=-1), 0) - r
    rad = ob.size[0]
    if ob.kind == "sphere":
        return np.linalg.norm(L, axis=-1) - rad - r
    half = ob.size[1] / 2
    if ob.kind == "capsule":
        z = L[..., 2] - np.clip(L[..., 2], -half, half)
        return np.sqrt(L[..., 0] ** 2 + L[..., 1] ** 2 + z**2) - rad - r
    e0, e1 = np.hypot(L[..., 0], L[..., 1]) - rad, np.abs(L[..., 2]) - half  # cylinder
    return np.hypot(np.maximum(e0, 0), np.maximum(e1, 0)) + np.minimum(np.maximum(e0, e1), 0) - r


def reference(s, w, Q, infl=0.0):
    """[N] the smallest sphere distance over the checked pairs at each row of Q, each sphere's radius
    grown by ``infl`` [S] (or a scalar)."""
    X, r, gs = _centres(s, w, Q), w.sradius + infl, w.gstart
    best = np.full(len(Q), np.inf)
    obstacles = list(s.obstacles.values())
    for a, b in w.obs_pairs:
        sl = slice(gs[a], gs[a + 1])
        best = np.minimum(best, _obstacle_distance(obstacles[b], w, b, X[:, sl], r[sl]).min(axis=1))
    for a, b in w.self_pairs:
        A, B = slice(gs[a], gs[a + 1]), slice(gs[b], gs[b + 1])
        d = np.linalg.norm(X[:, A, None] - X[:, None, B], axis=-1) - r[A][:, None] - r[B][None]
        best = np.minimum(best, d.min(axis=(1, 2)))
    return best


@pytest.fixture(scope="module")
def worlds(tmp_path_factory):
    out = []
    for s in (_panda(), _odd(tmp_path_factory.mktemp("odd"))):
        out.append((s, s.sphere_checker()))
    return out


@pytest.mark.parametrize("which", [0, 1])
def test_batch_verdicts_and_clearances_are_the_references(worlds, which):
    s, checker = worlds[which]
    w = checker.world
    kinds = {ob.kind for ob in s.obstacles.values()}
    assert which == 0 or kinds == {"box", "sphere", "cylinder", "capsule", "plane", "mesh", "point_cloud"}
    rng = np.random.default_rng(11 + which)
    Q = s.robot.random_q(rng, 3000)
    ref = reference(s, w, Q)
    thr = w.threshold
    free = checker.free_batch(Q)
    clear = checker.clearance_batch(Q)
    sure = np.abs(ref - thr) > 1e-9  # a verdict within rounding of the threshold may go either way
    assert 0.1 < free.mean() < 0.95
    assert (free[sure] == (ref[sure] > thr)).all()
    assert (clear <= ref + 1e-12).all()  # a lower bound...
    assert np.allclose(clear, np.minimum(ref, 1e3), rtol=0, atol=1e-9)  # ...and the spheres' own distance
    for n in (1, 3, 4, 5, 31, 32, 33, 64, 100):  # one by one (to an ulp), a partial block, blocks
        i = rng.integers(0, len(Q) - n)
        assert (checker.free_batch(Q[i : i + n])[sure[i : i + n]] == free[i : i + n][sure[i : i + n]]).all()
        assert np.allclose(checker.clearance_batch(Q[i : i + n]), clear[i : i + n], rtol=0, atol=1e-15)


@pytest.mark.parametrize("which", [0, 1])
def test_rows_with_nan_and_inf_rows_and_the_first_hit(worlds, which):
    s, checker = worlds[which]
    w = checker.world
    rng = np.random.default_rng(3)
    Q = s.robot.random_q(rng, 64)
    Q[[5, 40], 1] = np.nan
    Q[17, 0] = np.inf
    Q[50, -1] = -np.inf
    out = np.empty(64, dtype=bool)
    assert K.free_batch(Q, w, out) == 4  # the rows holding NaN or inf, reported...
    assert not out[[5, 17, 40, 50]].any()  # ...and not free
    good = np.setdiff1d(np.arange(64), [5, 17, 40, 50])
    ref = reference(s, w, Q[good])
    sure = np.abs(ref - w.threshold) > 1e-9
    assert (out[good][sure] == (ref > w.threshold)[sure]).all()
    gap = np.empty(64)
    assert K.clearance_batch(Q, w, gap) == 4 and (gap[[5, 17, 40, 50]] == -1e300).all()
    with pytest.raises(ShapeError):
        checker.free_batch(Q)
    # n < 0: up to the first row at or below stop (a NaN row counts), as row by row
    thr, scratch = w.threshold, K.new_scratch(w)
    F, C = Q[good][ref > thr + 1e-9], Q[good][ref < thr - 1e-9]
    assert len(F) >= 7 and len(C) >= 2
    for k in range(20):
        hit = Q[[5]] if k % 3 == 0 else C[[k % 2]]  # a NaN row or a colliding one
        block = np.ascontiguousarray(np.concatenate([F[:7][np.arange(3 + k) % 7], hit, F[:7], C[:1]]))
        d = np.empty(len(block))
        done = K.rows(block, -len(block), w, scratch, thr + 1e-12, thr, d)
        first = next(i for i, q in enumerate(block) if not K.check(q, w, scratch, thr + 1e-12, thr) > thr)
        assert done == first + 1 and not d[first] > thr and (d[:first] > thr).all()


def test_lanes_poses_are_forward_bit_for_bit(worlds):
    """The lanes' forward kinematics is _forward's, operation for operation (bit for bit), and the
    batch's clearances are the one-by-one check's (up to an ulp: a pair found far rounds its bound
    differently in the two)."""
    for s, checker in worlds:
        w = checker.world
        J = w.parents.shape[0]
        Q = s.robot.random_q(np.random.default_rng(8), K.LANES)
        Q[3, 0] = 2e4  # beyond sincos's polynomial range: libm's
        scratch = K.new_scratch(w)
        out = np.empty(K.LANES)
        K.rows(Q, K.LANES, w, scratch, 1e3, -1e300, out)
        T = scratch[9].reshape(J, 12, K.LANES)
        oR, op = np.empty((J, 3, 3)), np.empty((J, 3))
        for lane, q in enumerate(Q):
            K.forward(q, w, oR, op)
            assert np.array_equal(T[:, :9, lane].reshape(J, 3, 3), oR) and np.array_equal(T[:, 9:, lane], op)
        one = np.array([K.check(q, w, scratch, 1e3, -1e300) for q in Q])
        assert np.allclose(out, one, rtol=0, atol=1e-15)
