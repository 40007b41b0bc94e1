"""Validation of DH rows and tables: the checks that :mod:`manip.dh.table`, :mod:`manip.dh.file` and
:mod:`manip.urdf` share (one validator for the DH format).

Every check raises :class:`~manip.errors.DHTableError` naming the row, the field and the value.
"""

from __future__ import annotations

import math
import re
from typing import TYPE_CHECKING, Mapping  # noqa: UP035

import numpy as np

from .._util import checks as _checks
from ..errors import DHTableError, ManipError, NotARotation
from ..limits import BOUNDS, LIMIT_SLACK
from ..spatial import as_rotation

if TYPE_CHECKING:
    from .table import DHJoint

# The DH schema: conventions, joint types, units and the keys of a DH file (re-exported by manip.dh).
CONVENTIONS = ("standard", "modified")
JOINT_TYPES = ("revolute", "prismatic")
LENGTH_UNITS = {"m": 1.0, "mm": 1e-3}
ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0}
MOTOR_KEYS = ("inertia", "gear", "viscous", "coulomb")
JOINT_KEYS = (
    "name",
    "type",
    "a",
    "alpha",
    "d",
    "theta",
    "limits",
    "velocity",
    "effort",
    "mass",
    "com",
    "inertia",
    "motor",
)
TABLE_KEYS = ("name", "convention", "units", "gravity", "base", "tool", "inertia_check", "radius", "poses", "joints")
INERTIA_CHECKS = ("physical", "psd")
INERTIA_KEYS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")


def check_number(value, row, fld: str) -> float:
    """A finite real number (not a bool, not a string) as a float."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise DHTableError(row, fld, value, "expected a number")
    try:
        x = float(value)
    except OverflowError:  # an integer of hundreds of digits
        raise DHTableError(row, fld, f"an integer of {len(str(abs(int(value))))} digits", "out of range") from None
    if not math.isfinite(x):
        raise DHTableError(row, fld, value, "expected a finite number")
    return x


def check_vector(value, n: int, row, fld: str) -> np.ndarray:
    """A list of ``n`` finite numbers as a float array [n]."""
    if isinstance(value, (str, bytes, Mapping)) or not hasattr(value, "__len__") or len(value) != n:
        raise DHTableError(row, fld, value, f"expected a list of {n} numbers")
    return np.array([check_number(v, row, fld) for v in value])


def check_bound(x: float, row, fld: str, kind: str) -> float:
    """A finite number ``x`` at most :data:`manip.limits.BOUNDS` ``[kind]`` in magnitude (the one table of
    physical bounds; its unit is SI), else a DHTableError naming ``row`` and ``fld``."""
    b = BOUNDS[kind]
    if not abs(x) <= b.limit:
        raise DHTableError(
            row,
            fld,
            x,
            f"beyond the bound of {b.limit:.6g}{' ' * bool(b.unit)}{b.unit} for a {kind} "
            f"({b.why}; manip.limits.BOUNDS)",
        )
    return x


def check_bounded(value, row, fld: str, kind: str) -> float:
    """:func:`check_number` then :func:`check_bound`."""
    return check_bound(check_number(value, row, fld), row, fld, kind)


#: [m/s^2] the largest gravity a DH table takes (about 100,000 g, far above any load an arm is built
#: for): a gravity near the top of the float range (1e308) overflows every torque and energy
MAX_GRAVITY = BOUNDS["gravity"].limit


def check_gravity(value) -> np.ndarray:
    """The table's gravity [3; m/s^2]: three finite numbers whose norm is at most :data:`MAX_GRAVITY`."""
    g = check_vector(value, 3, None, "gravity")
    if not (np.abs(g).max() <= MAX_GRAVITY and np.linalg.norm(g) <= MAX_GRAVITY):  # first: no overflow in the norm
        raise DHTableError(
            None, "gravity", value, f"expected a norm of at most {MAX_GRAVITY:g} m/s^2 (100,000 g; manip.limits.BOUNDS)"
        )
    return g


#: how far [|R^T R - I| + |det R - 1|] a base or tool rotation may be from a rotation: Pinocchio builds
#: the nearest rotation, so the model's FK would differ from the table's product by about this much
ROTATION_TOL = 1e-10
#: [rad] largest |alpha| or |theta| of a row: two turns (a DH twist or offset is an angle in (-pi, pi]; far
#: beyond, sin and cos of it no longer give the same model in the URDF as in the table's product)
MAX_ANGLE = BOUNDS["angle"].limit


def check_pose(T, key: str) -> np.ndarray:
    """A 4x4 homogeneous transform whose rotation block is a rotation to :data:`ROTATION_TOL` (the
    ``base`` or ``tool``)."""
    try:
        A = _checks.pose(T, key)
    except ManipError as exc:
        raise DHTableError(None, key, T, str(exc)) from None
    for x in A[:3, 3]:
        check_bound(float(x), None, f"{key} translation", "length")

    try:
        as_rotation(A[:3, :3], key, tol=ROTATION_TOL)
    except NotARotation as exc:
        raise DHTableError(
            None,
            key,
            T,
            f"{exc} beyond {ROTATION_TOL:g}: a model built from it would not be the table's (give xyz/rpy, or "
            "the matrix to full precision)",
        ) from None
    return A


