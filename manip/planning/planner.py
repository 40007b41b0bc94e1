"""Motion planning around obstacles (course notes, chapter 4 "the presence of obstacles", chapter 7
"via points ... could be obstacles and that requires obstacle avoidance planning").

:func:`plan` is a pipeline of named steps, each a function below, run in this order:

1. :func:`_validate` the arguments (a malformed one raises; everything after is a result);
2. :func:`_goal_states`: the configuration given, or every collision-free IK solution of a goal pose
   (all closed-form branches where the robot has them);
3. :func:`_check_start` and :func:`_free_goals`: inside the limits and collision-free;
4. :func:`_search`: on the sphere checker (``checker="spheres"``, :mod:`manip.collision.fast`, the
   default where it can express the robot) the compiled RRTConnect and shortcutting (:mod:`.rrt`;
   a start or goal the spheres do not clear is first left by a short certified motion, :mod:`.escape`), or
   any other OMPL planner with validators calling that checker; on the meshes (``checker="meshes"``)
   an OMPL planner (RRTConnect by default) checking each state and motion with coal, then OMPL's path
   simplifier;
5. :func:`_polyline`: the waypoints re-checked (by the spheres first, coal on the segments they do
   not clear);
6. retiming (:func:`manip.planning.retime.retime`): time-optimal under the velocity and torque limits
   (toppra), the timed trajectory re-checked densely, certified free between its samples
   (:func:`manip.planning.certify.certify`) and repaired where it leaves the checked path;
7. :func:`_certify`: the verdict on the executed trajectory (that dense check, its certificate, and its
   peak velocity and torque against the limits).

``success=True`` means that the trajectory a controller will follow is proven collision-free (its
certificate: at steps derived from the robot's geometry, whatever the resolution of the search),
inside the joint limits at the scene's resolution and within the velocity and torque limits; never a
path claimed free that is not. Each way out has its :class:`~manip.planning.PlanStatus`.

The planned joints are the chain to the end effector, plus any joint whose goal differs from its
start; the others (e.g. the Panda's fingers) stay at their start values.
"""

from __future__ import annotations

import functools
import random
import time
import weakref
from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import ik
from .._util import checks as _checks
from .._util.types import ArrayLike, PoseLike
from ..errors import ArgumentError, ManipError, OptionError, RobotError
from ..ik.targets import checked_pose
from ..limits import LIMIT_SLACK, MAX_LIMIT
from ..robot.dynamics import max_inertia
from ..robot.sampling import coordinate_joint
from ..trajectory.timeopt import limit_ratios, load_toppra
from . import constraints as _constraints
from . import ompl as _ompl
from . import rrt as _rrt
from .certify import certify_path
from .certify.segment import prepare as prepare_escapes
from .escape import leave, too_close
from .result import PlanResult, PlanStatus
from .retime import check_resolution, dense_check
from .retime import retime as _retime

if TYPE_CHECKING:
    from ..collision import Scene
    from ..robot.robot import Robot

MAX_TIME_LIMIT = 600.0  # [s]
MAX_CHECKS = 100_000_000  #: the largest ``max_checks`` (about 10-20 minutes of checks on the Panda)
DEFAULT_TIME_LIMIT = 1.0  #: [s] the search's budget when neither ``time_limit`` nor ``max_checks`` is given
#: [s] the same with path constraints: the projection planner (Python) solved 30 of 30 held-out
#: upright problems within 10 s, median 0.68 s (benchmarks/bench_constrained.py, 2026-12-18)
CONSTRAINED_TIME_LIMIT = 10.0
RATIO_SLACK = 0.0  #: how far a certified peak |qd| and |tau| may exceed the limits: not at all (time_optimal)
INERTIA_SAMPLES = 200  #: max_inertia's random configurations for the accelerations of ``torque=False``
CHECKERS = ("spheres", "meshes")  #: the collision checkers of the search (``plan(checker=...)``)
COMPILED = "RRTConnect"  #: the planner that runs compiled (:mod:`.rrt`) on the sphere checker


def planners() -> tuple[str, ...]:
    """The OMPL planner names :func:`plan` accepts (what the installed OMPL bindings offer)."""
    return _ompl.planners()


