"""Errors raised by manip.

Every failure caused by user input is a :class:`ManipError`; each subclass carries the offending
input as attributes and names it in its message, so a caller (or the CLI, which prints one line and
exits with status 2) can say exactly what was wrong.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any


class ManipError(Exception):
    """Base class of every error manip raises for bad input or impossible requests."""


class ShapeError(ManipError, ValueError):
    """An array argument has the wrong shape, or holds NaN / infinite values.

    Attributes:
        argument: name of the offending argument.
        expected: what was expected (a shape tuple or a description).
        got: what was received (its shape, or a description such as "NaN at index 2").
    """

    def __init__(self, argument: str, expected: Any, got: Any):
        self.argument = argument
        self.expected = expected
        self.got = self.value = got  # ``value``: as every bad-argument error names it
        super().__init__(f"{argument}: expected {expected}, got {got}")


class DHTableError(ManipError, ValueError):
    """A DH table (or DH file) is malformed.

    Attributes:
        row: joint number (1-based, as in the notes' tables), or None for a table-level field.
        field: the offending field (e.g. "alpha", "limits", "convention").
        value: the offending value.
    """

    def __init__(self, row: Any, field: str, value: Any, reason: str = ""):
        self.row = row
        self.field = self.argument = field  # ``argument``: as every bad-argument error names it
        self.value = value
        self.reason = reason
        where = "table" if row is None else f"row {row}"
        msg = f"DH {where}, field {shorten(field)!r}: invalid value {shorten(repr(_plain(value)))}"
        if reason:
            msg += f" ({reason})"
        super().__init__(msg)


def shorten(text: Any, limit: int = 80) -> str:
    """``text`` (a str) cut to ``limit`` characters: no message repeats unbounded input."""
    text = text if isinstance(text, str) else str(text)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _plain(value: Any) -> Any:
    """numpy scalars and arrays (also inside tuples and lists) as Python numbers and lists, so a
    message reads (1.0, -1.0), not (np.float64(1.0), np.float64(-1.0))."""
    if hasattr(value, "tolist") and type(value).__module__ == "numpy":
        return value.tolist()
    if isinstance(value, (tuple, list)):
        return type(value)(_plain(v) for v in value)
    return value


class URDFError(ManipError, ValueError):
    """A URDF could not be read or built; ``detail`` holds the parser's own message."""

    def __init__(self, detail: str, source: str | None = None):
        self.detail = detail
        self.source = source
        prefix = f"URDF {source}: " if source else "URDF: "
        super().__init__(prefix + detail)


class FrameNotFound(ManipError, KeyError):
    """A frame name is unknown; ``available`` lists every known frame."""

    def __init__(self, name: str, available: Iterable[str]):
        self.name = name
        self.available = sorted(available)
        super().__init__(name)

    def __str__(self) -> str:  # KeyError would repr() the message
        return f"frame {self.name!r} not found; known frames: {', '.join(self.available)}"


class FrameLoopError(ManipError, ValueError):
    """Adding a transform closed a loop of frames inconsistently.

    Attributes:
        loop: the frames of the loop, in order.
        error: the size of the inconsistency (rotation [rad] + translation [m]).
    """

    def __init__(self, loop: list[str], error: float):
        self.loop = list(loop)
        self.error = float(error)
        super().__init__(
            f"transform closes the loop {' -> '.join(self.loop)} inconsistently (mismatch {self.error:.3g})"
        )


class FramesNotConnected(ManipError, ValueError):
    """Two frames are both known but no chain of transforms links them."""

    def __init__(self, a: str, b: str):
        self.a, self.b = a, b
        super().__init__(f"no chain of transforms links frame {a!r} to frame {b!r}")


class AngleSetError(ManipError, ValueError):
    """An angle-set name is not one of the 24 conventions."""

    def __init__(self, seq: Any, valid: Iterable[str]):
        self.seq = self.value = seq
        self.argument = "seq"
        self.valid = list(valid)
        super().__init__(
            f"unknown angle set {seq!r}; valid: {', '.join(self.valid)} "
            "(lowercase = fixed axes, uppercase = Euler axes)"
        )


class NotARotation(ManipError, ValueError):
    """A 3x3 matrix is not a proper rotation (orthonormal with determinant +1)."""

    def __init__(self, argument: str, error: float):
        self.argument = argument
        self.error = self.value = float(error)  # ``value``: how far from a rotation
        super().__init__(f"{argument} is not a rotation matrix (|R^T R - I| + |det R - 1| = {self.error:.3g})")


class Unreachable(ManipError, ValueError):
    """A target lies outside the workspace (or no candidate solution is left).

    Attributes:
        distance: the target's distance from the base [m], where one applies, else None.
        ring: the reachable (inner, outer) radii [m] of a two-link arm, else None.
    """

    def __init__(self, message: str, distance: float | None = None, ring: tuple | None = None):
        self.distance, self.ring = distance, ring
        super().__init__(message)


class SimulationDiverged(ManipError, RuntimeError):
    """The simulated state became non-finite or ran away (|v| above the runaway bound)."""


class Infeasible(ManipError, ValueError):
    """toppra found no parametrization under the limits (its reason is in the message)."""


class SingularPath(ManipError, ValueError):
    """A pose of a Cartesian path comes within the tolerance of a singularity."""


class GimbalLockWarning(UserWarning):
    """rot_to_euler met a degenerate rotation: only a sum or difference of two angles is defined."""


class ResonanceWarning(UserWarning):
    """The chosen natural frequency exceeds half the lowest structural resonance (the notes' rule)."""


class GimbalLock(ManipError, ValueError):
    """Raised by rot_to_euler(..., on_degenerate="raise") at a degenerate rotation."""


class ArgumentError(ManipError, ValueError):
    """An argument's value is outside what the call accepts (a gain that is not positive, times that
    do not increase, a table with no closed form...).

    Attributes:
        argument: the offending argument's name (several, comma-separated, when they conflict).
        value: its value, where one applies, else None.
    """

    def __init__(self, message: str, argument: str | None = None, value: Any = None):
        self.argument, self.value = argument, value
        super().__init__(message)


class RobotError(ManipError, ValueError):
    """The robot cannot do what is asked (no URDF to draw, infinite joint limits for sampling, a joint
    type a solver does not handle...). ``robot``: its name."""

    def __init__(self, message: str, robot: str | None = None):
        self.robot = robot
        super().__init__(message)


class FileError(ManipError, OSError):
    """A file or folder cannot be read or written as asked (missing, not a regular file, exists
    without ``force``, too large, not the expected table). ``path``: the file, where known."""

    def __init__(self, message: str, path: Any = None):
        self.path = None if path is None else str(path)
        super().__init__(message)


class MissingDependency(ManipError, ImportError):
    """An optional dependency (sympy, OMPL, toppra, meshcat, Chromium...) is not installed; the message
    says how to install it. ``package``: its name."""

    def __init__(self, message: str, package: str | None = None):
        self.package = package
        super().__init__(message)


class ToolError(ManipError, RuntimeError):
    """A program manip runs failed (the MeshCat server, Chromium), or a result failed manip's own
    independent check (the FK round trip of a generated URDF); the message says which."""


class OptionError(ManipError, ValueError):
    """An option string is not one of the accepted values."""

    def __init__(self, argument: str, value: Any, valid: Iterable[str]):
        self.argument = argument
        self.value = value
        self.valid = list(valid)
        super().__init__(f"{argument}: unknown value {value!r}; valid: {', '.join(map(str, self.valid))}")


class ArgumentTypeError(ManipError, TypeError):
    """An argument has the wrong type (e.g. a controller that is not callable).

    Attributes:
        argument: its name.  expected: what was expected.  got: the type received.
    """

    def __init__(self, argument: str, expected: str, got: Any):
        self.argument, self.expected, self.got = argument, expected, got
        self.value = got
        super().__init__(f"{argument}: expected {expected}, got {shorten(str(got))}")


class SizeLimitError(ManipError, ValueError):
    """An input asks for more than a stated limit (:mod:`manip.limits`): refused before allocating.

    Attributes:
        argument: the offending argument.  value: its value (shortened in the message).  reason: what it asks for.
    """

    def __init__(self, argument: str, value: Any, reason: str):
        self.argument, self.value, self.reason = argument, value, reason
        super().__init__(f"{argument} = {shorten(repr(_plain(value)))}: {reason}")


class SceneError(ManipError, ValueError):
    """A collision scene (an obstacle, or a scene file) is malformed; the scene is left unchanged.

    Attributes:
        obstacle: the obstacle's name (or its 1-based index in a scene file), None for the scene.
        field: the offending field (e.g. "size", "T", "name", "mesh").
        value: the offending value (shortened in the message).
    """

    def __init__(self, obstacle: Any, field: str, value: Any, reason: str = ""):
        self.obstacle, self.field, self.value, self.reason = obstacle, field, value, reason
        self.argument = field
        where = "scene" if obstacle is None else f"obstacle {obstacle!r}"
        text = shorten(repr(_plain(value)))
        super().__init__(f"{where}, field {field!r}: invalid value {text}" + (f" ({reason})" if reason else ""))


__all__ = [
    "shorten",
    "ArgumentError",
    "RobotError",
    "FileError",
    "MissingDependency",
    "ToolError",
    "ResonanceWarning",
    "ArgumentTypeError",
    "SizeLimitError",
    "SceneError",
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
    "SimulationDiverged",
    "Infeasible",
    "SingularPath",
    "GimbalLockWarning",
    "GimbalLock",
    "OptionError",
]
