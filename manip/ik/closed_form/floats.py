"""ik.analytic's closed form of the PUMA family on plain Python floats (private): for one target the
float formulas cost a fifth of the numpy path's, and each candidate is verified by the DH product
on floats (12 column floats a frame, 30 products a row).
"""

from __future__ import annotations

import math

import numpy as np

from ...dh.table import DHTable
from ...errors import Unreachable
from ..closed import into_limits, trig_floats, two_link_floats, wrap_to_pi
from .tables import same_angle


def link_angle(a: float) -> float:
    """The planar angle [rad] a link of length ``a`` adds: 0, or pi for a negative length (its x axis
    points backwards)."""
    return 0.0 if a >= 0 else math.pi


def _columns(M) -> tuple:
    """A 3x4 (or 4x4) affine matrix as its 12 floats by column: x, y, z axes, then the origin."""
    r0, r1, r2 = M[0], M[1], M[2]
    return (r0[0], r1[0], r2[0], r0[1], r1[1], r2[1], r0[2], r1[2], r2[2], r0[3], r1[3], r2[3])


_IDENTITY = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)


def _dh_product(F: tuple, rows: list, offsets: list, q: list) -> tuple:
    """F A_1 ... A_k for standard DH rows (a, cos alpha, sin alpha, d) at DH angles offset + q, F and
    the result as 12 column floats (:func:`_columns`): A = Rz(theta) Tz(d) Tx(a) Rx(alpha) turns F's
    x, y about z, moves the origin by d z + a x', then turns y, z about x' (30 products a row; the
    origin's terms skipped where a or d is 0)."""
    x0, x1, x2, y0, y1, y2, z0, z1, z2, t0, t1, t2 = F
    for (a, ca, sa, d), off, x in zip(rows, offsets, q):
        th = off + x
        c, s = math.cos(th), math.sin(th)
        u0, u1, u2 = c * x0 + s * y0, c * x1 + s * y1, c * x2 + s * y2
        v0, v1, v2 = c * y0 - s * x0, c * y1 - s * x1, c * y2 - s * x2
        if d:
            t0, t1, t2 = t0 + d * z0, t1 + d * z1, t2 + d * z2
        if a:
            t0, t1, t2 = t0 + a * u0, t1 + a * u1, t2 + a * u2
        y0, y1, y2, z0, z1, z2 = (
            ca * v0 + sa * z0,
            ca * v1 + sa * z1,
            ca * v2 + sa * z2,
            ca * z0 - sa * v0,
            ca * z1 - sa * v1,
            ca * z2 - sa * v2,
        )
        x0, x1, x2 = u0, u1, u2
    return (x0, x1, x2, y0, y1, y2, z0, z1, z2, t0, t1, t2)


def _compose_columns(A: tuple, B: tuple) -> tuple:
    """A B of two affine matrices as column floats (:func:`_columns`)."""
    out = []
    for k in range(4):
        b0, b1, b2 = B[3 * k], B[3 * k + 1], B[3 * k + 2]
        out += [A[0] * b0 + A[3] * b1 + A[6] * b2, A[1] * b0 + A[4] * b1 + A[7] * b2, A[2] * b0 + A[5] * b1 + A[8] * b2]
    out[9], out[10], out[11] = out[9] + A[9], out[10] + A[10], out[11] + A[11]  # the origin: plus A's
    return tuple(out)


def _plan(t: DHTable) -> tuple:
    """What the float path needs of a table, read once per table (cached; tables are frozen): the DH
    rows (a, cos alpha, sin alpha, d), the angle offsets theta, the limits (None: none), base and tool
    with their inverses as column floats (None for the identity), and the constants of the arm."""
    hit = _PLANS.get(id(t))
    if hit is not None and hit[0] is t:  # each entry holds its table: no other can take that id
        return hit[1]
    j = t.joints
    rows = [(r.a, math.cos(r.alpha), math.sin(r.alpha), r.d) for r in j]
    base, tool = (
        (None, None) if np.array_equal(M, np.eye(4)) else (_columns(M.tolist()), _columns(np.linalg.inv(M).tolist()))
        for M in (t.base, t.tool)
    )
    d4 = j[3].d if t.n == 6 else 0.0
    reach = (j[2].a, -math.sin(j[2].alpha) * d4)
    h = j[1].d + j[2].d + math.cos(j[2].alpha) * d4
    arm = (h, math.hypot(*reach), math.atan2(reach[1], reach[0]), link_angle(j[1].a))
    plan = (rows, [r.theta for r in j], [r.limits for r in j], base, tool, arm)
    if len(_PLANS) >= 16:
        del _PLANS[next(iter(_PLANS))]  # the oldest
    _PLANS[id(t)] = (t, plan)
    return plan


