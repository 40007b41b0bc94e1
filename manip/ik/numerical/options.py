"""The options of numerical IK, validated once (:class:`IKOptions`), and what both paths of batch IK
solve (:class:`BatchProblem`); the targets are checked by :mod:`manip.ik.targets`."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..._util import checks as _checks
from ...errors import ArgumentError, ArgumentTypeError
from ...kinematics import task_rows
from ...limits import check_tolerance
from ..targets import lm_rot_tol

MAX_ITER, MAX_RESTARTS = 10_000, 10_000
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
        put(self, "tol", check_tolerance("tol", self.tol))
        put(self, "rot_tol", check_tolerance("rot_tol", self.rot_tol))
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


@dataclass(frozen=True, eq=False)
class BatchProblem:
    """What both paths of :func:`~manip.ik.solve_batch` (the compiled kernel and stacked numpy) solve.

    Attributes:
        R_t [N x 3 x 3], p_t [N x 3], gap [N]: the checked targets (:func:`manip.ik.targets.check_targets`:
            the rotations aimed at, and each given rotation's distance from its R_t).
        lo, hi [nq]: the finite joint bounds; turns: [nq] bool, the full-turn joints, or None when
            there are none (:func:`.limits.full_turns`).
        lib: the seed library (:func:`.seeds.seed_library`; on the compiled kernel's path its own,
            :func:`.seeds.grid_library`), or None (the first seeds are q0's).
        n_seeds: library seeds per target before random restarts (1 from q0).
        options: the :class:`IKOptions`.
    """

    R_t: np.ndarray
    p_t: np.ndarray
    gap: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    turns: np.ndarray | None
    lib: Any  # tuple[np.ndarray, np.ndarray, np.ndarray] | seeds.GridLibrary | None
    n_seeds: int
    options: IKOptions

    @property
    def stop(self) -> float:
        """|e|^2 at which an attempt has converged: every component within half its tolerance (the
        rotation's less the targets' largest gap, :func:`~manip.ik.targets.lm_rot_tol`)."""
        o = self.options
        gap = float(self.gap.max()) if o.uses_rotation and self.gap.size else 0.0
        return 0.25 * min(o.tol, lm_rot_tol(o.rot_tol, gap)) ** 2


__all__ = ["BatchProblem", "IKOptions", "MAX_ITER", "MAX_RESTARTS", "resolve"]
