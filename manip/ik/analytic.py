"""Closed-form IK of DH tables (course notes, chapter 4: "Very special cases ... like the Puma 560").

Decoupling at the wrist: the position of the wrist centre gives the first three joints, the
orientation left over gives the wrist. Recognised structures (standard DH):

* arm ``RRR`` with a1 = 0, alpha2 = 0 (joints 2 and 3 parallel), e.g. the PUMA 560: theta1 from the
  shoulder offset by the notes' tangent half-angle equation (:func:`~manip.ik.closed.trig`), then
  theta2, theta3 as a two-link planar arm (:func:`~manip.ik.closed.two_link`): up to 4 solutions;
* arm ``RRP`` with a1 = a2 = a3 = 0, alpha2 = +-90, alpha3 = 0: the notes' spherical RRP (and the
  Stanford arm): theta1 from the same equation, then d3 = +-|..| and theta2: up to 4;
* arm ``RRP`` with alpha1 = 0, alpha2 in {0, 180}, a3 = 0: the SCARA: two-link (theta1, theta2) and
  d3 from the height: up to 2;
* a spherical wrist (joints 4-6 with a4 = a5 = 0, d5 = 0, alpha4, alpha5 = +-90 deg): a Z-Y-Z Euler
  decomposition and its flip (theta4 + pi, -theta5, theta6 + pi, as in the notes): x 2.

Three-joint arms are solved for the position of the tool point only; six-joint ones for the pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _checks
from .._types import PoseLike
from ..dh import DHTable, dh_matrix
from ..errors import Unreachable
from ..spatial import rot_to_euler, rotation_angle, rotx
from ._dhkind import _close, check_table
from .closed import _wrap_to_pi, into_limits, trig, two_link

_TOL = 1e-9


@dataclass(frozen=True)
@_checks.read_only_arrays
class AnalyticSolution:
    """One closed-form solution, verified by FK.

    Attributes:
        q: joint values [n; rad or m] (offsets removed, wrapped into the limits where possible).
        within_limits: q lies inside the table's joint limits.
        position_error [m], rotation_error [rad]: of table.fk(q) against the target (rotation not
            constrained, and only reported, for three-joint arms).
        branch: e.g. ``"shoulder=1 elbow=down wrist=flip"``.
    """

    q: np.ndarray
    within_limits: bool
    position_error: float
    rotation_error: float
    branch: str


def _theta1(t: DHTable, p: np.ndarray, h: float) -> np.ndarray:
    """theta1 with z1 . (p - d1 z0) = h: the notes' a cos + b sin = c."""
    j1 = t.joints[0]
    s, c = math.sin(j1.alpha), math.cos(j1.alpha)
    return trig(-s * p[1], s * p[0], h - c * (p[2] - j1.d))


def _in_frame1(t: DHTable, theta1: float, p: np.ndarray) -> np.ndarray:
    j1 = t.joints[0]
    A = dh_matrix(0.0, j1.alpha, j1.d, theta1)
    return A[:3, :3].T @ (p - A[:3, 3])


def _ang(a: float) -> float:
    """A negative link length points its x axis backwards: a planar angle of pi."""
    return 0.0 if a >= 0 else math.pi


def _arm(t: DHTable, kind: str, p: np.ndarray) -> list[tuple[tuple[float, float, float], str]]:
    """(theta1, theta2, var3) of the first three joints placing the wrist centre / tool point at p."""
    j1, j2, j3 = t.joints[:3]
    out = []
    if kind == "scara":  # planar angles (theta1 + ang1, theta1 + theta2 + ang2), height from d3
        for k, (A, B) in enumerate(two_link(abs(j1.a), abs(j2.a), p[0], p[1])):
            d3 = (p[2] - j1.d - j2.d) / math.cos(j2.alpha)
            t1, t2 = A - _ang(j1.a), B + _ang(j1.a) - _ang(j2.a)
            out.append(((t1, t2, d3), "elbow=" + ("down", "up")[k]))
        return out
    if kind == "RRR":  # the wrist centre in frame 2 is Rz(theta3) [a3, -s_alpha3 d4, d3 + c_alpha3 d4]
        d4 = t.joints[3].d if t.n == 6 else 0.0
        reach = (j3.a, -math.sin(j3.alpha) * d4)
        h = j2.d + j3.d + math.cos(j3.alpha) * d4
        l3, phi = math.hypot(*reach), math.atan2(reach[1], reach[0])
        g = _ang(j2.a)
        for s_idx, t1 in enumerate(_theta1(t, p, h)):
            x1, y1, _ = _in_frame1(t, t1, p)
            for k, (A, B) in enumerate(two_link(abs(j2.a), l3, x1, y1)):
                out.append(((t1, A - g, B + g - phi), f"shoulder={s_idx} elbow={('down', 'up')[k]}"))
        return out
    # spherical RRP: in frame 1, O3 = (s_alpha2 d3 sin theta2, -s_alpha2 d3 cos theta2, d2)
    s2 = math.sin(j2.alpha)
    for s_idx, t1 in enumerate(_theta1(t, p, j2.d)):
        x1, y1, _ = _in_frame1(t, t1, p)
        r = math.hypot(x1, y1)
        if r < 1e-12:
            out.append(((t1, 0.0, 0.0), f"shoulder={s_idx} reach=0"))
            continue
        for sign, name in ((1.0, "+"), (-1.0, "-")):
            d3 = sign * r
            out.append(((t1, math.atan2(x1 / (s2 * d3), -y1 / (s2 * d3)), d3), f"shoulder={s_idx} reach={name}"))
    return out


