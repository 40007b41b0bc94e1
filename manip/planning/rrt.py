"""The compiled RRTConnect behind :func:`manip.planning.plan` on the sphere checker (the driver of
:mod:`._rrt_kernel`): the trees allocated and grown, the search run in chunks of iterations with the
clock read between them, then the compiled shortcutting.

Why compiled (benchmarks/bench_search.py; measured interleaved in one process on the benchmark's
Panda problems, under load): OMPL's RRTConnect with validators calling the sphere checker pays a
Python callback per state and per motion (OMPL's bindings take no batch), 18-64 us per configuration
checked against 15-31 us compiled; the compiled search makes no Python call between two checks.
OMPL's simplifier shortens more (more attempts), at a higher cost.
"""

from __future__ import annotations

import math
import time

import numpy as np

RANGE_FRACTION = 0.2  #: the extension step over the diagonal of the sampled box (OMPL's RRTConnect default)
SIMPLIFY_CHECKS = 300  #: the simplification's budget in configurations checked (a path gives one result)
CORNER_CUTS = (0.6, 0.3)  #: a corner cut's points at these fractions of the segments from the vertex, largest first
PROBE_MARGIN = 4.0  #: a probed shortcut clear by this many edge inflations is certified only at the end
LAZY_ATTEMPTS = 3  #: lazy passes (certified at the end) before the pass that certifies each motion as taken
FINE_FLOOR = 2e-4  #: [m] the smallest edge inflation of the motions from a start or goal near an obstacle
_FIRST_CHUNK, _LAST_CHUNK = 16, 512  # iterations per kernel call: doubled from the first up to the last
_CAPACITY = 1024  # nodes per tree at first (doubled when full)


def solve(world, qfull, joints, lo, hi, goals, time_limit, max_checks, seed, simplify):
    """RRTConnect from ``qfull[joints]`` to any of ``goals`` [g x k] in the box [lo, hi], then shortcut.

    Args:
        world: the sphere checker's arrays (``SphereChecker.world``).  qfull [nq]: the start; its
            other joints stay.  joints [k]: the planned joints.  time_limit [s] or None; max_checks
            or None (at least one given): whichever ends first ends the search (the clock is read
            between chunks of iterations, so a time limit is kept to within a chunk, about a
            millisecond; the check budget exactly, at the first iteration past it).
        seed: an integer.  simplify: shortcut the path found.

    Returns:
        (status in words, waypoints [m x k] or None, search [s], simplification [s], checks made)
    """
    from ._rrt_kernel import (  # numba: its machine code loaded on the first compiled search
        CHECKS,
        FOUND,
        FULL,
        ITERATIONS,
        LINK0,
        LINK1,
        N_COUNTERS,
        RUNNING,
        UNKNOWN,
        path_of,
        rrt_connect,
        shortcut,
    )

    key = _key(world)  # the kernels called without numba's typing of the world (15 -> 8 us a call)
    joints = np.array(joints, dtype=np.int64)  # fresh arrays of one type each: see _call
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    qfull = np.array(qfull, dtype=float)
    goals = np.array(goals, dtype=float).reshape(-1, len(joints))
    diagonal = float(np.linalg.norm(hi - lo))
    step = RANGE_FRACTION * diagonal
    reserve = math.ceil(diagonal / max(step, 1e-12)) + 2
    cap = max(_CAPACITY, 2 * (len(goals) + reserve))
    nodes, parent = np.empty((2, cap, len(joints))), np.full((2, cap), -1, dtype=np.int64)
    clear = np.full((2, cap), UNKNOWN)  # the nodes' sphere clearances, found by the search
    nodes[0, 0] = qfull[joints]
    nodes[1, : len(goals)] = goals
    sizes = np.array([1, len(goals)], dtype=np.int64)
    rng = np.array([np.uint64(int(seed) % 2**64)], dtype=np.uint64)
    fine = fine_world(world, qfull, joints, goals, key)
    counters = np.zeros(N_COUNTERS, dtype=np.int64)
    budget = np.iinfo(np.int64).max if max_checks is None else int(max_checks)
    deadline = math.inf if time_limit is None else float(time_limit)
    chunk, status = _FIRST_CHUNK, RUNNING
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < deadline:  # the clock read before each chunk, the first included
        trees = (nodes, parent, clear, sizes)
        args = (world, fine, qfull, joints, lo, hi, step, *trees, rng, counters, budget, chunk, reserve)
        status = _call(rrt_connect, args, key)
        if status == FULL:
            nodes, parent, clear = _grown(nodes, parent, clear)
        elif status != RUNNING:
            break
        chunk = min(2 * chunk, _LAST_CHUNK)
    search_s = time.perf_counter() - t0
    if status != FOUND:
        return f"no solution after {int(counters[ITERATIONS])} iterations", None, search_s, 0.0, int(counters[0])
    t0 = time.perf_counter()
    W, _root = _call(path_of, (nodes, parent, int(counters[LINK0]), int(counters[LINK1])), key)
    if simplify:
        cuts = np.array(CORNER_CUTS, dtype=float)
        budget, margin, attempts = int(SIMPLIFY_CHECKS), float(PROBE_MARGIN), int(LAZY_ATTEMPTS)
        W = _call(shortcut, (world, fine, qfull, joints, W, budget, counters, cuts, margin, attempts), key)
    return "exact", W, search_s, time.perf_counter() - t0, int(counters[CHECKS])


