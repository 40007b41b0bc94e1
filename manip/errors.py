"""Errors raised by manip.

Every failure caused by user input is a :class:`ManipError`; each subclass carries the offending
input as attributes and names it in its message, so a caller (or the CLI, which prints one line and
exits with status 2) can say exactly what was wrong.

The policy for a bad argument (each such error has ``argument`` and ``value`` attributes):

- the wrong shape, NaN or infinity, something that is not a number: :class:`ShapeError`; an object of
  the wrong kind (a controller that is not callable): :class:`ArgumentTypeError`, a ``TypeError``;
- a number out of range (not positive, too large, outside an interval): :class:`ArgumentError`, and
  its two kinds :class:`SizeLimitError` (above a stated limit of :mod:`manip.limits`) and
  :class:`OptionError` (not one of the accepted option values);
- the content of a DH table or a scene file, by row (obstacle) and field: :class:`DHTableError`,
  :class:`SceneError`.

Their messages have one format, ``func: argument = value: expected ...``, e.g.
``trajectory.quintic: T = -1.0: expected a duration in [1e-06, 1e+06] s``: ``value`` is shown
bounded (:func:`show`), and ``func`` (also an attribute) is the public function the failing call came
through, read from the stack when the error is built (:func:`entry_point`). The checks on the success
path therefore take no function name and pay nothing for one.
"""

from __future__ import annotations

import reprlib
import sys
from collections.abc import Iterable
from types import FrameType
from typing import Any

_UNSET: Any = object()  # "no value given" (None is a value an argument can have)


class ManipError(Exception):
    """Base class of every error manip raises for bad input or impossible requests."""

    def __reduce__(self):
        # the constructors take fields, not the message: rebuilt without them (Dask sends errors back
        # from its workers), then the attributes are restored as pickle restores any object's state
        return (_rebuild, (type(self), self.args), self.__dict__)


def _rebuild(cls, args):
    err = cls.__new__(cls, *args)
    err.args = args  # OSError's __new__ (FileError) leaves them to __init__
    return err


# ---------------------------------------------------------------- the message format


def shorten(text: Any, limit: int = 80) -> str:
    """``text`` (a str) cut to ``limit`` characters: no message repeats unbounded input."""
    text = text if isinstance(text, str) else str(text)
    return text if len(text) <= limit else text[: limit - 3] + "..."


class _Bounded(reprlib.Repr):
    """repr() that looks at a bounded part of its input: a few items of a list, the start of a
    string, numpy scalars and small arrays as Python numbers and lists, a large array by its shape."""

    def __init__(self):
        super().__init__()
        self.maxlevel, self.maxdict, self.maxstring, self.maxother, self.maxlong = 3, 4, 60, 60, 40
        self.maxlist = self.maxtuple = self.maxset = self.maxfrozenset = self.maxdeque = self.maxarray = 6

    def repr1(self, x, level):
        if type(x).__module__ == "numpy" and hasattr(x, "tolist") and hasattr(x, "shape"):
            if getattr(x, "size", 1) <= 8:
                return super().repr1(x.tolist(), level)
            return f"<array of shape {tuple(x.shape)}>"
        return super().repr1(x, level)

    def repr_int(self, x, level):  # str() of an int of more than 4300 digits raises
        return super().repr_int(x, level) if x.bit_length() < 256 else f"<a {x.bit_length()}-bit integer>"


_BOUNDED = _Bounded()


def show(value: Any, limit: int = 80) -> str:
    """``value`` as a message shows it: a bounded repr on one line, at most ``limit`` characters
    (``show([1.0, float("nan")])`` is ``"[1.0, nan]"``; a 10^6-element list costs no more than a short one)."""
    try:
        text = _BOUNDED.repr(value)
    except Exception:  # a message must not fail: a user object whose repr (or tolist) raises
        text = f"<{type(value).__name__}>"
    return shorten(" ".join(text.split()), limit)


_NEVER_NAMED = ("manip.errors", "manip.limits")  # the error classes and the shared checks: public, never "called"


def entry_point() -> str | None:
    """The public manip function that the call being made came through, as ``package.name``
    (``trajectory.quintic``, ``Robot.fk``, ``collision.Scene.path_free``), or None.

    Walking out from the caller: the outermost public function of the innermost run of manip frames
    that holds one. A run ends at a frame outside manip (the user's code, a user callback that
    :func:`manip.sim.simulate` calls, a test) or in :mod:`manip.cli` (the command line is a user of
    the library and says its command itself); private helpers (``_util.checks``, ``_name``), the
    checks of :mod:`manip.limits` and the error classes are walked through but never named. Called
    only while an error is built.
    """
    frame: FrameType | None = sys._getframe(1)
    entry = None
    for _ in range(200):  # deeper than any manip call chain; a recursive user program is cut short
        if frame is None:
            break
        module = frame.f_globals.get("__name__", "")
        if not module.startswith("manip.") or module == "manip.cli" or module.startswith("manip.cli."):
            if entry is not None:
                break
        elif module not in _NEVER_NAMED and _public(module, _qualname(frame)):
            entry = frame
        frame = frame.f_back
    return None if entry is None else _public_name(entry.f_globals, _qualname(entry))