_PLANS: dict[int, tuple] = {}


def _joint_values(values, offsets, limits) -> list[float]:
    """Joint variables from the closed form's DH angles: less the offset, into (-pi, pi], then into
    the limits (:func:`~manip.ik.closed.into_limits`), as :func:`_variables` and :func:`_into_limits`
    do on arrays."""
    return [
        wrap_to_pi(v - off) if lim is None else into_limits(wrap_to_pi(v - off), *lim)
        for v, off, lim in zip(values, offsets, limits)
    ]


def _wrist_floats(t: DHTable, R36: list) -> list[tuple[tuple[float, float, float], str]]:
    """:func:`_wrist` on floats: the Z-Y-Z angles of R_3_6 Rx(a6)^T (and Rx(pi)^T) by their formulas
    (beta in [0, pi]; the first angle 0 where sin(beta) < 1e-9, as rot_to_euler's "ignore")."""
    j4, j5, j6 = t.joints[3:]
    s = math.copysign(1.0, math.sin(j4.alpha))
    same = same_angle(j4.alpha + j5.alpha, 0.0)
    c, sn = math.cos(j6.alpha), math.sin(j6.alpha)
    R = [[r[0], r[1] * c + r[2] * sn, -r[1] * sn + r[2] * c] for r in R36]  # R36 @ Rx(a6)^T
    if not same:
        R = [[r[0], -r[1], -r[2]] for r in R]  # @ Rx(pi)^T
    sb = math.hypot(R[2][0], R[2][1])
    B = math.atan2(sb, R[2][2])
    if sb < 1e-9:
        A, C = 0.0, (math.atan2(R[1][0], R[0][0]) if R[2][2] > 0 else math.atan2(R[0][1], -R[0][0]))
    else:
        A, C = math.atan2(R[1][2], R[0][2]), math.atan2(R[2][1], -R[2][0])
    kappa = 1.0 if same else -1.0
    return [
        ((a, -s * b, kappa * g), "wrist=" + ("noflip", "flip")[flip])
        for flip, (a, b, g) in enumerate(((A, B, C), (A + math.pi, -B, C + math.pi)))
    ]


