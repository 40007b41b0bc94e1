"""The compiled shortcutting (manip.planning._rrt_kernel.shortcut, called by manip.planning.rrt.solve):
lazy passes whose motions are probed and certified once the path is made, a pass that certifies each
motion as it is taken, and the record of segments known free or not. Checked independently of it:
every segment of the result by the sphere checker's own motion test (``SphereChecker.motion_free``, one
call per segment; the finer inflation of an end near an obstacle for the first and last), the sampled
path by plain Pinocchio + coal, the ends and the length against the path found, the budget, and the
same answer for the same input."""

from __future__ import annotations

import numpy as np
import pytest

from manip.planning import rrt
from manip.planning._rrt_kernel import N_COUNTERS, _on, shortcut
from tests.planning.test_simplify_checks import _certified
from tests.support.recheck import BENCH_BOXES, Polyline, bench_scene, colliding_samples, panda_problems

NEAR_START = 1  #: a benchmark problem whose start is 3.5 mm from the wall on the spheres (< delta, 1 cm)


@pytest.fixture(scope="module")
def panda():
    return bench_scene()


@pytest.fixture(scope="module")
def problems(panda):
    return panda_problems(panda, 40, 2026)


@pytest.fixture(scope="module")
def found(panda, problems):
    """(problem index, start, goal, the path found, unsimplified [m x 7], the fine world) of eight
    problems whose ends are free on the spheres, the near-start one among them."""
    checker = panda.sphere_checker()
    joints = np.arange(7)
    lo, hi = panda.robot.lower[joints], panda.robot.upper[joints]
    out = []
    for i, (qa, qb) in enumerate(problems):
        if not (checker.free(qa) and checker.free(qb)) or (len(out) >= 7 and i != NEAR_START):
            continue
        goals = qb[joints][None]
        _, W, _, _, _ = rrt.solve(checker.world, qa, joints, lo, hi, goals, None, 200_000, i, False)
        assert W is not None
        out.append((i, qa, qb, W, rrt.fine_world(checker.world, qa, joints, goals)))
        if len(out) >= 8 and any(case[0] == NEAR_START for case in out):
            break
    return out


def _run(checker, qa, W, fine, budget=rrt.SIMPLIFY_CHECKS, margin=rrt.PROBE_MARGIN, attempts=rrt.LAZY_ATTEMPTS):
    counters = np.zeros(N_COUNTERS, dtype=np.int64)
    cuts = np.asarray(rrt.CORNER_CUTS, dtype=float)
    P = shortcut(checker.world, fine, qa, np.arange(7), W, budget, counters, cuts, float(margin), attempts)
    return P, int(counters[0])


def _full(q, W):
    P = np.repeat(q[None, :], len(W), axis=0)
    P[:, :7] = W
    return P


def _length(P):
    return float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())


def test_on_a_segment_against_its_closed_form():
    """_on: the points a + t (b - a) for t in [0, 1] lie on a-b, those past its ends or off its line do
    not (a point 1e-6 off in one coordinate, far above the tolerance)."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        a, b = rng.uniform(-2, 2, 7), rng.uniform(-2, 2, 7)
        for t in (0.0, 0.3, 0.6, 1.0):
            assert _on(a + t * (b - a), a, b)
        assert not _on(a + 1.01 * (b - a), a, b)
        assert not _on(a - 0.01 * (b - a), a, b)
        off = a + 0.5 * (b - a)
        off[rng.integers(7)] += 1e-6
        assert not _on(off, a, b)
    a = rng.uniform(-2, 2, 7)
    assert _on(a, a, a) and not _on(a + 1e-6, a, a)  # a zero-length segment holds its point alone


def test_shortcut_paths_are_certified_shorter_with_the_same_ends(panda, found):
    """The shortened paths: no longer than the path found, from the start to the goal, every segment
    certified by its own motion test, and free on the meshes (plain coal, 2 mrad samples) for two."""
    checker = panda.sphere_checker()
    shorter = 0
    for n, (i, qa, qb, W, fine) in enumerate(found):
        P, _ = _run(checker, qa, W, fine)
        F = _full(qa, P)
        np.testing.assert_array_equal(F[0], qa)
        np.testing.assert_array_equal(F[-1], qb)
        assert _length(F) <= _length(_full(qa, W)) + 1e-9
        shorter += _length(F) < 0.97 * _length(_full(qa, W))
        assert _certified(checker, F), f"problem {i}"
        if n < 2 or i == NEAR_START:
            obstacles = [("box", size, T) for _, size, T in BENCH_BOXES]
            vmax = float(np.abs(np.diff(F, axis=0)).max())
            robot = panda.robot
            args = (robot.model, robot.urdf, robot.package_dirs, robot.srdf, obstacles, Polyline(F), 4e-3, vmax)
            assert colliding_samples(*args)[0] == 0
    assert shorter >= len(found) // 2  # the shortcutting does shorten (most paths found are 20-40 % longer)


def test_the_lazy_and_the_eager_passes_and_a_weak_probe_all_give_certified_paths(panda, found):
    """With no lazy pass (every motion certified as taken), and with a probe that accepts any motion
    whose samples are free (no clearance margin: more lazy paths fail their certification, the next
    pass avoiding the segments found not free, then the eager pass), the paths stay certified."""
    checker = panda.sphere_checker()
    for i, qa, qb, W, fine in found:
        for margin, attempts in ((3.0, 0), (0.0, 1), (0.0, 3)):
            P, _ = _run(checker, qa, W, fine, margin=margin, attempts=attempts)
            F = _full(qa, P)
            assert _length(F) <= _length(_full(qa, W)) + 1e-9
            np.testing.assert_array_equal(F[[0, -1]], np.stack([qa, qb]))
            assert _certified(checker, F), f"problem {i}, margin {margin}, attempts {attempts}"


def test_the_budget_is_kept(panda, found):
    """No check at a budget of 0 (the path found, its repeated waypoints dropped); at 10 and 40 checks
    the count stays within the budget plus one motion's checks (each starts below it), the path
    certified; the default budget (300) is kept likewise."""
    checker = panda.sphere_checker()
    for i, qa, _qb, W, fine in found:
        P, used = _run(checker, qa, W, fine, budget=0)
        assert used == 0
        np.testing.assert_array_equal(P, W)  # the search's waypoints are distinct
        for budget in (10, 40, rrt.SIMPLIFY_CHECKS):
            P, used = _run(checker, qa, W, fine, budget=budget)
            one = max(np.abs(np.diff(W, axis=0)).max(), 1.0) * 1000  # a generous bound on one motion's samples
            assert used <= budget + one
            assert _certified(checker, _full(qa, P)), f"problem {i}, budget {budget}"


def test_the_same_input_gives_the_same_path(panda, found):
    checker = panda.sphere_checker()
    i, qa, qb, W, fine = found[0]
    (P1, n1), (P2, n2) = _run(checker, qa, W, fine), _run(checker, qa, W, fine)
    np.testing.assert_array_equal(P1, P2)
    assert n1 == n2
    joints = np.arange(7)
    lo, hi = panda.robot.lower[joints], panda.robot.upper[joints]
    a = rrt.solve(checker.world, qa, joints, lo, hi, qb[joints][None], None, 200_000, 7, True)
    b = rrt.solve(checker.world, qa, joints, lo, hi, qb[joints][None], None, 200_000, 7, True)
    np.testing.assert_array_equal(a[1], b[1])
    assert a[4] == b[4]
