"""Joint limits as numerical IK sees them (private): finite bounds, and the revolute joints whose
limits span a full turn (a step may re-enter those a turn away)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ...errors import RobotError
from ...urdf.joints import JointKind, joint_kind
from .cache import cache_of

if TYPE_CHECKING:
    from ...robot.robot import Robot

TWO_PI = 2.0 * math.pi


def finite_bounds(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) joint limits, checked once per Robot (numerical IK needs them finite)."""
    cache = cache_of(robot)
    if cache.limits is not None:
        return cache.limits
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        raise RobotError(f"{robot.name}: numerical IK needs finite joint limits", robot=robot.name)
    if robot.nq != robot.nv:
        raise RobotError(
            f"{robot.name}: numerical IK supports robots with nq = nv (no free-flyer or continuous joints)",
            robot=robot.name,
        )
    cache.limits = (lo.copy(), hi.copy())
    return cache.limits


def full_turns(robot: Robot) -> np.ndarray:
    """[nq] bool: the revolute joints whose limits span at least a full turn (the UR5's +-2 pi, the
    Puma's wrist). q and q -+ 2 pi give the same pose there, so a step that leaves the limits on one
    side re-enters them a turn away instead of stopping at the limit (cached per Robot)."""
    cache = cache_of(robot)
    if cache.turns is None:
        lo, hi = finite_bounds(robot)
        revolute = np.zeros(robot.nq, dtype=bool)
        for j in robot.model.joints[1:]:
            if joint_kind(j) is JointKind.REVOLUTE:
                revolute[j.idx_q] = True
        cache.turns = revolute & (hi - lo >= TWO_PI)
    return cache.turns


def wrap_turns(q: np.ndarray, turns: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
    """Move the full-turn joints (rows ``turns`` of q [nq] or [nq x N]) that left their limits by one
    turn back inside, in place (the pose is unchanged; see :func:`full_turns`)."""
    qw, lw, hw = q[turns], lo[turns], hi[turns]
    if q.ndim == 2:
        lw, hw = lw[:, None], hw[:, None]
    qw -= TWO_PI * ((qw > hw) & (qw - TWO_PI >= lw))
    qw += TWO_PI * ((qw < lw) & (qw + TWO_PI <= hw))
    q[turns] = qw