def plan(
    robot: Robot,
    scene: Scene,
    start: ArrayLike,
    goal: ArrayLike | PoseLike,
    planner: str = "RRTConnect",
    time_limit: float | None = None,
    seed: int | None = 0,
    resolution: float | None = None,
    retime: bool = True,
    torque: bool = True,
    frame: str | None = None,
    simplify: bool = True,
    max_checks: int | None = None,
    checker: str = "spheres",
    constraints: Sequence[Any] | None = None,
    group: str | None = None,
) -> PlanResult:
    """A collision-free motion from ``start`` to ``goal`` (see the module doc).

    Args:
        robot: the Robot; scene: its :class:`~manip.collision.Scene`.
        start: the start configuration [nq; rad or m].
        goal: a goal configuration [nq], or a pose [4x4 or pin.SE3, world] of ``frame`` (default
            the end effector): its collision-free IK solutions are all goal states.
        planner: an OMPL geometric planner by name (:func:`planners`); ``"RRTConnect"`` on the
            spheres runs compiled (:mod:`.rrt`: the same algorithm, no Python call between checks).
        time_limit: the search's budget [s] (default 1 s, 10 s with ``constraints``, or none when
            ``max_checks`` is given).
        max_checks: the search's budget in collision checks (configurations the scene checks for
            the planner's states and motions; the README's Panda plans take about 3,000): the
            planner stops at the first iteration past it. This budget, alone, makes a plan
            reproducible: the same seed then gives the same path under any load, while a time limit
            cuts the search wherever the clock is when it runs out (a seed that plans at load 1 can
            fail at load 5). With ``time_limit`` too, whichever comes first ends the search.
        seed: the search's seed (OMPL's, or the compiled search's own stream): the same seed gives
            the same plan within the same budget (default 0; None: a fresh random seed).
        resolution: joint-space step of the search's collision checks of a motion and of the dense
            check [rad or m], at most :data:`~manip.limits.MAX_RESOLUTION` (0.1; default: the
            scene's). The executed trajectory is certified at steps of its own whatever this is.
        retime: retime with toppra (False: return the checked waypoints only).
        torque: bound the torques by the robot's effort limits while retiming (else its
            velocity limits and accelerations of effort / largest m_ii, :func:`acceleration_limits`).
        checker: the search's collision checker: ``"spheres"`` (the robot's conservative sphere
            model, :meth:`~manip.collision.Scene.sphere_checker`; every motion certified free
            between its ends; RRTConnect then runs compiled) or ``"meshes"`` (coal on the collision
            meshes at ``resolution``). Where the spheres cannot express the robot or the scene,
            the meshes are used and ``result.checker_reason`` says why. Start and goal refusals,
            the polyline's final word and the retimed trajectory's certificate are coal's either way.
        constraints: path constraints (:mod:`manip.planning.constraints`: an axis within a cone, an
            origin inside a box) that every instant of the trajectory keeps: the search is then the
            projection planner there, and the retimed trajectory is certified inside them too.
        group: an SRDF planning group (:attr:`~manip.robot.Robot.groups`, the Panda's ``"arm"``): its
            joints are planned, the others stay at their start values (a goal configuration's values
            of them are not used; a goal pose's IK solutions move the group's joints only).

    Returns:
        PlanResult; ``success`` as stated there, ``status`` the :class:`~manip.planning.PlanStatus` of
        the outcome. Unsolvable problems are a result, not an error.

    Raises:
        ShapeError: a malformed argument (shape, NaN, type).  ArgumentError: an argument out of range
        (a resolution not in (0, 0.1], a time limit that is not positive, a scene of another robot).  OptionError:
        an unknown planner or checker.

    Example (the notes' two-link arm swings past a wall that its straight joint-space path hits):
        >>> from manip import Robot
        >>> from manip.collision import Scene
        >>> arm = Robot.load("planar2")
        >>> scene = Scene(arm)
        >>> _ = scene.add_box("wall", [0.2, 0.6, 0.3], [[1, 0, 0, 1.4], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        >>> result = plan(arm, scene, [-0.7, 0.0], [0.7, 0.0], seed=0)
        >>> scene.path_free([-0.7, 0.0], [0.7, 0.0]), result.success, result.status.value, result.dense_checks > 0
        (False, True, 'success', True)
    """
    res, limit, q_start = _validate(robot, scene, start, planner, time_limit, resolution, checker)
    cons = _constraints.checked(constraints, robot)  # the search is then theirs (CBiRRT, .constraints)
    seed = _checks.seed(seed, generator=False)
    budget = None if max_checks is None else _checks.integer(max_checks, "max_checks", 1, MAX_CHECKS)
    if limit is None and budget is None:
        limit = CONSTRAINED_TIME_LIMIT if cons else DEFAULT_TIME_LIMIT
    gidx = _group_indices(robot, group)
    goals, note = _goal_states(robot, scene, goal, q_start, frame, gidx)
    spheres, checker_reason = _sphere_checker(scene, checker)
    run = _Run(scene, spheres, planner=_constraints.PLANNER if cons else planner, goals_tried=len(goals))
    run.fields.update(checker="meshes", checker_reason=checker_reason)
    refused = _check_start(robot, scene, q_start) or _unsatisfiable(robot, cons, [q_start], "start")
    if refused is not None:
        return run.result(*refused, checks=0)
    free, note = _free_goals(robot, scene, goals, note, pose=np.ndim(goal) != 1)
    if not free:
        if not goals:  # no IK solution at all: nothing collided, so no word of collisions
            return run.result(PlanStatus.NO_IK_SOLUTION, f"goal: {note}", checks=0)
        return run.result(PlanStatus.NO_FREE_GOAL, f"goal: no collision-free goal state ({note})", checks=0)
    free, refused = _satisfying(robot, cons, free)
    if refused is not None:
        return run.result(*refused, checks=0)
    joints = _planned_joints(robot, frame, q_start, free, gidx)
    escape_setup = 0.0 if spheres is None else prepare_escapes(scene)  # first use: the hulls, once per scene
    t_ends = time.perf_counter()  # leaving ends the spheres do not clear: counted in the search's time
    free, too_near = _certifiable(scene, spheres, q_start, free)
    if too_near is not None:
        return run.result(PlanStatus.TRAJECTORY_NOT_CERTIFIED, too_near)  # its sphere and coal queries counted
    spheres, (q_from, searched, ends), run.fields["checker_reason"] = _on_spheres(
        scene, spheres, q_start, free, joints, checker_reason, cons
    )
    ends_s = time.perf_counter() - t_ends
    run.fields["checker"] = "meshes" if spheres is None else "spheres"
    run.fields["setup_s"] = escape_setup + (
        0.0 if spheres is None or planner != COMPILED else _rrt.warm(spheres.world, q_start, joints)
    )
    found, W, (search_s, simplify_s), run.compiled = _search(
        robot, scene, q_from, searched, joints, res, planner, (limit, budget), seed, simplify, spheres, cons
    )
    W = _with_ends(W, q_start, q_from, searched, ends, joints)
    search_s += ends_s
    run.fields.update(time_s=search_s + simplify_s, search_s=search_s, simplify_s=simplify_s, joints=tuple(joints))
    if W is None:
        return run.result(
            PlanStatus.SEARCH_FAILED, f"{_budget_words(limit, budget)}: {run.fields['planner']} found {found}"
        )
    P, reached, hit = _polyline(scene, q_start, ends, joints, W, res, spheres)
    run.fields.update(goal=reached, path_length=float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum()))
    if hit is not None:
        reason = f"the planner's path collides at waypoint segment {hit.segment}: {_pairs(hit.pairs)}"
        return run.result(PlanStatus.PATH_COLLIDES, reason)
    return _timed(run, robot, scene, P, res, retime, torque, checker, cons)


