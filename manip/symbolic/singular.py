"""det J of a symbolic table and its zeros, the singular configurations (notes, chapter 5).

The rows of the square task Jacobian are a ``task`` of :data:`manip.kinematics.TASKS` (or row
indices); by default they follow the joint count (:data:`DEFAULT_TASKS`). ``rows=`` is the deprecated
spelling of ``task=`` (its ``"planar"`` was x, y: ``"planar-position"``).
"""

from __future__ import annotations

from dataclasses import replace

from ..errors import ArgumentError
from ..kinematics import legacy_task, task_rows
from .chain import frames, jacobian, joint_axes
from .table import SymTable, as_table, sympy_module

#: the task of det J by joint count when none is given: x, y for two joints, the position for three
#: (x, y and the angle about z for a planar arm, whose vz, wx and wy rows are zero), all six for six
DEFAULT_TASKS = {2: "planar-position", 3: "position", 6: "pose"}


def det(table, task=None, *, rows=None):
    """det of the square task Jacobian, simplified: the ``task`` rows (default: :data:`DEFAULT_TASKS`
    for the joint count). The notes' two-link arm gives l1 l2 sin(theta2)."""
    task = legacy_task(rows, "rows") if rows is not None else task
    sympy = sympy_module()
    t = as_table(table)
    chosen = task if task is not None else DEFAULT_TASKS.get(t.n)
    idx = task_rows(chosen) if chosen is not None else None
    if idx is None or len(idx) != t.n:
        raise ArgumentError(f"det: give {t.n} task rows for a {t.n}-joint table (task=...)", argument="task")
    if t.n == 6 and idx == list(range(6)):
        D = _det_spherical_wrist(t)
        if D is not None:
            return _integral_floats(D)
    J = jacobian(t)
    if task is None and t.n == 3 and all(e == 0 for e in J[2:5, :]):
        idx = task_rows("planar")  # a planar arm: x, y and the angle in the plane
    return _integral_floats(sympy.factor(sympy.trigsimp(sympy.simplify(J.extract(idx, list(range(t.n))).det()))))


def _integral_floats(expr):
    """1.0 * (1.0 d3 + 0.3) as 1 * (d3 + 0.3): floats that are whole numbers become integers."""
    sympy = sympy_module()
    return expr.xreplace({f: sympy.Integer(int(f)) for f in expr.atoms(sympy.Float) if float(f).is_integer()})


def _det_spherical_wrist(t: SymTable):
    """det J of a six-joint arm whose last three axes meet at the wrist centre w (the origin of frame
    4), or None: seconds instead of a symbolic 6 x 6 determinant that does not finish (the Puma's).

    Moving J's reference point from the tool to w multiplies it by [[I, -[p - w]x], [0, I]], whose
    determinant is 1. At w the wrist joints move no point, so J_w = [[A, 0], [B, C]] and
    det J = det A det C: the arm's position Jacobian at w times the wrist's axes (notes, chapter 5,
    kinematic decoupling)."""
    sympy = sympy_module()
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
    exact_t = replace(
        t,
        joints=[
            replace(
                j,
                a=sympify(j.a).xreplace(sub),
                alpha=sympify(j.alpha).xreplace(sub),
                d=sympify(j.d).xreplace(sub),
                theta=sympify(j.theta).xreplace(sub),
            )
            for j in t.joints
        ],
        base=t.base.xreplace(sub),
        tool=t.tool.xreplace(sub),
    )
    axes = joint_axes(exact_t, frames(exact_t))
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


def manipulability(table, task=None, *, rows=None):
    """|det J| of the square task Jacobian (Yoshikawa's measure for square J); ``task`` as in :func:`det`."""
    task = legacy_task(rows, "rows") if rows is not None else task
    return sympy_module().Abs(det(table, task))


def singularities(table, task=None, *, rows=None) -> list:
    """Where det J = 0, factor by factor: ``{variable: value}`` for each root of a factor in one
    joint variable (angles in (-pi, pi]), and ``Eq(factor, 0)`` for a factor in several, unsolved
    (sympy's general solve takes minutes on the Puma's shoulder factor, and solving all at once gave
    values that are no roots). The notes' two-link arm gives [{theta2: 0}, {theta2: pi}]; the Puma
    its elbow (two theta3), its shoulder (an equation in theta2, theta3) and its wrist (theta5 = 0, pi).
    ``task`` as in :func:`det`.
    """
    task = legacy_task(rows, "rows") if rows is not None else task
    sympy = sympy_module()
    t = as_table(table)
    revolute = {q for q, j in zip(t.q, t.joints) if j.type == "revolute"}
    out: list = []
    for f in sympy.Mul.make_args(det(t, task)):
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
