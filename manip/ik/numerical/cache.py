"""What numerical IK computes once per robot and keeps (private to :mod:`manip.ik.numerical`).

The entries are keyed weakly by the :class:`~manip.robot.Robot`: an entry lives as long as its robot
and goes with it, nothing is written into the robot (it knows nothing of IK), and pickling a robot
or rebuilding it on a worker carries no cache (the copy computes its own on first use). A robot's
model does not change after it is built, so what is derived from it stays valid for its life.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ...robot.robot import Robot


@dataclass(eq=False)
class RobotCache:
    """Numerical IK's per-robot results (none of them refers to the robot itself, so that the weak
    key can die).

    Attributes:
        limits: the (lower, upper) joint bounds IK clips to, checked finite (:func:`.limits.finite_bounds`).
        turns: [nq] bool, the revolute joints whose limits span a full turn (:func:`.limits.full_turns`).
        seeds: the seed libraries (configurations and their poses), by frame id (:func:`.seeds.seed_library`).
        grids: the compiled kernel's seed libraries, by frame id (:func:`.seeds.grid_library`).
        chains: batch IK's stacked chains (or None), by frame id (:func:`.batch.stacked_chain`).
        views: the chain views (reduced robots), by frame id (:func:`.view.view`).
    """

    limits: tuple[np.ndarray, np.ndarray] | None = None
    turns: np.ndarray | None = None
    seeds: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = field(default_factory=dict)
    grids: dict[int, Any] = field(default_factory=dict)
    chains: dict[int, Any] = field(default_factory=dict)
    views: dict[int, Any] = field(default_factory=dict)


_CACHES: weakref.WeakKeyDictionary[Robot, RobotCache] = weakref.WeakKeyDictionary()


def cache_of(robot: Robot) -> RobotCache:
    """The robot's :class:`RobotCache`, made empty on first use."""
    try:
        return _CACHES[robot]
    except KeyError:
        return _CACHES.setdefault(robot, RobotCache())


__all__ = ["RobotCache", "cache_of"]
