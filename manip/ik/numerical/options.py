"""The options of numerical IK, validated once (:class:`IKOptions`), and the one check of its targets
(:func:`targets`), shared by :func:`~manip.ik.solve` and :func:`~manip.ik.solve_batch`."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..._util import checks as _checks
from ...errors import ArgumentError, ArgumentTypeError, NotARotation, ShapeError
from ...kinematics import task_rows

MAX_ITER, MAX_RESTARTS = 10_000, 10_000
ROTATION_TOL = 1e-6  # a target's R: max |R^T R - I| above this, or det R < 0, is no rotation
_ALL_ROWS = np.arange(6)
_ALL_ROWS.setflags(write=False)


@dataclass(frozen=True)
class IKOptions:
    """How :func:`~manip.ik.solve` and :func:`~manip.ik.solve_batch` solve (not what: the target, the
    frame, the initial guess q0 and the seed of the random restarts are arguments of each call).
    Validated once, when made; the solvers take it as ``options=`` or build it from their keywords.

    Attributes:
        tol: verified position tolerance [m] (> 0).
        rot_tol: verified rotation tolerance [rad] (> 0).
        max_iter: Levenberg-Marquardt iterations per attempt (1 to :data:`MAX_ITER`).
        restarts: further attempts after a failed one (0 to :data:`MAX_RESTARTS`).
        task: the error components held, in the task vocabulary of :data:`manip.kinematics.TASKS`:
            None (all six), a name ("position", "planar", ...), or row indices / six 0-1 flags over
            [x y z rx ry rz] (world axes), kept as the tuple of its row indices.
        rows: [k] the task's row indices (read-only), as the solvers index the error with them.

    Example:
        >>> IKOptions(task="planar-position", restarts=5).rows.tolist()
        [0, 1]
    """

    tol: float = 1e-9
    rot_tol: float = 1e-9
    max_iter: int = 30
    restarts: int = 30
    task: str | Iterable[int] | None = None
    rows: np.ndarray = field(init=False, repr=False, compare=False)
    _full: bool = field(init=False, repr=False, compare=False)  # (read by every solve: worked out once)
    _uses_rotation: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        put = object.__setattr__  # (frozen: the validated values replace the given ones once, here)
        put(self, "tol", _checks.positive(self.tol, "tol"))
        put(self, "rot_tol", _checks.positive(self.rot_tol, "rot_tol"))
        put(self, "max_iter", _checks.integer(self.max_iter, "max_iter", 1, MAX_ITER))
        put(self, "restarts", _checks.integer(self.restarts, "restarts", 0, MAX_RESTARTS))
        if self.task is None:
            rows = _ALL_ROWS
        else:
            rows = np.array(task_rows(self.task, "task"))
            rows.setflags(write=False)
            if not isinstance(self.task, str):
                put(self, "task", tuple(rows.tolist()))
        put(self, "rows", rows)
        put(self, "_full", len(rows) == 6)
        put(self, "_uses_rotation", bool((rows >= 3).any()))

    @property
    def full(self) -> bool:
        """True when the task holds all six components (the full pose)."""
        return self._full

    @property
    def uses_rotation(self) -> bool:
        """True when the task holds a rotation component (the seed ranking then weighs the rotation)."""
        return self._uses_rotation

    def __reduce__(self) -> tuple[Any, ...]:  # to a worker: made (and validated) again there
        return IKOptions, (self.tol, self.rot_tol, self.max_iter, self.restarts, self.task)


DEFAULT = IKOptions()
_DEFAULTS = (DEFAULT.tol, DEFAULT.rot_tol, DEFAULT.max_iter, DEFAULT.restarts)


def resolve(options: IKOptions | None, tol: Any, rot_tol: Any, max_iter: Any, restarts: Any, task: Any) -> IKOptions:
    """The IKOptions of a call: ``options`` when given (then the option keywords must keep their
    defaults: ArgumentError otherwise), else one made from the keywords (the default one when they
    all keep their defaults: a solve then makes none)."""
    given = (tol, rot_tol, max_iter, restarts)
    defaults = task is None and all(type(x) is type(d) and x == d for x, d in zip(given, _DEFAULTS))
    if options is None:
        return DEFAULT if defaults else IKOptions(tol, rot_tol, max_iter, restarts, task)
    if not isinstance(options, IKOptions):
        raise ArgumentTypeError("options", "an ik.IKOptions", type(options).__name__)
    if not defaults:
        raise ArgumentError(
            "ik: pass the options either as options= or as the keywords tol, rot_tol, max_iter, restarts and "
            f"task, not both (options = {options})",
            argument="options",
        )
    return options


def targets(Ts: Any, argument: str = "Ts", single: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(R* [N x 3 x 3], p* [N x 3]) of target poses Ts [N x 4 x 4] (``single``: one pose T [4 x 4] or
    a ``pin.SE3``, as N = 1), checked: finite, bottom rows [0 0 0 1] (1e-12), each R* a rotation
    (max |R^T R - I| <= 1e-6, det R > 0). ShapeError or NotARotation naming the argument (and the
    target) otherwise."""
    if single:
        if hasattr(Ts, "homogeneous") and not isinstance(Ts, np.ndarray):
            Ts = Ts.homogeneous
        Ts = _checks.array(Ts, (4, 4), argument)[None]
    else:
        Ts = _checks.array(Ts, (-1, 4, 4), argument)
    bottom = np.abs(Ts[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=1)
    if (bottom > 1e-12).any():
        k = int(bottom.argmax())
        where = "" if single else f" (target {k})"
        got = f"bottom row {Ts[k, 3].tolist()}{where}"
        raise ShapeError(argument, "homogeneous transforms, bottom row [0, 0, 0, 1]", got)
    R = Ts[:, :3, :3]
    err = np.abs(R.transpose(0, 2, 1) @ R - np.eye(3)).max(axis=(1, 2))
    det = np.linalg.det(R) if len(R) else np.ones(0)
    bad = (err > ROTATION_TOL) | (det < 0)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise NotARotation(f"{argument}[:3, :3]" if single else f"{argument}[{k}][:3, :3]", err[k])
    return R.copy(), Ts[:, :3, 3].copy()


_EYE3 = np.eye(3)


def target(T: Any, argument: str = "T") -> tuple[np.ndarray, np.ndarray]:
    """(R* [3 x 3], p* [3]) of one target pose: :func:`targets` with ``single``, after a fast path
    (about 2 us) that accepts a finite float 4 x 4 array whose bottom row is exactly [0 0 0 1] and
    whose R* passes the same test; anything else takes the full check, which names what is wrong."""
    if type(T) is np.ndarray and T.shape == (4, 4) and T.dtype == np.float64:
        if math.isfinite(T.sum()) and T[3, 3] == 1.0 and not T[3, :3].any():
            R = T[:3, :3]
            G = R.T.dot(R)
            G -= _EYE3
            (a, b, c), (d, e, f), (g, h, i) = R.tolist()
            if np.abs(G).max() <= ROTATION_TOL and a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g) >= 0:
                return R.copy(), T[:3, 3].copy()
    R, p = targets(T, argument, single=True)
    return R[0], p[0]


@dataclass(frozen=True, eq=False)
class BatchProblem:
    """What both paths of :func:`~manip.ik.solve_batch` (the compiled kernel and stacked numpy) solve.

    Attributes:
        R_t [N x 3 x 3], p_t [N x 3]: the checked targets (:func:`targets`).
        lo, hi [nq]: the finite joint bounds; turns: [nq] bool, the full-turn joints, or None when
            there are none (:func:`.limits.full_turns`).
        lib: the seed library (:func:`.seeds.seed_library`), or None (the first seeds are q0's).
        n_seeds: library seeds per target before random restarts (1 from q0).
        options: the :class:`IKOptions`.
    """

    R_t: np.ndarray
    p_t: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    turns: np.ndarray | None
    lib: tuple[np.ndarray, np.ndarray, np.ndarray] | None
    n_seeds: int
    options: IKOptions

    @property
    def stop(self) -> float:
        """|e|^2 at which an attempt has converged: every component within half its tolerance."""
        return 0.25 * min(self.options.tol, self.options.rot_tol) ** 2


__all__ = ["BatchProblem", "IKOptions", "MAX_ITER", "MAX_RESTARTS", "resolve", "target", "targets"]
