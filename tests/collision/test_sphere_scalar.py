"""The sphere kernel's check of one configuration (``check``, and ``rows`` on fewer than 4 rows, both
``_check``) against the numpy reference of test_sphere_batch_simd.py: Pinocchio's forward kinematics
of every sphere centre, each sphere grown by an inflation (as an edge's samples are), and the
closed-form distances of every checked pair's spheres, brute force, capped. Its bounding-sphere
skips (a geometry's bounding sphere against an obstacle's box or another geometry's, one sphere
against a geometry's bounding sphere) may only pass over distances no smaller than the best so far:
a skip that passes over a nearer pair returns a larger minimum (or misses a collision), which these
tests catch. Random configurations of the Panda among the benchmark's wall and table (free and
colliding) and of a robot with every obstacle kind, a mesh and a point cloud; caps from the free
check's to 1 km; inflations from none to the largest an edge uses."""

from __future__ import annotations

import numpy as np
import pytest

from manip.collision import _sphere_kernel as K
from tests.collision.test_sphere_batch_simd import _odd, reference


def _inflate(w, scratch, infl):
    """The inflations in the scratch as an edge's _inflate leaves them: per sphere, and their largest
    per geometry."""
    scratch[5][:] = infl
    for g in range(len(w.gradius)):
        scratch[6][g] = infl[w.gstart[g] : w.gstart[g + 1]].max()


@pytest.fixture(scope="module")
def worlds(bench_panda, tmp_path_factory):
    return {"panda": bench_panda, "odd": (lambda s: (s, s.sphere_checker()))(_odd(tmp_path_factory.mktemp("odd")))}


def _cases(w, rng):
    """(cap, stop, inflations [S]) to try: the free check's, clearances and a cap between."""
    S, thr = len(w.sradius), w.threshold
    return [
        (thr + 1e-12, thr, np.zeros(S)),
        (0.1, thr, np.zeros(S)),
        (0.1, thr, rng.uniform(0.0, 0.01, S)),  # an edge's samples: each sphere by at most delta
        (0.03, thr, np.full(S, w.delta)),
        (1e3, -1e300, np.zeros(S)),  # a clearance: never ends early
        (1e3, -1e300, rng.uniform(0.0, 0.01, S)),
    ]


@pytest.mark.parametrize("which", ["panda", "odd"])
def test_one_configuration_is_the_capped_minimum_of_the_spheres(worlds, which):
    s, checker = worlds[which]
    w = checker.world
    rng = np.random.default_rng(21)
    Q = s.robot.random_q(rng, 600)
    scratch = K.new_scratch(w)
    seen_free = seen_hit = seen_capped = 0
    try:
        for cap, stop, infl in _cases(w, rng):
            ref = np.minimum(reference(s, w, Q, infl), cap)
            _inflate(w, scratch, infl)
            got = np.array([K.check(q, w, scratch, cap, stop) for q in Q])
            free = ref > stop + 1e-9
            hit = ref <= stop - 1e-9  # within rounding of stop either way may hold
            # free: the minimum itself (Pinocchio's and the kernel's kinematics agree to ~1e-15)
            assert np.abs(got[free] - ref[free]).max(initial=0.0) <= 1e-12
            # a collision: some distance <= stop (the check ends at the first it finds)
            assert (got[hit] <= stop).all() and (got[hit] >= ref[hit] - 1e-12).all()
            seen_free, seen_hit = seen_free + free.sum(), seen_hit + hit.sum()
            seen_capped += (free & (ref >= cap)).sum()
            if stop < 0:  # never ends early: the minimum at every row
                assert np.allclose(got, ref, rtol=0, atol=1e-12)
    finally:
        _inflate(w, scratch, np.zeros(len(w.sradius)))
    assert seen_free > 500 and seen_hit > 500 and seen_capped > 20  # each case seen


@pytest.mark.parametrize("which", ["panda", "odd"])
def test_fewer_than_four_rows_are_each_one_configuration(worlds, which):
    s, checker = worlds[which]
    w = checker.world
    rng = np.random.default_rng(22)
    Q = s.robot.random_q(rng, 300)
    scratch = K.new_scratch(w)
    Qs, out = scratch[7], scratch[8]
    try:
        for cap, stop, infl in _cases(w, rng):
            ref = np.minimum(reference(s, w, Q, infl), cap)
            _inflate(w, scratch, infl)
            for start in range(0, len(Q) - 3, 3):
                for n in (1, 2, 3):
                    Qs[:n] = Q[start : start + n]
                    r = ref[start : start + n]
                    assert K.rows(Qs, n, w, scratch, cap, stop, out) == n
                    free = r > stop + 1e-9
                    assert np.abs(out[:n][free] - r[free]).max(initial=0.0) <= 1e-12
                    assert (out[:n][r <= stop - 1e-9] <= stop).all()
                    # up to the first collision only: the rows checked, the last of them colliding
                    Qs[:n] = Q[start : start + n]
                    done = K.rows(Qs, -n, w, scratch, cap, stop, out)
                    unsure = np.abs(r - stop) <= 1e-9
                    if unsure[:done].any():
                        continue
                    first = np.flatnonzero(r <= stop)
                    assert done == (first[0] + 1 if len(first) else n)
                    assert np.abs(out[:done][r[:done] > stop] - r[:done][r[:done] > stop]).max(initial=0.0) <= 1e-12
    finally:
        _inflate(w, scratch, np.zeros(len(w.sradius)))


def test_nan_and_inf_read_as_a_collision(worlds):
    s, checker = worlds["panda"]
    w = checker.world
    scratch = K.new_scratch(w)
    q = s.robot.random_q(np.random.default_rng(23))
    for bad in (np.nan, np.inf, -np.inf, 1e300):
        for j in (0, 4, w.nq - 1):
            x = q.copy()
            x[j] = bad
            for cap, stop in ((w.threshold + 1e-12, w.threshold), (1e3, -1e300)):
                assert K.check(x, w, scratch, cap, stop) == -1e300
