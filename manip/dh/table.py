"""Denavit-Hartenberg tables: the notes' kinematic description, its file format and its FK product.

Course notes, chapter 3 ("Forward kinematics: the Denavit-Hartenberg convention").

Two conventions (see :data:`CONVENTIONS`):

* ``"standard"`` (the notes, Spong): :math:`{}^{i-1}T_i = R_z(\\theta_i) T_z(d_i) T_x(a_i) R_x(\\alpha_i)`;
  joint i moves about / along z_{i-1}, frame i sits at the far end of link i.
* ``"modified"`` (Craig): :math:`{}^{i-1}T_i = R_x(\\alpha_{i-1}) T_x(a_{i-1}) R_z(\\theta_i) T_z(d_i)`;
  row i holds (alpha_{i-1}, a_{i-1}, theta_i, d_i) as in Craig's tables, frame i sits on joint i.

A revolute joint's variable is theta (the row's ``theta`` is its constant offset); a prismatic
joint's variable is d (the row's ``d`` is its offset). Link i's mass, centre of mass [m] and inertia
about the centre of mass [kg m^2] are given in frame i. The whole chain is
``T_base_tool = base @ T_0_1 @ ... @ T_{n-1}_n @ tool``.

File format (YAML), keys = the dataclass fields; see the README for a complete example. ``units``
(``length: m|mm``, ``angle: deg|rad``) applies to a, d, com, xyz, prismatic limits and velocities
(length) and to alpha, theta, rpy, revolute limits and velocities (angle); mass [kg], inertia
[kg m^2], effort [N m or N] and motor data are always SI. :meth:`DHTable.save` writes m and rad.
"""

from __future__ import annotations

import math
import operator
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping, Sequence  # noqa: UP035

import numpy as np

from .._util import checks as _checks
from .._util.deprecation import renamed_keywords, warn_renamed
from .._util.io import write_atomic
from .._util.types import ArrayLike
from ..errors import DHTableError
from ..limits import MAX_DH_JOINTS
from .describe import describe
from .validate import (
    ANGLE_UNITS,
    CONVENTIONS,
    INERTIA_CHECKS,
    JOINT_KEYS,
    JOINT_TYPES,
    LENGTH_UNITS,
    MOTOR_KEYS,
    TABLE_KEYS,
    check_configuration,
    check_gravity,
    check_joint,
    check_motor,
    check_name,
    check_number,
    check_pose,
    moments_are_physical,
)


@dataclass(frozen=True)
class Motor:
    """Motor and transmission of one joint (SI): rotor ``inertia`` Jm [kg m^2], ``gear`` ratio G
    (joint = motor / G; may be negative), ``viscous`` friction B [N m s/rad] and ``coulomb``
    friction (Tc+, Tc-) [N m], all on the motor side as in Corke's toolbox."""

    inertia: float = 0.0
    gear: float = 1.0
    viscous: float = 0.0
    coulomb: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self):  # a Motor validates itself: numbers, signs, a nonzero gear
        values = check_motor(self.inertia, self.gear, self.viscous, self.coulomb, row=None)
        for name, value in zip(("inertia", "gear", "viscous", "coulomb"), values):
            object.__setattr__(self, name, value)


@dataclass(frozen=True)
class DHJoint:
    """One row of a DH table, in SI units (m, rad).

    Args:
        type: ``"revolute"`` (theta is the variable) or ``"prismatic"`` (d is the variable).
        a, alpha, d, theta: the DH parameters [m, rad]; the variable's entry is its constant offset.
        name: joint name (default ``j1``, ``j2``, ...).
        limits: (lower, upper) of the joint variable [rad or m], offset excluded.
        velocity, effort: limits [rad/s or m/s] and [N m or N].
        mass [kg], com [3, m, frame i], inertia [3x3, kg m^2, about the com, frame i axes].
        motor: :class:`Motor` data.
    """

    type: str
    a: float = 0.0
    alpha: float = 0.0
    d: float = 0.0
    theta: float = 0.0
    name: str | None = None
    limits: tuple[float, float] | None = None
    velocity: float | None = None
    effort: float | None = None
    mass: float | None = None
    com: tuple[float, float, float] | None = None
    inertia: tuple[tuple[float, float, float], ...] | None = None
    motor: Motor | None = None

    def __post_init__(self):
        if self.motor is not None and not isinstance(self.motor, Motor):
            raise DHTableError(self.name or "?", "motor", self.motor, "expected a Motor")
        for name, value in check_joint(self, self.name or "?").items():
            object.__setattr__(self, name, value)

    @property
    def revolute(self) -> bool:
        return self.type == "revolute"

    def transform(self, q: float, convention: str = "standard") -> np.ndarray:
        """^{i-1}T_i [4x4] of this row at joint value ``q`` [rad or m] (notes, chapter 3)."""
        theta = self.theta + q if self.revolute else self.theta
        d = self.d + q if not self.revolute else self.d
        return dh_matrix(self.a, self.alpha, d, theta, convention)


