"""OMPL behind one function (private): a joint-space problem in, simplified waypoints out.

Uses the ``ompl`` wheel (2.x, nanobind). ``og.SimpleSetup`` segfaults in this build when states are
handed to it, so the pieces are assembled by hand: a RealVectorStateSpace over the planned joints,
SpaceInformation with our validity checker and a motion-check resolution, a ProblemDefinition with
one start and one or more goal states, the planner, and OMPL's PathSimplifier. OMPL's own log is
silenced (its messages would reach the user's terminal); its RNG is seeded per call for determinism.
"""

from __future__ import annotations

import atexit
import functools
import gc
import time

import numpy as np

from ..errors import MissingDependency, OptionError

#: OMPL's PathSimplifier steps, in order, each re-checked (see :func:`solve`)
SIMPLIFY_STEPS = ("ropeShortcutPath", "reduceVertices")


@functools.cache
def _ompl():
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError:  # pragma: no cover - a dependency
        raise MissingDependency("planning needs OMPL: pip install 'ompl>=2,<3'", package="ompl") from None
    ou.setLogLevel(ou.LOG_NONE)
    return ob, og, ou


@functools.cache  # the installed bindings do not change in a process (scanning them: ~0.5 ms a plan)
def planners() -> tuple[str, ...]:
    """Names of the OMPL geometric planners the installed bindings offer (RRTConnect, BITstar, ...)."""
    ob, og, _ = _ompl()
    return tuple(
        sorted(n for n in dir(og) if isinstance(getattr(og, n), type) and issubclass(getattr(og, n), ob.Planner))
    )


def _space_information(ob, lower, upper, valid, motion):
    """(space, space information, checks) of the box [lower, upper] with the state and motion checks
    set; the checks (the state check and the motion validator) are returned so that the caller keeps
    them alive as long as OMPL may call them, and releases the validator with the problem."""
    k = len(lower)
    space = ob.RealVectorStateSpace(k)
    bounds = ob.RealVectorBounds(k)
    for i in range(k):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    q = np.empty(k)

    def check(state) -> bool:
        for i in range(k):
            q[i] = state[i]
        return valid(q)

    qa, qb = np.empty(k), np.empty(k)

    class Motion(ob.MotionValidator):  # OMPL is imported at run time
        def checkMotion(self, s1, s2, *last):
            for i in range(k):
                qa[i], qb[i] = s1[i], s2[i]
            if last:  # the variant that reports the last valid state: none is reported (planners fall back)
                return False if not motion(qa, qb) else True
            return motion(qa, qb)

    si.setStateValidityChecker(check)
    validator = Motion(si)
    si.setMotionValidator(validator)
    si.setup()
    return space, si, (check, validator)