MAX_NAME = _checks.MAX_NAME


def check_name(name, row, fld: str) -> str:
    """A robot, joint or pose name by the one rule for names (:func:`manip._util.checks.name_problem`:
    letters, digits, '_', '-', '.', ':' and spaces; no markup, no path separators, no '--')."""
    problem = _checks.name_problem(name)
    if problem is not None:
        raise DHTableError(row, fld, name, problem)
    return name


#: the names that :func:`manip.urdf.from_dh` gives to what it generates around the table's joints (and
#: Pinocchio's root frame): a joint of the same name would make two frames of one name, so that
#: ``robot.fk(q, "link1")`` returns the joint's frame instead of DH frame 1
GENERATED_NAMES = ("universe", "base", "tool", "base_to_link0")
_GENERATED = re.compile(r"link[0-9]+(_root|_root_to_link[0-9]+|_to_tool)?")


def check_name_free(name: str, row, fld: str = "name") -> str:
    """A joint name that is none of the names the URDF generator gives its links and fixed joints:
    ``base``, ``tool``, ``base_to_link0``, ``link<k>``, ``link<k>_root``, ``link<k>_root_to_link<k>``,
    ``link<k>_to_tool``, nor Pinocchio's ``universe`` (DHTableError naming the clash)."""
    if name in GENERATED_NAMES or _GENERATED.fullmatch(name):
        m = re.fullmatch(r"link([0-9]+)", name)
        what = f"the generated link of DH frame {int(m.group(1))}" if m else "a generated link or fixed joint"
        raise DHTableError(
            row,
            fld,
            name,
            f"clashes with {what} (the URDF generator names them base, tool, link<k>, link<k>_root, base_to_link0, "
            "link<k>_root_to_link<k>, link<k>_to_tool; Pinocchio's root is universe): rename the joint",
        )
    return name


def joint_variable(jtype: str) -> str:
    """The :data:`manip.limits.BOUNDS` kind of a joint's variable: "joint angle" (revolute) or "length"."""
    return "joint angle" if jtype == "revolute" else "length"


#: the limits a row without ``limits`` gets in the generated URDF (:mod:`manip.urdf.write`): +-pi rad, +-1 m
DEFAULT_LIMITS = {"revolute": (-math.pi, math.pi), "prismatic": (-1.0, 1.0)}


def check_configuration(q, joints, key: str) -> np.ndarray:
    """A named configuration ``q`` [n; rad or m] of a table whose rows are ``joints``: n finite numbers,
    each within its joint's limits (:data:`manip.limits.LIMIT_SLACK`), or the :data:`DEFAULT_LIMITS` its
    URDF gets. DHTableError naming the pose and the joint."""
    q = check_vector(q, len(joints), None, f"poses.{key}")
    for i, (x, j) in enumerate(zip(q, joints)):
        check_bound(float(x), i + 1, f"poses.{key}", joint_variable(j.type))
        lo, hi = j.limits if j.limits is not None else DEFAULT_LIMITS[j.type]
        if not lo - LIMIT_SLACK <= x <= hi + LIMIT_SLACK:
            unit, k = ("rad", 180 / math.pi) if j.revolute else ("m", 1.0)
            shown = f"{x:.6g} {unit}" + (f" ({x * k:.4g} deg)" if j.revolute else "")
            raise DHTableError(
                i + 1,
                f"poses.{key}",
                float(x),
                f"pose {key!r}: joint {j.name or i + 1} at {shown} is outside its "
                f"{'limits' if j.limits is not None else 'default limits (the row gives none)'} "
                f"[{lo:.6g}, {hi:.6g}] {unit}"
                + (" (a pose in degrees? say units: {angle: deg})" if j.revolute and abs(x) > 2 * math.pi else ""),
            )
    return q


