"""Closed-form inverse kinematics of the notes' elementary problems (course notes, chapter 4)."""

from __future__ import annotations

import math

import numpy as np

from .._util import checks as _checks
from ..errors import ArgumentError, Unreachable


def two_link(l1: float, l2: float, x: float, y: float, tol: float = 1e-12) -> np.ndarray:
    """Both solutions (theta1, theta2) [rad] of the two-link planar arm reaching (x, y) [m].

    The notes' algebraic solution (chapter 4, Ex. 1): cos(theta2) = (x^2 + y^2 - l1^2 - l2^2) /
    (2 l1 l2), sin(theta2) = +-sqrt(1 - cos^2), theta2 = atan2(s2, c2); then with k1 = l1 + l2 c2,
    k2 = l2 s2: theta1 = atan2(k1 y - k2 x, k1 x + k2 y).

    Returns:
        [k x 2]: row 0 elbow down (the notes' "+" sign, 0 < theta2 < 180 deg), row 1 elbow up; a
        single row on the workspace boundary (arm fully stretched or folded).

    Raises:
        Unreachable: (x, y) outside the ring |l1 - l2| <= r <= l1 + l2 (its ``distance`` and ``ring``
            are attributes), or the origin with l1 = l2 (every theta1 reaches it).

    Example (l1 = l2 = 1 reaching (1, 1): theta = (0, 90) deg elbow down, (90, -90) deg elbow up):
        >>> np.degrees(two_link(1.0, 1.0, 1.0, 1.0)).round(6) + 0.0
        array([[  0.,  90.],
               [ 90., -90.]])
    """
    l1, l2 = _checks.scalar(l1, "l1"), _checks.scalar(l2, "l2")
    x, y = _checks.scalar(x, "x"), _checks.scalar(y, "y")
    if l1 <= 0 or l2 <= 0:
        raise ArgumentError(argument="l1" if l1 <= 0 else "l2", value=min(l1, l2), expected="a link length > 0 [m]")
    return np.array(two_link_floats(l1, l2, x, y, tol))


def two_link_floats(l1: float, l2: float, x: float, y: float, tol: float = 1e-12) -> list[tuple[float, float]]:
    """:func:`two_link` on checked floats (l1, l2 > 0), its rows as a list of tuples (the closed-form
    IK's inner step, without the argument checks)."""
    r2 = x * x + y * y
    r = math.sqrt(r2)
    inner, outer = abs(l1 - l2), l1 + l2
    c2 = (r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    scale = tol * max(1.0, outer)
    if r > outer + scale or r < inner - scale:
        raise Unreachable(
            f"({x:g}, {y:g}) is at distance {r:.6g} m from the base, outside the reachable ring "
            f"{inner:.6g} <= r <= {outer:.6g} m",
            distance=r,
            ring=(inner, outer),
        )
    if r < scale:
        raise Unreachable(
            "the base point is reached with every theta1 (l1 = l2): no isolated solution",
            distance=r,
            ring=(inner, outer),
        )
    c2 = min(1.0, max(-1.0, c2))
    s2 = math.sqrt(max(0.0, 1.0 - c2 * c2))
    boundary = abs(r - outer) <= scale or abs(r - inner) <= scale
    out = []
    for s in (s2, -s2) if not boundary else (0.0,):
        k1, k2 = l1 + l2 * c2, l2 * s
        out.append((math.atan2(k1 * y - k2 * x, k1 * x + k2 * y), math.atan2(s, c2)))
    return out


def trig(a: float, b: float, c: float, tol: float = 1e-12) -> np.ndarray:
    """All solutions theta [rad, in (-pi, pi]] of a cos(theta) + b sin(theta) = c.

    The notes' tangent half-angle substitution (chapter 4): u = tan(theta / 2) turns the equation into
    (a + c) u^2 - 2 b u + (c - a) = 0. When a + c = 0 the quadratic degenerates: theta = pi (u -> inf)
    is a root, and the linear remainder gives the other. No solution when |c| > sqrt(a^2 + b^2).

    Returns:
        sorted array of 0, 1 or 2 angles.

    Raises:
        ManipError: a = b = c = 0 (every theta is a solution).

    Example (cos(theta) + sin(theta) = 1: theta = 0 and 90 deg):
        >>> np.degrees(trig(1.0, 1.0, 1.0)).round(9) + 0.0
        array([ 0., 90.])
    """
    a, b, c = (_checks.scalar(v, n) for v, n in ((a, "a"), (b, "b"), (c, "c")))
    if max(abs(a), abs(b), abs(c)) == 0.0:
        raise ArgumentError("trig: 0 cos(theta) + 0 sin(theta) = 0 holds for every theta", argument="a, b")
    return np.array(trig_floats(a, b, c, tol))


def trig_floats(a: float, b: float, c: float, tol: float = 1e-12) -> list[float]:
    """:func:`trig` on checked floats (not all zero), its roots as a sorted list (the closed-form IK's
    inner step, without the argument checks)."""
    scale = max(abs(a), abs(b), abs(c))
    a, b, c = a / scale, b / scale, c / scale
    disc = b * b - (a + c) * (c - a)  # = a^2 + b^2 - c^2, without its cancellation when |a| = |c|
    if disc < -tol:
        return []
    root = math.sqrt(max(disc, 0.0))
    roots: list[float] = []
    if abs(a + c) <= tol:
        roots.append(math.pi)
        if abs(b) > tol:
            roots.append(2.0 * math.atan((c - a) / (2.0 * b)))
    else:  # u = (b +- root) / (a + c); the second root as (c - a) / (b + sign(b) root): no cancellation
        q = b + math.copysign(root, b)
        roots.append(2.0 * math.atan2(q, a + c))
        if q != 0.0:
            roots.append(2.0 * math.atan2(c - a, q))
    out = sorted({wrap_to_pi(t) for t in roots})
    return [t for k, t in enumerate(out) if k == 0 or t - out[k - 1] > 1e-12]


def into_limits(angle: float, lo: float, hi: float) -> float:
    """``angle`` [rad] moved by the first of 0, +2 pi, -2 pi that brings it into [lo, hi]; unchanged
    where none does (closed-form solutions are wrapped into (-pi, pi] first, the limits may span more)."""
    for shift in (0.0, 2 * math.pi, -2 * math.pi):
        if lo - 1e-12 <= angle + shift <= hi + 1e-12:
            return angle + shift
    return angle


def wrap_to_pi(t: float) -> float:
    """The angle ``t`` [rad] moved by a multiple of 2 pi into (-pi, pi]."""
    t = math.remainder(t, 2 * math.pi)
    return math.pi if t <= -math.pi else t
