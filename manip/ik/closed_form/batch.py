"""The closed form of :mod:`manip.ik.analytic` for the PUMA 560 family, vectorised over targets.

The RRR arm with a1 = 0 and joints 2, 3 parallel (theta1 by the notes' tangent half-angle equation,
theta2 and theta3 as a two-link arm), with or without a spherical wrist (Z-Y-Z Euler angles and
their flip): the same formulas as the scalar code, on arrays of N targets at once, then every
candidate verified by the table's DH product (also vectorised). :func:`manip.ik.analytic` uses it
for one target; :func:`analytic_batch` for many (the reachability maps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..._util import checks as _checks
from ..._util.types import ArrayLike
from ...dh.table import DHTable
from ...limits import check_tolerance
from ..targets import check_targets
from .tables import check_table

_TOL = 1e-12  # the scalar code's trig / two_link tolerance


@dataclass(frozen=True)
@_checks.read_only_arrays
class AnalyticBatch:
    """Every closed-form candidate of N targets.

    Attributes:
        q [N x B x n]: joint values (offsets removed, wrapped into the limits where possible).
        valid [N x B]: the candidate exists and its FK reproduces the target to ``tol``.
        within_limits [N x B]: q inside the table's joint limits.
        position_error [N x B, m], rotation_error [N x B, rad]: of the FK against the target (inf
            where no candidate exists).
        branches: the B branch names, e.g. ``"shoulder=0 elbow=down wrist=flip"``.
    """

    q: np.ndarray
    valid: np.ndarray
    within_limits: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    branches: tuple[str, ...]

    def count(self, within_limits: bool = True) -> np.ndarray:
        """Solutions per target [N] (verified, and inside the limits unless ``within_limits=False``)."""
        ok = self.valid & self.within_limits if within_limits else self.valid
        return ok.sum(axis=1)


def _wrap(t: np.ndarray) -> np.ndarray:
    """Into (-pi, pi] (as closed.wrap_to_pi)."""
    t = np.remainder(t + np.pi, 2 * np.pi) - np.pi
    return np.where(t <= -np.pi, np.pi, t)


def _trig(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both roots [N x 2] of a cos t + b sin t = c (sorted; the scalar trig's algebra) and which exist."""
    scale = np.maximum(np.maximum(np.abs(a), np.abs(b)), np.abs(c))
    scale = np.where(scale == 0.0, 1.0, scale)
    a, b, c = a / scale, b / scale, c / scale
    disc = b * b - (a + c) * (c - a)
    exists = disc >= -_TOL
    root = np.sqrt(np.maximum(disc, 0.0))
    degenerate = np.abs(a + c) <= _TOL
    q = b + np.copysign(root, b)
    with np.errstate(divide="ignore", invalid="ignore"):
        r0 = np.where(degenerate, np.pi, 2.0 * np.arctan2(q, a + c))
        r1 = np.where(degenerate, 2.0 * np.arctan((c - a) / (2.0 * b)), 2.0 * np.arctan2(c - a, q))
    has1 = np.where(degenerate, np.abs(b) > _TOL, q != 0.0)
    r0, r1 = _wrap(r0), _wrap(np.where(has1, r1, r0))
    lo, hi = np.minimum(r0, r1), np.maximum(r0, r1)
    second = has1 & (hi - lo > 1e-12)
    return np.stack([lo, hi], axis=1), np.stack([exists, exists & second], axis=1)


