"""Input validation shared by every public function (private module).

Each helper turns its argument into a float numpy array of the stated shape (or a number in range),
or raises naming the argument, by the policy of :mod:`manip.errors`: the wrong shape, NaN / infinity
or not a number is a :class:`~manip.errors.ShapeError`; a number out of range an
:class:`~manip.errors.ArgumentError`. They are cheap: one ``np.asarray``, one shape comparison and
one finiteness test; the message's function name is found only when one is raised.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import numbers
import sys
from typing import Any

import numpy as np

from ..errors import ArgumentError, ArgumentTypeError, ShapeError, URDFError


def _describe_bad(a: np.ndarray) -> str:
    bad = np.argwhere(~np.isfinite(a))
    idx = tuple(int(i) for i in bad[0]) if a.ndim else ()
    value = a[idx] if a.ndim else a
    return f"non-finite value {value} at index {idx if len(idx) != 1 else idx[0]}"


#: the element types of a list or tuple that :func:`as_float_array` converts at once: Python's and
#: numpy's reals (a complex, a string, a nested sequence or any other object takes numpy's general path)
REAL_TYPES = frozenset({float, int, bool, np.float64, np.float32, np.int64, np.int32, np.bool_})
_ndarray, _isfinite, _fsum = np.ndarray, math.isfinite, math.fsum


def as_float_array(x):
    """``x`` as a new 1-D float array when it is a list or tuple of reals (:data:`REAL_TYPES`), else
    ``x`` itself, untested: the fast paths of Robot call it before Pinocchio, whose bindings take only
    arrays and refuse anything else slowly (a failed overload costs 40-70 us, against 0.3 us for this
    conversion), so that ``robot.fk(table.poses["qn"])`` costs what an array costs."""
    if (type(x) is tuple or type(x) is list) and REAL_TYPES.issuperset(map(type, x)):
        try:
            return np.array(x, dtype=float)
        except OverflowError:  # an int beyond the float range: the validating path names it
            return x
    return x


def array(x, shape: tuple, name: str) -> np.ndarray:
    """Float array of exactly ``shape`` (use -1 for any length in that axis), all finite and real."""
    if (type(x) is tuple or type(x) is list) and len(shape) == 1 and (shape[0] == -1 or shape[0] == len(x)):
        a = as_float_array(x)
        if type(a) is _ndarray:  # a list or tuple of reals: one sum tests them all (0.2 us for 6)
            try:
                if _isfinite(_fsum(a.tolist())):
                    return a
            except (OverflowError, ValueError):  # inf - inf, or finite values whose sum overflows
                pass
            x = a  # the general path below names the non-finite entry
    try:
        raw = np.asarray(x)
        if raw.dtype.kind in "cUSV":
            raise TypeError  # complex (the imaginary part would be dropped), strings, bytes, records
        a = raw.astype(float) if raw.dtype != np.float64 else raw
    except (TypeError, ValueError, OverflowError):
        raise ShapeError(name, f"a real numeric array of shape {_fmt(shape)}", value=x) from None
    if a.ndim != len(shape) or any(s != -1 and s != n for s, n in zip(shape, a.shape)):
        raise ShapeError(name, f"shape {_fmt(shape)}", f"shape {a.shape}", x)
    if not np.isfinite(a).all():
        raise ShapeError(name, "finite values", _describe_bad(a), x)
    return a


def overflow(argument: str, value, what: str, got: str = "an overflow to inf") -> ShapeError:
    """The error for finite input whose result overflows (tau = 1e308 in forward dynamics, v = 1e160 in
    the kinetic energy, zeta = 1e-300 in pd_gains): it names ``argument`` (several, comma-separated,
    when they overflow only together) and ``what`` overflowed ("the torques", "the gains kp, kd").
    Every public numeric result goes through one such test: none is returned as inf or NaN."""
    return ShapeError(argument, f"values that keep {what} finite", got, value)


def finite(x, argument: str, value, what: str):
    """``x`` (a number or an array) when it is finite, else :func:`overflow`'s error (the first
    non-finite entry shown)."""
    if isinstance(x, float) and math.isfinite(x):
        return x
    a = np.asarray(x, dtype=float)
    if np.isfinite(a).all():
        return x
    raise overflow(argument, value, what, f"{_describe_bad(a) if a.ndim else float(a)} (an overflow)")


def scalar(x, name: str) -> float:
    """A finite real number."""
    if isinstance(x, bool) or not isinstance(x, (numbers.Real, np.ndarray, np.generic)):
        raise ShapeError(name, "a real number", value=x)
    a = np.asarray(x, dtype=float)
    if a.shape != ():
        raise ShapeError(name, "a scalar", f"shape {a.shape}", x)
    if not np.isfinite(a):
        raise ShapeError(name, "a finite number", value=float(a))
    return float(a)


def positive(x, name: str, allow_zero: bool = False, allow_inf: bool = False) -> float:
    """A real number > 0 (>= 0 with ``allow_zero``; +inf with ``allow_inf``): ShapeError for what is
    not a number (or NaN, or an infinity not allowed), ArgumentError for a number out of range."""
    if isinstance(x, bool) or not isinstance(x, (numbers.Real, np.ndarray, np.generic)) or getattr(x, "ndim", 0) != 0:
        raise ShapeError(name, "a real number", value=x)
    v = float(x)
    expected = f"a {'' if allow_inf else 'finite '}number {'>= 0' if allow_zero else '> 0'}"
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise ShapeError(name, expected, value=v)
    if not (v >= 0 if allow_zero else v > 0):
        raise ArgumentError(argument=name, value=v, expected=expected)
    return v


def integer(x, name: str, lo: int = 0, hi: int | None = None) -> int:
    """A whole number in [lo, hi] (>= lo without ``hi``; a bool or a float is refused): ShapeError for
    what is not a whole number, ArgumentError for one out of range."""
    expected = f"a whole number >= {lo}" if hi is None else f"a whole number in [{lo}, {hi}]"
    if isinstance(x, bool) or not isinstance(x, (numbers.Integral, np.integer)):
        raise ShapeError(name, expected, value=x)
    if not (lo <= int(x) and (hi is None or int(x) <= hi)):
        raise ArgumentError(argument=name, value=int(x), expected=expected)
    return int(x)


def points(x, name: str) -> tuple[np.ndarray, bool]:
    """A point (3,) or a batch (N, 3); returns the (N, 3) array and whether the input was one point."""
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ShapeError(name, "shape (3,) or (N, 3)", value=x) from None
    single = a.ndim == 1
    if not (a.shape == (3,) or (a.ndim == 2 and a.shape[1] == 3)):
        raise ShapeError(name, "shape (3,) or (N, 3)", f"shape {a.shape}", x)
    if not np.isfinite(a).all():
        raise ShapeError(name, "finite values", _describe_bad(a), x)
    return (a[None, :] if single else a), single


def pose(T, name: str) -> np.ndarray:
    """A 4x4 homogeneous transform (a ``pin.SE3`` is accepted), bottom row [0, 0, 0, 1]."""
    if hasattr(T, "homogeneous") and not isinstance(T, np.ndarray):
        T = T.homogeneous
    a = array(T, (4, 4), name)
    b = a[3]
    if abs(b[0]) > 1e-12 or abs(b[1]) > 1e-12 or abs(b[2]) > 1e-12 or abs(b[3] - 1.0) > 1e-12:
        raise ShapeError(name, "a homogeneous transform with bottom row [0, 0, 0, 1]", f"bottom row {a[3].tolist()}", T)
    return a


def _fmt(shape: tuple) -> str:
    inner = ", ".join("N" if s == -1 else str(s) for s in shape)
    return f"({inner},)" if len(shape) == 1 else f"({inner})"


def read_only_arrays(cls):
    """Class decorator, placed under ``@dataclass(frozen=True)``: after ``__init__`` every ndarray
    field holds a read-only view, so a frozen value is immutable all the way down (the caller's
    own array, if it passed one, stays writable)."""
    post = vars(cls).get("__post_init__")
    names: list[tuple[str, ...]] = []  # the field names, read once (dataclasses.fields costs ~3 us a call)

    def __post_init__(self):
        if post is not None:
            post(self)
        if not names:
            names.append(tuple(f.name for f in dataclasses.fields(self)))
        for name in names[0]:
            value = getattr(self, name)
            if isinstance(value, np.ndarray) and value.flags.writeable:
                view = value.view()
                view.setflags(write=False)
                object.__setattr__(self, name, view)

    cls.__post_init__ = __post_init__
    return cls


# ---------------------------------------------------------------- object arguments (one validator per kind)

SEED_RULE = "a seed: None, a whole number >= 0 or a numpy.random.Generator"
SEED_INT_RULE = "a seed: None or a whole number >= 0"


def seed(x, name: str = "seed", generator: bool = True):
    """The one check of a random seed: None (fresh entropy), a whole number >= 0 (a bool, a float,
    NaN or a string is refused) or, with ``generator``, a ``numpy.random.Generator`` (returned as
    given). Where a seed is cut into chunk seeds or handed to OMPL, ``generator=False``: a Generator
    has no number to derive them from. ShapeError for what is not one, ArgumentError for a negative one."""
    if x is None or (generator and isinstance(x, np.random.Generator)):
        return x
    if isinstance(x, bool) or not isinstance(x, (numbers.Integral, np.integer)):
        raise ShapeError(name, SEED_RULE if generator else SEED_INT_RULE, value=x)
    if int(x) < 0:
        raise ArgumentError(argument=name, value=int(x), expected=SEED_RULE if generator else SEED_INT_RULE)
    return int(x)


def rng(x, name: str = "seed") -> np.random.Generator:
    """``numpy.random.default_rng`` of a seed checked by :func:`seed`."""
    return np.random.default_rng(seed(x, name))


def instance(x, cls: type | tuple[type, ...], name: str, what: str, optional: bool = False):
    """``x`` when it is an instance of ``cls`` (or None with ``optional``), else ArgumentTypeError
    naming ``name`` and ``what`` was expected: the check of every result object or model argument."""
    if (x is None and optional) or isinstance(x, cls):
        return x
    raise ArgumentTypeError(name, what + (" or None" if optional else ""), type(x).__name__, x)


def _loaded(module: str, cls: str) -> Any:
    """The class ``cls`` of ``module`` if that module is imported, else None. An object of a class
    whose module was never imported cannot exist: a sibling layer checks the type without importing it."""
    return getattr(sys.modules.get(module), cls, None)


def scene(x, name: str = "scene", robot=None, optional: bool = True):
    """The one check of a scene argument: a :class:`manip.collision.Scene` (built for ``robot``, when
    given) or, with ``optional``, None. ArgumentTypeError for another object, ArgumentError for the
    scene of another Robot object."""
    cls = _loaded("manip.collision.scene", "Scene")
    if x is None and optional:
        return None
    if cls is None or not isinstance(x, cls):
        what = "a manip.collision.Scene" + (" or None" if optional else "")
        raise ArgumentTypeError(name, what, type(x).__name__, x)
    if robot is not None and x.robot is not robot:
        expected = f"a Scene built for this Robot object ({robot.name!r}), not for another"
        raise ArgumentError(argument=name, value=x, expected=expected)
    return x


# ---------------------------------------------------------------- names

MAX_NAME = 100
NAME_RULE = (
    f"at most {MAX_NAME} letters, digits, '_', '-', '.', ':' and spaces, not starting with '.', '-' "
    "or a space, not ending with a space, without '--'"
)


def name_problem(name) -> str | None:
    """The one rule for the names of robots, joints, links and frames, named poses and obstacles
    (they reach HTML pages, XML attributes and comments, file names): None if ``name`` keeps it,
    else what is wrong, for the caller's error (DHTableError, URDFError, SceneError) to name.

    A name is a non-empty string of at most 100 characters: letters and digits (Unicode ones too),
    '_', '-', '.', ':' and spaces; not starting with '.', '-' or a space (a hidden or option-like
    file name), not ending with a space, without '--' (it ends an XML comment). So no markup
    (``< > " ' &``), no path separators, no control or invisible formatting characters.
    """
    if not isinstance(name, str) or not name:
        return "expected a non-empty string"
    if len(name) > MAX_NAME:
        return f"longer than {MAX_NAME} characters; expected {NAME_RULE}"
    bad = next((c for c in name if not (c.isalnum() or c in _NAME_PUNCTUATION)), None)
    if bad is not None:
        return f"holds {bad!r}; expected {NAME_RULE}"
    if name[0] in ".- " or name[-1] == " " or "--" in name:
        return f"expected {NAME_RULE}"
    return None


_NAME_PUNCTUATION = frozenset("_-.: ")


def check_urdf_names(root, source: str | None = None) -> None:
    """The names of a parsed URDF (an lxml ``<robot>`` element) by :func:`name_problem`: the robot's,
    every link's and joint's, and those a ``<visual>`` or ``<collision>`` gives its geometry (they
    become the viewer's node names). Namespaced elements are judged by their local name.

    Raises:
        URDFError: naming the element and the name.
    """
    for el in root.iter():
        tag = el.tag.rpartition("}")[2] if isinstance(el.tag, str) else None
        if tag not in _NAMED_ELEMENTS:
            continue
        name = el.get("name")
        if name is None or (name == "" and tag in ("visual", "collision")):
            continue  # a missing robot, link or joint name is Pinocchio's parser's to refuse
        problem = name_problem(name)
        if problem is not None:
            raise URDFError(f"<{tag}> name {name[:120]!r}: {problem}", source=source)


_NAMED_ELEMENTS = frozenset(("robot", "link", "joint", "visual", "collision"))


def caller_stacklevel() -> int:
    """The ``stacklevel`` that makes a warning issued by the function calling this one point at the first
    caller outside manip (the user's line, not a manip internal)."""
    level, frame = 1, inspect.currentframe()
    frame = frame.f_back if frame is not None else None  # the function that warns
    for _ in range(200):  # deeper than any manip call chain
        if frame is None or not str(frame.f_globals.get("__name__", "")).startswith("manip."):
            break
        frame, level = frame.f_back, level + 1
    return level
