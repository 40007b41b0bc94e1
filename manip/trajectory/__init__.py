"""Trajectory generation (course notes, chapter 7).

One :class:`Trajectory` type (a piecewise polynomial q(t) with exact derivatives) for every
generator: :func:`linear`, :func:`cubic`, :func:`quintic`, :func:`via_points`, :func:`lspb`,
:func:`cartesian_line` (task-space line through IK) and :func:`time_optimal` (toppra retiming).
"""

from .cartesian import CartesianLine, SingularPath, cartesian_line
from .core import Trajectory
from .poly import LSPBTrajectory, cubic, linear, lspb, quintic, via_points
from .timeopt import Infeasible, time_optimal

__all__ = [
    "Trajectory",
    "linear",
    "cubic",
    "quintic",
    "via_points",
    "lspb",
    "LSPBTrajectory",
    "cartesian_line",
    "CartesianLine",
    "time_optimal",
    "SingularPath",
    "Infeasible",
]
