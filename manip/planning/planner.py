"""Motion planning around obstacles (course notes, chapter 4 "the presence of obstacles", chapter 7
"via points ... could be obstacles and that requires obstacle avoidance planning").

:func:`plan` chains: collision-free goal states (the configuration given, or every collision-free
IK solution of a goal pose: all closed-form branches where the robot has them) -> an OMPL planner in
joint space (RRTConnect by default) -> OMPL's path simplifier -> the polyline re-checked by the scene
-> time-optimal retiming under the velocity and torque limits (toppra) -> the timed trajectory
re-checked densely and repaired (:mod:`manip.planning.retime`). ``success=True`` means that the
trajectory a controller will follow is collision-free at the scene's resolution, inside the joint
limits and within the velocity and torque limits; never a path claimed free that is not.

The planned joints are the chain to the end effector, plus any joint whose goal differs from its
start; the others (e.g. the Panda's fingers) stay at their start values.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import ik
from .._util import checks as _checks
from .._util.types import ArrayLike, PoseLike
from ..control import max_inertia
from ..errors import ArgumentError, ManipError, OptionError, RobotError
from ..trajectory import Trajectory
from . import ompl as _ompl
from .retime import dense_check
from .retime import retime as _retime

if TYPE_CHECKING:
    from ..collision import Scene
    from ..robot.robot import Robot

MAX_TIME_LIMIT = 600.0  # [s]


@dataclass(frozen=True)
@_checks.read_only_arrays
class PlanResult:
    """The outcome of :func:`plan`.

    Attributes:
        success: True only if ``trajectory`` was re-checked densely and is collision-free, inside the
            joint limits and within the velocity and torque limits.
        reason: ``"planned"``, or why not (start in collision, no collision-free goal, time limit, ...).
        path: the simplified collision-free waypoints [k x nq] (None on failure).
        trajectory: the retimed Trajectory (None on failure).
        time_s: planning and simplification [s].  retime_s: retiming and the dense re-check [s].
        planner: the OMPL planner's name.  checks: collision checks made in all.
        dense_checks: those of the final re-check of the trajectory.  repairs: retiming rounds that
            inserted points; ``segmentwise``: the trajectory stops at every waypoint (last resort).
        goal: the goal configuration reached [nq].  joints: indices of the planned joints in q.
        path_length: of the waypoints in joint space [rad or m, Euclidean].
        velocity_ratio, torque_ratio: the trajectory's peak |qd| and |tau| over the limits.
    """

    success: bool
    reason: str
    path: np.ndarray | None = None
    trajectory: Trajectory | None = None
    time_s: float = 0.0
    retime_s: float = 0.0
    planner: str = "RRTConnect"
    checks: int = 0
    dense_checks: int = 0
    repairs: int = 0
    segmentwise: bool = False
    goal: np.ndarray | None = None
    joints: tuple = ()
    path_length: float = 0.0
    velocity_ratio: float = float("nan")
    torque_ratio: float = float("nan")
    goals_tried: int = 0
    extra: dict = field(default_factory=dict)


def planners() -> tuple[str, ...]:
    """The OMPL planner names :func:`plan` accepts (what the installed OMPL bindings offer)."""
    return _ompl.planners()


def plan(
    robot: Robot,
    scene: Scene,
    start: ArrayLike,
    goal: ArrayLike | PoseLike,
    planner: str = "RRTConnect",
    time_limit: float = 1.0,
    seed: int | None = None,
    resolution: float | None = None,
    retime: bool = True,
    torque: bool = True,
    frame: str | None = None,
    simplify: bool = True,
) -> PlanResult:
    """A collision-free motion from ``start`` to ``goal`` (see the module doc).

    Args:
        robot: the Robot; scene: its :class:`~manip.collision.Scene`.
        start: the start configuration [nq].
        goal: a goal configuration [nq], or a pose [4x4 or pin.SE3, world] of ``frame`` (default
            the end effector): its collision-free IK solutions are all goal states.
        planner: an OMPL geometric planner by name (:func:`planners`).
        time_limit: the planner's budget [s].  seed: OMPL's seed: the same seed gives the same plan
            (None: OMPL's own random seed).
        resolution: joint-space step of every collision check of a motion [rad or m] (default:
            the scene's).
        retime: retime with toppra (False: return the checked waypoints only).
        torque: bound the torques by the robot's effort limits while retiming (else its
            velocity limits and accelerations of effort / largest m_ii).

    Returns:
        PlanResult; ``success`` as stated there. Unsolvable problems are a result, not an error.

    Raises:
        ShapeError, ArgumentError, OptionError: shapes or NaN; a value out of range; an unknown planner.

    Example (the notes' two-link arm swings past a wall that its straight joint-space path hits):
        >>> from manip import Robot
        >>> from manip.collision import Scene
        >>> arm = Robot.load("planar2")
        >>> scene = Scene(arm)
        >>> _ = scene.add_box("wall", [0.2, 0.6, 0.3], [[1, 0, 0, 1.4], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        >>> result = plan(arm, scene, [-0.7, 0.0], [0.7, 0.0], seed=0)
        >>> scene.path_free([-0.7, 0.0], [0.7, 0.0]), result.success, result.dense_checks > 0
        (False, True, True)
    """
    if scene.robot is not robot:
        raise ArgumentError("plan: the scene was built for another Robot object", argument="scene")
    res = scene.resolution if resolution is None else _checks.scalar(resolution, "resolution")
    if res <= 0:
        raise ArgumentError(argument="resolution", value=res, expected="a step > 0 [rad or m]")
    limit = _checks.scalar(time_limit, "time_limit")
    if not 0 < limit <= MAX_TIME_LIMIT:
        raise ArgumentError(argument="time_limit", value=limit, expected=f"a budget in (0, {MAX_TIME_LIMIT:g}] s")
    if planner not in planners():
        raise OptionError("planner", planner, planners())
    q0 = _checks.array(start, (robot.nq,), "start")
    if np.ndim(goal) == 1:
        goals, goal_note = [_checks.array(goal, (robot.nq,), "goal")], "the goal configuration"
    else:
        goals, goal_note = _pose_goals(robot, scene, _checks.pose(goal, "goal"), q0, frame)
    base: dict[str, Any] = dict(planner=planner, goals_tried=len(goals))
    checks0 = scene.checks
    lo, hi = robot.lower, robot.upper
    if not robot.within_limits(q0):
        return PlanResult(False, "start: outside the joint limits", **base)
    if scene.in_collision(q0):
        return PlanResult(False, f"start in collision: {_pairs(scene.collisions(q0))}", **base)
    free = []
    for g in goals:
        if not robot.within_limits(g):
            continue
        if scene.in_collision(g):
            goal_note = f"{goal_note} in collision: {_pairs(scene.collisions(g))}"
            continue
        free.append(g)
    if not free:
        return PlanResult(False, f"goal: no collision-free goal state ({goal_note})", **base)
    joints = _planned_joints(robot, frame, q0, free)
    fixed, fa, fb = q0.copy(), q0.copy(), q0.copy()

    def valid(x) -> bool:
        fixed[joints] = x
        return not scene.in_collision(fixed)

    def motion(xa, xb) -> bool:  # checked exactly as the final re-check does
        fa[joints], fb[joints] = xa, xb
        return scene.path_free(fa, fb, res)

    def polyline_free(W) -> bool:
        P = np.repeat(q0[None, :], len(W), axis=0)
        P[:, joints] = W
        return scene.first_collision(P, res) is None

    status, W, t_plan, t_simp = _ompl.solve(lo[joints], hi[joints], valid, motion, q0[joints],
                                            [g[joints] for g in free], planner, limit, seed,
                                            polyline_free if simplify else None)  # fmt: skip
    time_s = t_plan + t_simp
    if W is None:
        return PlanResult(False, f"time limit: {planner} found {status} in {limit:g} s", time_s=time_s,
                          checks=scene.checks - checks0, joints=tuple(joints), **base)  # fmt: skip
    P = np.repeat(q0[None, :], len(W), axis=0)
    P[:, joints] = W
    reached = free[int(np.argmin([np.abs(g[joints] - W[-1]).max() for g in free]))]
    P[-1] = reached  # the goal state itself (OMPL's copy is a float copy of it)
    hit = scene.first_collision(P, res)  # our own check of the planner's polyline
    length = float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())
    common = dict(time_s=time_s, joints=tuple(joints), goal=reached, path_length=length, **base)
    if hit is not None:
        return PlanResult(False, f"the planner's path collides at waypoint segment {hit.segment}: {_pairs(hit.pairs)}",
                          checks=scene.checks - checks0, **common)  # fmt: skip
    if not retime:
        return PlanResult(True, "planned (not retimed)", path=P, checks=scene.checks - checks0, **common)
    t0 = time.perf_counter()
    acc = None
    if not torque:
        acc = robot.effort_limit / max_inertia(robot, 200)[0]
    try:
        traj, info = _retime(robot, scene, P, res, torque=torque, acc=acc)
    except ManipError as exc:  # toppra: no parametrization under the limits
        return PlanResult(False, f"retiming: {exc}", path=P, checks=scene.checks - checks0,
                          retime_s=time.perf_counter() - t0, **common)  # fmt: skip
    v_ratio, tau_ratio = _ratios(robot, traj, torque)
    retime_s = time.perf_counter() - t0
    out = dict(path=P, trajectory=traj, checks=scene.checks - checks0, dense_checks=info["dense_checks"],
               repairs=info["repairs"], segmentwise=info["segmentwise"], velocity_ratio=v_ratio,
               torque_ratio=tau_ratio, retime_s=retime_s, **common)  # fmt: skip
    if info["hit"] is not None and info["segmentwise"]:
        return PlanResult(False, f"retimed trajectory collides: {_pairs(info['hit'].pairs)}", **out)
    if v_ratio > 1.0 + 1e-3 or (torque and tau_ratio > 1.0 + 1e-3):
        return PlanResult(False, f"retimed trajectory exceeds a limit (velocity {v_ratio:.4f}, torque "
                          f"{tau_ratio:.4f} of the limits)", **out)  # fmt: skip
    return PlanResult(True, "planned" + (" (stops at every waypoint)" if info["segmentwise"] else ""), **out)


def _ratios(robot, traj, torque: bool) -> tuple[float, float]:
    """Peak |qd| / velocity limit and |tau| / effort limit, sampled at 1000 points."""
    t = np.linspace(0.0, traj.duration, 1000)
    QD = traj.derivative(t, 1)
    v = float((np.abs(QD) / robot.velocity_limit).max())
    if not torque:
        return v, float("nan")
    Q, QDD = traj.derivative(t, 0), traj.derivative(t, 2)
    tau = np.array([robot.inverse_dynamics(q, qd, qdd, friction=False) for q, qd, qdd in zip(Q, QD, QDD)])
    return v, float((np.abs(tau) / robot.effort_limit).max())


def _pairs(pairs) -> str:
    return ", ".join(f"{a} and {b}" if b else a for a, b in pairs) or "?"


def _planned_joints(robot, frame, q0, goals) -> np.ndarray:
    """Indices in q of the chain to ``frame`` and of every joint some goal moves (1-DoF joints only)."""
    model = robot.model
    chain = set(robot.chain_joint_ids(frame))
    idx = set()
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        moves = any(np.abs(g[jm.idx_q : jm.idx_q + jm.nq] - q0[jm.idx_q : jm.idx_q + jm.nq]).max() > 0 for g in goals)
        if jid in chain or moves:
            if jm.nq != 1 or jm.nv != 1:
                raise RobotError(f"plan: joint {model.names[jid]!r} ({jm.shortname()}) is not a 1-DoF joint; "
                                 "planning supports revolute and prismatic joints", robot=robot.name)  # fmt: skip
            idx.add(jm.idx_q)
    return np.array(sorted(idx), dtype=int)


def _pose_goals(robot, scene, T, q0, frame):
    """Goal configurations for a pose: every closed-form branch (DH robots that have one) and
    numerical solutions from several seeds, the unplanned joints at their start values."""
    candidates = []
    if robot.table is not None and frame is None:
        try:
            candidates += [s.q for s in ik.analytic(robot.table, T) if s.within_limits]
        except ManipError:
            pass  # no closed form for this table
    for seed in range(4):
        r = ik.solve(robot, T, frame=frame, seed=seed, scene=scene, restarts=10 if seed else 30,
                     q0=None if seed == 0 else robot.random_q(np.random.default_rng(seed)))  # fmt: skip
        if r.success:
            candidates.append(r.q)
    if not candidates:
        return [], "the goal pose: no IK solution (unreachable)"
    chain = _planned_joints(robot, frame, q0, [])
    goals = []
    for q in candidates:
        g = q0.copy()
        g[chain] = q[chain]
        if not any(np.abs(g - h).max() < 1e-6 for h in goals):
            goals.append(g)
    return goals, f"the goal pose's {len(goals)} IK solutions"


__all__ = ["plan", "PlanResult", "planners", "dense_check"]
