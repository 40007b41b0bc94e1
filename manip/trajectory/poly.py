"""Polynomial trajectories of the notes (chapter 7): straight line, cubic, quintic, via points, LSPB."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..errors import ArgumentError, OptionError
from .core import Trajectory


def _ends(q0, q1) -> tuple[np.ndarray, np.ndarray]:
    q0 = _checks.array(q0, (-1,), "q0") if np.ndim(q0) else _checks.array([q0], (1,), "q0")
    q1 = _checks.array(q1, (-1,), "q1") if np.ndim(q1) else _checks.array([q1], (1,), "q1")
    if q0.shape != q1.shape:
        raise _checks.ShapeError("q1", f"shape {q0.shape} like q0", f"shape {q1.shape}", q1)
    return q0, q1


MIN_DURATION, MAX_DURATION = 1e-6, 1e6  # [s]: a polynomial's coefficients grow as 1 / T^5


def _duration(T) -> float:
    T = _checks.scalar(T, "T")
    if not MIN_DURATION <= T <= MAX_DURATION:
        raise ArgumentError(argument="T", value=T, expected=f"a duration in [{MIN_DURATION:g}, {MAX_DURATION:g}] s")
    return T


def _like(x, q0, name) -> np.ndarray | float:
    """A boundary condition: a scalar (for every joint) or one value per joint."""
    if isinstance(x, (int, float)) and not isinstance(x, bool):
        if not np.isfinite(x):
            raise _checks.ShapeError(name, "finite values", x)
        return float(x)  # broadcasts over the joints
    return _checks.array(x, q0.shape, name)


def _per_joint(x, q0, name) -> np.ndarray:
    """A boundary condition as an array of one value per joint."""
    return np.broadcast_to(_like(x, q0, name), q0.shape).astype(float)


def linear(q0: ArrayLike, q1: ArrayLike, T: float) -> Trajectory:
    """The notes' straight line u(t) = a0 + a1 t from q0 to q1 in T [s] (velocity jumps at the ends).

    Example:
        >>> linear([0.0, 1.0], [1.0, 3.0], 2.0)(1.0)[0].tolist()
        [0.5, 2.0]
    """
    q0, q1 = _ends(q0, q1)
    T = _duration(T)
    return Trajectory(np.array([0.0, T]), np.stack([q0, (q1 - q0) / T])[None], name="linear", _checked=True)


def cubic(q0: ArrayLike, q1: ArrayLike, T: float, v0: ArrayLike = 0.0, v1: ArrayLike = 0.0) -> Trajectory:
    """The notes' cubic u(t) = a0 + a1 t + a2 t^2 + a3 t^3 with u(0) = q0, u(T) = q1, u'(0) = v0,
    u'(T) = v1 (chapter 7):

        a0 = q0, a1 = v0, a2 = 3 (q1 - q0) / T^2 - 2 v0 / T - v1 / T,
        a3 = -2 (q1 - q0) / T^3 + (v1 + v0) / T^2

    (the notes print a3 with "+2 (uf - ui) / tf^3"; the sign must be minus for u(T) = q1).
    """
    q0, q1 = _ends(q0, q1)
    T = _duration(T)
    v0, v1 = _like(v0, q0, "v0"), _like(v1, q0, "v1")
    h = q1 - q0
    c = np.empty((1, 4, len(q0)))
    c[0, 0], c[0, 1], c[0, 2], c[0, 3] = q0, v0, 3 * h / T**2 - 2 * v0 / T - v1 / T, -2 * h / T**3 + (v1 + v0) / T**2
    return Trajectory(np.array([0.0, T]), c, name="cubic", _checked=True)


def quintic(
    q0: ArrayLike,
    q1: ArrayLike,
    T: float,
    v0: ArrayLike = 0.0,
    v1: ArrayLike = 0.0,
    a0: ArrayLike = 0.0,
    a1: ArrayLike = 0.0,
) -> Trajectory:
    """The fifth-order polynomial of the notes (chapter 7, note 2) with position, velocity and
    acceleration given at both ends."""
    q0, q1 = _ends(q0, q1)
    T = _duration(T)
    v0, v1, a0, a1 = (_like(x, q0, n) for x, n in ((v0, "v0"), (v1, "v1"), (a0, "a0"), (a1, "a1")))
    h = q1 - q0
    c = np.empty((1, 6, len(q0)))
    c[0, 0], c[0, 1], c[0, 2] = q0, v0, a0 / 2
    c[0, 3] = (20 * h - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T**2) / (2 * T**3)
    c[0, 4] = (-30 * h + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T**2) / (2 * T**4)
    c[0, 5] = (12 * h - 6 * (v1 + v0) * T + (a1 - a0) * T**2) / (2 * T**5)
    return Trajectory(np.array([0.0, T]), c, name="quintic", _checked=True)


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


def lspb(q0: ArrayLike, q1: ArrayLike, T: float, v_max: ArrayLike | None = None) -> Trajectory:
    """Linear segment with parabolic blends (trapezoidal velocity) from q0 to q1 in T [s], at rest at
    both ends. Each joint cruises at v = 1.5 |q1 - q0| / T by default (blends of T / 3), or at
    ``v_max`` (scalar or per joint) when given, with blends of tb = T - |q1 - q0| / v; a v_max above
    2 |q1 - q0| / T gives the triangular profile (tb = T / 2).

    Raises:
        ManipError: a joint's v_max is below |q1 - q0| / T: it cannot reach q1 in T.
    """
    q0, q1 = _ends(q0, q1)
    T = _duration(T)
    h = q1 - q0
    dist = np.abs(h)
    if v_max is None:
        v = 1.5 * dist / T
    else:
        v = np.abs(_per_joint(v_max, q0, "v_max"))
        short = (v * T < dist * (1 - 1e-12)) & (dist > 0)
        if short.any():
            j = int(np.flatnonzero(short)[0])
            need = f"a speed above {dist[j] / T:.6g} for joint {j}: it travels {dist[j]:.6g} in {T:.6g} s"
            raise ArgumentError(
                argument="v_max", value=v_max, expected=f"{need}; {v[j]:.6g} reaches at most {v[j] * T:.6g}"
            )
        v = np.minimum(v, 2 * dist / T)
    tb = np.where(dist > 0, T - np.divide(dist, v, out=np.zeros_like(dist), where=v > 0), T / 2)
    acc = np.where(dist > 0, np.divide(v, tb, out=np.zeros_like(v), where=tb > 0), 0.0) * np.sign(h)
    vel = v * np.sign(h)
    breaks = np.unique(np.concatenate([[0.0, T], tb, T - tb]))
    breaks = breaks[(breaks >= 0) & (breaks <= T)]
    starts = breaks[:-1]

    def state(t):  # per joint: position, velocity, acceleration at times t [K] -> [K x n]
        t = t[:, None]
        accel_phase = t < tb
        decel_phase = t >= T - tb
        q = np.where(
            accel_phase,
            q0 + 0.5 * acc * t**2,
            np.where(decel_phase, q1 - 0.5 * acc * (T - t) ** 2, q0 + 0.5 * acc * tb**2 + vel * (t - tb)),
        )
        qd = np.where(accel_phase, acc * t, np.where(decel_phase, acc * (T - t), vel))
        qdd = np.where(accel_phase, acc, np.where(decel_phase, -acc, 0.0))
        return q, qd, qdd  # fmt: skip

    # each joint is one quadratic on every interval of the union of the joints' breakpoints
    mid = 0.5 * (starts + breaks[1:])
    q, qd, qdd = state(starts)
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
