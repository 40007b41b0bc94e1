"""What :func:`manip.planning.plan` returns: a :class:`PlanResult` whose :class:`PlanStatus` names the
outcome (one member per way a plan call ends) beside a ``reason`` in words."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from .._util import checks as _checks
from ..errors import ArgumentError
from ..trajectory import Trajectory


class PlanStatus(enum.Enum):
    """How a :func:`~manip.planning.plan` call ended, in the order of its steps.

    Compare members with ``is`` (``result.status is PlanStatus.SUCCESS``); ``.value`` is the name in
    words for a file or a log.
    """

    SUCCESS = "success"  #: planned (and, with ``retime=True``, retimed and certified)
    START_OUTSIDE_LIMITS = "start outside the limits"  #: the start is outside the joint limits
    START_IN_COLLISION = "start in collision"  #: the start collides (the reason names the pairs)
    NO_IK_SOLUTION = "no IK solution"  #: a goal pose that no IK solution reaches
    NO_FREE_GOAL = "no free goal"  #: every goal state is outside the limits or in collision
    SEARCH_FAILED = "search failed"  #: the OMPL planner found no exact solution in its time limit
    PATH_COLLIDES = "path collides"  #: our own check of the planner's polyline found a collision
    RETIME_FAILED = "retime failed"  #: toppra found no timing under the limits (or a cap was hit)
    TRAJECTORY_COLLIDES = "trajectory collides"  #: the dense check of the timed trajectory found a hit
    #: no collision found, but the timed trajectory is not proven free between its samples: it passes
    #: closer than 0.3 mm to an obstacle or to itself, or its certificate is over its budget
    #: (:mod:`manip.planning.certify`); or, before any search, the start or every goal is that close
    #: (no certified trajectory can leave or reach it; the reason names the pair)
    TRAJECTORY_NOT_CERTIFIED = "trajectory not certified"
    TRAJECTORY_OVER_LIMITS = "trajectory over limits"  #: its peak velocity or torque exceeds a limit
    #: the start or every goal violates a path constraint (``plan(constraints=...)``; the reason names it)
    CONSTRAINT_UNSATISFIABLE = "constraint unsatisfiable"
    #: the timed trajectory is not certified inside the path constraints (:mod:`manip.planning.constraints`)
    TRAJECTORY_VIOLATES_CONSTRAINT = "trajectory violates a constraint"


@dataclass(frozen=True)
@_checks.read_only_arrays
class PlanResult:
    """The outcome of :func:`~manip.planning.plan`.

    Attributes:
        success: True only if ``trajectory`` was re-checked densely, is certified collision-free
            between its samples (:mod:`manip.planning.certify`), inside the joint limits and within
            the velocity and torque limits; always ``status is PlanStatus.SUCCESS``.
        reason: ``"planned"``, or why not (start in collision, no collision-free goal, time limit, ...).
        status: the outcome as a :class:`PlanStatus`.
        path: the simplified collision-free waypoints [k x nq] (None on failure).
        trajectory: the retimed Trajectory (None on failure).
        time_s: the search and its simplification [s]: ``search_s + simplify_s``.
        search_s: the search [s].  simplify_s: the simplification (shortcutting) of its path [s].
        retime_s: retiming, the dense re-check and the certificate [s].  certify_s: the part of
            ``retime_s`` spent certifying the trajectory (0.0 when not retimed).
        setup_s: one-time costs kept out of those [s]: importing toppra on the first retimed plan of
            a process (about 1 s), 0.0 on later calls.
        planner: the planner's name (RRTConnect runs compiled on the spheres, the others in OMPL).
        checker: the search's collision checker, ``"spheres"`` or ``"meshes"``.  checker_reason: why
            the meshes were used where the spheres were asked for ("" otherwise).
        checks: collision checks made in all (coal's and the spheres'; a compiled motion check
            counts one).
        dense_checks: those of the dense re-checks of the trajectory.  certify_checks: those of its
            certificates (clearance checks at steps derived from the robot's geometry).  repairs: retiming rounds that
            inserted points; ``segmentwise``: the trajectory stops at every waypoint (last resort).
        goal: the goal configuration reached [nq].  joints: indices of the planned joints in q.
        path_length: of the waypoints in joint space [rad or m, Euclidean].
        velocity_ratio, torque_ratio: the trajectory's peak |qd| and |tau| over the limits.
    """

    success: bool
    reason: str
    status: PlanStatus
    path: np.ndarray | None = None
    trajectory: Trajectory | None = None
    time_s: float = 0.0
    retime_s: float = 0.0
    planner: str = "RRTConnect"
    checks: int = 0
    dense_checks: int = 0
    certify_checks: int = 0
    repairs: int = 0
    segmentwise: bool = False
    goal: np.ndarray | None = None
    joints: tuple = ()
    path_length: float = 0.0
    velocity_ratio: float = float("nan")
    torque_ratio: float = float("nan")
    goals_tried: int = 0
    setup_s: float = 0.0
    checker: str = "meshes"
    checker_reason: str = ""
    search_s: float = 0.0
    simplify_s: float = 0.0
    certify_s: float = 0.0
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.status, PlanStatus) or self.success is not (self.status is PlanStatus.SUCCESS):
            raise ArgumentError(
                f"PlanResult: success = {self.success!r} with status = {self.status!r}: expected success "
                "True exactly when status is PlanStatus.SUCCESS",
                argument="success, status",
            )


__all__ = ["PlanResult", "PlanStatus"]
