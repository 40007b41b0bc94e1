"""manip: rigid-body robot algorithms of a robotics course, on Pinocchio.

Import cost is kept low: Pinocchio-backed names (``Robot``) and the sub-modules are loaded on first
use, so ``import manip`` itself needs only numpy.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
from typing import Any

from ._util.version import __version__
from .errors import (
    AngleSetError,
    ArgumentError,
    ArgumentTypeError,
    DHTableError,
    FileError,
    FrameLoopError,
    FrameNotFound,
    FramesNotConnected,
    ManipError,
    MissingDependency,
    NotARotation,
    OptionError,
    RobotError,
    SceneError,
    ShapeError,
    SizeLimitError,
    ToolError,
    Unreachable,
    URDFError,
)

_LAZY = {
    "DHTable": ("manip.dh", "DHTable"),
    "DHJoint": ("manip.dh", "DHJoint"),
    "Motor": ("manip.dh", "Motor"),
    "Robot": ("manip.robot", "Robot"),
}
_SUBMODULES = {
    name: f"manip.{name}"
    for name in (
        "spatial",
        "dh",
        "urdf",
        "robot",
        "kinematics",
        "taskspace",
        "ik",
        "workspace",
        "collision",
        "planning",
        "limits",
        "trajectory",
        "control",
        "sim",
        "symbolic",
        "identify",
        "viewer",
        "cli",
        "distributed",
        "errors",
    )
}
# public modules that live inside a package: `from manip import frames` as before the tree by tiers
_SUBMODULES.update(frames="manip.spatial.frames", plot="manip.viewer.plot", demo="manip.cli.demo")


class _PublicAlias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """``import manip.frames`` (and ``manip.plot``, ``manip.demo``): the public modules by their
    first names, which now live in a package (spatial, viewer, cli). The alias is the module itself."""

    ALIASES = {
        "manip.frames": "manip.spatial.frames",
        "manip.plot": "manip.viewer.plot",
        "manip.demo": "manip.cli.demo",
    }

    def find_spec(self, fullname, path=None, target=None):
        return importlib.util.spec_from_loader(fullname, self) if fullname in self.ALIASES else None

    def create_module(self, spec):
        self._real = importlib.import_module(self.ALIASES[spec.name])
        self._saved = (self._real.__spec__, self._real.__loader__)
        return self._real

    def exec_module(self, module) -> None:
        module.__spec__, module.__loader__ = self._saved  # the import system set them to the alias's


if not any(isinstance(f, _PublicAlias) for f in sys.meta_path):
    sys.meta_path.append(_PublicAlias())


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module, attr = _LAZY[name]
        value = getattr(importlib.import_module(module), attr)
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        return importlib.import_module(_SUBMODULES[name])
    raise AttributeError(f"module 'manip' has no attribute {name!r}")


def __dir__() -> list[str]:
    """The module's names and the lazily loaded ones (Robot, DHTable, the sub-modules), for tab completion."""
    return sorted(set(globals()) | set(_LAZY) | set(_SUBMODULES))


__all__ = [
    "__version__",
    "DHTable",
    "DHJoint",
    "Robot",
    "ManipError",
    "ShapeError",
    "DHTableError",
    "URDFError",
    "FrameNotFound",
    "FrameLoopError",
    "FramesNotConnected",
    "AngleSetError",
    "NotARotation",
    "Unreachable",
    "OptionError",
    "SceneError",
    "SizeLimitError",
    "ArgumentTypeError",
    "ArgumentError",
    "RobotError",
    "FileError",
    "MissingDependency",
    "ToolError",
]
