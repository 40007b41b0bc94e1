"""Time-optimal retiming of a joint path with toppra (optional part, imported lazily): the
:func:`time_optimal` loop and toppra's loading (:mod:`.core`, whose module doc says how the result
is built), the two solvers of one problem (toppra's own, :mod:`.solvers`; the same algorithm
compiled, :mod:`.compiled`), the peak ratios and batched RNEA that verify a result (:mod:`.ratios`),
and the compiled RNEA both the compiled solver and the verification use (:mod:`.dynamics`)."""

from .core import MARGIN, Infeasible, limit_ratios, load_toppra, spline_path, time_optimal
from .ratios import BatchDynamics, batch_dynamics, peak_ratios
from .solvers import compose

#: solve toppra's problem with its algorithm compiled (:mod:`manip.trajectory._topp_kernel`; False:
#: toppra's own Python loop and seidel solver, the same grid and constraints). Read from here at each
#: call: ``manip.trajectory.timeopt.COMPILED = False`` switches it.
COMPILED = True

__all__ = [
    "time_optimal",
    "compose",
    "peak_ratios",
    "load_toppra",
    "BatchDynamics",
    "batch_dynamics",
    "limit_ratios",
    "spline_path",
    "Infeasible",
    "MARGIN",
]