def _wrist(t: DHTable, R36: np.ndarray) -> list[tuple[tuple[float, float, float], str]]:
    """(theta4, theta5, theta6) of R_3_6 = Rz(t4) Rx(a4) Rz(t5) Rx(a5) Rz(t6) Rx(a6)."""
    j4, j5, j6 = t.joints[3:]
    s = math.copysign(1.0, math.sin(j4.alpha))
    same = _close(j4.alpha + j5.alpha, 0.0)  # Rx(a4) Rx(a5) = I, else Rx(pi)
    R = R36 @ rotx(j6.alpha).T
    if not same:
        R = R @ rotx(math.pi).T
    A, B, C = rot_to_euler(R, "ZYZ", on_degenerate="ignore")
    kappa = 1.0 if same else -1.0
    sols = []
    for flip, (a, b, c) in enumerate(((A, B, C), (A + math.pi, -B, C + math.pi))):
        sols.append(((a, -s * b, kappa * c), "wrist=" + ("noflip", "flip")[flip]))
    return sols


def analytic(table: DHTable, T: PoseLike, tol: float = 1e-9) -> list[AnalyticSolution]:
    """Every closed-form solution of ``table`` (a DHTable, or a Robot built from one) reaching the pose
    ``T`` [4x4, world] (see the module doc).

    Each solution is checked by ``table.fk``: only those reproducing the target to ``tol`` (position
    [m] and, for six joints, rotation [rad]) are returned, each flagged for the joint limits. A PUMA
    560 target inside the workspace gives up to 8 (2 shoulders x 2 elbows x 2 wrists).

    Raises:
        ManipError: the table has no closed form here.  Unreachable: the target is out of reach.

    Example (the bundled PUMA 560 at its nominal pose qn: 8 solutions, qn among them):
        >>> from manip import Robot
        >>> puma = Robot.load("puma560").table
        >>> sols = analytic(puma, puma.fk(puma.poses["qn"]))
        >>> len(sols), any(np.allclose(s.q, puma.poses["qn"]) for s in sols)
        (8, True)
    """
    table, kind = check_table(table)
    T = _checks.pose(T, "T")
    T06 = np.linalg.solve(table.base, T) @ np.linalg.inv(table.tool)  # the target of frame n
    if kind == "RRR" and table.convention == "standard":  # plain floats: ~5x faster than the general path
        fast = _rrr_floats(table, T06, T, tol)
        if fast is not None:  # else the general path below says why (out of reach, no shoulder angle)
            return fast
    if table.n == 6:
        j6 = table.joints[5]
        z5 = T06[:3, :3] @ np.array([0.0, math.sin(j6.alpha), math.cos(j6.alpha)])
        p = T06[:3, 3] - j6.d * z5 - j6.a * T06[:3, 0]  # the wrist centre O4 = O5
    else:
        p = T06[:3, 3]
    try:
        arms = _arm(table, kind, p)
    except Unreachable as exc:
        raise Unreachable(
            f"ik.analytic: the {'wrist centre' if table.n == 6 else 'target'} is out of reach: {exc}"
        ) from None
    if not arms:
        raise Unreachable(f"ik.analytic: no shoulder angle reaches the {'wrist centre' if table.n == 6 else 'target'}")
    candidates = []
    for (t1, t2, v3), branch in arms:
        first = np.array([t1, t2, v3])
        if table.n == 3:
            candidates.append((first, branch))
            continue
        q3 = _variables(table, first, 0)
        R03 = _prefix(table, q3)[:3, :3]
        for (t4, t5, t6), wb in _wrist(table, R03.T @ T06[:3, :3]):
            candidates.append((np.array([t1, t2, v3, t4, t5, t6]), f"{branch} {wb}"))
    out = []
    for values, branch in candidates:
        q = _variables(table, values, 0)
        q = _into_limits(table, q)
        sol = _verify(table, q, T, branch)
        if sol.position_error <= tol and (table.n == 3 or sol.rotation_error <= tol):
            out.append(sol)
    return out


