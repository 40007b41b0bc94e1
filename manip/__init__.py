"""manip: rigid-body robot algorithms of a robotics course, on Pinocchio.

Import cost is kept low: Pinocchio-backed names (``Robot``) and the sub-modules are loaded on first
use, so ``import manip`` itself needs only numpy.
"""

from __future__ import annotations

import importlib
from typing import Any

from ._version import __version__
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
_SUBMODULES = (
    "spatial",
    "frames",
    "dh",
    "urdf",
    "robot",
    "kinematics",
    "ik",
    "workspace",
    "collision",
    "planning",
    "limits",
    "trajectory",
    "control",
    "sim",
    "symbolic",
    "viewer",
    "plot",
    "cli",
    "demo",
)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module, attr = _LAZY[name]
        value = getattr(importlib.import_module(module), attr)
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        return importlib.import_module(f"manip.{name}")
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