def rrr_floats(t: DHTable, T: np.ndarray, tol: float, gap: float = 0.0) -> list[tuple] | None:
    """The RRR-arm closed form (with its spherical wrist) on Python floats for one target T (world):
    the same formulas as :func:`_arm` and :func:`_wrist`, then each candidate verified by the DH product
    against T, also on floats (the first three joints' product shared by the two wrists of an arm); the
    rotation error is the angle to T's rotation plus ``gap``, the given target's distance from it.
    Returns (q read-only [6], within_limits, position_error, rotation_error, branch) per verified
    solution, or None when some step has no candidate (the general path then raises the same error)."""
    # One function of 70-odd lines on purpose: the wrist centre, the arm's branches and their check
    # read the same twenty-odd floats (the target's columns, the plan of the arm); split, they would
    # travel as tuples, the overhead this plain-float path exists to avoid (see the module doc).
    rows, offsets, limits, (base, base_inv), (tool, tool_inv), (h, l3, phi, g) = _plan(t)
    j1, j2 = t.joints[0], t.joints[1]
    Tc = _columns(T[:3].tolist())
    T06 = Tc
    if base_inv is not None:
        T06 = _compose_columns(base_inv, T06)
    if tool_inv is not None:
        T06 = _compose_columns(T06, tool_inv)
    x0, x1, x2, y0, y1, y2, z0, z1, z2, o0, o1, o2 = T06
    X0, X1, X2, Y0, Y1, Y2, Z0, Z1, Z2 = T06[:9]  # R_0_6 by columns
    if t.n == 6:  # the wrist centre
        a6, ca6, sa6, d6 = rows[5]
        p = [
            o0 - d6 * (y0 * sa6 + z0 * ca6) - a6 * x0,
            o1 - d6 * (y1 * sa6 + z1 * ca6) - a6 * x1,
            o2 - d6 * (y2 * sa6 + z2 * ca6) - a6 * x2,
        ]
    else:
        p = [o0, o1, o2]
    c1, s1 = rows[0][1], rows[0][2]
    arms = []
    try:
        for s_idx, t1 in enumerate(trig_floats(-s1 * p[1], s1 * p[0], h - c1 * (p[2] - j1.d))):
            ct, st = math.cos(t1), math.sin(t1)
            u0, u1, u2 = p[0], p[1], p[2] - j1.d
            xa, ya = ct * u0 + st * u1, c1 * (-st * u0 + ct * u1) + s1 * u2
            for k, (A, B) in enumerate(two_link_floats(abs(j2.a), l3, xa, ya)):
                arms.append(((t1, A - g, B + g - phi), f"shoulder={s_idx} elbow={('down', 'up')[k]}"))
    except Unreachable:
        return None
    if not arms:
        return None
    G0, G1, G2, H0, H1, H2, K0, K1, K2, P0, P1, P2 = Tc  # the world target by columns
    out = []

    def check(q: list, F: tuple, branch: str) -> None:
        if base is not None:
            F = _compose_columns(base, F)
        if tool is not None:
            F = _compose_columns(F, tool)
        x0, x1, x2, y0, y1, y2, z0, z1, z2, f0, f1, f2 = F
        pos = math.sqrt((f0 - P0) ** 2 + (f1 - P1) ** 2 + (f2 - P2) ** 2)
        if pos > tol:
            return
        # the angle of F^T T: E_ij = (column i of F) . (column j of T)
        e21, e12 = z0 * H0 + z1 * H1 + z2 * H2, y0 * K0 + y1 * K1 + y2 * K2
        e02, e20 = x0 * K0 + x1 * K1 + x2 * K2, z0 * G0 + z1 * G1 + z2 * G2
        e10, e01 = y0 * G0 + y1 * G1 + y2 * G2, x0 * H0 + x1 * H1 + x2 * H2
        trace = x0 * G0 + x1 * G1 + x2 * G2 + y0 * H0 + y1 * H1 + y2 * H2 + z0 * K0 + z1 * K1 + z2 * K2
        rot = math.atan2(0.5 * math.hypot(e21 - e12, e02 - e20, e10 - e01), (trace - 1.0) / 2.0) + gap
        if t.n == 3 or rot <= tol:
            inside = all(lim is None or lim[0] - 1e-12 <= x <= lim[1] + 1e-12 for lim, x in zip(limits, q))
            qa = np.array(q)
            qa.flags.writeable = False
            out.append((qa, inside, pos, rot, branch))

    for values, branch in arms:
        q3 = _joint_values(values, offsets, limits)
        F3 = _dh_product(_IDENTITY, rows[:3], offsets, q3)
        if t.n == 3:
            check(q3, F3, branch)
            continue
        a0, a1, a2, b0, b1, b2, c0, c1, c2 = F3[:9]  # R_0_3 by columns (base excluded, as R_0_6)
        R36 = [
            [a0 * X0 + a1 * X1 + a2 * X2, a0 * Y0 + a1 * Y1 + a2 * Y2, a0 * Z0 + a1 * Z1 + a2 * Z2],
            [b0 * X0 + b1 * X1 + b2 * X2, b0 * Y0 + b1 * Y1 + b2 * Y2, b0 * Z0 + b1 * Z1 + b2 * Z2],
            [c0 * X0 + c1 * X1 + c2 * X2, c0 * Y0 + c1 * Y1 + c2 * Y2, c0 * Z0 + c1 * Z1 + c2 * Z2],
        ]
        for wrist, wb in _wrist_floats(t, R36):
            q6 = q3 + _joint_values(wrist, offsets[3:], limits[3:])
            F6 = _dh_product(F3, rows[3:], offsets[3:], q6[3:])
            check(q6, F6, f"{branch} {wb}")
    return out