def _timed(run, robot, scene, P, res, retime: bool, torque: bool, checker: str, cons) -> PlanResult:
    """plan's last steps on the polyline P: retimed under the limits (with ``retime``) and certified,
    or the polyline alone certified."""
    if not retime:
        return run.result(*_unretimed(robot, scene, P, cons), path=P)
    run.fields["setup_s"] += load_toppra()  # once per process (about 1 s), not in retime_s
    t0 = time.perf_counter()
    acc = None if torque else acceleration_limits(robot)  # the bound of torque=False, once per robot
    try:
        traj, info = _retimer(cons)(robot, scene, P, res, torque=torque, acc=acc, checker=checker)
        first_use = float(info.get("setup_s", 0.0))  # the sphere checker's build and compilation: setup
        t0 += first_use
        run.fields["setup_s"] = run.fields.get("setup_s", 0.0) + first_use
    except ManipError as exc:  # toppra found no timing (Infeasible), or a dense check over its cap
        return run.result(PlanStatus.RETIME_FAILED, f"retiming: {exc}", path=P, retime_s=time.perf_counter() - t0)
    path_cert = info.get("path_certificate")
    if path_cert is not None and path_cert.collides:  # found between the samples of the search's checks
        hit = path_cert.hit
        reason = f"the planner's path collides at waypoint segment {hit.segment}: {_pairs(hit.pairs)}"
        return run.result(PlanStatus.PATH_COLLIDES, reason, retime_s=time.perf_counter() - t0)
    status, reason, certified = _certify(robot, traj, info, torque)
    certified["certify_s"] = float(info.get("certify_s", 0.0))
    return run.result(status, reason, path=P, retime_s=time.perf_counter() - t0, **certified)


