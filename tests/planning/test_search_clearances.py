"""The compiled RRTConnect's node clearances (manip.planning._rrt_kernel: ``clear``, bound (4) of the
sphere kernel): kept in the caller's array, so that running the search in chunks of one iteration
grows the same trees, clearances and counts as one call; every clearance known is a lower bound of
that node's exact sphere clearance (``clearance_batch``) above the threshold; and the path found is
free at every 1e-4 of each segment on the collision tests' independent reference."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import tests.collision.test_sphere_advance as reference
from manip import Robot
from manip.collision import Scene
from manip.collision import _sphere_kernel as K
from manip.planning import _rrt_kernel as R
from manip.planning import rrt
from tests.support.recheck import BENCH_BOXES, panda_problems


@pytest.fixture(scope="module")
def panda():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = Scene(Robot.load("panda"))
    for name, size, T in BENCH_BOXES:
        s.add_box(name, size, T)
    return s, s.sphere_checker().world


def _search(s, w, qa, qb, seed, chunk):
    """rrt_connect from qa to qb (the arm's 7 joints), ``chunk`` iterations a call, until it ends."""
    joints = np.arange(7, dtype=np.int64)
    lo, hi = s.robot.lower[:7].copy(), s.robot.upper[:7].copy()
    step = rrt.RANGE_FRACTION * float(np.linalg.norm(hi - lo))
    cap = 4096
    nodes, parent = np.empty((2, cap, 7)), np.full((2, cap), -1, dtype=np.int64)
    clear = np.full((2, cap), K.UNKNOWN)
    nodes[0, 0], nodes[1, 0] = qa[:7], qb[:7]
    sizes = np.array([1, 1], dtype=np.int64)
    rng = np.array([np.uint64(seed)], dtype=np.uint64)
    counters = np.zeros(R.N_COUNTERS, dtype=np.int64)
    fine = rrt.fine_world(w, qa, joints, qb[None, :7])
    status = R.RUNNING
    while status == R.RUNNING and counters[R.ITERATIONS] < 2000:
        status = R.rrt_connect(
            w, fine, qa, joints, lo, hi, step, nodes, parent, clear, sizes, rng, counters, 10**6, chunk, 10
        )
    return status, nodes, parent, clear, sizes, counters


def test_chunks_do_not_change_the_search_and_its_clearances(panda):
    s, w = panda
    for k, (qa, qb) in enumerate(panda_problems(s, 3, 5)):
        one = _search(s, w, qa, qb, k, 10**6)
        many = _search(s, w, qa, qb, k, 1)
        assert one[0] == many[0] == R.FOUND
        sizes = one[4]
        assert np.array_equal(sizes, many[4]) and np.array_equal(one[5][:3], many[5][:3])
        assert one[5][R.ITERATIONS] == many[5][R.ITERATIONS]
        for t in range(2):
            n = sizes[t]
            assert np.array_equal(one[1][t, :n], many[1][t, :n])
            assert np.array_equal(one[2][t, :n], many[2][t, :n])
            assert np.array_equal(one[3][t, :n], many[3][t, :n])


def test_node_clearances_are_lower_bounds_and_the_path_is_free(panda):
    s, w = panda
    model, thr = s.robot.model, w.threshold
    known = 0
    for k, (qa, qb) in enumerate(panda_problems(s, 3, 6)):
        status, nodes, parent, clear, sizes, counters = _search(s, w, qa, qb, k, 64)
        assert status == R.FOUND
        for t in range(2):
            n = sizes[t]
            Q = np.repeat(qa[None, :], n, axis=0)
            Q[:, :7] = nodes[t, :n]
            exact = np.empty(n)
            K.clearance_batch(Q, w, exact)
            got = clear[t, :n]
            mask = got > K.UNKNOWN
            known += mask.sum()
            assert np.all(got[mask] <= exact[mask] + 1e-12)
            assert np.all(got[1:] > thr)  # every node but the root was checked free, as some motion's end
        W, _ = R.path_of(nodes, parent, counters[R.LINK0], counters[R.LINK1])
        for i in range(len(W) - 1):
            a, b = qa.copy(), qa.copy()
            a[:7], b[:7] = W[i], W[i + 1]
            assert reference._reference(model, w, a, b).min() > thr
    assert known >= 20
