"""OMPL behind one function (private): a joint-space problem in, simplified waypoints out.

Uses the ``ompl`` wheel (2.x, nanobind). ``og.SimpleSetup`` segfaults in this build when states are
handed to it, so the pieces are assembled by hand: a RealVectorStateSpace over the planned joints,
SpaceInformation with our validity checker and a motion-check resolution, a ProblemDefinition with
one start and one or more goal states, the planner, and OMPL's PathSimplifier. OMPL's own log is
silenced (its messages would reach the user's terminal); its RNG is seeded per call for determinism.
"""

from __future__ import annotations

import functools
import time

import numpy as np

from ..errors import ManipError, OptionError


@functools.cache
def _ompl():
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError:  # pragma: no cover - a dependency
        raise ManipError("planning needs OMPL: pip install 'ompl>=2,<3'") from None
    ou.setLogLevel(ou.LOG_NONE)
    return ob, og, ou


def planners() -> tuple[str, ...]:
    """Names of the OMPL geometric planners the installed bindings offer (RRTConnect, BITstar, ...)."""
    ob, og, _ = _ompl()
    return tuple(
        sorted(n for n in dir(og) if isinstance(getattr(og, n), type) and issubclass(getattr(og, n), ob.Planner))
    )


def solve(lower, upper, valid, motion, start, goals, planner: str, time_limit: float, seed, simplify: bool):
    """Plan from ``start`` [k] to any of ``goals`` [g x k] inside the box [lower, upper].

    Args:
        valid: fn(q [k]) -> bool, the state validity check (collision-free).
        motion: fn(qa [k], qb [k]) -> bool, the motion check (the straight segment is free): OMPL's
            motions are checked exactly as the scene re-checks the final path, so that the two agree.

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

    class Motion(ob.MotionValidator):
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
    pdef = ob.ProblemDefinition(si)
    pdef.addStartState(_state(space, start))
    goal = ob.GoalStates(si)
    for g in goals:
        goal.addState(_state(space, g))
    pdef.setGoal(goal)
    algo = getattr(og, planner)(si)
    algo.setProblemDefinition(pdef)
    algo.setup()
    t0 = time.perf_counter()
    algo.solve(float(time_limit))
    t_plan = time.perf_counter() - t0
    if not pdef.hasExactSolution():
        status = "approximate only" if pdef.hasApproximateSolution() else "no solution"
        _release(si, pdef, algo, validator)
        return status, None, t_plan, 0.0
    path = pdef.getSolutionPath()
    t0 = time.perf_counter()
    if simplify:  # fixed work (no time budget), so that a seed gives one answer
        ps = og.PathSimplifier(si)
        ps.reduceVertices(path)
        ps.ropeShortcutPath(path)
    t_simp = time.perf_counter() - t0
    W = np.array([[path.getState(j)[i] for i in range(k)] for j in range(path.getStateCount())])
    _release(si, pdef, algo, validator)
    return "exact", W, t_plan, t_simp


def _release(si, *objects) -> None:
    """Break the Python <-> C++ reference cycles (the validators hold the SpaceInformation), so that
    nothing is alive at exit for nanobind to report as leaked."""
    import gc

    si.setStateValidityChecker(lambda state: True)
    si.setMotionValidator(_ompl()[0].DiscreteMotionValidator(si)) if hasattr(
        _ompl()[0], "DiscreteMotionValidator"
    ) else None
    del objects
    gc.collect()


def _state(space, values):
    s = space.allocState()
    for i, x in enumerate(values):
        s[i] = float(x)
    return s


__all__ = ["solve", "planners"]