class _Run:
    """One :func:`plan` call's bookkeeping: the fields its results carry and the checks it made."""

    def __init__(self, scene: Scene, spheres, **fields: Any):
        self.scene, self.checks0, self.fields = scene, scene.checks, fields
        self.spheres, self.spheres0 = spheres, 0 if spheres is None else spheres.checks
        self.compiled = 0  # checks of the compiled search (its own count: the checker's does not see them)

    def result(self, status: PlanStatus, reason: str, **more: Any) -> PlanResult:
        """The PlanResult of ``status``; ``checks`` (coal's and the spheres') counted now unless given
        (the refusals of the start and of the goals report 0, as they always have)."""
        sphere_checks = 0 if self.spheres is None else self.spheres.checks - self.spheres0
        more.setdefault("checks", self.scene.checks - self.checks0 + sphere_checks + self.compiled)
        return PlanResult(status is PlanStatus.SUCCESS, reason, status, **self.fields, **more)


def _budget_words(limit: float | None, budget: int | None) -> str:
    """The budget that ended a failed search, in words ("time limit 1 s", "check budget 5000 checks")."""
    words = [f"time limit {limit:g} s"] if limit is not None else []
    words += [f"check budget {budget} collision checks"] if budget is not None else []
    return " or ".join(words)


def _validate(robot, scene, start, planner, time_limit, resolution, checker) -> tuple[float, float | None, np.ndarray]:
    """(resolution [rad or m], time limit [s] or None, start [nq]) checked, or the error naming the argument."""
    _checks.scene(scene, robot=robot, optional=False)
    res = scene.resolution if resolution is None else check_resolution(resolution)
    limit = None if time_limit is None else _checks.scalar(time_limit, "time_limit")
    if limit is not None and not 0 < limit <= MAX_TIME_LIMIT:
        raise ArgumentError(argument="time_limit", value=limit, expected=f"a budget in (0, {MAX_TIME_LIMIT:g}] s")
    if planner not in planners():
        raise OptionError("planner", planner, planners())
    if not isinstance(checker, str) or checker not in CHECKERS:
        raise OptionError("checker", checker, CHECKERS)
    return res, limit, _checks.array(start, (robot.nq,), "start")


def _goal_states(robot, scene, goal, q_start, frame, gidx=None) -> tuple[list[np.ndarray], str]:
    """(goal configurations, what they are in words): the configuration given, or a pose's IK
    solutions (an empty list when none reaches it)."""
    if np.ndim(goal) == 1:
        g = _checks.array(goal, (robot.nq,), "goal")
        if gidx is not None:  # the group's joints from the goal, the others kept at the start's
            kept = q_start.copy()
            kept[gidx] = g[gidx]
            g = kept
        return [g], "the goal configuration"
    return _pose_goals(robot, scene, checked_pose(goal, "goal"), q_start, frame, gidx)  # refused here, by name


def _group_indices(robot, group: str | None) -> np.ndarray | None:
    """The indices in q of an SRDF group's joints (``plan``'s ``group``), or None without one."""
    if group is None:
        return None
    groups = robot.groups
    if not isinstance(group, str) or group not in groups:
        raise (
            OptionError("group", group, groups)
            if groups
            else ArgumentError(
                argument="group", value=group, expected=f"an SRDF planning group ({robot.name} has none)"
            )
        )
    model = robot.model
    return np.array(sorted(model.joints[model.getJointId(j)].idx_q for j in groups[group]), dtype=int)


def _check_start(robot, scene, q_start) -> tuple[PlanStatus, str] | None:
    """None if the start is inside the limits and collision-free, else (status, reason)."""
    if not robot.within_limits(q_start):
        return PlanStatus.START_OUTSIDE_LIMITS, f"start: outside the joint limits ({_outside(robot, q_start)})"
    if scene.in_collision(q_start):
        return PlanStatus.START_IN_COLLISION, f"start in collision: {_pairs(scene.collisions(q_start))}"
    return None


