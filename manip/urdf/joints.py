"""The kinds of joint a Pinocchio model holds: one table of their sizes, units and storage.

Pinocchio names a joint's type by a string (``JointModelRZ``, ``JointModelRUBZ``, ...): this module
is the one place that reads it. Every other module asks :func:`joint_kind` and compares the
:class:`JointKind` it returns (``kind is JointKind.CONTINUOUS``), and reads the sizes and units from
it. It sits in the urdf tier, below :mod:`manip.robot`, because the URDF -> DH extraction needs it too.

A joint's configuration q has ``nq`` coordinates and its velocity v ``nv``. The velocity slots are in
metres (m/s) for the first ``metres`` of them and in radians (rad/s) for the rest (a free flyer: the
translation, then the rotation). The last ``normalized`` coordinates of q store a rotation as a unit
vector -- (cos, sin) of an angle (2), or a unit quaternion (x, y, z, w) (4) -- that no limit bounds;
the others are bounded by the model's position limits.

Example:
    >>> import pinocchio as pin
    >>> kind = joint_kind(pin.JointModelRUBZ())  # a URDF "continuous" joint
    >>> kind is JointKind.CONTINUOUS, kind.nq, kind.nv, kind.units
    (True, 2, 1, ('rad',))
"""

from __future__ import annotations

import enum
from typing import Any, NamedTuple


class _Facts(NamedTuple):
    label: str  # as a joint table prints it
    nq: int | None  # None: as the joint says (a composite joint)
    nv: int | None
    metres: int  # leading velocity slots in metres
    normalized: int  # trailing q coordinates of a unit vector: 0, 2 (cos, sin) or 4 (a quaternion)
    names: tuple[str, ...]  # Pinocchio's JointModel...shortname() of the kind


class JointKind(enum.Enum):
    """A kind of joint (see the module doc); :func:`joint_kind` gives a model joint's."""

    REVOLUTE = "revolute"  #: one angle within limits (URDF "revolute"), about any axis
    PRISMATIC = "prismatic"  #: one translation within limits (URDF "prismatic")
    CONTINUOUS = "continuous"  #: an unbounded angle stored as (cos, sin) (URDF "continuous")
    HELICAL = "helical"  #: one angle with a coupled translation (a screw)
    UNIVERSAL = "universal"  #: two angles about orthogonal axes
    SPHERICAL = "spherical"  #: a rotation stored as a unit quaternion
    SPHERICAL_ZYX = "spherical-zyx"  #: a rotation as Z-Y-X Euler angles within limits
    PLANAR = "planar"  #: x, y translation and an angle about z stored as (cos, sin) (URDF "planar")
    TRANSLATION = "translation"  #: x, y, z translation within limits
    FREE_FLYER = "free flyer"  #: a translation and a unit quaternion (URDF "floating", a mobile base)
    ELLIPSOID = "ellipsoid"  #: three angles moving a point on an ellipsoid
    OTHER = "other"  #: anything else (a composite or mimic joint): sizes from the joint itself

    @property
    def label(self) -> str:
        """The kind as a joint table prints it ("revolute", "free flyer", ...)."""
        return _FACTS[self].label

    @property
    def nq(self) -> int | None:
        """Configuration coordinates (None for OTHER: read the joint's own ``nq``)."""
        return _FACTS[self].nq

    @property
    def nv(self) -> int | None:
        """Velocity coordinates (None for OTHER: read the joint's own ``nv``)."""
        return _FACTS[self].nv

    @property
    def metres(self) -> int:
        """How many of the leading velocity slots are in metres (the others are in radians)."""
        return _FACTS[self].metres

    @property
    def normalized(self) -> int:
        """How many trailing q coordinates store a rotation as a unit vector: 0, 2 (cos, sin) or 4
        (a unit quaternion x, y, z, w); no position limit bounds them."""
        return _FACTS[self].normalized

    @property
    def units(self) -> tuple[str, ...]:
        """The unit of each velocity slot, "m" or "rad" (of its velocity: m/s or rad/s); empty for OTHER."""
        facts = _FACTS[self]
        return ("m",) * facts.metres + ("rad",) * ((facts.nv or 0) - facts.metres)


_FACTS: dict[JointKind, _Facts] = {
    JointKind.REVOLUTE: _Facts("revolute", 1, 1, 0, 0, ("RX", "RY", "RZ", "RevoluteUnaligned")),
    JointKind.PRISMATIC: _Facts("prismatic", 1, 1, 1, 0, ("PX", "PY", "PZ", "PrismaticUnaligned")),
    JointKind.CONTINUOUS: _Facts("continuous", 2, 1, 0, 2, ("RUBX", "RUBY", "RUBZ", "RevoluteUnboundedUnaligned")),
    JointKind.HELICAL: _Facts("helical", 1, 1, 0, 0, ("HX", "HY", "HZ", "HelicalUnaligned")),
    JointKind.UNIVERSAL: _Facts("universal", 2, 2, 0, 0, ("Universal",)),
    JointKind.SPHERICAL: _Facts("spherical", 4, 3, 0, 4, ("Spherical",)),
    JointKind.SPHERICAL_ZYX: _Facts("spherical", 3, 3, 0, 0, ("SphericalZYX",)),
    JointKind.PLANAR: _Facts("planar", 4, 3, 2, 2, ("Planar",)),
    JointKind.TRANSLATION: _Facts("translation", 3, 3, 3, 0, ("Translation",)),
    JointKind.FREE_FLYER: _Facts("free flyer", 7, 6, 3, 4, ("FreeFlyer",)),
    JointKind.ELLIPSOID: _Facts("ellipsoid", 3, 3, 0, 0, ("Ellipsoid",)),
    JointKind.OTHER: _Facts("other", None, None, 0, 0, ()),
}
_BY_NAME = {"JointModel" + name: kind for kind, facts in _FACTS.items() for name in facts.names}


def joint_kind(joint: Any) -> JointKind:
    """The :class:`JointKind` of a Pinocchio joint model (``model.joints[i]``); OTHER for a type the
    table does not name (a composite or mimic joint)."""
    return _BY_NAME.get(joint.shortname(), JointKind.OTHER)


__all__ = ["JointKind", "joint_kind"]
