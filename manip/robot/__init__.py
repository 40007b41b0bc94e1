"""A robot: one Pinocchio model and its data (:mod:`.robot`), the joint-space dynamics' fast paths
(:mod:`.dynamics`) and their finiteness sentinels (:mod:`.sentinels`), its text (:mod:`.describe`); the
kinds of joint (:class:`JointKind`, from :mod:`manip.urdf.joints`)."""

from ..urdf.joints import JointKind, joint_kind
from .robot import (
    NAMED_EE,
    Robot,
    RobotSpec,
    bundled_robots,
    default_ee,
    robots_dir,
)

__all__ = [
    "JointKind",
    "NAMED_EE",
    "Robot",
    "RobotSpec",
    "bundled_robots",
    "default_ee",
    "joint_kind",
    "robots_dir",
]
