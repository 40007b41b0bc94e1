"""Stated limits on the size of input, checked before anything is allocated or built.

Each is far above what a real robot or motion needs, and far below what would exhaust this kind of
machine's memory (a 300-row DH table already takes 1.9 GB in Pinocchio; 2,000 rows crash it).
Exceeding one raises :class:`~manip.errors.SizeLimitError` naming the argument, its value and the limit.
"""

from __future__ import annotations

import math
import numbers

from .errors import ArgumentError, ShapeError, SizeLimitError

MAX_DH_JOINTS = 64  #: rows of a DH table
MAX_URDF_JOINTS = 256  #: <joint> elements of a URDF (fixed ones included)
MAX_URDF_LINKS = 512  #: <link> elements of a URDF
MAX_URDF_BYTES = 32 << 20  #: a URDF file or text [bytes]
MAX_URDF_LENGTH = 1e4  #: [m] a URDF origin's offset, a centre of mass, a geometry's size
MIN_URDF_SIZE = 1e-9  #: [m] a URDF shape's smallest size (radius, side): manip.urdf.write drops shorter segments
MAX_URDF_MASS = 1e6  #: [kg] a URDF link's mass
MAX_URDF_INERTIA = 1e9  #: [kg m^2] a URDF link's inertia entries
MAX_SAMPLES = 2_000_000  #: samples of a Trajectory (Trajectory.sample) or random configurations (Robot.random_q)
#: configurations one joint-space path query (Scene.path_free, Scene.first_collision) or one dense check
#: of a timed trajectory (planning.dense_check) may visit. Bounds the time (the Panda's check costs
#: 7-25 us: 35 s to 2 minutes) and the dense check's memory, which holds q, qd and qdd at every sample
#: (3 x 8 x nq bytes a sample: 0.7 GB for 6 joints, 1.1 GB for the Panda's 9)
MAX_PATH_CHECKS = 5_000_000
#: [rad or m] the coarsest joint-space step of a path query or a plan's checks (Scene(resolution=),
#: a scene file's ``resolution``, plan(resolution=)): 5 times the default 0.02. A plan's trajectory is
#: certified at a step of its own whatever this is (manip.planning.certify); a coarser step only hid
#: obstacles (at 2 rad a 0.2 m wall was crossed unseen)
MAX_RESOLUTION = 0.1
MAX_STEPS = 2_000_000  #: steps of one simulation (2000 s at 1 kHz)
MAX_FPS = 1000.0  #: frames per second of an animation
MAX_FRAMES = 100_000  #: frames of one animation

#: poses of one Cartesian line (trajectory.cartesian_line's n): each is an IK solve (~50 us), so 100,000
#: is about 5 s; 10**6 ran past a minute and 10**9 asked for 7.45 GiB
MAX_CARTESIAN_POSES = 100_000
#: obstacles of one Scene (added one by one or from a scene file). Each one added rebuilds the scene's
#: geometry and pairs (Pinocchio's GeometryModel: quadratic in the pairs), so N obstacles cost ~N^2: measured
#: on the Puma 560, 100 took 7 s, 200 28 s, 300 65 s (and 1,000-10,000 ran for many minutes)
MAX_OBSTACLES = 200
#: [m or rad] the bounds of a verified tolerance (ik.solve's tol and rot_tol, the closed forms' tol):
#: below MIN_TOLERANCE no double-precision pose can be verified (the rounding of a 1 m arm is 1e-16 m), above
#: MAX_TOLERANCE (1 m, 1 rad, 57 deg) nothing is verified at all (tol = 1e300 overflowed)
MIN_TOLERANCE, MAX_TOLERANCE = 1e-15, 1.0
#: [rad or m] the largest |limit| of a joint that is sampled (Robot.random_q, workspace sampling, a plan's
#: state space): 1e6 rad is 159,155 turns, 1e6 m a thousand km; +-1e308 overflowed numpy's uniform (its range is inf)
MAX_LIMIT = 1e6

#: [rad or m] how far past a joint limit a value still counts as inside it (:meth:`Robot.within_limits`):
#: the rounding of an interpolated or retimed path, far below any joint's resolution
LIMIT_SLACK = 1e-9


def check_count(argument: str, value, count: float, limit: float, what: str) -> None:
    """Raise SizeLimitError if ``count`` (what ``argument = value`` asks for) is above ``limit``."""
    if not count <= limit:  # NaN is refused too
        raise SizeLimitError(argument, value, f"expected at most {_fmt(limit)} {what}, got {_fmt(count)}")


def check_tolerance(argument: str, value) -> float:
    """A verified tolerance in [:data:`MIN_TOLERANCE`, :data:`MAX_TOLERANCE`], as a float: ShapeError for
    what is not a finite number, ArgumentError for one outside the interval."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ShapeError(argument, "a real number", value=value)
    x = float(value)
    expected = f"a tolerance in [{MIN_TOLERANCE:g}, {MAX_TOLERANCE:g}]"
    if not math.isfinite(x):
        raise ShapeError(argument, expected, value=value)
    if not MIN_TOLERANCE <= x <= MAX_TOLERANCE:
        raise ArgumentError(argument=argument, value=x, expected=expected)
    return x


def check_rate(argument: str, value, limit: float) -> float:
    """A rate (e.g. frames per second) in (0, limit], as a float: ShapeError for what is not a finite
    number, SizeLimitError (an ArgumentError) for one outside the interval."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ShapeError(argument, "a number", value=value) from None
    if not math.isfinite(x):
        raise ShapeError(argument, f"a finite rate in (0, {_fmt(limit)}]", value=value)
    if not 0 < x <= limit:
        raise SizeLimitError(argument, value, f"expected a rate in (0, {_fmt(limit)}]")
    return x


def _fmt(x) -> str:
    if isinstance(x, (int, float)) and math.isfinite(x) and x >= 1:
        return f"{x:,.0f}" if x < 1e15 else f"{x:.3g}"  # 1e300 checks: not 300 digits
    return f"{x}"


__all__ = [
    "MAX_DH_JOINTS",
    "MAX_URDF_JOINTS",
    "MAX_URDF_LINKS",
    "MAX_URDF_BYTES",
    "MAX_URDF_LENGTH",
    "MIN_URDF_SIZE",
    "MAX_URDF_MASS",
    "MAX_URDF_INERTIA",
    "MAX_SAMPLES",
    "MAX_PATH_CHECKS",
    "MAX_RESOLUTION",
    "MAX_STEPS",
    "MAX_FPS",
    "MAX_FRAMES",
    "MAX_CARTESIAN_POSES",
    "MAX_OBSTACLES",
    "MIN_TOLERANCE",
    "MAX_TOLERANCE",
    "MAX_LIMIT",
    "check_count",
    "check_tolerance",
    "check_rate",
]
