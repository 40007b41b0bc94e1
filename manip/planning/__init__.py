"""Motion planning around obstacles (course notes, chapter 4 "the presence of obstacles", chapter 7
"via points ... could be obstacles and that requires obstacle avoidance planning").

:func:`plan` (:mod:`.planner`) chains: collision-free goal states (the configuration given, or every
collision-free IK solution of a goal pose: all closed-form branches where the robot has them) -> an
OMPL planner in joint space (:mod:`.ompl`; RRTConnect by default) -> OMPL's path simplifier -> the
polyline re-checked by the scene -> time-optimal retiming under the velocity and torque limits
(toppra) -> the timed trajectory re-checked densely, certified free between its samples
(:mod:`.certify`, at steps derived from the robot's geometry) and repaired (:mod:`.retime`).
``success=True`` means that the trajectory a controller will follow is proven collision-free,
inside the joint limits and within the velocity and torque limits; never a path claimed free that is
not. :class:`PlanResult` (:mod:`.result`) says how the call ended as a :class:`PlanStatus` and in words.

The planned joints are the chain to the end effector, plus any joint whose goal differs from its
start; the others (e.g. the Panda's fingers) stay at their start values.

:func:`cartesian` (:mod:`.cartesian`) moves the tool along straight lines, every step and every
segment between steps collision-checked, like MoveIt's computeCartesianPath: a
:class:`CartesianResult` with the fraction achieved and why it stopped. Path constraints on a frame
(:mod:`.constraints`: an axis within a cone, an origin inside a box) are honoured by
``plan(constraints=[...])``."""

from .cartesian import CartesianResult, CartesianStop, cartesian
from .planner import acceleration_limits, plan, planners
from .result import PlanResult, PlanStatus
from .retime import dense_check

__all__ = [
    "CartesianResult",
    "CartesianStop",
    "cartesian",
    "PlanResult",
    "PlanStatus",
    "acceleration_limits",
    "dense_check",
    "plan",
    "planners",
]