def _qualname(frame: FrameType) -> str:
    code = frame.f_code
    if hasattr(code, "co_qualname"):  # Python >= 3.11
        return code.co_qualname
    first = code.co_varnames[0] if code.co_argcount else None  # 3.10: a method's class from its self
    owner = frame.f_locals.get(first) if first in ("self", "cls") else None
    if owner is None:
        return code.co_name
    return f"{(owner if first == 'cls' else type(owner)).__qualname__}.{code.co_name}"


def _public(module: str, qualname: str) -> bool:
    parts = module.split(".")[1:] + qualname.split(".")  # no _private part; dunders (__init__, __call__) are public
    return "<" not in qualname and all(not p.startswith("_") or p.endswith("__") for p in parts)


def _public_name(scope: dict, qualname: str) -> str:
    """``qualname`` after the shortest public module that exports it (``manip.trajectory.poly``'s
    ``quintic`` is ``trajectory.quintic``; ``Robot``, exported by ``manip``, stays ``Robot``)."""
    parts = qualname.split(".")
    if len(parts) > 1 and parts[-1] in ("__init__", "__post_init__", "__new__"):
        parts = parts[:-1]  # a constructor: the class
    head, obj, names = parts[0], scope.get(parts[0]), scope["__name__"].split(".")
    if head in getattr(sys.modules.get("manip"), "__all__", ()):
        return ".".join(parts)
    for i in range(2, len(names) + 1):
        package = sys.modules.get(".".join(names[:i]))
        if obj is not None and package is not None and vars(package).get(head) is obj:
            return ".".join(names[1:i] + parts)
    return ".".join(names[1:] + parts)


def _located(argument: Any) -> tuple[str | None, str]:
    """(func, argument): the entry point, else the ``func`` of an argument given as "func: name"."""
    text = str(argument)
    explicit, sep, name = text.rpartition(": ")
    return entry_point() or (explicit if sep else None), (name if sep else text)


def _message(func: str | None, argument: str, shown: str, expected: Any, got: Any = None) -> str:
    head = f"{func}: " if func else ""
    tail = "" if got is None else f", got {shorten(got)}"
    return f"{head}{shorten(argument)} = {shown}: expected {expected}{tail}"


# ---------------------------------------------------------------- bad arguments


class ShapeError(ManipError, ValueError):
    """An argument has the wrong shape, holds NaN / infinite values, or is not a number.

    Attributes:
        argument: name of the offending argument.
        value: the argument as given (or, from a caller that gives none, ``got``).
        expected: what was expected (a shape tuple or a description).
        got: what was wrong with it (its shape, or a description such as "non-finite value nan at index 2").
        func: the public function the call came through (:func:`entry_point`), or None.
    """

    def __init__(self, argument: str, expected: Any, got: Any = None, value: Any = _UNSET):
        self.func, self.argument = _located(argument)
        self.expected, self.got = expected, got
        if value is _UNSET:  # a caller that gives only ``got``: it is the value, or describes it
            self.value = got
            shown, got = (shorten(got) if isinstance(got, str) else show(got)), None
        else:
            self.value, shown = value, show(value)
        super().__init__(_message(self.func, self.argument, shown, expected, got))


class ArgumentError(ManipError, ValueError):
    """An argument's value is outside what the call accepts: a gain that is not positive, a count
    above its bound, times that do not increase, a table with no closed form...

    ``ArgumentError(argument=..., value=..., expected=...)`` writes the message in the common format;
    ``ArgumentError(message, argument, value)`` takes it as written (for arguments that conflict,
    or a reason that is not a range).

    Attributes:
        argument: the offending argument's name (several, comma-separated, when they conflict).
        value: its value, where one applies, else None.
        expected: what was expected (None with a written message).
        func: the public function the call came through (:func:`entry_point`), or None.
    """

    func: str | None
    argument: str | None

    def __init__(
        self,
        message: str | None = None,
        argument: str | None = None,
        value: Any = None,
        *,
        expected: str | None = None,
        got: Any = None,
    ):
        self.func, self.argument = (None, None) if argument is None else _located(argument)
        self.value, self.expected, self.got = value, expected, got
        if message is None:
            if self.argument is None or expected is None:
                raise TypeError("ArgumentError: give a message, or argument= and expected=")
            message = _message(self.func, self.argument, show(value), expected, got)
        super().__init__(message)


