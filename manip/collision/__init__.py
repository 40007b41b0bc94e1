"""Collision scenes (course notes, chapters 4 and 7: obstacles among IK solutions and via points).

* :class:`Scene`: a robot's collision geometry (its URDF's ``<collision>`` elements, through
  Pinocchio and coal) plus obstacles, with ``in_collision``, ``collisions``, ``distance``,
  ``path_free`` / ``first_collision`` and a batch form;
* :func:`load_scene`: a Scene from a scene file (YAML, :mod:`manip.collision.scenefile`);
* :mod:`manip.collision.pairs`: which self-collision pairs are checked, and why the others are not;
* :func:`sphere_model`, :func:`fit_shape`: spheres covering the robot's collision geometry (or one
  shape), conservative by construction, cached on disk (:mod:`manip.collision.spheres`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from .._util.types import PathLike
from . import scenefile
from .obstacles import Obstacle
from .pairs import PairInfo
from .scene import DEFAULT_RESOLUTION, Distance, PathHit, Scene
from .spheres import SphereModel, fit_shape, sphere_model

if TYPE_CHECKING:
    from ..robot.robot import Robot


def load_scene(robot: Robot, path: PathLike, **kwargs) -> Scene:
    """A :class:`Scene` of ``robot`` with the obstacles of the scene file ``path`` (see the README).

    ``kwargs`` go to :class:`Scene` (``srdf``, ``samples``, ...); the file's ``resolution`` and
    ``margin`` are used unless given there.
    """
    spec = scenefile.read(Path(path))
    for key in ("resolution", "margin"):
        if key in spec and key not in kwargs:
            kwargs[key] = spec[key]
    scene = Scene(robot, **kwargs)
    for kind, args in spec["obstacles"]:
        getattr(scene, f"add_{kind}")(**args)
    return scene


__all__ = [
    "Scene",
    "Obstacle",
    "PairInfo",
    "Distance",
    "PathHit",
    "load_scene",
    "DEFAULT_RESOLUTION",
    "SphereModel",
    "sphere_model",
    "fit_shape",
]
