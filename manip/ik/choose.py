"""Choosing among IK solutions the notes' way (course notes, chapter 4, "Multiple solutions").

The notes list three criteria: "closest solution", "the presence of obstacles!", "moving smaller
joints". :func:`choose` applies them in that spirit: candidates outside the joint limits or in
collision with a scene are removed first; of the rest, ``rule="closest"`` takes the one nearest to
the current configuration in a weighted joint metric, ``rule="smallest_joints"`` the one that moves
the big proximal joints least (the wrist may turn more).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..errors import OptionError, Unreachable

if TYPE_CHECKING:
    from ..collision import Scene

RULES = ("closest", "smallest_joints")


@dataclass(frozen=True)
@_checks.read_only_arrays
class Choice:
    """The outcome of :func:`choose`.

    Attributes:
        q: the chosen configuration [n].  index: its position in the candidate list.
        cost: its cost under the rule.  removed: {index: why} for the candidates taken out first.
    """

    q: np.ndarray
    index: int
    cost: float
    removed: dict


def choose(
    solutions: Sequence[Any],  # IKResults, AnalyticSolutions or configurations
    q_current: ArrayLike,
    rule: str = "closest",
    weights: ArrayLike | None = None,
    scene: Scene | None = None,
) -> Choice:
    """The IK solution the notes would pick (see the module doc).

    Args:
        solutions: the candidates: :class:`~manip.ik.AnalyticSolution` (its ``within_limits`` is
            honoured), :class:`~manip.ik.IKResult` (only successes count), or configurations [n].
        q_current: the configuration the robot is in now [n; rad or m].
        rule: ``"closest"``: least sqrt(sum w_i dq_i^2) (weights default to 1);
            ``"smallest_joints"``: least sum w_i |dq_i| with weights n, n-1, ..., 1 by default, so that a
            radian of the shoulder costs n times a radian of the last wrist joint.
        weights: per-joint weights [n] (> 0), replacing the rule's default.
        scene: a :class:`~manip.collision.Scene` of the robot: candidates in collision are removed.

    Raises:
        Unreachable: no candidate is left (each removal's reason is in the message).

    Example:
        >>> c = choose([[0.1, 2.0], [1.5, 0.0]], q_current=[0.0, 0.0], rule="closest")
        >>> c.index, round(c.cost, 3)
        (1, 1.5)
        >>> choose([[0.1, 2.0], [1.5, 0.0]], [0.0, 0.0], rule="smallest_joints").index
        0
    """
    if rule not in RULES:
        raise OptionError("rule", rule, RULES)
    q_now = _checks.array(q_current, (-1,), "q_current")
    scene = _checks.scene(scene)
    n = len(q_now)
    if weights is None:
        w = np.ones(n) if rule == "closest" else np.arange(n, 0, -1, dtype=float)
    else:
        w = _checks.array(weights, (n,), "weights")
        if (w <= 0).any():
            raise _checks.ArgumentError(argument="weights", value=weights, expected="positive weights (> 0)")
    candidates, removed = [], {}
    for k, s in enumerate(solutions):
        if hasattr(s, "within_limits") and not s.within_limits:
            removed[k] = "outside the joint limits"
            continue
        if hasattr(s, "success") and not s.success:
            removed[k] = "not a solution (IK failed)"
            continue
        q = _checks.array(getattr(s, "q", s), (n,), f"solutions[{k}]")
        if scene is not None and scene.in_collision(q):
            removed[k] = "in collision: " + ", ".join(f"{a}-{b}" for a, b in scene.collisions(q))
            continue
        candidates.append((k, q))
    if not candidates:
        why = "; ".join(f"#{k}: {r}" for k, r in removed.items()) or "the list is empty"
        raise Unreachable(f"choose: no candidate left ({why})")
    dq = np.array([q for _, q in candidates]) - q_now
    cost = np.sqrt((w * dq**2).sum(axis=1)) if rule == "closest" else (w * np.abs(dq)).sum(axis=1)
    best = int(np.argmin(cost))
    return Choice(candidates[best][1].copy(), candidates[best][0], float(cost[best]), removed)


__all__ = ["choose", "Choice", "RULES"]
