"""Inertial-parameter identification (issue 30): the joint-torque regressor extended by the motor
terms (regress), base parameters (base), exciting trajectories (fourier), measured samples and
their CSV file (data), least-squares estimates and physical consistency (fit), plots (plot).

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
from .data import Samples, from_array, read_samples, samples
from .fit import Estimate, consistency, estimate, pseudo_inertia
from .fourier import Excitation, excitation
from .plot import plot_excitation, plot_residuals
from .regress import INERTIAL, MOTOR, layout, names, parameters, regressor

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
    "plot_excitation",
    "plot_residuals",
    "pseudo_inertia",
    "read_samples",
    "regressor",
    "samples",
]
