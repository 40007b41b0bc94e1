"""Closed-loop simulation (notes, ch. 6 and 8): forward dynamics under a controller, with contact.

* :func:`simulate` / :class:`SimResult` (:mod:`manip.sim.core`): the integrator loop;
* :class:`Contact`, :class:`ContactSphere` (:mod:`manip.sim.contact`): compliant contact between
  spheres on the robot and the Scene's obstacles, recorded in a :class:`ContactRecord`;
* :class:`ForceSensor` (:mod:`manip.sim.sensor`): a force/torque sensor with noise and a filter;
* :func:`linearize` / :class:`LinearModel` (:mod:`manip.sim.linear`): the state-space model
  (A, B) about a state, continuous or sampled;
* :func:`monte_carlo` (:mod:`manip.sim.montecarlo`): runs over perturbed link masses;
* :mod:`manip.sim.reference`: the rigid-contact reference on Pinocchio's constraint dynamics.
"""

from __future__ import annotations

from ..errors import RobotError, SimulationDiverged
from .contact import Contact, ContactSphere
from .core import SimResult, energy, simulate
from .linear import LinearModel, linearize
from .montecarlo import MonteCarloResult, monte_carlo
from .record import ContactRecord
from .sensor import ForceSensor

__all__ = [
    "simulate",
    "SimResult",
    "SimulationDiverged",
    "energy",
    "monte_carlo",
    "MonteCarloResult",
    "RobotError",
    "Contact",
    "ContactSphere",
    "ContactRecord",
    "ForceSensor",
    "linearize",
    "LinearModel",
]
