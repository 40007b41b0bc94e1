"""Inverse kinematics (course notes, chapter 4): closed forms and numerical IK on Pinocchio.

* :func:`two_link`, :func:`trig`: the notes' elementary closed forms;
* :func:`analytic`: every closed-form solution of a DH table (PUMA 560 and relatives, spherical
  RRP, Stanford, SCARA), each verified by FK;
* :func:`solve`, :func:`solve_batch`: damped least squares / Levenberg-Marquardt for any robot, with a
  verified :class:`IKResult` that never claims a solution it does not have (collision-free too, given a
  ``scene``); their options (task, tolerances, iterations, restarts) as one :class:`IKOptions`;
* :func:`choose`: the notes' pick among several solutions (closest, obstacles, moving smaller joints).
"""

from .choose import Choice, choose
from .closed import trig, two_link
from .closed_form.batch import AnalyticBatch, analytic_batch
from .closed_form.general import AnalyticSolution, analytic
from .numerical.batch import BatchIKResult, solve_batch
from .numerical.options import IKOptions
from .numerical.scalar import IKResult, solve, verify

__all__ = [
    "analytic_batch",
    "AnalyticBatch",
    "two_link",
    "trig",
    "analytic",
    "AnalyticSolution",
    "solve",
    "IKResult",
    "IKOptions",
    "verify",
    "solve_batch",
    "BatchIKResult",
    "choose",
    "Choice",
]
