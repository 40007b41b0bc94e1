"""The sphere kernel's work arrays (``new_scratch``: views into three allocations) and their reuse: the
views do not overlap, and a scratch reused across calls (a colliding batch, then a free one, an
edge's inflations set and reset, blocks of every size) gives every row the answer of the reference
written in tests/collision/test_sphere_batch_simd.py (Pinocchio's forward kinematics and closed-form
distances), the same as a fresh scratch's."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from manip.collision import _sphere_kernel as K
from manip.collision import sphere_model
from manip.collision.fast import SphereChecker
from manip.errors import ShapeError
from tests.collision.test_sphere_batch_simd import reference


@pytest.fixture(scope="module")
def split(bench_panda):
    """(scene, checker, free rows, colliding rows, their reference clearances) on the benchmark's
    scene, each row at least 1e-9 m from the threshold on the reference (no verdict within rounding)."""
    s, checker = bench_panda
    w = checker.world
    Q = s.robot.random_q(np.random.default_rng(21), 3000)
    ref = reference(s, w, Q)
    sure = np.abs(ref - w.threshold) > 1e-9
    free, hit = sure & (ref > w.threshold), sure & (ref < w.threshold)
    assert free.sum() >= 200 and hit.sum() >= 200
    return s, checker, Q[free], Q[hit], ref[free], ref[hit]


def test_scratch_views_are_shaped_and_disjoint(bench_panda):
    w = bench_panda[1].world
    J, S, G, nq, L, C = len(w.parents), len(w.sradius), len(w.gradius), w.nq, K.LANES, K.CHUNK
    scratch = K.new_scratch(w)
    shapes = [(J, 3, 3), (J, 3), (S, 3), (G, 3), (G,), (S,), (G,), (C, nq), (C,), (J * 12 * L,), (G * 3 * L,)]
    shapes += [(S * 3 * L,), ((nq + 1) * L,), (3 * L,), (L,), (L,), (L,), (L,), (L,), (12 * L,)]
    kinds = [np.float64] * 4 + [np.bool_] + [np.float64] * 10 + [np.int64] * 4 + [np.float64]
    assert [a.shape for a in scratch] == shapes
    assert [a.dtype for a in scratch] == [np.dtype(k) for k in kinds]
    assert all(a.flags.c_contiguous and a.flags.writeable for a in scratch)
    assert not scratch[4].any() and not scratch[5].any() and not scratch[6].any()  # placed flags, inflations
    for a, b in itertools.combinations(scratch, 2):
        assert not np.shares_memory(a, b)
    for a in scratch:
        a[...] = 0
    for i, a in enumerate(scratch):  # each view written in turn: every other one stays 0
        a[...] = 7
        assert a.all() and not any(b.any() for j, b in enumerate(scratch) if j != i)
        a[...] = 0


def test_a_reused_scratch_keeps_no_state(split):
    """One scratch through a colliding batch, a free one, an edge (its inflations set and reset) and
    blocks of every size: each row's clearance is the reference's and a fresh scratch's."""
    s, checker, F, H, ref_f, ref_h = split
    w = checker.world
    thr, scratch = w.threshold, K.new_scratch(w)
    cases = [(H[:64], ref_h[:64]), (F[:64], ref_f[:64]), (H[64:67], ref_h[64:67]), (F[64:65], ref_f[64:65])]
    mixed = np.concatenate([F[100:140], H[100:140]])
    order = np.random.default_rng(4).permutation(len(mixed))
    cases.append((mixed[order], np.concatenate([ref_f[100:140], ref_h[100:140]])[order]))
    for n in (1, 2, 3, 4, 5, 31, 32, 33, 63, 64, 65):
        cases.append((F[150 : 150 + n], ref_f[150 : 150 + n]))
        cases.append((H[150 : 150 + n], ref_h[150 : 150 + n]))
    for round_ in range(2):
        for Q, ref in cases:
            Q = np.ascontiguousarray(Q)
            d, fresh = np.empty(len(Q)), np.empty(len(Q))
            assert K.rows(Q, len(Q), w, scratch, 1e3, -1e300, d) == len(Q)
            K.rows(Q, len(Q), w, K.new_scratch(w), 1e3, -1e300, fresh)
            assert np.array_equal(d, fresh)
            assert np.allclose(d, np.minimum(ref, 1e3), rtol=0, atol=1e-9)
            v = np.empty(len(Q))
            K.rows(Q, len(Q), w, scratch, thr + 1e-12, thr, v)  # the verdicts' query
            assert ((v > thr) == (ref > thr)).all()
        if round_ == 0:  # an edge between two free rows sets the inflations, then resets them
            K.motion_count(F[0], F[1], w, scratch)
            assert not scratch[5].any() and not scratch[6].any()


def test_checker_batches_in_any_order_are_the_reference(split):
    s, checker, F, H, ref_f, ref_h = split
    thr = checker.world.threshold
    rng = np.random.default_rng(9)
    for n in (64, 1, 64, 3, 17, 64, 70, 2):
        for Q, ref in ((H, ref_h), (F, ref_f)):
            i = rng.integers(0, len(Q) - n)
            free = checker.free_batch(Q[i : i + n])
            clear = checker.clearance_batch(Q[i : i + n])
            assert (free == (ref[i : i + n] > thr)).all()
            assert np.allclose(clear, np.minimum(ref[i : i + n], 1e3), rtol=0, atol=1e-9)


def test_free_of_one_configuration_on_every_path(split):
    """SphereChecker.free: the reference's verdict through its first call and the cached entry, for an
    array as it is, a read-only one, a strided one and a list; NaN or inf refused by name on either path."""
    s, checker, F, H, ref_f, ref_h = split
    thr = checker.world.threshold
    rows = np.concatenate([F[:20], H[:20]])
    want = np.concatenate([ref_f[:20], ref_h[:20]]) > thr
    fresh = SphereChecker(s, sphere_model(s))
    assert fresh.free(rows[0]) == want[0]  # the first call: the input checked, the entry looked up
    for q, ok in zip(rows, want):
        frozen = q.copy()
        frozen.setflags(write=False)
        assert fresh.free(q) == ok and fresh.free(frozen) == ok
        strided = np.stack([q, q], axis=1)[:, 0]  # not C-contiguous: the checked path
        assert fresh.free(list(q)) == ok and fresh.free(strided) == ok
    for bad in (np.nan, np.inf, -np.inf):
        q = rows[0].copy()
        q[3] = bad
        with pytest.raises(ShapeError, match="q"):
            fresh.free(q)
        with pytest.raises(ShapeError, match="q"):
            SphereChecker(s, sphere_model(s)).free(q)  # before any entry is cached