def _affine(a: float, alpha: float, d: float, theta: float) -> tuple:
    """A standard DH row as a 3x4 affine matrix of floats (rows r0, r1, r2)."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return ((ct, -st * ca, st * sa, a * ct), (st, ct * ca, -ct * sa, a * st), (0.0, sa, ca, d))


def _compose(A: tuple, B: tuple) -> tuple:
    """A @ B of 3x4 affine matrices (rows), unrolled: the verification's inner loop."""
    (a00, a01, a02, a03), (a10, a11, a12, a13), (a20, a21, a22, a23) = A
    (b00, b01, b02, b03), (b10, b11, b12, b13), (b20, b21, b22, b23) = B
    return (
        (a00 * b00 + a01 * b10 + a02 * b20, a00 * b01 + a01 * b11 + a02 * b21, a00 * b02 + a01 * b12 + a02 * b22,
         a00 * b03 + a01 * b13 + a02 * b23 + a03),
        (a10 * b00 + a11 * b10 + a12 * b20, a10 * b01 + a11 * b11 + a12 * b21, a10 * b02 + a11 * b12 + a12 * b22,
         a10 * b03 + a11 * b13 + a12 * b23 + a13),
        (a20 * b00 + a21 * b10 + a22 * b20, a20 * b01 + a21 * b11 + a22 * b21, a20 * b02 + a21 * b12 + a22 * b22,
         a20 * b03 + a21 * b13 + a22 * b23 + a23),
    )  # fmt: skip


def _transpose3(A) -> list:
    return [[A[0][r], A[1][r], A[2][r]] for r in range(3)]


def _mul3(A, B) -> list:
    """A @ B of the 3x3 rotation parts (of 3x3 or 3x4 row lists)."""
    return [[a[0] * B[0][c] + a[1] * B[1][c] + a[2] * B[2][c] for c in range(3)] for a in A]


def _wrist_floats(t: DHTable, R36: list) -> list[tuple[tuple[float, float, float], str]]:
    """:func:`_wrist` on floats: the Z-Y-Z angles of R_3_6 Rx(a6)^T (and Rx(pi)^T) by their formulas
    (beta in [0, pi]; the first angle 0 where sin(beta) < 1e-9, as rot_to_euler's "ignore")."""
    j4, j5, j6 = t.joints[3:]
    s = math.copysign(1.0, math.sin(j4.alpha))
    same = _close(j4.alpha + j5.alpha, 0.0)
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
    return [((a, -s * b, kappa * g), "wrist=" + ("noflip", "flip")[flip])
            for flip, (a, b, g) in enumerate(((A, B, C), (A + math.pi, -B, C + math.pi)))]  # fmt: skip


