"""det J of a symbolic table and its zeros, the singular configurations (notes, chapter 5)."""

from __future__ import annotations

from dataclasses import replace

from ..errors import ArgumentError
from ..kinematics import task_rows
from .chain import _axes, frames, jacobian
from .table import SymTable, _sympy, _table


def _rows(n: int, rows):
    if rows is None:
        return {2: [0, 1], 3: [0, 1, 2], 6: list(range(6))}.get(n)

    return task_rows(rows)


def det(table, rows=None):
    """det of the square task Jacobian, simplified: rows (default: vx, vy for 2 joints; for 3 the
    position rows, or vx, vy, wz for a planar arm, whose vz, wx and wy rows are zero; all six for 6).
    The notes' two-link arm gives l1 l2 sin(theta2)."""
    sympy = _sympy()
    t = _table(table)
    idx = _rows(t.n, rows)
    if idx is None or len(idx) != t.n:
        raise ArgumentError(f"det: give {t.n} task rows for a {t.n}-joint table (rows=...)", argument="rows")
    if t.n == 6 and idx == list(range(6)):
        D = _det_spherical_wrist(t)
        if D is not None:
            return _integral_floats(D)
    J = jacobian(t)
    if rows is None and t.n == 3 and all(e == 0 for e in J[2:5, :]):
        idx = [0, 1, 5]  # a planar arm: x, y and the angle in the plane
    return _integral_floats(sympy.factor(sympy.trigsimp(sympy.simplify(J.extract(idx, list(range(t.n))).det()))))


def _integral_floats(expr):
    """1.0 * (1.0 d3 + 0.3) as 1 * (d3 + 0.3): floats that are whole numbers become integers."""
    sympy = _sympy()
    return expr.xreplace({f: sympy.Integer(int(f)) for f in expr.atoms(sympy.Float) if float(f).is_integer()})


def _det_spherical_wrist(t: SymTable):
    """det J of a six-joint arm whose last three axes meet at the wrist centre w (the origin of frame
    4), or None: seconds instead of a symbolic 6 x 6 determinant that does not finish (the Puma's).

    Moving J's reference point from the tool to w multiplies it by [[I, -[p - w]x], [0, I]], whose
    determinant is 1. At w the wrist joints move no point, so J_w = [[A, 0], [B, C]] and
    det J = det A det C: the arm's position Jacobian at w times the wrist's axes (notes, chapter 5,
    kinematic decoupling)."""
    sympy = _sympy()
    # the table's decimal lengths become one positive symbol per magnitude before any arithmetic, so
    # that the algebra is exact (0.15005 - 0.15005 cancels, and no sum of floats rounds two ways: in
    # floats, d1 = 0.67183 left a 1e-17 residue where 0.6718 cancelled) and factors as the textbooks
    # print it; the numbers go back in at the end
    entries = [x for j in t.joints for x in (j.a, j.alpha, j.d, j.theta)]
    floats = {f for x in entries for f in sympy.sympify(x).atoms(sympy.Float) if f != 0}
    floats |= {f for T in (t.base, t.tool) for f in T.atoms(sympy.Float) if f != 0}
    k = {m: sympy.Dummy(positive=True) for m in sorted({abs(f) for f in floats}, key=float)}
    sub = {f: k[abs(f)] if f > 0 else -k[abs(f)] for f in floats}
    sympify = sympy.sympify
    exact_t = replace(t, joints=[replace(j, a=sympify(j.a).xreplace(sub), alpha=sympify(j.alpha).xreplace(sub),
                                         d=sympify(j.d).xreplace(sub), theta=sympify(j.theta).xreplace(sub))
                                 for j in t.joints], base=t.base.xreplace(sub), tool=t.tool.xreplace(sub))  # fmt: skip
    axes = _axes(exact_t, frames(exact_t))
    w = axes[4][:3, 3]  # on joint 5's axis: where the wrist axes meet, for a spherical wrist
    cols = []
    for A, j in zip(axes, exact_t.joints):
        z, o = A[:3, 2], A[:3, 3]
        cols.append(z.cross(w - o).col_join(z) if j.type == "revolute" else z.col_join(sympy.zeros(3, 1)))
    exact = sympy.Matrix.hstack(*cols)
    if any(sympy.simplify(sympy.expand_trig(e)) != 0 for e in exact[:3, 3:]):
        return None  # not a spherical wrist

    def det3(M):
        return sympy.factor(sympy.trigsimp(sympy.expand(sympy.expand_trig(M.det()))))

    D = det3(exact[:3, :3]) * det3(exact[3:, 3:])
    return D.xreplace({s: m for m, s in k.items()})


def manipulability(table, rows=None):
    """|det J| of the square task Jacobian (Yoshikawa's measure for square J)."""
    return _sympy().Abs(det(table, rows))


def singularities(table, rows=None) -> list:
    """Where det J = 0, factor by factor: ``{variable: value}`` for each root of a factor in one
    joint variable (angles in (-pi, pi]), and ``Eq(factor, 0)`` for a factor in several, unsolved
    (sympy's general solve takes minutes on the Puma's shoulder factor, and solving all at once gave
    values that are no roots). The notes' two-link arm gives [{theta2: 0}, {theta2: pi}]; the Puma
    its elbow (two theta3), its shoulder (an equation in theta2, theta3) and its wrist (theta5 = 0, pi).
    """
    sympy = _sympy()
    t = _table(table)
    revolute = {q for q, j in zip(t.q, t.joints) if j.type == "revolute"}
    out: list = []
    for f in sympy.Mul.make_args(det(t, rows)):
        if f.is_Pow:
            if not f.exp.is_positive:
                continue  # a denominator is never zero
            f = f.base  # d3**2 vanishes where d3 does
        free = [q for q in t.q if f.has(q)]
        if not free:
            continue
        roots = None
        if len(free) == 1:
            v = free[0]
            roots = sympy.solveset(
                f, v, domain=sympy.Interval.Lopen(-sympy.pi, sympy.pi) if v in revolute else sympy.S.Reals
            )
        if isinstance(roots, sympy.FiniteSet):
            found = ({v: r.evalf() if r.atoms(sympy.Float) else r} for r in roots)
            out.extend(x for x in found if x not in out)
        else:
            out.append(sympy.Eq(f, 0))
    return out
