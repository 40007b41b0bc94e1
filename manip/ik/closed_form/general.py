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

from ..._util import checks as _checks
from ..._util.types import PoseLike
from ...dh.table import DHTable, dh_matrix
from ...errors import Unreachable
from ...limits import check_tolerance
from ...spatial import rot_to_euler, rotation_angle, rotx
from ..closed import into_limits, trig, two_link, wrap_to_pi
from ..targets import check_target
from .floats import link_angle, rrr_floats
from .tables import check_table, same_angle

_TOL = 1e-9


@dataclass(frozen=True)
@_checks.read_only_arrays
class AnalyticSolution:
    """One closed-form solution, verified by FK.

    Attributes:
        q: joint values [n; rad or m] (offsets removed, wrapped into the limits where possible).
        within_limits: q lies inside the table's joint limits.
        position_error [m], rotation_error [rad]: of table.fk(q) against the target as given (the
            rotation not constrained, and only reported, for three-joint arms; see :mod:`manip.ik.targets`).
        branch: e.g. ``"shoulder=1 elbow=down wrist=flip"``.
    """

    q: np.ndarray
    within_limits: bool
    position_error: float
    rotation_error: float
    branch: str

    @classmethod
    def of_checked(
        cls, q: np.ndarray, within_limits: bool, position_error: float, rotation_error: float, branch: str
    ) -> AnalyticSolution:
        """The solver's own construction: q already a read-only float array, the others plain values
        (what ``__init__`` and the read-only check would do, without their cost: 8 solutions a call)."""
        self = object.__new__(cls)
        for name, value in (
            ("q", q),
            ("within_limits", within_limits),
            ("position_error", position_error),
            ("rotation_error", rotation_error),
            ("branch", branch),
        ):
            object.__setattr__(self, name, value)
        return self


def _theta1(t: DHTable, p: np.ndarray, h: float) -> np.ndarray:
    """theta1 with z1 . (p - d1 z0) = h: the notes' a cos + b sin = c."""
    j1 = t.joints[0]
    s, c = math.sin(j1.alpha), math.cos(j1.alpha)
    return trig(-s * p[1], s * p[0], h - c * (p[2] - j1.d))


def _in_frame1(t: DHTable, theta1: float, p: np.ndarray) -> np.ndarray:
    j1 = t.joints[0]
    A = dh_matrix(0.0, j1.alpha, j1.d, theta1)
    return A[:3, :3].T @ (p - A[:3, 3])


def _arm(t: DHTable, kind: str, p: np.ndarray) -> list[tuple[tuple[float, float, float], str]]:
    """(theta1, theta2, var3) of the first three joints placing the wrist centre / tool point at p."""
    j1, j2, j3 = t.joints[:3]
    out = []
    if kind == "scara":  # planar angles (theta1 + ang1, theta1 + theta2 + ang2), height from d3
        for k, (A, B) in enumerate(two_link(abs(j1.a), abs(j2.a), p[0], p[1])):
            d3 = (p[2] - j1.d - j2.d) / math.cos(j2.alpha)
            t1, t2 = A - link_angle(j1.a), B + link_angle(j1.a) - link_angle(j2.a)
            out.append(((t1, t2, d3), "elbow=" + ("down", "up")[k]))
        return out
    if kind == "RRR":  # the wrist centre in frame 2 is Rz(theta3) [a3, -s_alpha3 d4, d3 + c_alpha3 d4]
        d4 = t.joints[3].d if t.n == 6 else 0.0
        reach = (j3.a, -math.sin(j3.alpha) * d4)
        h = j2.d + j3.d + math.cos(j3.alpha) * d4
        l3, phi = math.hypot(*reach), math.atan2(reach[1], reach[0])
        g = link_angle(j2.a)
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
    same = same_angle(j4.alpha + j5.alpha, 0.0)  # Rx(a4) Rx(a5) = I, else Rx(pi)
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
    [m] and, for six joints, rotation [rad], against T's rotation as given: :mod:`manip.ik.targets`)
    are returned, each flagged for the joint limits. A PUMA 560 target inside the workspace gives up
    to 8 (2 shoulders x 2 elbows x 2 wrists).

    Raises:
        ManipError: the table has no closed form here.  Unreachable: the target is out of reach.
        ShapeError: T is not a finite pose.  NotARotation: T's rotation is none, or (six joints) is
            farther from one than ``tol``, which no solution could then meet.

    Example (the bundled PUMA 560 at its nominal pose qn: 8 solutions, qn among them):
        >>> from manip import Robot
        >>> puma = Robot.load("puma560").table
        >>> sols = analytic(puma, puma.fk(puma.configurations["qn"]))
        >>> len(sols), any(np.allclose(s.q, puma.configurations["qn"]) for s in sols)
        (8, True)
    """
    table, kind = check_table(table)
    tol = check_tolerance("tol", tol)
    R_t, p_t, gap = check_target(T, "T", tol if table.n == 6 else None, tol_name="tol")
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R_t, p_t  # the nearest rotation (T's own, to rounding); gap: T's distance from it
    if kind == "RRR":  # plain floats: faster than the general path (benchmarks/bench_ik.py)
        fast = rrr_floats(table, T, tol, gap)
        if fast is not None:  # else the general path below says why (out of reach, no shoulder angle)
            return [AnalyticSolution.of_checked(*solution) for solution in fast]
    T06 = np.linalg.solve(table.base, T) @ np.linalg.inv(table.tool)  # the target of frame n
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
        sol = _verify(table, q, T, branch, gap)
        if sol.position_error <= tol and (table.n == 3 or sol.rotation_error <= tol):
            out.append(sol)
    return out


def _variables(table: DHTable, values: np.ndarray, start: int) -> np.ndarray:
    """Joint variables from DH values: theta - offset for revolute, d - offset for prismatic."""
    q = np.array(values, dtype=float)
    for k, v in enumerate(values):
        j = table.joints[start + k]
        q[k] = wrap_to_pi(v - j.theta) if j.revolute else v - j.d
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


def _verify(table: DHTable, q: np.ndarray, T: np.ndarray, branch: str, gap: float) -> AnalyticSolution:
    """The solution q, checked by the table's FK against T (the rotation error plus the given
    rotation's distance ``gap`` from T's)."""
    F = table.fk(q)
    pos = float(np.linalg.norm(F[:3, 3] - T[:3, 3]))
    rot = rotation_angle(F[:3, :3].T @ T[:3, :3]) + gap
    inside = all(j.limits is None or j.limits[0] - 1e-12 <= qi <= j.limits[1] + 1e-12 for j, qi in zip(table.joints, q))
    return AnalyticSolution(q=q, within_limits=inside, position_error=pos, rotation_error=rot, branch=branch)