def _certifiable(scene, spheres, q_start, goals) -> tuple[list[np.ndarray], str | None]:
    """(the goals a certified trajectory can end at, None), or (goals, why not) when the start or every
    goal is closer to an obstacle than the certificate proves (:func:`~manip.planning.escape.too_close`):
    said before a search whose every trajectory would be refused at its certificate. Asked on the
    sphere checker's pairs (without it, the certificate itself says so at the end)."""
    if spheres is None:
        return goals, None
    close = too_close(scene, spheres, np.vstack([q_start, *goals]))
    if close[0] is not None:
        return goals, f"start: {close[0]}: no certified trajectory leaves it"
    kept = [g for g, why in zip(goals, close[1:]) if why is None]
    if not kept:
        return goals, f"goal: {close[1]}: no certified trajectory ends there"
    return kept, None


def _unsatisfiable(robot, cons, states, which: str) -> tuple[PlanStatus, str] | None:
    """(CONSTRAINT_UNSATISFIABLE, reason) when every one of ``states`` violates a path constraint."""
    broken = [_constraints.violations(robot, cons, q) for q in states] if cons else [[]]
    if all(broken):
        return PlanStatus.CONSTRAINT_UNSATISFIABLE, f"constraint unsatisfiable at {which}: {'; '.join(broken[0])}"
    return None


def _satisfying(robot, cons, goals) -> tuple[list[np.ndarray], tuple[PlanStatus, str] | None]:
    """(the goals inside the path constraints, None), or (goals, the refusal) when none is."""
    refused = _unsatisfiable(robot, cons, goals, "goal")
    return [g for g in goals if not cons or not _constraints.violations(robot, cons, g)], refused


def _unretimed(robot, scene, P, cons) -> tuple[PlanStatus, str]:
    """(status, reason) of the polyline P executed as it is (``retime=False``): certified collision-free
    (:func:`~manip.planning.certify.certify_path`) and inside the path constraints."""
    cert = certify_path(scene, P)
    if not cert.certified:
        status = PlanStatus.PATH_COLLIDES if cert.collides else PlanStatus.TRAJECTORY_NOT_CERTIFIED
        return status, f"the planner's path is not certified free: {cert.reason}"
    held = _constraints.certify_path(robot, P, cons) if cons else None
    if held is not None and not held.certified:
        return PlanStatus.TRAJECTORY_VIOLATES_CONSTRAINT, f"the planner's path: {held.reason}"
    return PlanStatus.SUCCESS, "planned (not retimed)"


def _retimer(cons):
    """:func:`~manip.planning.retime.retime`, or with path constraints :func:`.constraints.retime`."""
    return functools.partial(_constraints.retime, constraints=cons) if cons else _retime


def _outside(robot, q) -> str:
    """The first coordinate of ``q`` outside the joint limits, in words (the value and its limits)."""
    lo, hi = robot.lower - LIMIT_SLACK, robot.upper + LIMIT_SLACK
    k = int(np.flatnonzero(~((q >= lo) & (q <= hi)))[0])
    joint = coordinate_joint(robot.model, k)
    return f"joint {joint!r} q[{k}] = {q[k]:.6g} not in [{robot.lower[k]:.6g}, {robot.upper[k]:.6g}]"


def _free_goals(robot, scene, goals, note: str, pose: bool = False) -> tuple[list[np.ndarray], str]:
    """(the goals inside the limits and collision-free, ``note`` with why the others are not: the
    first outside the limits, the colliding pairs of all, each pair once; for a goal pose whose every
    IK solution collides, that said in so many words)."""
    free, outside, pairs, hits = [], "", {}, 0
    for g in goals:
        if not robot.within_limits(g):
            outside = outside or f" outside the joint limits: {_outside(robot, g)}"
            continue
        if scene.in_collision(g):
            hits += 1
            pairs.update(dict.fromkeys(scene.collisions(g)))
            continue
        free.append(g)
    if hits and pose and hits == len(goals):
        note = f"{note}: every IK solution found collides: {_pairs(pairs)}"
    elif hits:
        every = "" if len(goals) == 1 else (", every one" if hits == len(goals) else f", {hits} of them")
        note = f"{note}{every} in collision: {_pairs(pairs)}"
    return free, note + ("," if hits and outside else "") + outside


def _sphere_checker(scene, checker: str):
    """(the scene's sphere checker or None, why not in words or ""): None for ``checker="meshes"``,
    or when the sphere model cannot express the robot or the scene (the search then runs on the meshes)."""
    if checker == "meshes":
        return None, ""
    try:
        return scene.sphere_checker(), ""
    except ManipError as exc:  # e.g. a robot without collision geometry, an obstacle the spheres lack
        return None, f"spheres unavailable, planned on the meshes: {exc}"