def solve(lower, upper, valid, motion, start, goals, planner: str, time_limit, seed, simplify=None, stop=None):
    """Plan from ``start`` [k] to any of ``goals`` [g x k] inside the box [lower, upper].

    Args:
        time_limit: the search's budget [s], or None for none (then ``stop`` must be given).
        stop: None, or fn() -> bool, a deterministic budget (the planner asks it once per iteration
            through a ``PlannerTerminationCondition`` with that callable; with ``time_limit`` too, the
            search ends on whichever comes first).
        valid: fn(q [k]) -> bool, the state validity check (collision-free).
        motion: fn(qa [k], qb [k]) -> bool, the motion check (the straight segment is free): OMPL's
            motions are checked exactly as the scene re-checks the final path, so that the two agree.
        simplify: None (keep the planner's path), or fn(W [m x k]) -> bool, the path check that each
            step of OMPL's simplifier must pass (else the path before that step is kept).

    Returns:
        (status, waypoints [m x k] or None, planning seconds, simplification seconds)
    """
    ob, og, ou = _ompl()
    names = planners()
    if planner not in names:
        raise OptionError("planner", planner, names)
    if seed is not None:
        ou.RNG.setSeed(int(seed) % (2**31 - 1) + 1)  # OMPL refuses 0; new RNGs below draw from this seed
    k = len(start)
    space, si, (check, validator) = _space_information(ob, lower, upper, valid, motion)
    pdef = ob.ProblemDefinition(si)
    pdef.addStartState(_state(space, start))
    goal = ob.GoalStates(si)
    for g in goals:
        goal.addState(_state(space, g))
    pdef.setGoal(goal)
    algo = getattr(og, planner)(si)
    algo.setProblemDefinition(pdef)
    algo.setup()
    ptc = _termination(ob, time_limit, stop)
    t0 = time.perf_counter()
    algo.solve(ptc)
    t_plan = time.perf_counter() - t0
    del ptc  # it holds ``stop`` (a reference cycle through the planner's closure otherwise)
    if not pdef.hasExactSolution():
        status = "approximate only" if pdef.hasApproximateSolution() else "no solution"
        _release(si, pdef, algo, validator)
        return status, None, t_plan, 0.0
    path = pdef.getSolutionPath()
    t0 = time.perf_counter()
    W = _waypoints(path, k)
    if simplify is not None:  # fixed work (no time budget), so that a seed gives one answer
        ps = og.PathSimplifier(si)
        for step in SIMPLIFY_STEPS:
            getattr(ps, step)(path)
            W_next = _waypoints(path, k)
            if not simplify(W_next):  # seen: ropeShortcutPath after reduceVertices returns colliding paths
                break
            W = W_next
    t_simp = time.perf_counter() - t0
    _release(si, pdef, algo, validator)
    return "exact", W, t_plan, t_simp


def validators(scene, spheres, q_start, joints, res):
    """OMPL's (state check, motion check, path check, the checks made so far) on the planned joints:
    the sphere checker's (a motion certified free between its ends) or the scene's (coal at ``res``,
    exactly as the final re-check samples it). OMPL's bindings call one state or motion at a time:
    there is no batch to give the checker."""
    fixed, fa, fb = q_start.copy(), q_start.copy(), q_start.copy()
    collides = scene.in_collision if spheres is None else (lambda q: not spheres.free(q))

    def valid(x) -> bool:
        fixed[joints] = x
        return not collides(fixed)

    def motion(xa, xb) -> bool:
        fa[joints], fb[joints] = xa, xb
        return scene.path_free(fa, fb, res) if spheres is None else spheres.motion_free(fa, fb)

    def polyline_free(W) -> bool:
        P = np.repeat(q_start[None, :], len(W), axis=0)
        P[:, joints] = W
        return scene.first_collision(P, res) is None if spheres is None else spheres.first_unsafe(P) is None

    return valid, motion, polyline_free, (lambda: scene.checks) if spheres is None else (lambda: spheres.checks)


def _termination(ob, time_limit, stop):
    """The planner's termination condition: OMPL's timed one, the callable ``stop``'s, or either."""
    if stop is None:
        return ob.timedPlannerTerminationCondition(float(time_limit))
    by_budget = ob.PlannerTerminationCondition(stop)
    if time_limit is None:
        return by_budget
    return ob.plannerOrTerminationCondition(by_budget, ob.timedPlannerTerminationCondition(float(time_limit)))


def _release(si, *objects) -> None:
    """Break the Python <-> C++ reference cycles (the validators hold the SpaceInformation) so that the
    garbage collector frees them; at exit, one collection runs before nanobind looks for leaks (it
    would print a report of every OMPL object still alive)."""
    si.setStateValidityChecker(_always_valid)
    if not _AT_EXIT:
        atexit.register(gc.collect)
        _AT_EXIT.append(True)


def _always_valid(state) -> bool:
    return True


_AT_EXIT: list = []


def _waypoints(path, k: int) -> np.ndarray:
    return np.array([[path.getState(j)[i] for i in range(k)] for j in range(path.getStateCount())])


def _state(space, values):
    s = space.allocState()
    for i, x in enumerate(values):
        s[i] = float(x)
    return s


__all__ = ["solve", "planners", "validators"]