def dh_matrix(a: float, alpha: float, d: float, theta: float, convention: str = "standard") -> np.ndarray:
    """One DH link transform [4x4].

    Standard (the notes' matrix, chapter 3):
    [[c_t, -s_t c_a,  s_t s_a, a c_t], [s_t, c_t c_a, -c_t s_a, a s_t], [0, s_a, c_a, d], [0, 0, 0, 1]].
    Modified (Craig): Rx(alpha) Tx(a) Rz(theta) Tz(d).

    Example (notes, the two-link arm: ^0T_1 for a1 = 1, theta1 = 90 deg):
        >>> dh_matrix(1.0, 0.0, 0.0, np.pi / 2).round(3)[:2] + 0.0
        array([[ 0., -1.,  0.,  0.],
               [ 1.,  0.,  0.,  1.]])
    """
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    if convention == "standard":
        return np.array(
            [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [0.0, sa, ca, d],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
    if convention == "modified":
        return np.array(
            [
                [ct, -st, 0.0, a],
                [st * ca, ct * ca, -sa, -sa * d],
                [st * sa, ct * sa, ca, ca * d],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
    raise DHTableError(None, "convention", convention, f"expected one of {', '.join(CONVENTIONS)}")


@dataclass(frozen=True)
@_checks.read_only_arrays
class DHTable:
    """A serial robot as a DH table (SI units), with optional base and tool transforms.

    Args:
        joints: the rows, one :class:`DHJoint` per joint (at least one).
        convention: ``"standard"`` (the notes) or ``"modified"`` (Craig).
        name: robot name.
        base: ``T_world_0`` [4x4] (identity when None).  tool: ``T_n_tool`` [4x4].
        gravity: [3, m/s^2] in the base (world) frame.
        configurations: named joint configurations {name: q [n; rad or m]} (e.g. the Puma's qz, qr,
            qs, qn): a read-only mapping. The DH file keeps them under its key ``poses``; ``poses=``
            and :attr:`poses` are the deprecated spellings (:meth:`manip.Robot.poses` is frame poses).
        inertia_check: ``"physical"`` (default): every inertia must be symmetric positive
            semi-definite and its principal moments must satisfy the triangle inequality, as for any
            rigid body; ``"psd"``: only symmetric positive semi-definite, for published models whose
            lumped or estimated inertias are not physically consistent (the Puma 560's links 1 and 3).
        radius: radius [m] of the links' cylinders in the generated URDF, visual and collision alike
            (None: 2.5% of the reach, within [8, 50] mm; see :func:`manip.urdf.from_dh`).
        units: (length, angle) in which :meth:`describe` and ``print(table)`` show the table: a DH
            file's own units, else ("m", "deg"). The values themselves are always SI.
    """

    joints: tuple[DHJoint, ...]
    convention: str = "standard"
    name: str | None = None
    # None gives the identity: always a read-only 4x4 array once built
    base: np.ndarray = field(default_factory=lambda: np.eye(4), compare=False)
    tool: np.ndarray = field(default_factory=lambda: np.eye(4), compare=False)
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)
    configurations: Mapping[str, tuple[float, ...]] = field(default_factory=dict, compare=False)
    inertia_check: str = "physical"
    radius: float | None = None
    units: tuple[str, str] = field(default=("m", "deg"), compare=False)

    def __post_init__(self) -> None:
        joints = tuple(self.joints)
        if not joints:
            raise DHTableError(None, "joints", [], "a table needs at least one joint")
        if len(joints) > MAX_DH_JOINTS:
            raise DHTableError(None, "joints", f"{len(joints)} rows", f"more than the limit of {MAX_DH_JOINTS} joints")
        for i, j in enumerate(joints):
            if not isinstance(j, DHJoint):
                raise DHTableError(i + 1, "joint", j, "expected a DHJoint")
        if self.convention not in CONVENTIONS:
            raise DHTableError(None, "convention", self.convention, f"expected one of {', '.join(CONVENTIONS)}")
        if self.name is not None:
            check_name(self.name, None, "name")
        named = [j if j.name else _renamed(j, f"j{i + 1}") for i, j in enumerate(joints)]
        seen: dict[str, int] = {}
        for i, j in enumerate(named):
            name = str(j.name)
            if name in seen:
                raise DHTableError(i + 1, "name", name, f"duplicate of row {seen[name]}")
            seen[name] = i + 1
        object.__setattr__(self, "joints", tuple(named))
        for key in ("base", "tool"):
            T = getattr(self, key)
            A = np.eye(4) if T is None else check_pose(T, key).copy()
            A.setflags(write=False)  # a frozen table is immutable all the way down
            object.__setattr__(self, key, A)
        g = check_gravity(self.gravity)
        object.__setattr__(self, "gravity", tuple(float(x) for x in g))
        if self.inertia_check not in INERTIA_CHECKS:
            raise DHTableError(
                None, "inertia_check", self.inertia_check, f"expected one of {', '.join(INERTIA_CHECKS)}"
            )
        if self.inertia_check == "physical":
            for i, j in enumerate(named):
                if j.inertia is not None and not moments_are_physical(np.array(j.inertia)):
                    raise DHTableError(
                        i + 1,
                        "inertia",
                        j.inertia,
                        "principal moments violate the triangle inequality (set inertia_check: psd for a "
                        "published model that is not physically consistent)",
                    )
        units = tuple(self.units) if isinstance(self.units, (tuple, list)) else ()
        if len(units) != 2 or units[0] not in LENGTH_UNITS or units[1] not in ANGLE_UNITS:
            raise DHTableError(
                None, "units", self.units, f"expected (length, angle) in {tuple(LENGTH_UNITS)} x {tuple(ANGLE_UNITS)}"
            )
        object.__setattr__(self, "units", units)
        if self.radius is not None:
            r = check_number(self.radius, None, "radius")
            if not 0.0 < r <= 1.0:
                raise DHTableError(None, "radius", r, "a link radius in metres, in (0, 1]")
            object.__setattr__(self, "radius", r)
        object.__setattr__(self, "configurations", _configurations(self.configurations, named))

    @property
    def poses(self) -> Mapping[str, tuple[float, ...]]:
        """Deprecated: the named configurations are :attr:`configurations` (frame poses are
        :meth:`manip.Robot.poses`)."""
        warn_renamed("DHTable.poses", "DHTable.configurations")
        return self.configurations

    def __getstate__(self) -> dict:  # a mappingproxy does not pickle: a plain dict travels (e.g. to a Dask worker)
        return {**vars(self), "configurations": dict(self.configurations)}

    def __setstate__(self, state: dict) -> None:
        for key, value in state.items():
            if key in ("base", "tool"):
                value = np.array(value)
                value.setflags(write=False)
            if key == "poses":  # pickled before the rename
                key = "configurations"
            object.__setattr__(self, key, MappingProxyType(dict(value)) if key == "configurations" else value)

    def __eq__(self, other) -> bool:
        if not isinstance(other, DHTable):
            return NotImplemented
        return (
            _COMPARED(self) == _COMPARED(other)
            and np.array_equal(self.base, other.base)
            and np.array_equal(self.tool, other.tool)
        )

    __hash__ = None  # type: ignore[assignment]  # equal tables need not be one object: unhashable, as dicts

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joints)

    @property
    def joint_names(self) -> list[str]:
        return [str(j.name) for j in self.joints]  # every row is named once built

    def link_transforms(self, q: ArrayLike) -> list[np.ndarray]:
        """[^0T_1, ^1T_2, ..., ^{n-1}T_n] at joint values ``q`` [n; rad or m] (base and tool excluded)."""
        q = _checks.array(q, (self.n,), "q")
        return [j.transform(qi, self.convention) for j, qi in zip(self.joints, q)]

    def frames(self, q: ArrayLike) -> list[np.ndarray]:
        """World poses of the DH frames [base @ ^0T_i for i = 0..n] at ``q``, then the tool."""
        T = self.base.copy()
        out = [T]
        for A in self.link_transforms(q):
            T = T @ A
            out.append(T)
        out.append(T @ self.tool)
        return out

    def fk(self, q: ArrayLike) -> np.ndarray:
        """``T_base_tool`` [4x4]: the textbook product base @ ^0T_1 ... ^{n-1}T_n @ tool (pure numpy).

        Example (notes, chapter 3: the two-link planar arm, a1 = a2 = 1, at theta = (90, -90) deg):
            >>> arm = DHTable([DHJoint("revolute", a=1.0), DHJoint("revolute", a=1.0)])
            >>> arm.fk(np.radians([90, -90]))[:3, 3].round(6)
            array([1., 1., 0.])
        """
        return self.frames(q)[-1]

    # ------------------------------------------------------------------ file format

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> DHTable:
        """Build a table from the DH file format (a mapping, as read from YAML); see the module doc.

        Raises:
            DHTableError: naming the row, field and value of the first problem found.
        """
        from .file import table_from_dict  # noqa: PLC0415 - the declared facade over dhfile (which imports dh)

        return table_from_dict(d)

    def to_dict(self) -> dict:
        """The table in the file format, in SI units (m, rad); ``from_dict(to_dict())`` is exact."""
        from .file import table_to_dict  # noqa: PLC0415 - the declared facade over dhfile (which imports dh)

        return table_to_dict(self)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> DHTable:
        """Read a DH YAML file (see the README for the format).

        Raises:
            ManipError: the file cannot be read.  DHTableError: the table is malformed.
        """
        from .file import read_yaml, table_from_dict  # noqa: PLC0415 - the declared facade over dhfile (which imports dh)

        return table_from_dict(read_yaml(path))

    def describe(self, dynamics: bool = False) -> str:
        """The table as the notes print it: one aligned row per joint (a, alpha, d, theta, the joint
        variable shown as q_i plus its offset, and the limits), in :attr:`units`, the convention
        stated; with ``dynamics`` also each link's mass, centre of mass, inertia and motor."""
        return describe(self, dynamics)

    def __str__(self) -> str:
        return self.describe()

    def to_yaml(self) -> str:
        """The table as YAML text, in SI units (m, rad)."""
        from .file import dump_yaml  # noqa: PLC0415 - the declared facade over dhfile (which imports dh)

        return dump_yaml(self.to_dict())

    def save(self, path: str | Path, force: bool = False) -> Path:
        """Write the table as YAML in SI units, atomically; ``load(save(t)) == t`` exactly.

        Raises:
            ManipError: ``path`` exists and ``force`` is False.
        """
        return write_atomic(path, self.to_yaml(), force=force)


#: the fields two equal tables share (base and tool compared as arrays; units are only for display)
_COMPARED = operator.attrgetter("joints", "convention", "name", "gravity", "configurations", "inertia_check", "radius")


def _renamed(j: DHJoint, name: str) -> DHJoint:
    return replace(j, name=name)


def _configurations(value: Any, joints: Sequence[DHJoint]) -> MappingProxyType:
    """Named configurations {name: q [n]} checked (within the joints' limits), as a read-only mapping of
    float tuples."""
    out = {}
    for key, q in (value or {}).items():
        if not isinstance(key, str):
            raise DHTableError(None, "poses", key, "pose names must be strings")
        check_name(key, None, "poses")  # the one rule for names: pose names reach the teach page
        out[key] = tuple(float(x) for x in check_configuration(q, joints, key))
    return MappingProxyType(out)


# ``DHTable(..., poses=...)``: the old keyword of ``configurations``, for one release (the position is
# the same, so positional calls are unchanged)
DHTable.__init__ = renamed_keywords(poses="configurations")(DHTable.__init__)  # type: ignore[method-assign]


__all__ = [
    "DHJoint",
    "DHTable",
    "Motor",
    "dh_matrix",
    "CONVENTIONS",
    "JOINT_TYPES",
    "ANGLE_UNITS",
    "LENGTH_UNITS",
    "INERTIA_CHECKS",
    "JOINT_KEYS",
    "MOTOR_KEYS",
    "TABLE_KEYS",
]
