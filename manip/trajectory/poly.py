"""Polynomial trajectories of the notes (chapter 7): straight line, cubic, quintic, via points, LSPB.

Each generator goes from ``start`` to ``goal`` [n] in ``duration`` [s]; in the formulas tf = duration
is the notes' final time t_f. (``q0``, ``q1`` and ``T``, the old keywords, are deprecated.)
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from .._util import checks as _checks
from .._util.deprecation import renamed_keywords
from .._util.types import ArrayLike
from ..errors import ArgumentError, OptionError
from .core import Trajectory

#: the old keywords of the generators' end points and duration (deprecated for one release)
_RENAMED = {"q0": "start", "q1": "goal", "T": "duration"}


def _ends(start, goal) -> tuple[np.ndarray, np.ndarray]:
    start = _checks.array(start, (-1,), "start") if np.ndim(start) else _checks.array([start], (1,), "start")
    goal = _checks.array(goal, (-1,), "goal") if np.ndim(goal) else _checks.array([goal], (1,), "goal")
    if start.shape != goal.shape:
        raise _checks.ShapeError("goal", f"shape {start.shape} like start", f"shape {goal.shape}", goal)
    return start, goal


MIN_DURATION, MAX_DURATION = 1e-6, 1e6  # [s]: a polynomial's coefficients grow as 1 / duration^5


def _duration(duration) -> float:
    duration = _checks.scalar(duration, "duration")
    if not MIN_DURATION <= duration <= MAX_DURATION:
        raise ArgumentError(
            argument="duration", value=duration, expected=f"a duration in [{MIN_DURATION:g}, {MAX_DURATION:g}] s"
        )
    return duration


def _like(x, q, name) -> np.ndarray | float:
    """A boundary condition: a scalar (for every joint) or one value per joint (shaped like ``q``)."""
    if isinstance(x, (int, float)) and not isinstance(x, bool):
        if not np.isfinite(x):
            raise _checks.ShapeError(name, "finite values", x)
        return float(x)  # broadcasts over the joints
    return _checks.array(x, q.shape, name)


def _per_joint(x, q, name) -> np.ndarray:
    """A boundary condition as an array of one value per joint."""
    return np.broadcast_to(_like(x, q, name), q.shape).astype(float)


@renamed_keywords(**_RENAMED)
def linear(start: ArrayLike, goal: ArrayLike, duration: float) -> Trajectory:
    """The notes' straight line u(t) = a0 + a1 t from ``start`` to ``goal`` in ``duration`` [s]
    (the velocity jumps at the ends).

    Example:
        >>> linear([0.0, 1.0], [1.0, 3.0], 2.0)(1.0)[0].tolist()
        [0.5, 2.0]
    """
    start, goal = _ends(start, goal)
    tf = _duration(duration)
    coeffs = np.stack([start, (goal - start) / tf])[None]
    return Trajectory(np.array([0.0, tf]), coeffs, name="linear", _checked=True)


@renamed_keywords(**_RENAMED)
def cubic(start: ArrayLike, goal: ArrayLike, duration: float, v0: ArrayLike = 0.0, v1: ArrayLike = 0.0) -> Trajectory:
    """The notes' cubic u(t) = a0 + a1 t + a2 t^2 + a3 t^3 with u(0) = start, u(tf) = goal,
    u'(0) = v0, u'(tf) = v1, tf = ``duration`` [s] (chapter 7):

        a0 = start, a1 = v0, a2 = 3 (goal - start) / tf^2 - 2 v0 / tf - v1 / tf,
        a3 = -2 (goal - start) / tf^3 + (v1 + v0) / tf^2

    (the notes print a3 with "+2 (uf - ui) / tf^3"; the sign must be minus for u(tf) = goal).
    """
    start, goal = _ends(start, goal)
    tf = _duration(duration)
    v0, v1 = _like(v0, start, "v0"), _like(v1, start, "v1")
    h = goal - start
    c = np.empty((1, 4, len(start)))
    c[0, 0], c[0, 1] = start, v0
    c[0, 2], c[0, 3] = 3 * h / tf**2 - 2 * v0 / tf - v1 / tf, -2 * h / tf**3 + (v1 + v0) / tf**2
    return Trajectory(np.array([0.0, tf]), c, name="cubic", _checked=True)


@renamed_keywords(**_RENAMED)
def quintic(
    start: ArrayLike,
    goal: ArrayLike,
    duration: float,
    v0: ArrayLike = 0.0,
    v1: ArrayLike = 0.0,
    a0: ArrayLike = 0.0,
    a1: ArrayLike = 0.0,
) -> Trajectory:
    """The fifth-order polynomial of the notes (chapter 7, note 2) from ``start`` to ``goal`` in
    ``duration`` [s], with the velocities v0, v1 and accelerations a0, a1 given at both ends."""
    start, goal = _ends(start, goal)
    tf = _duration(duration)
    v0, v1, a0, a1 = (_like(x, start, n) for x, n in ((v0, "v0"), (v1, "v1"), (a0, "a0"), (a1, "a1")))
    h = goal - start
    c = np.empty((1, 6, len(start)))
    c[0, 0], c[0, 1], c[0, 2] = start, v0, a0 / 2
    c[0, 3] = (20 * h - (8 * v1 + 12 * v0) * tf - (3 * a0 - a1) * tf**2) / (2 * tf**3)
    c[0, 4] = (-30 * h + (14 * v1 + 16 * v0) * tf + (3 * a0 - 2 * a1) * tf**2) / (2 * tf**4)
    c[0, 5] = (12 * h - 6 * (v1 + v0) * tf + (a1 - a0) * tf**2) / (2 * tf**5)
    return Trajectory(np.array([0.0, tf]), c, name="quintic", _checked=True)


def via_points(
    points: ArrayLike,
    times: ArrayLike,
    velocities: str | ArrayLike = "heuristic",
    v0: ArrayLike = 0.0,
    v1: ArrayLike = 0.0,
) -> Trajectory:
    """Cubic segments through via points with continuous velocity (notes, chapter 7, note 3).

    Args:
        points: [m x n] joint positions at the via points; times: [m] increasing, times[0] = 0 [s].
        velocities: the velocity at each via point:
            ``"heuristic"``: the average of the neighbouring slopes, zero where the slope changes sign
            (Craig, section 7.3); ``"spline"``: chosen for continuous acceleration too (a clamped cubic
            spline); or an [m x n] array of velocities.
        v0, v1: start and end velocities (heuristic and spline modes).
    """
    P = _checks.array(points, (-1, -1), "points")
    t = _checks.array(times, (-1,), "times")
    m, n = P.shape
    if m < 2 or len(t) != m:
        raise ArgumentError(
            f"via_points: need >= 2 points and one time per point, got {m} points and {len(t)} times", argument="t"
        )
    if t[0] != 0.0 or (np.diff(t) <= 0).any():
        raise ArgumentError(argument="t", value=t, expected="times that start at 0 and increase strictly")
    h = np.diff(t)[:, None]
    slopes = np.diff(P, axis=0) / h
    if isinstance(velocities, str):
        if velocities == "heuristic":
            V = np.zeros((m, n))
            V[0], V[-1] = _per_joint(v0, P[0], "v0"), _per_joint(v1, P[0], "v1")
            inner = 0.5 * (slopes[:-1] + slopes[1:])
            inner[np.sign(slopes[:-1]) != np.sign(slopes[1:])] = 0.0
            V[1:-1] = inner
        elif velocities == "spline":
            bc = ((1, _per_joint(v0, P[0], "v0")), (1, _per_joint(v1, P[0], "v1")))
            spline = CubicSpline(t, P, bc_type=bc)
            return Trajectory(t, np.moveaxis(spline.c[::-1], 0, 1), name="via points (spline)")
        else:
            raise OptionError("velocities", velocities, ("heuristic", "spline", "an [m x n] array"))
    else:
        V = _checks.array(velocities, (m, n), "velocities")
    # cubic Hermite pieces: the notes' a0..a3 with the via-point velocities
    d = np.diff(P, axis=0)
    c = np.stack(
        [P[:-1], V[:-1], 3 * d / h**2 - (2 * V[:-1] + V[1:]) / h, -2 * d / h**3 + (V[:-1] + V[1:]) / h**2], axis=1
    )
    return Trajectory(t, c, name="via points")


@renamed_keywords(**_RENAMED)
def lspb(start: ArrayLike, goal: ArrayLike, duration: float, v_max: ArrayLike | None = None) -> Trajectory:
    """Linear segment with parabolic blends (trapezoidal velocity) from ``start`` to ``goal`` in
    tf = ``duration`` [s], at rest at both ends. Each joint cruises at v = 1.5 |goal - start| / tf by
    default (blends of tf / 3), or at ``v_max`` (scalar or per joint) when given, with blends of
    tb = tf - |goal - start| / v; a v_max above 2 |goal - start| / tf gives the triangular profile
    (tb = tf / 2).

    Raises:
        ManipError: a joint's v_max is below |goal - start| / tf: it cannot reach the goal in time.
    """
    start, goal = _ends(start, goal)
    tf = _duration(duration)
    h = goal - start
    dist = np.abs(h)
    if v_max is None:
        v = 1.5 * dist / tf
    else:
        v = np.abs(_per_joint(v_max, start, "v_max"))
        short = (v * tf < dist * (1 - 1e-12)) & (dist > 0)
        if short.any():
            j = int(np.flatnonzero(short)[0])
            need = f"a speed above {dist[j] / tf:.6g} for joint {j}: it travels {dist[j]:.6g} in {tf:.6g} s"
            raise ArgumentError(
                argument="v_max", value=v_max, expected=f"{need}; {v[j]:.6g} reaches at most {v[j] * tf:.6g}"
            )
        v = np.minimum(v, 2 * dist / tf)
    tb = np.where(dist > 0, tf - np.divide(dist, v, out=np.zeros_like(dist), where=v > 0), tf / 2)
    acc = np.where(dist > 0, np.divide(v, tb, out=np.zeros_like(v), where=tb > 0), 0.0) * np.sign(h)
    vel = v * np.sign(h)
    breaks = np.unique(np.concatenate([[0.0, tf], tb, tf - tb]))
    breaks = breaks[(breaks >= 0) & (breaks <= tf)]
    piece_starts = breaks[:-1]

    def state(t):  # per joint: position, velocity, acceleration at times t [K] -> [K x n]
        t = t[:, None]
        accel_phase = t < tb
        decel_phase = t >= tf - tb
        q = np.where(
            accel_phase,
            start + 0.5 * acc * t**2,
            np.where(decel_phase, goal - 0.5 * acc * (tf - t) ** 2, start + 0.5 * acc * tb**2 + vel * (t - tb)),
        )
        qd = np.where(accel_phase, acc * t, np.where(decel_phase, acc * (tf - t), vel))
        qdd = np.where(accel_phase, acc, np.where(decel_phase, -acc, 0.0))
        return q, qd, qdd

    # each joint is one quadratic on every interval of the union of the joints' breakpoints
    mid = 0.5 * (piece_starts + breaks[1:])
    q, qd, qdd = state(piece_starts)
    _, _, qdd_mid = state(mid)  # the acceleration inside the interval (not at its boundary)
    c = np.stack([q, qd, 0.5 * qdd_mid], axis=1)
    return LSPBTrajectory(breaks, c, tb, vel)


class LSPBTrajectory(Trajectory):
    """The trajectory of :func:`lspb`, with its ``blend_time`` [n, s] and ``cruise_velocity`` [n]
    per joint (read-only)."""

    def __init__(self, breaks: ArrayLike, coeffs: ArrayLike, blend_time: ArrayLike, cruise_velocity: ArrayLike):
        super().__init__(breaks, coeffs, name="lspb")
        self.blend_time = np.array(blend_time, dtype=float)
        self.cruise_velocity = np.array(cruise_velocity, dtype=float)
        self.blend_time.setflags(write=False)
        self.cruise_velocity.setflags(write=False)


__all__ = ["linear", "cubic", "quintic", "via_points", "lspb"]