ESCAPE_GOALS = 4  #: the sphere-colliding goals tried so when no goal is free on the spheres


def _on_spheres(scene, spheres, q_start, goals, joints, reason: str, cons=()):
    """(the sphere checker or None, (the start searched from, the goals searched to, the ends they
    stand for), why not the spheres or ""). The spheres are conservative, so a start or goal free on
    the meshes may collide on them, or sit closer to an obstacle on them than the edge inflation
    (no motion of the search would leave it): each such end is joined to a nearby configuration
    clear on the spheres by a short motion certified on its own (:func:`~manip.planning.escape.leave`),
    and the search runs between those. Sphere-free goals are preferred (the others left out while one
    remains); the search runs on the meshes when the start or every goal finds no such motion. With
    path constraints ``cons`` no end is left (an escape would not keep them): the constrained search
    starts at the ends."""
    if spheres is None or any(np.array_equal(g, q_start) for g in goals):  # the latter: a zero-length plan
        return spheres, (q_start, goals, goals), reason
    if cons:  # the constrained search leaves no end: an end the spheres refuse sends it to the meshes
        kept = [g for g in goals if spheres.free(g)]
        if not spheres.free(q_start) or not kept:
            which = "the start is" if not spheres.free(q_start) else "no goal is"
            return None, (q_start, goals, goals), f"{which} free on the spheres (conservative): planned on the meshes"
        return spheres, (q_start, kept, kept), reason
    q_from = leave(scene, spheres, q_start, joints)
    if q_from is None:
        why = "the start is free on the meshes, not on the spheres (conservative): planned on the meshes"
        return None, (q_start, goals, goals), why
    ends = [g for g in goals if spheres.free(g)]
    pairs = [(e, g) for g in (ends or goals[:ESCAPE_GOALS]) if (e := leave(scene, spheres, g, joints)) is not None]
    if not pairs:
        return None, (q_start, goals, goals), "no goal is free on the spheres (conservative): planned on the meshes"
    on_meshes = [w for w, on in (("start", not spheres.free(q_start)), ("goal", not ends)) if on]
    if on_meshes:
        words = " and ".join(on_meshes)
        reason = f"the {words} collide on the spheres (conservative): left by a motion certified on the meshes"
    return spheres, (q_from, [e for e, _ in pairs], [g for _, g in pairs]), reason


def _with_ends(W, q_start, q_from, searched, ends, joints):
    """The search's waypoints W with the escapes' ends put back: the start before W when the search
    left from an escape (``q_from``), the goal ``ends[i]`` after W when it reached ``searched[i]``
    in place of it (None stays None)."""
    if W is None:
        return None
    if q_from is not q_start:
        W = np.vstack([q_start[joints], W])
    i = int(np.argmin([np.abs(g[joints] - W[-1]).max() for g in searched]))
    if ends[i] is not searched[i]:
        W = np.vstack([W, ends[i][joints]])
    return W


def _search(robot, scene, q_start, goals, joints, res, planner, budgets, seed, simplify, spheres, cons=()):
    """(the search's status in words, waypoints of the planned joints [m x len(joints)] or None,
    (search [s], simplification [s]), the compiled search's checks): RRTConnect compiled on the sphere
    checker (:mod:`.rrt`), or an OMPL planner with every state and motion checked by the spheres or by
    the scene at ``res``, then its simplifier (each step kept only if the whole path stays free).
    ``budgets``: (time limit [s] or None, collision checks or None). With path constraints ``cons``: the
    projection planner of :mod:`.constraints` (its motions checked against them too)."""
    if cons:
        return _constraints.search(robot, scene, q_start, goals, joints, res, cons, budgets, seed, spheres)
    limit, budget = budgets
    lo, hi, targets = robot.lower[joints], robot.upper[joints], [g[joints] for g in goals]
    _check_box(robot, joints, lo, hi)
    if any(np.array_equal(g, q_start) for g in goals):  # a zero-length plan: nothing to search
        return "the start itself", np.repeat(q_start[joints][None, :], 2, axis=0), (0.0, 0.0), 0
    if spheres is not None and planner == COMPILED:
        rng_seed = random.getrandbits(63) if seed is None else seed  # None: a fresh seed, as OMPL's
        found, W, t_plan, t_simp, n = _rrt.solve(
            spheres.world, q_start, joints, lo, hi, np.array(targets), limit, budget, rng_seed, simplify
        )
        return found, W, (t_plan, t_simp), n
    valid, motion, polyline_free, count = _ompl.validators(scene, spheres, q_start, joints, res)
    checks0 = count()
    stop = None if budget is None else (lambda: count() - checks0 >= budget)
    path_check = polyline_free if simplify else None
    found, W, t_plan, t_simp = _ompl.solve(
        lo, hi, valid, motion, q_start[joints], targets, planner, limit, seed, path_check, stop
    )
    return found, W, (t_plan, t_simp), 0