def _rrr_floats(t: DHTable, T06: np.ndarray, T: np.ndarray, tol: float) -> list[AnalyticSolution] | None:
    """The RRR-arm closed form (with its spherical wrist) on Python floats for one target: the same
    formulas as :func:`_arm` and :func:`_wrist`, then each candidate verified by the DH product, also
    on floats. None when some step has no candidate (the general path then raises the same error)."""
    j = t.joints
    j1, j2, j3 = j[:3]
    R06 = T06[:3, :3].tolist()
    if t.n == 6:
        j6 = j[5]
        s6, c6 = math.sin(j6.alpha), math.cos(j6.alpha)
        p = [T06[i, 3] - j6.d * (R06[i][1] * s6 + R06[i][2] * c6) - j6.a * R06[i][0] for i in range(3)]
    else:
        p = T06[:3, 3].tolist()
    d4 = j[3].d if t.n == 6 else 0.0
    reach = (j3.a, -math.sin(j3.alpha) * d4)
    h = j2.d + j3.d + math.cos(j3.alpha) * d4
    l3, phi = math.hypot(*reach), math.atan2(reach[1], reach[0])
    g = _ang(j2.a)
    s1, c1 = math.sin(j1.alpha), math.cos(j1.alpha)
    arms = []
    try:
        for s_idx, t1 in enumerate(trig(-s1 * p[1], s1 * p[0], h - c1 * (p[2] - j1.d)).tolist()):
            ct, st = math.cos(t1), math.sin(t1)
            u = (p[0], p[1], p[2] - j1.d)
            x1, y1 = ct * u[0] + st * u[1], c1 * (-st * u[0] + ct * u[1]) + s1 * u[2]
            for k, (A, B) in enumerate(two_link(abs(j2.a), l3, x1, y1).tolist()):
                arms.append(((t1, A - g, B + g - phi), f"shoulder={s_idx} elbow={('down', 'up')[k]}"))
    except Unreachable:
        return None
    if not arms:
        return None
    candidates: list[tuple[tuple[float, ...], str]] = []
    for (t1, t2, t3), branch in arms:
        if t.n == 3:
            candidates.append(((t1, t2, t3), branch))
            continue
        A03 = _compose(_compose(_affine(0.0, j1.alpha, 0.0, t1), _affine(0.0, j2.alpha, 0.0, t2)),
                       _affine(0.0, j3.alpha, 0.0, t3))  # fmt: skip
        R36 = _mul3(_transpose3(A03), R06)
        for (t4, t5, t6), wb in _wrist_floats(t, R36):
            candidates.append(((t1, t2, t3, t4, t5, t6), f"{branch} {wb}"))
    lo_hi = [j_.limits for j_ in j]
    base = tuple(tuple(r) for r in t.base[:3].tolist())
    tool = None if np.array_equal(t.tool, np.eye(4)) else tuple(tuple(r) for r in t.tool[:3].tolist())
    Tl = T[:3].tolist()
    out = []
    for values, branch in candidates:
        q = []
        for k, (v, row) in enumerate(zip(values, j)):
            x = _wrap_to_pi(v - row.theta)
            lim = lo_hi[k]
            q.append(x if lim is None else into_limits(x, *lim))
        F = base
        for x, row in zip(q, j):
            F = _compose(F, _affine(row.a, row.alpha, row.d, row.theta + x))
        if tool is not None:
            F = _compose(F, tool)
        pos = math.sqrt(sum((F[i][3] - Tl[i][3]) ** 2 for i in range(3)))
        E = _mul3(_transpose3(F), Tl)  # F^T T
        rot = math.atan2(0.5 * math.hypot(E[2][1] - E[1][2], E[0][2] - E[2][0], E[1][0] - E[0][1]),
                         (E[0][0] + E[1][1] + E[2][2] - 1.0) / 2.0)  # fmt: skip
        if pos <= tol and (t.n == 3 or rot <= tol):
            inside = all(lim is None or lim[0] - 1e-12 <= x <= lim[1] + 1e-12 for lim, x in zip(lo_hi, q))
            out.append(AnalyticSolution(q=np.array(q), within_limits=inside, position_error=pos, rotation_error=rot,
                                        branch=branch))  # fmt: skip
    return out


def _variables(table: DHTable, values: np.ndarray, start: int) -> np.ndarray:
    """Joint variables from DH values: theta - offset for revolute, d - offset for prismatic."""
    q = np.array(values, dtype=float)
    for k, v in enumerate(values):
        j = table.joints[start + k]
        q[k] = _wrap_to_pi(v - j.theta) if j.revolute else v - j.d
    return q


def _prefix(table: DHTable, q: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    for j, qi in zip(table.joints, q):
        T = T @ j.transform(qi)
    return T


def _into_limits(table: DHTable, q: np.ndarray) -> np.ndarray:
    q = q.copy()
    for k, j in enumerate(table.joints):
        if j.revolute and j.limits is not None:
            q[k] = into_limits(float(q[k]), *j.limits)
    return q


def _verify(table: DHTable, q: np.ndarray, T: np.ndarray, branch: str) -> AnalyticSolution:
    F = table.fk(q)
    pos = float(np.linalg.norm(F[:3, 3] - T[:3, 3]))
    rot = rotation_angle(F[:3, :3].T @ T[:3, :3])
    inside = all(j.limits is None or j.limits[0] - 1e-12 <= qi <= j.limits[1] + 1e-12 for j, qi in zip(table.joints, q))
    return AnalyticSolution(q=q, within_limits=inside, position_error=pos, rotation_error=rot, branch=branch)
