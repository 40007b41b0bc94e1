"""Stated limits on the size of input, checked before anything is allocated or built.

Each is far above what a real robot or motion needs, and far below what would exhaust this kind of
machine's memory (a 300-row DH table already takes 1.9 GB in Pinocchio; 2,000 rows crash it).
Exceeding one raises :class:`~manip.errors.SizeLimitError` naming the argument, its value and the limit.
:data:`BOUNDS` holds the physical bounds of a DH table's and a URDF's numbers (lengths, masses,
inertias, gears, friction, limits, gravity): a value beyond one is a DHTableError or URDFError naming
the field.
"""

from __future__ import annotations

import math
import numbers
from typing import NamedTuple

from .errors import ArgumentError, ShapeError, SizeLimitError

MAX_DH_JOINTS = 64  #: rows of a DH table
MAX_URDF_JOINTS = 256  #: <joint> elements of a URDF (fixed ones included)
MAX_URDF_LINKS = 512  #: <link> elements of a URDF
MAX_URDF_BYTES = 32 << 20  #: a URDF file or text [bytes]


class Bound(NamedTuple):
    """The largest magnitude a physical quantity of a DH table or a URDF may have, its unit, and what
    the bound is far above."""

    limit: float
    unit: str
    why: str


#: The physical bounds of every number a DH table (file or objects) or a URDF holds, one table for both
#: (a DH table becomes a URDF: a value the table takes, the URDF takes). Each is far above any robot
#: arm's, and far below where the float range runs out in a product (1e300 overflows an inertia's
#: eigenvalues, a gear's square, a limit's range). A value beyond is refused, naming the field, by
#: :func:`manip.dh.validate.check_bound` and :func:`manip.urdf.read.check_physics`. A velocity or effort
#: limit is a real limit: "no limit" is not 1e308 (a DH row without one gets the URDF writer's default,
#: :data:`manip.urdf.write.DEFAULT_VELOCITY`, and says so in the file).
BOUNDS: dict[str, Bound] = {
    "length": Bound(1e4, "m", "10 km: a, d, com, base/tool xyz, prismatic limits and poses, URDF origins, sizes"),
    "angle": Bound(4 * math.pi, "rad", "two turns: a DH alpha or theta, a base or tool rpy (reduce modulo 2 pi)"),
    "joint angle": Bound(1e3, "rad", "159 turns: a revolute joint's limits and named poses"),
    "urdf angle": Bound(1e6, "rad", "a URDF origin's rpy (sin and cos still exact to 1e-10)"),
    "velocity": Bound(1e4, "rad/s or m/s", "95,000 rpm: a joint's velocity limit"),
    "effort": Bound(1e7, "N m or N", "an excavator's boom: a joint's effort limit"),
    "mass": Bound(1e6, "kg", "1,000 t: a link's mass"),
    "inertia": Bound(1e9, "kg m^2", "a link's inertia entries (1,000 t at 30 m)"),
    "motor inertia": Bound(10.0, "kg m^2", "a motor rotor's inertia (the largest servo motors: 0.1)"),
    "gear": Bound(1e4, "", "a gear ratio's magnitude (harmonic drives: 30-320)"),
    "viscous": Bound(1e2, "N m s/rad", "a motor-side viscous friction (the Puma's: 1.5e-3)"),
    "coulomb": Bound(1e3, "N m", "a motor-side Coulomb friction"),
    # a DH motor's friction reaches the URDF joint side through the gear: G^2 B and |G| Tc
    "damping": Bound(1e4**2 * 1e2, "N m s/rad or N s/m", "a URDF joint's damping (the largest gear^2 x viscous)"),
    "friction": Bound(1e4 * 1e3, "N m or N", "a URDF joint's friction (the largest gear x Coulomb)"),
    "gravity": Bound(1e6, "m/s^2", "100,000 g: a table's gravity (its norm)"),
    "ratio": Bound(1e4, "", "a URDF mimic multiplier"),
    "gain": Bound(1e9, "", "a URDF safety controller's k_position or k_velocity (the PR2's: 2e6)"),
    "direction": Bound(1e6, "", "a URDF axis component (the axis is normalised)"),
}
MAX_URDF_LENGTH = BOUNDS["length"].limit  #: [m] a URDF origin's offset, a centre of mass, a geometry's size
MIN_URDF_SIZE = 1e-9  #: [m] a URDF shape's smallest size (radius, side): manip.urdf.write drops shorter segments
MAX_URDF_MASS = BOUNDS["mass"].limit  #: [kg] a URDF link's mass
MAX_URDF_INERTIA = BOUNDS["inertia"].limit  #: [kg m^2] a URDF link's inertia entries
#: <collision> or <visual> elements of one URDF (each kind): tiago_dual has 114. A scene checks pairs of
#: them: 500 spheres on two links took 3 s to build, 2,000 took 90 s, 20,000 ran for many minutes
MAX_URDF_GEOMETRIES = 512
#: [bytes] a mesh file a URDF or a scene names (example-robot-data's largest, go1's trunk.dae: 29 MB);
#: checked before the mesh is loaded
MAX_MESH_BYTES = 48 << 20
#: triangles of one mesh file, as its header or text declares them (binary and ASCII STL, OBJ, PLY,
#: Collada), checked before the mesh is loaded
MAX_MESH_TRIANGLES = 1_000_000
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
#: obstacles of one Scene (added one by one or from a scene file). An obstacle added is validated and
#: recorded; the GeometryModel is assembled once, by the next query (manip.collision.assemble), so N
#: obstacles cost ~N (benchmarks/bench_scene.py). The cap bounds that assembly's pairs and memory: each
#: robot geometry makes a pair with each obstacle (the Panda: 17 x 5,000 = 85,000 pairs, ~1.5 s, ~0.3 GB)
MAX_OBSTACLES = 5_000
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
    "MAX_URDF_GEOMETRIES",
    "MAX_MESH_BYTES",
    "MAX_MESH_TRIANGLES",
    "BOUNDS",
    "Bound",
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