def fine_world(world, qfull, joints, goals, key=None):
    """``world`` with its edge inflation (``delta``) at most half the sphere clearance of the start
    and of the goals [g x k] (at least :data:`FINE_FLOOR`): the search and the simplification check
    the motions from those ends on it. The bound of the kernel grows every sphere by up to delta on
    a motion, so from a start 3 mm from the wall no motion of the default 1 cm would be certified
    (three of the benchmark's 40 problems); ``world`` itself when the ends are clear."""
    from ..collision._sphere_kernel import clearance_batch

    Q = np.repeat(np.asarray(qfull, dtype=float)[None, :], len(goals) + 1, axis=0)  # a fresh array (_call)
    Q[1:, joints] = goals
    gap = np.empty(len(Q))
    _call(clearance_batch, (Q, world, gap), _key(world) if key is None else key)
    delta = min(world.delta, max(FINE_FLOOR, 0.5 * (float(gap.min()) - world.threshold)))
    if delta >= world.delta:
        return world
    copies = _LAST[2] if _LAST[0] is world else {}  # kept for the world _key keeps
    fine = copies.get(delta)
    if fine is None:
        if len(copies) >= 64:
            copies.clear()
        fine = copies[delta] = _with_delta(world, delta)
    return fine


def _with_delta(world, delta: float):
    """``world`` with its edge inflation ``delta`` replaced (:func:`manip.collision.fast.world_with`)."""
    from ..collision.fast import world_with

    return world_with(world, delta=delta)


def fine_motion_free(world, qa, qb, gap: float) -> bool:
    """The motion qa -> qb [nq each] is free at every configuration between on the spheres, checked
    at an edge inflation of at most half ``gap`` [m] (qa's sphere clearance over the threshold; at
    least :data:`FINE_FLOOR`): a motion from a configuration that close to an obstacle."""
    from ..collision._sphere_kernel import motion_free_count

    delta = min(world.delta, max(FINE_FLOOR, 0.5 * float(gap)))
    fine = world if delta >= world.delta else _with_delta(world, delta)
    qa, qb = np.ascontiguousarray(qa, dtype=float), np.ascontiguousarray(qb, dtype=float)
    return bool(motion_free_count(qa, qb, fine)[0])


def _call(fn, args: tuple, key: tuple):
    """``fn(*args)`` through numba's compiled entry point, kept per kernel and world key: the arguments
    of every call here are of one type each (solve's own fresh arrays, ints and floats), so that the
    per-call typing of :func:`manip.collision.fast.call_compiled` (10 us for the search's 15
    arguments) is paid once per process; the first call goes through it (compiling, or loading)."""
    entry = _ENTRY.get((fn, key))
    if entry is not None:
        return entry(*args)
    from ..collision.fast import call_compiled

    out = call_compiled(fn, args, key)
    cres = fn.overloads.get(tuple(fn.typeof_pyval(a) for a in args))
    if cres is not None:
        _ENTRY[(fn, key)] = cres.entry_point
    return out


_ENTRY: dict = {}  # (kernel, world key) -> its compiled entry point (see _call)
_LAST: list = [None, None, {}]  # the last world given to _key, its key, its finer copies by delta


def _key(world) -> tuple:
    """:func:`manip.collision.fast.world_key` of ``world``, kept for the last world given (27 us a call,
    a third of the Python around a short search; a planner gives one checker's world call after call),
    and with it that world's copies at a finer delta (:func:`fine_world`)."""
    if _LAST[0] is not world:
        from ..collision.fast import world_key

        _LAST[:] = [world, world_key(world), {}]
    return _LAST[1]


def warm(world, qfull, joints) -> float:
    """Compile (or load from numba's disk cache) the kernels for this ``world``'s array types, once per
    process and layout: the seconds it took (0.0 when done before), kept out of the search's times."""
    key = tuple((a.dtype.str, a.ndim) if isinstance(a, np.ndarray) else type(a).__name__ for a in world)
    if key in _WARM:
        return 0.0
    t0 = time.perf_counter()
    from ._rrt_kernel import N_COUNTERS, path_of, rrt_connect, shortcut  # numba

    joints = np.ascontiguousarray(joints, dtype=np.int64)
    qfull = np.ascontiguousarray(qfull, dtype=float)
    x = qfull[joints]
    nodes, parent = np.empty((2, 8, len(joints))), np.full((2, 8), -1, dtype=np.int64)
    nodes[0, 0] = nodes[1, 0] = x
    sizes, rng = np.array([1, 1], dtype=np.int64), np.zeros(1, dtype=np.uint64)
    counters = np.zeros(N_COUNTERS, dtype=np.int64)
    clear = np.full((2, 8), -1e300)
    rrt_connect(world, world, qfull, joints, x, x, 1.0, nodes, parent, clear, sizes, rng, counters, 0, 1, 2)
    path_of(nodes, parent, 0, 0)
    cuts = np.asarray(CORNER_CUTS, dtype=float)
    shortcut(world, world, qfull, joints, np.stack([x, x]), 0, counters, cuts, PROBE_MARGIN, LAZY_ATTEMPTS)
    _WARM.add(key)
    return time.perf_counter() - t0


_WARM: set = set()


def _grown(nodes, parent, clear):
    """The trees' arrays at twice their capacity (the nodes and their clearances kept; the new slots'
    clearances unknown: -1e300, the kernel's ``UNKNOWN``)."""
    two, cap, k = nodes.shape
    bigger, up = np.empty((two, 2 * cap, k)), np.full((two, 2 * cap), -1, dtype=np.int64)
    wider = np.full((two, 2 * cap), -1e300)
    bigger[:, :cap], up[:, :cap], wider[:, :cap] = nodes, parent, clear
    return bigger, up, wider


__all__ = ["fine_motion_free", "fine_world", "solve", "warm"]
