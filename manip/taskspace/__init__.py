"""Task-space (operational-space) dynamics: Lambda, mu, p, the dynamically consistent inverse and the
null-space projector of a frame (Khatib 1987; the notes' chapter 6 dynamics seen at the tool, the
terms that force and impedance control in :mod:`manip.control` are built on). See
:mod:`manip.taskspace.dynamics` for the definitions and the singularity policy."""

from ..errors import SingularityWarning  # defined there, exported here too
from .dynamics import DEFAULT_DAMPING, SINGULAR_TOL, TaskDynamics, task_dynamics, task_inertia, task_mass

__all__ = [
    "task_dynamics",
    "task_inertia",
    "task_mass",
    "TaskDynamics",
    "SingularityWarning",
    "DEFAULT_DAMPING",
    "SINGULAR_TOL",
]
