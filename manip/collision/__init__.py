"""Collision scenes (course notes, chapters 4 and 7: obstacles among IK solutions and via points).

* :class:`Scene`: a robot's collision geometry (its URDF's ``<collision>`` elements, through
  Pinocchio and coal) plus obstacles, with ``in_collision``, ``collisions``, ``distance``,
  ``path_free`` / ``first_collision`` and a batch form;
* :func:`load_scene`: a Scene from a scene file (YAML, :mod:`manip.collision.scenefile`), and
  :func:`save_scene` to write one;
* attached objects (:meth:`Scene.attach`, :mod:`manip.collision.attached`) and the user's allowed /
  disallowed pairs (:meth:`Scene.allow`, :meth:`Scene.disallow`);
* :mod:`manip.collision.pairs`: which self-collision pairs are checked, and why the others are not;
* :func:`sphere_model`, :func:`fit_shape`: spheres covering the robot's collision geometry (or one
  shape), conservative by construction, cached on disk (:mod:`manip.collision.spheres`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from .._util import checks as _checks
from .._util.types import PathLike
from . import scenefile
from .attached import Attached
from .obstacles import Obstacle
from .pairs import PairInfo
from .scene import DEFAULT_RESOLUTION, Distance, PathHit, Scene
from .spheres import SphereModel, fit_shape, sphere_model

if TYPE_CHECKING:
    from ..robot.robot import Robot


def load_scene(robot: Robot, path: PathLike, **kwargs) -> Scene:
    """A :class:`Scene` of ``robot`` with the obstacles of the scene file ``path`` (see the README).

    ``kwargs`` go to :class:`Scene` (``srdf``, ``samples``, ...); the file's ``resolution`` and
    ``margin`` are used unless given there. The file's obstacles are added, then its attached objects
    attached, then its ``allow`` and ``disallow`` entries applied (:func:`save_scene` writes one back).
    """
    return scene_from_spec(robot, scenefile.read(Path(path)), **kwargs)


def scene_from_spec(robot: Robot, spec: dict, **kwargs) -> Scene:
    """The :class:`Scene` of a scene file already read (:func:`manip.collision.scenefile.read`'s
    mapping): what :func:`load_scene` builds, for a caller that also reads the file's other entries
    (``manip plan``: its ``constraints``) without reading the file twice."""
    for key in ("resolution", "margin"):
        if key in spec and key not in kwargs:
            kwargs[key] = spec[key]
    scene = Scene(robot, **kwargs)
    for kind, args in spec["obstacles"]:
        getattr(scene, f"add_{kind}")(**args)
    for args in spec["attached"]:
        scene.attach(**args)
    for a, b in spec["allow"]:
        scene.allow(a, b)
    for a, b in spec["disallow"]:
        scene.disallow(a, b)
    return scene


def save_scene(scene: Scene, path: PathLike, force: bool = False) -> Path:
    """Write ``scene`` as a scene file (:func:`manip.collision.scenefile.write`): :func:`load_scene` of it
    gives the same obstacles, attached objects and allow / disallow entries."""
    _checks.scene(scene, optional=False)
    return scenefile.write(scene, path, force=force)


__all__ = [
    "Scene",
    "Obstacle",
    "PairInfo",
    "Distance",
    "PathHit",
    "load_scene",
    "scene_from_spec",
    "save_scene",
    "Attached",
    "DEFAULT_RESOLUTION",
    "SphereModel",
    "sphere_model",
    "fit_shape",
]
