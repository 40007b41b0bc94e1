"""The mass matrix and the equations of motion of a symbolic table by Lagrange (notes, chapter 6)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..errors import OptionError
from .chain import frames, joint_axes, step, tidy
from .table import SymTable, as_table, sympy_module


def _bodies(t: SymTable, bodies: str, F):
    """[(mass, com [3, world], inertia about the com [3x3, world]) per link]."""
    sympy = sympy_module()
    out = []
    for i, j in enumerate(t.joints, start=1):
        R, o = F[i][:3, :3], F[i][:3, 3]
        m = j.mass if (bodies == "table" and j.mass is not None) else sympy.Symbol(f"m{i}", positive=True)
        if bodies == "point":
            out.append((m, o, sympy.zeros(3, 3)))
        elif bodies == "rod":  # a uniform rod from o_{i-1} to o_i
            a, b = F[i - 1][:3, 3], o
            u = b - a
            L2 = (u.T * u)[0]
            out.append((m, (a + b) / 2, m / 12 * (L2 * sympy.eye(3) - u * u.T)))
        elif bodies == "table":
            com = sympy.Matrix(j.com or [0, 0, 0])
            I = sympy.Matrix(3, 3, j.inertia) if j.inertia is not None else sympy.zeros(3, 3)  # noqa: E741
            out.append((m, o + R * com, R * I * R.T))
        else:
            raise OptionError("bodies", bodies, ("point", "rod", "table"))
    return out


def mass_matrix(table, bodies: str = "point"):
    """M(q) = sum over links of m J_v^T J_v + J_w^T I J_w (notes, chapter 6), simplified.

    Args:
        bodies: ``"point"`` (mass m_i at the origin of frame i, the notes' two-link model), ``"rod"``
            (a uniform rod from o_{i-1} to o_i) or ``"table"`` (the table's masses, centres of mass and
            inertias); masses not in the table are symbols m1, m2, ...
    """
    sympy = sympy_module()
    t = as_table(table)
    F = frames(t)
    M = sympy.zeros(t.n, t.n)
    for k, (m, c, I) in enumerate(_bodies(t, bodies, F)):  # noqa: E741
        Jv, Jw = _com_jacobian(t, F, k, c)
        M += m * Jv.T * Jv + Jw.T * I * Jw
    step("the mass matrix's entries")
    return M.applyfunc(tidy)


def _com_jacobian(t, F, k, c):
    sympy = sympy_module()
    Jv, Jw = sympy.zeros(3, t.n), sympy.zeros(3, t.n)
    axes = joint_axes(t, F)
    for i in range(k + 1):  # joints 1..k+1 move link k+1
        z, o = axes[i][:3, 2], axes[i][:3, 3]
        if t.joints[i].type == "revolute":
            Jv[:, i], Jw[:, i] = z.cross(c - o), z
        else:
            Jv[:, i] = z
    return Jv, Jw


@dataclass
class EquationsOfMotion:
    """tau = M(q) qdd + C(q, qd) qd + G(q), and the Lagrange equations themselves (``tau``)."""

    M: Any
    C: Any
    G: Any
    tau: Any
    q: list
    qd: list
    qdd: list


def equations_of_motion(table, bodies: str = "point") -> EquationsOfMotion:
    """By Lagrange: L = K - P with K = qd^T M qd / 2 and P = -sum m_i g . c_i; tau_k =
    d/dt dL/dqd_k - dL/dq_k (notes, chapter 6). C comes from the Christoffel symbols of M and G = dP/dq.
    Gravity is the table's (symbol g for a name)."""
    sympy = sympy_module()
    t = as_table(table)
    F = frames(t)
    M = mass_matrix(t, bodies)
    q = t.q
    qd = [sympy.Symbol(f"{v.name}_dot", real=True) for v in q]
    qdd = [sympy.Symbol(f"{v.name}_ddot", real=True) for v in q]
    P = -sum((m * (t.gravity.T * c)[0] for m, c, _ in _bodies(t, bodies, F)), sympy.Integer(0))
    K = (sympy.Matrix(qd).T * M * sympy.Matrix(qd))[0] / 2
    L = K - P
    tau = []
    for k in range(t.n):
        step(f"tau {k + 1} of {t.n}")
        dL_dqd = sympy.diff(L, qd[k])
        ddt = sum(sympy.diff(dL_dqd, q[i]) * qd[i] + sympy.diff(dL_dqd, qd[i]) * qdd[i] for i in range(t.n))
        tau.append(tidy(ddt - sympy.diff(L, q[k])))
    G = sympy.Matrix([tidy(sympy.diff(P, v)) for v in q])
    C = sympy.zeros(t.n, t.n)
    for k in range(t.n):
        step(f"C row {k + 1} of {t.n}")
        for j in range(t.n):
            half, d = sympy.Rational(1, 2), sympy.diff
            C[k, j] = tidy(
                sum(half * (d(M[k, j], q[i]) + d(M[k, i], q[j]) - d(M[i, j], q[k])) * qd[i] for i in range(t.n))
            )
    return EquationsOfMotion(M, C, G, sympy.Matrix(tau), q, qd, qdd)
