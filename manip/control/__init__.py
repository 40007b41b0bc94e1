"""Control (course notes, chapter 8): gain design, response measures, and controllers.

Design: :func:`pd_gains`, :func:`second_order`, :func:`independent_joint_gains`,
:func:`closed_loop_rate`, :func:`response_metrics`, and :func:`max_inertia` (the largest m_ii, the
gain design's input; it lives in :mod:`manip.robot.dynamics`). Controllers (callables ``(t, q, v) -> tau``):
:class:`PD`, :class:`PID`, :class:`GravityCompensatedPD`, :class:`ComputedTorque`, :class:`ResolvedRate`.
"""

from ..robot.dynamics import max_inertia  # a fact of M(q); here as the gain design's input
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
]
