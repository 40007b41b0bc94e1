"""Inertial-parameter identification (issue 30): the joint-torque regressor extended by the motor
terms (regress), base parameters (base), exciting trajectories (excitation), measured samples and
their CSV file (samples), least-squares estimates and physical consistency (estimate), plots (plot).

Example:
    >>> from manip import identify
    >>> from manip.robot import Robot
    >>> robot = Robot.load("puma560")
    >>> base = identify.base_parameters(robot)
    >>> base.b, len(base.names)
    (58, 84)
    >>> base.formulas()[1]
    'link2.mx + 0.4318 link3.m + 0.4318 link4.m + 0.4318 link5.m + 0.4318 link6.m'
"""

from .base import BaseParameters, base_parameters
from .estimate import Estimate, consistency, estimate, pseudo_inertia
from .excitation import Excitation, excitation
from .regress import INERTIAL, MOTOR, layout, names, parameters, regressor
from .samples import Samples, from_array, read_samples, samples

__all__ = [
    "INERTIAL",
    "MOTOR",
    "BaseParameters",
    "Estimate",
    "Excitation",
    "Samples",
    "base_parameters",
    "consistency",
    "estimate",
    "excitation",
    "from_array",
    "layout",
    "names",
    "parameters",
    "pseudo_inertia",
    "read_samples",
    "regressor",
    "samples",
]