def _check_box(robot, joints, lo, hi) -> None:
    """The planned joints' limits are a box to sample (OMPL's +-1e308 overflowed), else RobotError."""
    if not (np.abs(np.concatenate([lo, hi])) <= MAX_LIMIT).all():
        k = int(joints[np.argmax(np.maximum(np.abs(lo), np.abs(hi)))])
        raise RobotError(
            f"plan: joint q[{k}]'s limits [{robot.lower[k]:.3g}, {robot.upper[k]:.3g}] exceed +-{MAX_LIMIT:g} "
            "(manip.limits.MAX_LIMIT): no state space to sample",
            robot=robot.name,
        )


def _polyline(scene, q_start, goals, joints, W, res, spheres=None):
    """(the path P [m x nq], the goal reached, the first PathHit of P or None): the search's waypoints
    as full configurations, ending on the goal state itself, re-checked: by the sphere checker first
    (when given), and by the scene at ``res`` on each segment the spheres do not certify free (on every
    segment without them); certified by :func:`~manip.planning.certify.certify_path` where it is
    executed as it is (with ``retime=False``, or when the trajectory's certificate finds a collision)."""
    P = _full(q_start, joints, W)
    reached = goals[int(np.argmin([np.abs(g[joints] - W[-1]).max() for g in goals]))]
    P[-1] = reached  # the goal state itself (OMPL's copy is a float copy of it)
    if spheres is None:
        return P, reached, scene.first_collision(P, res)
    k = 0
    while k < len(P) - 1:
        unsafe = spheres.first_unsafe(P[k:])
        if unsafe is None:
            break
        k += int(unsafe)
        hit = scene.first_collision(P[k : k + 2], res)
        if hit is not None:
            return P, reached, replace(hit, segment=hit.segment + k)
        k += 1
    return P, reached, None


def _certify(robot, traj, info, torque: bool) -> tuple[PlanStatus, str, dict[str, Any]]:
    """(status, reason, the result's fields) of the executed trajectory: the retiming's final dense
    check (collisions and the joint limits), its certificate (free between the samples,
    :mod:`manip.planning.certify`) and its peak velocity and torque over the limits."""
    v_ratio, tau_ratio = _ratios(robot, traj, torque)
    cert, hit = info.get("certificate"), info["hit"]
    fields = dict(
        trajectory=traj,
        dense_checks=info["dense_checks"],
        certify_checks=info.get("certify_checks", 0),
        repairs=info["repairs"],
        segmentwise=info["segmentwise"],
        velocity_ratio=v_ratio,
        torque_ratio=tau_ratio,
    )
    if cert is not None and cert.hit is not None:
        hit = cert.hit
    if hit is not None and (cert is None or cert.hit is not hit or cert.collides):
        return PlanStatus.TRAJECTORY_COLLIDES, f"retimed trajectory collides: {_pairs(hit.pairs)}", fields
    if cert is None or not cert.certified:
        why = cert.reason if cert is not None else "no certificate"
        return PlanStatus.TRAJECTORY_NOT_CERTIFIED, f"retimed trajectory not certified free: {why}", fields
    if v_ratio > 1.0 + RATIO_SLACK or (torque and tau_ratio > 1.0 + RATIO_SLACK):
        reason = f"retimed trajectory exceeds a limit (velocity {v_ratio:.4f}, torque {tau_ratio:.4f} of the limits)"
        return PlanStatus.TRAJECTORY_OVER_LIMITS, reason, fields
    held = info.get("constraint_certificate")  # plan(constraints=...): constraints.retime's certificate
    if held is not None and not held.certified:
        return PlanStatus.TRAJECTORY_VIOLATES_CONSTRAINT, f"retimed trajectory: {held.reason}", fields
    return PlanStatus.SUCCESS, "planned" + (" (stops at every waypoint)" if info["segmentwise"] else ""), fields


