"""Control (course notes, chapter 8): gain design, response measures, and controllers.

Design: :func:`pd_gains`, :func:`force_gains` (a force loop against a surface of stiffness k_e),
:func:`second_order`, :func:`independent_joint_gains`,
:func:`closed_loop_rate`, :func:`response_metrics`, and :func:`max_inertia` (the largest m_ii, the
gain design's input; it lives in :mod:`manip.robot.dynamics`). Controllers (callables ``(t, q, v) -> tau``):
:class:`PD`, :class:`PID`, :class:`GravityCompensatedPD`, :class:`ComputedTorque`, :class:`ResolvedRate`;
the linear-quadratic regulator :func:`lqr` / :func:`dlqr` and :class:`PoseHold` (regulator);
in task space :class:`OperationalSpace` and :class:`CartesianImpedance` (task), and the force
controllers, which read the force/torque sensor (``reads_wrench = True``: called ``(t, q, v, wrench)``)
:class:`HybridForcePosition`, :class:`ForceControl` (force) and :class:`Admittance`. Pose references:
:func:`pose_line` (reference).
"""

from ..errors import ControlRateWarning
from ..robot.dynamics import max_inertia  # a fact of M(q); here as the gain design's input
from .admittance import Admittance
from .controllers import PD, PID, ComputedTorque, GravityCompensatedPD, ResolvedRate
from .design import (
    Metrics,
    ResonanceWarning,
    SecondOrder,
    closed_loop_rate,
    independent_joint_gains,
    pd_gains,
    response_metrics,
    second_order,
    step_response,
)
from .force import ForceControl, HybridForcePosition
from .force_design import ForceGains, force_gains, force_loop_radius
from .reference import PoseLine, pose_line
from .regulator import LQRGain, PoseHold, dlqr, lqr
from .task import CartesianImpedance, OperationalSpace

__all__ = [
    "pd_gains",
    "second_order",
    "step_response",
    "independent_joint_gains",
    "max_inertia",
    "closed_loop_rate",
    "response_metrics",
    "SecondOrder",
    "Metrics",
    "ResonanceWarning",
    "PD",
    "PID",
    "GravityCompensatedPD",
    "ComputedTorque",
    "ResolvedRate",
    "OperationalSpace",
    "CartesianImpedance",
    "HybridForcePosition",
    "ForceControl",
    "Admittance",
    "force_gains",
    "force_loop_radius",
    "ForceGains",
    "ControlRateWarning",
    "pose_line",
    "PoseLine",
    "lqr",
    "dlqr",
    "LQRGain",
    "PoseHold",
]