def _two_link(l1: float, l2: float, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(theta1, theta2) [.. x 2] elbow down / up and which exist (the scalar two_link's algebra)."""
    r2 = x * x + y * y
    r = np.sqrt(r2)
    inner, outer = abs(l1 - l2), l1 + l2
    scale = _TOL * max(1.0, outer)
    reach = (r <= outer + scale) & (r >= inner - scale) & (r >= scale)
    c2 = np.clip((r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0, 1.0)
    s2 = np.sqrt(np.maximum(0.0, 1.0 - c2 * c2))
    boundary = (np.abs(r - outer) <= scale) | (np.abs(r - inner) <= scale)
    s2 = np.where(boundary, 0.0, s2)
    t1, t2 = [], []
    for s in (s2, -s2):
        k1, k2 = l1 + l2 * c2, l2 * s
        t1.append(np.arctan2(k1 * y - k2 * x, k1 * x + k2 * y))
        t2.append(np.arctan2(s, c2))
    ok = np.stack([reach, reach & ~boundary], axis=-1)
    return np.stack(t1, axis=-1), np.stack(t2, axis=-1), ok


def _rz_rx(theta: np.ndarray, alpha: float) -> np.ndarray:
    """The rotation of a standard DH row, Rz(theta) Rx(alpha), stacked [.. x 3 x 3]."""
    c, s, ca, sa = np.cos(theta), np.sin(theta), math.cos(alpha), math.sin(alpha)
    R = np.empty((*theta.shape, 3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 0, 2] = c, -s * ca, s * sa
    R[..., 1, 0], R[..., 1, 1], R[..., 1, 2] = s, c * ca, -c * sa
    R[..., 2, 0], R[..., 2, 1], R[..., 2, 2] = 0.0, sa, ca
    return R


def _rx(alpha: float) -> np.ndarray:
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _zyz(R: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Z-Y-Z Euler angles of stacked rotations (beta in [0, pi]; the first angle 0 where sin(beta) = 0)."""
    sb = np.hypot(R[..., 2, 0], R[..., 2, 1])
    beta = np.arctan2(sb, R[..., 2, 2])
    degenerate = sb < 1e-9
    alpha = np.where(degenerate, 0.0, np.arctan2(R[..., 1, 2], R[..., 0, 2]))
    flipped = R[..., 2, 2] < 0
    gamma_d = np.where(flipped, np.arctan2(R[..., 0, 1], -R[..., 0, 0]), np.arctan2(R[..., 1, 0], R[..., 0, 0]))
    gamma = np.where(degenerate, gamma_d, np.arctan2(R[..., 2, 1], -R[..., 2, 0]))
    return alpha, beta, gamma


def fk_many(table: DHTable, Q: np.ndarray) -> np.ndarray:
    """base @ prod A_i(q_i) @ tool [.. x 4 x 4] of stacked configurations Q [.. x n] (standard DH)."""
    T = np.broadcast_to(table.base, (*Q.shape[:-1], 4, 4)).copy()
    for i, j in enumerate(table.joints):
        theta = j.theta + Q[..., i] if j.revolute else np.full(Q.shape[:-1], j.theta)
        d = j.d if j.revolute else j.d + Q[..., i]
        A = np.zeros((*Q.shape[:-1], 4, 4))
        A[..., :3, :3] = _rz_rx(theta, j.alpha)
        A[..., 0, 3], A[..., 1, 3], A[..., 2, 3], A[..., 3, 3] = j.a * np.cos(theta), j.a * np.sin(theta), d, 1.0
        T = T @ A
    return T @ table.tool


def rrr_candidates(table: DHTable, T06: np.ndarray) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """DH values [N x B x n] of every candidate for the targets of frame n, T06 [N x 4 x 4], and which
    exist [N x B]; B = 4 (three joints) or 8 (with the spherical wrist)."""
    t = table
    j1, j2, j3 = t.joints[:3]
    N = len(T06)
    if t.n == 6:
        j6 = t.joints[5]
        z5 = T06[:, :3, :3] @ np.array([0.0, math.sin(j6.alpha), math.cos(j6.alpha)])
        p = T06[:, :3, 3] - j6.d * z5 - j6.a * T06[:, :3, 0]
    else:
        p = T06[:, :3, 3]
    d4 = t.joints[3].d if t.n == 6 else 0.0
    reach = (j3.a, -math.sin(j3.alpha) * d4)
    h = j2.d + j3.d + math.cos(j3.alpha) * d4
    l3, phi = math.hypot(*reach), math.atan2(reach[1], reach[0])
    g = 0.0 if j2.a >= 0 else math.pi
    s1, c1 = math.sin(j1.alpha), math.cos(j1.alpha)
    T1, ok1 = _trig(-s1 * p[:, 1], s1 * p[:, 0], h - c1 * (p[:, 2] - j1.d))  # [N, 2]
    u = p - np.array([0.0, 0.0, j1.d])
    ct, st = np.cos(T1), np.sin(T1)
    vx, vy = ct * u[:, :1] + st * u[:, 1:2], -st * u[:, :1] + ct * u[:, 1:2]
    x1, y1 = vx, c1 * vy + s1 * u[:, 2:3]
    A, B, ok2 = _two_link(abs(j2.a), l3, x1, y1)  # [N, 2 shoulders, 2 elbows]
    arms = np.stack(np.broadcast_arrays(T1[:, :, None], A - g, B + g - phi), axis=-1)  # [N, 2, 2, 3]
    arm_ok = ok1[:, :, None] & ok2
    names = [f"shoulder={s} elbow={e}" for s in (0, 1) for e in ("down", "up")]
    if t.n == 3:
        return arms.reshape(N, 4, 3), arm_ok.reshape(N, 4), tuple(names)
    j4, j5 = t.joints[3:5]
    R03 = _rz_rx(arms[..., 0], j1.alpha) @ _rz_rx(arms[..., 1], j2.alpha) @ _rz_rx(arms[..., 2], j3.alpha)
    R = np.swapaxes(R03, -1, -2) @ T06[:, None, None, :3, :3] @ _rx(j6.alpha).T
    same = abs(math.remainder(j4.alpha + j5.alpha, 2 * math.pi)) < 1e-9  # Rx(a4) Rx(a5) = I, else Rx(pi)
    if not same:
        R = R @ _rx(math.pi).T
    a, b, c = _zyz(R)
    s, kappa = math.copysign(1.0, math.sin(j4.alpha)), 1.0 if same else -1.0
    # [N, 2 shoulders, 2 elbows, 2 wrists, 3]: (a, -s b, kappa c) and its flip (a + pi, s b, kappa (c + pi))
    wrist = np.stack(
        [np.stack([a, -s * b, kappa * c], axis=-1), np.stack([a + np.pi, s * b, kappa * (c + np.pi)], axis=-1)], axis=-2
    )
    values = np.concatenate([np.broadcast_to(arms[..., None, :], (*arms.shape[:3], 2, 3)), wrist], axis=-1)
    ok = np.broadcast_to(arm_ok[..., None], (*arm_ok.shape, 2))
    full = [f"{n} wrist={w}" for n in names for w in ("noflip", "flip")]
    return values.reshape(N, 8, 6), ok.reshape(N, 8), tuple(full)


def verify(table: DHTable, values: np.ndarray, exists: np.ndarray, Ts: np.ndarray, tol: float, gap: np.ndarray):
    """(q, valid, within_limits, position_error, rotation_error) of candidate DH values [N x B x n]
    against the targets Ts [N x 4 x 4] (rotations), the rotation error plus each given target's
    distance ``gap`` [N] from Ts's rotation."""
    q = values.copy()
    lo = np.array([j.limits[0] if j.limits is not None else -np.inf for j in table.joints])
    hi = np.array([j.limits[1] if j.limits is not None else np.inf for j in table.joints])
    for i, j in enumerate(table.joints):
        if not j.revolute:
            q[..., i] = values[..., i] - j.d
            continue
        qi = _wrap(values[..., i] - j.theta)
        if j.limits is not None:  # the first of 0, +2 pi, -2 pi that brings it inside, as the scalar code
            fitted = qi.copy()
            placed = np.zeros(qi.shape, dtype=bool)
            for shift in (0.0, 2 * np.pi, -2 * np.pi):
                fits = ~placed & (lo[i] - 1e-12 <= qi + shift) & (qi + shift <= hi[i] + 1e-12)
                fitted = np.where(fits, qi + shift, fitted)
                placed |= fits
            qi = fitted
        q[..., i] = qi
    F = fk_many(table, np.where(exists[..., None], q, 0.0))
    pos = np.linalg.norm(F[..., :3, 3] - Ts[:, None, :3, 3], axis=-1)
    E = np.swapaxes(F[..., :3, :3], -1, -2) @ Ts[:, None, :3, :3]
    skew = 0.5 * np.sqrt(
        (E[..., 2, 1] - E[..., 1, 2]) ** 2 + (E[..., 0, 2] - E[..., 2, 0]) ** 2 + (E[..., 1, 0] - E[..., 0, 1]) ** 2
    )
    rot = np.arctan2(skew, (np.trace(E, axis1=-2, axis2=-1) - 1.0) / 2.0) + gap[:, None]
    pos, rot = np.where(exists, pos, np.inf), np.where(exists, rot, np.inf)
    valid = exists & (pos <= tol) & ((rot <= tol) if table.n == 6 else True)
    within = ((q >= lo - 1e-12) & (q <= hi + 1e-12)).all(axis=-1)
    return q, valid, within, pos, rot


def analytic_batch(table: DHTable, Ts: ArrayLike, tol: float = 1e-9) -> AnalyticBatch:
    """Every closed-form solution of N targets Ts [N x 4 x 4, world] of a PUMA-type table (see the
    module doc), vectorised: about 10 us per target here, against ~1 ms for the scalar loop.

    The targets are checked as :func:`manip.ik.analytic` checks its one (:mod:`manip.ik.targets`), the
    rotation errors measured against each target's rotation as given.

    Raises:
        ArgumentError: the table is not of that family (use :func:`manip.ik.analytic` per target).
        ShapeError, NotARotation: a target that is no pose, or (six joints) whose rotation is farther
            from one than ``tol``.
    """
    table, _ = check_table(table, batch=True)
    tol = check_tolerance("tol", tol)
    R_t, p_t, gap = check_targets(Ts, "Ts", tol if table.n == 6 else None, tol_name="tol")
    Ts = np.zeros((len(R_t), 4, 4))
    Ts[:, :3, :3], Ts[:, :3, 3], Ts[:, 3, 3] = R_t, p_t, 1.0
    T06 = np.linalg.solve(table.base, Ts) @ np.linalg.inv(table.tool)
    values, exists, names = rrr_candidates(table, T06)
    q, valid, within, pos, rot = verify(table, values, exists, Ts, tol, gap)
    return AnalyticBatch(q, valid, within, pos, rot, names)


__all__ = ["analytic_batch", "AnalyticBatch", "fk_many"]
