"""A robot: one Pinocchio model and its data (:mod:`.robot`), the joint-space dynamics' fast paths
(:mod:`.dynamics`) and their finiteness sentinels (:mod:`.sentinels`)."""

from .robot import (
    NAMED_EE,
    Caches,
    Robot,
    RobotSpec,
    bundled_robots,
    default_ee,
    robots_dir,
)

__all__ = [
    "Caches",
    "NAMED_EE",
    "Robot",
    "RobotSpec",
    "bundled_robots",
    "default_ee",
    "robots_dir",
]