_ACCELERATIONS: weakref.WeakKeyDictionary[Robot, np.ndarray] = weakref.WeakKeyDictionary()  # acceleration_limits


def acceleration_limits(robot: Robot) -> np.ndarray:
    """The accelerations [nv; rad/s^2 or m/s^2] that ``plan(torque=False)`` retimes under: each
    joint's effort limit over its largest m_ii (:func:`~manip.robot.dynamics.max_inertia`, 200
    samples): what its motor can give the joint at its largest inertia, gravity and coupling aside.
    Computed once per robot (6,788 mass matrices on the PUMA 560) and kept for the robot's life (its
    model does not change); read-only."""
    acc = _ACCELERATIONS.get(robot)
    if acc is None:
        acc = robot.effort_limit / max_inertia(robot, INERTIA_SAMPLES)[0]
        acc.setflags(write=False)
        _ACCELERATIONS[robot] = acc
    return acc


def _full(q_start: np.ndarray, joints: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Waypoints of the planned joints W [m x k] as full configurations [m x nq], the rest at the start."""
    P = np.repeat(q_start[None, :], len(W), axis=0)
    P[:, joints] = W
    return P


def _ratios(robot, traj, torque: bool) -> tuple[float, float]:
    """Peak |qd| / velocity limit and |tau| / effort limit at 9 points of each piece, both sides of
    every break (:func:`~manip.trajectory.timeopt.limit_ratios`: the retiming's own verification of
    the trajectory it returned, not computed twice)."""
    return limit_ratios(robot, traj, torque)


def _pairs(pairs) -> str:
    return ", ".join(f"{a} and {b}" if b else a for a, b in pairs) or "?"


def _planned_joints(robot, frame, q_start, goals, gidx=None) -> np.ndarray:
    """Indices in q of the chain to ``frame`` and of every joint some goal moves (1-DoF joints only);
    with a group (``gidx``), the group's joints."""
    model = robot.model
    if gidx is not None:  # the goals move the group's joints alone (_goal_states)
        return gidx
    chain = set(robot.chain_joint_ids(frame))
    idx = set()
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        span = slice(jm.idx_q, jm.idx_q + jm.nq)
        if jid in chain or any(np.abs(g[span] - q_start[span]).max() > 0 for g in goals):
            if jm.nq != 1 or jm.nv != 1:
                raise RobotError(
                    f"plan: joint {model.names[jid]!r} ({jm.shortname()}) is not a 1-DoF joint; "
                    "planning supports revolute and prismatic joints",
                    robot=robot.name,
                )
            idx.add(jm.idx_q)
    return np.array(sorted(idx), dtype=int)


def _pose_goals(robot, scene, T, q_start, frame, gidx=None) -> tuple[list[np.ndarray], str]:
    """Goal configurations for a pose: every closed-form branch (DH robots that have one) and
    numerical solutions from several seeds, the unplanned joints at their start values."""
    candidates = []
    if robot.table is not None and frame is None:
        try:
            # inside the limits by the one test (Robot.within_limits), not the closed form's own flag
            candidates += [s.q for s in ik.analytic(robot.table, T) if robot.within_limits(s.q)]
        except ManipError:  # ik.analytic's documented refusals: no closed form for this table, Unreachable
            pass
    for seed in range(4):
        r = ik.solve(
            robot,
            T,
            frame=frame,
            seed=seed,
            scene=scene,
            restarts=10 if seed else 30,
            q0=None if seed == 0 else robot.random_q(np.random.default_rng(seed)),
        )
        if r.success:
            candidates.append(r.q)
    if not candidates:  # reachable where every solution collides? (ik.solve with the scene: no success)
        candidates = [
            r.q for r in (ik.solve(robot, T, frame=frame, seed=s, restarts=10) for s in range(2)) if r.success
        ]
    if not candidates:
        return [], "the goal pose: no IK solution (unreachable)"
    chain = gidx if gidx is not None else _planned_joints(robot, frame, q_start, [])
    goals: list[np.ndarray] = []
    for q in candidates:
        g = q_start.copy()
        g[chain] = q[chain]
        if not any(np.abs(g - h).max() < 1e-6 for h in goals):
            goals.append(g)
    return goals, f"the goal pose's {len(goals)} IK solution" + ("s" if len(goals) > 1 else "")


__all__ = ["plan", "PlanResult", "PlanStatus", "planners", "dense_check", "acceleration_limits"]