class SizeLimitError(ArgumentError):
    """An input asks for more than a stated limit (:mod:`manip.limits`): refused before allocating.

    Attributes:
        argument: the offending argument.  value: its value (shown bounded).  reason: what it asks for
        ("expected at most 2,000,000 samples, got ...").  func: as for every bad argument.
    """

    def __init__(self, argument: str, value: Any, reason: str):
        self.func, self.argument = _located(argument)
        self.value, self.reason, self.expected, self.got = value, reason, reason, None
        ValueError.__init__(self, f"{self.func + ': ' if self.func else ''}{self.argument} = {show(value)}: {reason}")


class OptionError(ArgumentError):
    """An option string (or value) is not one of the accepted values, listed in ``valid``."""

    def __init__(self, argument: str, value: Any, valid: Iterable[Any]):
        self.func, self.argument = _located(argument)
        self.value, self.valid, self.got = value, list(valid), None
        self.expected = f"one of {', '.join(map(str, self.valid))}"
        ValueError.__init__(self, _message(self.func, self.argument, show(value), self.expected))


class ArgumentTypeError(ManipError, TypeError):
    """An argument has the wrong type (e.g. a controller that is not callable).

    Attributes:
        argument: its name.  expected: what was expected.  got: the type received (its name).
        value: the argument (or, from a caller that gives none, ``got``).  func: as for every bad argument.
    """

    def __init__(self, argument: str, expected: str, got: Any, value: Any = _UNSET):
        self.func, self.argument = _located(argument)
        self.expected, self.got = expected, got
        self.value = got if value is _UNSET else value
        shown = f"<{shorten(str(got))}>" if value is _UNSET else show(value)
        tail = None if value is _UNSET else got
        super().__init__(_message(self.func, self.argument, shown, expected, tail))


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
    """A 3x3 matrix is not a proper rotation (orthonormal with determinant +1), or not one to the
    tolerance asked for (``got``, ``expected``: the message in the common format).

    Attributes:
        argument: the matrix's name.  error, value: its distance from a rotation.  func: the public
            function the call came through (with ``got`` and ``expected``), or None.
    """

    def __init__(self, argument: str, error: float, *, got: str | None = None, expected: str | None = None):
        self.error = self.value = float(error)  # ``value``: how far from a rotation
        if got is None or expected is None:
            self.func, self.argument = None, argument
            super().__init__(f"{argument} is not a rotation matrix (|R^T R - I| + |det R - 1| = {self.error:.3g})")
            return
        self.func, self.argument = _located(argument)  # the common format: "func: argument = got: expected ..."
        super().__init__(_message(self.func, self.argument, got, expected))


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


class SingularityWarning(UserWarning):
    """A task is at (or near) a singularity: a damped inverse was used; the message names the lost directions."""


class ResonanceWarning(UserWarning):
    """The chosen natural frequency exceeds half the lowest structural resonance (the notes' rule)."""


class ControlRateWarning(UserWarning):
    """A loop's natural frequency is a large fraction of the control rate: the sampled (zero-order
    hold) response departs from the continuous design (manip.control.force_gains states the bound)."""


class CollisionCoverageWarning(UserWarning):
    """Part of a collision scene is never checked although it could touch something: a link with mass
    but no collision geometry (:attr:`manip.collision.Scene.links_without_geometry`), or an obstacle
    that overlaps a link fixed to the world (that pair's rule is ``fixed to the world (overlapping)``).
    Turn it into an error with ``warnings.simplefilter("error", CollisionCoverageWarning)``."""


class CacheWarning(UserWarning):
    """A cache file (a fitted sphere model, :mod:`manip.collision.spheres`) was refused (corrupt,
    truncated, of another content or hostile) and rebuilt, or could not be written; nothing is read
    from a refused file."""


class UnitsWarning(UserWarning):
    """A number of a DH file reads as if written in other units than the file declares (a velocity of
    180 rad/s, limits of +-3.1 deg, a 400 m link): the message names the row, the field and the likely
    fix (``units: {angle: deg}``, ``units: {length: mm}``). Turn it into an error with
    ``warnings.simplefilter("error", UnitsWarning)``."""


class MimicWarning(UserWarning):
    """A URDF ``<mimic>`` joint is modelled as an independent joint: the message names the joint and the
    joint it mimics; manip does not enforce the coupling (keep the two equal, times the multiplier)."""


class GimbalLock(ManipError, ValueError):
    """Raised by rot_to_euler(..., on_degenerate="raise") at a degenerate rotation."""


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
    "show",
    "entry_point",
    "ArgumentError",
    "RobotError",
    "FileError",
    "MissingDependency",
    "ToolError",
    "ResonanceWarning",
    "ControlRateWarning",
    "SingularityWarning",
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
    "CollisionCoverageWarning",
    "CacheWarning",
    "UnitsWarning",
    "MimicWarning",
    "GimbalLock",
    "OptionError",
]
