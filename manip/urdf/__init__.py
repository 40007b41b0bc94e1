"""URDF: strict reading (:func:`load`), DH -> URDF (:func:`from_dh`), URDF -> DH (:func:`to_dh`), and
the kinds of joint a model holds (:class:`JointKind`, :func:`joint_kind`)."""

from .extract import to_dh
from .joints import JointKind, joint_kind
from .read import load, parse_strict
from .write import check_model, check_round_trip, from_dh, link_names

__all__ = [
    "load",
    "parse_strict",
    "from_dh",
    "to_dh",
    "check_round_trip",
    "check_model",
    "link_names",
    "JointKind",
    "joint_kind",
]