def check_joint(j: DHJoint, row) -> dict:
    """The checked, normalised fields of a DHJoint as it is built (its ``__post_init__`` sets them;
    nothing here writes into the joint)."""
    if j.type not in JOINT_TYPES:
        raise DHTableError(row, "type", j.type, f"expected one of {', '.join(JOINT_TYPES)}")
    if j.name is not None:
        check_name_free(check_name(j.name, row, "name"), row)
    out: dict = {fld: check_bounded(getattr(j, fld), row, fld, "length") for fld in ("a", "d")}
    out.update({fld: check_number(getattr(j, fld), row, fld) for fld in ("alpha", "theta")})
    for fld in ("alpha", "theta"):
        if abs(out[fld]) > MAX_ANGLE:
            raise DHTableError(
                row,
                fld,
                out[fld],
                f"more than two turns ({MAX_ANGLE:.6g} rad) is not a DH angle: reduce it modulo 2 pi",
            )
    if j.limits is not None:
        lo, hi = check_vector(j.limits, 2, row, "limits")
        for x in (lo, hi):
            check_bound(float(x), row, "limits", joint_variable(j.type))
        if lo > hi:
            raise DHTableError(row, "limits", j.limits, "lower limit above upper limit")
        out["limits"] = (float(lo), float(hi))
    for fld in ("velocity", "effort"):
        v = getattr(j, fld)
        if v is not None:
            v = check_number(v, row, fld)
            if v <= 0:
                raise DHTableError(row, fld, v, "a limit must be positive")
            if v > BOUNDS[fld].limit:  # on purpose: no "unbounded" 1e308; leave the key out for the default
                raise DHTableError(
                    row,
                    fld,
                    v,
                    f"beyond the bound of {BOUNDS[fld].limit:g} {BOUNDS[fld].unit} ({BOUNDS[fld].why}; "
                    "manip.limits.BOUNDS): give the joint's real limit (a huge one is not 'unbounded'), or leave "
                    "the key out for manip.urdf.write's default",
                )
            out[fld] = v
    if j.mass is not None:
        m = check_number(j.mass, row, "mass")
        if m < 0:
            raise DHTableError(row, "mass", j.mass, "mass must be >= 0")
        out["mass"] = check_bound(m, row, "mass", "mass")
    if j.com is not None:
        out["com"] = tuple(check_bound(float(c), row, "com", "length") for c in check_vector(j.com, 3, row, "com"))
    if j.inertia is not None:
        if j.mass is None:
            raise DHTableError(row, "inertia", j.inertia, "an inertia needs a mass")
        out["inertia"] = _inertia(j.inertia, row)
    return out


def _inertia(value, row) -> tuple:
    """An inertia about the com: 3x3 matrix, or mapping ixx..iyz; symmetric positive semi-definite."""
    if isinstance(value, Mapping):
        unknown = set(value) - set(INERTIA_KEYS)
        if unknown:
            raise DHTableError(row, "inertia", value, f"unknown keys {sorted(unknown)}; expected {INERTIA_KEYS}")
        for k in ("ixx", "iyy", "izz"):
            if k not in value:
                raise DHTableError(row, "inertia", value, f"missing {k}")
        v = {k: check_bounded(value.get(k, 0.0), row, f"inertia.{k}", "inertia") for k in INERTIA_KEYS}
        inertia = np.array(
            [
                [v["ixx"], v["ixy"], v["ixz"]],
                [v["ixy"], v["iyy"], v["iyz"]],
                [v["ixz"], v["iyz"], v["izz"]],
            ]
        )
    else:
        try:
            inertia = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise DHTableError(row, "inertia", value, "expected a 3x3 matrix or ixx..iyz") from None
        if inertia.shape != (3, 3) or not np.isfinite(inertia).all():
            raise DHTableError(row, "inertia", value, "expected a finite 3x3 matrix or ixx..iyz")
    for x in inertia.ravel():  # before the eigenvalues: 1e300 entries overflow them
        check_bound(float(x), row, "inertia", "inertia")
    if np.abs(inertia - inertia.T).max() > 1e-12 * max(1.0, np.abs(inertia).max()):
        raise DHTableError(row, "inertia", value, "not symmetric")
    eig = np.linalg.eigvalsh(inertia)
    scale = max(1e-300, np.abs(eig).max())
    if eig.min() < -1e-12 * scale:
        raise DHTableError(row, "inertia", value, f"not positive semi-definite (eigenvalue {eig.min():.3g})")
    return tuple(tuple(float(x) for x in r) for r in inertia)


def moments_are_physical(inertia: np.ndarray) -> bool:
    """The triangle inequality of a rigid body's principal moments [3x3 inertia]: each at most the
    sum of the other two."""
    e = np.sort(np.linalg.eigvalsh(inertia))
    return bool(e[0] + e[1] >= e[2] - 1e-9 * max(1e-300, e[2]))


def check_motor(inertia, gear, viscous, coulomb, row) -> tuple:
    """A motor's (inertia, gear, viscous, (Tc+, Tc-)) as floats; a single Coulomb value c means (c, -c)."""
    jm = check_bounded(inertia, row, "motor.inertia", "motor inertia")
    if jm < 0:
        raise DHTableError(row, "motor.inertia", inertia, "must be >= 0")
    g = check_bounded(gear, row, "motor.gear", "gear")
    if g == 0:
        raise DHTableError(row, "motor.gear", gear, "a gear ratio cannot be 0")
    b = check_bounded(viscous, row, "motor.viscous", "viscous")
    if b < 0:
        raise DHTableError(row, "motor.viscous", viscous, "must be >= 0")
    tc = coulomb
    if isinstance(tc, (int, float)) and not isinstance(tc, bool):
        tc = (tc, -tc)
    tc = check_vector(tc, 2, row, "motor.coulomb")
    for x in tc:
        check_bound(float(x), row, "motor.coulomb", "coulomb")
    if tc[0] < 0 or tc[1] > 0:
        raise DHTableError(row, "motor.coulomb", coulomb, "expected [Tc+ >= 0, Tc- <= 0]")
    return jm, g, b, (float(tc[0]), float(tc[1]))
