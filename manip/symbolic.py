"""Symbolic derivations from a DH table, as the notes do them by hand (sympy; the ``symbolic`` extra).

A symbolic table reads the DH file format where any parameter may be a name or a small expression
(``a: l1``, ``d: -d2``, ``com: [-l1/2, 0, 0]``): names become sympy symbols. The joint variables are
``theta{i}`` (revolute) and ``d{i}`` (prismatic); their table entries are the constant offsets. From
it: ^0T_n (:func:`fk`), the geometric Jacobian (:func:`jacobian`), det J (:func:`det`) and its zeros
(:func:`singularities`), the mass matrix (:func:`mass_matrix`) and the equations of motion by
Lagrange (:func:`equations_of_motion`). :func:`shorthand` prints them with the notes' c1, s12.
Angles given as numbers in degrees become exact multiples of pi.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .errors import DHTableError, ManipError

_EXPR = re.compile(r"^[A-Za-z0-9_+\-*/(). ]+$")
_CALL = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\s*\(")


def _sympy():
    try:
        import sympy
    except ImportError:  # pragma: no cover - an optional extra
        raise ManipError(
            "symbolic derivations need sympy: pip install 'manip[symbolic]' (or pip install sympy)"
        ) from None
    return sympy


@dataclass
class SymJoint:
    type: str
    a: Any
    alpha: Any
    d: Any
    theta: Any
    mass: Any = None
    com: Any = None
    inertia: Any = None


@dataclass
class SymTable:
    """A DH table with sympy entries; ``q`` are the joint variables, ``gravity`` a 3-vector."""

    joints: list
    convention: str
    q: list
    gravity: Any
    base: Any
    tool: Any

    @property
    def n(self) -> int:
        return len(self.joints)

    @property
    def symbols(self) -> set:
        """The table's own symbols (link lengths, masses...), joint variables excluded."""
        out = set()
        for j in self.joints:
            for x in (j.a, j.alpha, j.d, j.theta, j.mass, *(j.com or ()), *(j.inertia or [])):
                if x is not None and hasattr(x, "free_symbols"):
                    out |= x.free_symbols
        return out - set(self.q)


def _value(x, row, field, scale=None):
    """A number or a name / small expression -> sympy; numbers are scaled by ``scale`` (exactly)."""
    sp = _sympy()
    if isinstance(x, bool) or x is None:
        raise DHTableError(row, field, x, "expected a number or a symbol name")
    if isinstance(x, (int, float)):
        v = sp.nsimplify(x) if float(x).is_integer() or scale is not None else sp.Float(x)
        return v * scale if scale is not None else v
    if isinstance(x, str):
        if not _EXPR.match(x) or _CALL.search(x) or "__" in x:
            raise DHTableError(row, field, x, "expected a number, a name or +-*/ of names and numbers")
        names = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", x))
        return sp.sympify(x, locals={n: sp.Symbol(n, real=True) for n in names})
    raise DHTableError(row, field, x, "expected a number or a symbol name")


def from_dict(d: dict) -> SymTable:
    """A symbolic table from the DH file format (see the module doc); names become symbols."""
    sp = _sympy()
    if not isinstance(d, dict) or not isinstance(d.get("joints"), list) or not d["joints"]:
        raise DHTableError(None, "joints", d.get("joints") if isinstance(d, dict) else d, "expected a list of joints")
    units = d.get("units") or {}
    deg = sp.pi / 180 if units.get("angle") == "deg" else None
    mm = sp.Rational(1, 1000) if units.get("length") == "mm" else None
    convention = d.get("convention", "standard")
    if convention not in ("standard", "modified"):
        raise DHTableError(None, "convention", convention, "expected standard or modified")
    joints, q = [], []
    for i, r in enumerate(d["joints"], start=1):
        if not isinstance(r, dict) or r.get("type") not in ("revolute", "prismatic"):
            raise DHTableError(i, "type", r.get("type") if isinstance(r, dict) else r, "expected revolute or prismatic")
        vals = {
            f: _value(r.get(f, 0), i, f, deg if f in ("alpha", "theta") else mm) for f in ("a", "alpha", "d", "theta")
        }
        mass = _value(r["mass"], i, "mass") if r.get("mass") is not None else None
        com = [_value(c, i, "com", mm) for c in r["com"]] if r.get("com") is not None else None
        inertia = None
        if isinstance(r.get("inertia"), dict):
            v = {
                k: _value(r["inertia"].get(k, 0), i, f"inertia.{k}") for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
            }
            inertia = [v["ixx"], v["ixy"], v["ixz"], v["ixy"], v["iyy"], v["iyz"], v["ixz"], v["iyz"], v["izz"]]
        joints.append(SymJoint(r["type"], mass=mass, com=com, inertia=inertia, **vals))
        q.append(sp.Symbol(f"theta{i}" if r["type"] == "revolute" else f"d{i}", real=True))
    g = d.get("gravity", [0, 0, "-g"])
    gravity = sp.Matrix([_value(x, None, "gravity") for x in g])
    poses = []
    for key in ("base", "tool"):  # numeric poses, read as in the DH file format, made exact where they are
        if d.get(key) is None:
            poses.append(sp.eye(4))
            continue
        from .dhfile import _pose, _units

        L, A = _units(units or None)
        T = _pose(d[key], key, L, A)
        poses.append(sp.Matrix(4, 4, [sp.nsimplify(x, tolerance=1e-12, rational=True) for x in T.ravel()]))
    return SymTable(joints, convention, q, gravity, poses[0], poses[1])


def load(path: str | Path) -> SymTable:
    """Read a DH YAML file whose parameters may be names (see :func:`from_dict`)."""
    from .dhfile import read_yaml

    return from_dict(read_yaml(path))


def from_table(table) -> SymTable:
    """A numeric :class:`~manip.dh.DHTable` as a symbolic table (numbers kept as floats)."""
    d = table.to_dict()
    for key in ("base", "tool"):
        d.pop(key, None)
    sym = from_dict(d)
    sp = _sympy()
    sym.base, sym.tool = sp.Matrix(table.base), sp.Matrix(table.tool)
    return sym


def _tidy(e):
    """Expanded, then fully simplified when small (the notes' examples print as the notes do); a large
    expression is left expanded, as simplify() costs seconds on it."""
    sp = _sympy()
    ex = sp.expand(e)
    return sp.simplify(ex) if sp.count_ops(ex) <= 60 else ex


def _table(t) -> SymTable:
    if isinstance(t, SymTable):
        return t
    from .dh import DHTable

    if isinstance(t, DHTable):
        return from_table(t)
    if isinstance(t, dict):
        return from_dict(t)
    if isinstance(t, (str, Path)):
        return load(t)
    raise ManipError(f"expected a symbolic table, a DHTable, a mapping or a path, got {type(t).__name__}")


def link_transform(joint: SymJoint, qi, convention: str):
    """^{i-1}T_i of a row: Rz(theta) Tz(d) Tx(a) Rx(alpha) (standard) or Rx(alpha) Tx(a) Rz(theta) Tz(d)."""
    sp = _sympy()
    theta = joint.theta + qi if joint.type == "revolute" else joint.theta
    d = joint.d + qi if joint.type == "prismatic" else joint.d
    ct, st, ca, sa = sp.cos(theta), sp.sin(theta), sp.cos(joint.alpha), sp.sin(joint.alpha)
    a = joint.a
    if convention == "standard":
        return sp.Matrix(
            [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]
        )
    return sp.Matrix([[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d], [st * sa, ct * sa, ca, ca * d], [0, 0, 0, 1]])


def frames(table) -> list:
    """The frames base @ ^0T_i, i = 0..n (sympy matrices, simplified; computed once per table)."""
    sp = _sympy()
    t = _table(table)
    cached = t.__dict__.get("_frames")
    if cached is not None:
        return cached
    T = t.base
    out = [T]
    for j, qi in zip(t.joints, t.q):
        T = (T * link_transform(j, qi, t.convention)).applyfunc(lambda e: _tidy(sp.expand_trig(e)))
        out.append(T)
    t.__dict__["_frames"] = out
    return out


def _axes(t: SymTable, F: list) -> list:
    """The frame whose z axis is joint i's, i = 1..n: frame i-1 in the standard convention (the
    notes'), frame i in the modified one (Craig's, where Rz(theta_i) comes last)."""
    return F[:-1] if t.convention == "standard" else F[1:]


def fk(table, simplify: bool = True):
    """^0T_n (base and tool included) as a sympy Matrix in the joint variables and the table's symbols.

    Example (notes, chapter 3, the two-link arm):
        >>> T = fk({"joints": [{"type": "revolute", "a": "a1"}, {"type": "revolute", "a": "a2"}]})
        >>> shorthand(T[0, 3])
        'a1*c1 + a2*c12'
    """
    t = _table(table)
    T = frames(t)[-1] * t.tool
    return T.applyfunc(_tidy) if simplify else T


def jacobian(table, simplify: bool = True):
    """The geometric Jacobian [6 x n] of the tool origin in the base frame: rows [v; w]; column i is
    [z_{i-1} x (p - o_{i-1}); z_{i-1}] (revolute) or [z_{i-1}; 0] (prismatic) (notes, chapter 5)."""
    sp = _sympy()
    t = _table(table)
    F = frames(t)
    p = (F[-1] * t.tool)[:3, 3]
    cols = []
    for A, j in zip(_axes(t, F), t.joints):
        z, o = A[:3, 2], A[:3, 3]
        cols.append(z.cross(p - o).col_join(z) if j.type == "revolute" else z.col_join(sp.zeros(3, 1)))
    J = sp.Matrix.hstack(*cols)
    return J.applyfunc(_tidy) if simplify else J


def _rows(n: int, rows):
    if rows is None:
        return {2: [0, 1], 3: [0, 1, 2], 6: list(range(6))}.get(n)
    from .kinematics import task_rows

    return task_rows(rows)


def det(table, rows=None):
    """det of the square task Jacobian, simplified: rows (default: vx, vy for 2 joints; for 3 the
    position rows, or vx, vy, wz for a planar arm, whose vz, wx and wy rows are zero; all six for 6).
    The notes' two-link arm gives l1 l2 sin(theta2)."""
    sp = _sympy()
    t = _table(table)
    idx = _rows(t.n, rows)
    if idx is None or len(idx) != t.n:
        raise ManipError(f"det: give {t.n} task rows for a {t.n}-joint table (rows=...)")
    if t.n == 6 and idx == list(range(6)):
        D = _det_spherical_wrist(t)
        if D is not None:
            return _integral_floats(D)
    J = jacobian(t)
    if rows is None and t.n == 3 and all(e == 0 for e in J[2:5, :]):
        idx = [0, 1, 5]  # a planar arm: x, y and the angle in the plane
    return _integral_floats(sp.factor(sp.trigsimp(sp.simplify(J.extract(idx, list(range(t.n))).det()))))


def _integral_floats(expr):
    """1.0 * (1.0 d3 + 0.3) as 1 * (d3 + 0.3): floats that are whole numbers become integers."""
    sp = _sympy()
    return expr.xreplace({f: sp.Integer(int(f)) for f in expr.atoms(sp.Float) if float(f).is_integer()})


def _det_spherical_wrist(t: SymTable):
    """det J of a six-joint arm whose last three axes meet at the wrist centre w (the origin of frame
    4), or None: seconds instead of a symbolic 6 x 6 determinant that does not finish (the Puma's).

    Moving J's reference point from the tool to w multiplies it by [[I, -[p - w]x], [0, I]], whose
    determinant is 1. At w the wrist joints move no point, so J_w = [[A, 0], [B, C]] and
    det J = det A det C: the arm's position Jacobian at w times the wrist's axes (notes, chapter 5,
    kinematic decoupling)."""
    sp = _sympy()
    axes = _axes(t, frames(t))
    w = axes[4][:3, 3]  # on joint 5's axis: where the wrist axes meet, for a spherical wrist
    cols = []
    for A, j in zip(axes, t.joints):
        z, o = A[:3, 2], A[:3, 3]
        cols.append(z.cross(w - o).col_join(z) if j.type == "revolute" else z.col_join(sp.zeros(3, 1)))
    Jw = sp.Matrix.hstack(*cols)
    if any(sp.simplify(sp.expand_trig(e)) != 0 for e in Jw[:3, 3:]):
        return None  # not a spherical wrist
    # a table's decimal lengths become one positive symbol per magnitude, so that the algebra is
    # exact (0.15005 - 0.15005 cancels) and factors as the textbooks print it; then back to numbers
    floats = [f for f in Jw.atoms(sp.Float) if f != 0]
    k = {m: sp.Dummy(positive=True) for m in sorted({abs(f) for f in floats}, key=float)}
    exact = Jw.xreplace({f: k[abs(f)] if f > 0 else -k[abs(f)] for f in floats})

    def det3(M):
        return sp.factor(sp.trigsimp(sp.expand(sp.expand_trig(M.det()))))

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
    sp = _sympy()
    t = _table(table)
    revolute = {q for q, j in zip(t.q, t.joints) if j.type == "revolute"}
    out = []
    for f in sp.Mul.make_args(det(t, rows)):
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
            roots = sp.solveset(f, v, domain=sp.Interval.Lopen(-sp.pi, sp.pi) if v in revolute else sp.S.Reals)
        if isinstance(roots, sp.FiniteSet):
            found = ({v: r.evalf() if r.atoms(sp.Float) else r} for r in roots)
            out.extend(x for x in found if x not in out)
        else:
            out.append(sp.Eq(f, 0))
    return out


def _bodies(t: SymTable, bodies: str, F):
    """[(mass, com [3, world], inertia about the com [3x3, world]) per link]."""
    sp = _sympy()
    out = []
    for i, j in enumerate(t.joints, start=1):
        R, o = F[i][:3, :3], F[i][:3, 3]
        m = j.mass if (bodies == "table" and j.mass is not None) else sp.Symbol(f"m{i}", positive=True)
        if bodies == "point":
            out.append((m, o, sp.zeros(3, 3)))
        elif bodies == "rod":  # a uniform rod from o_{i-1} to o_i
            a, b = F[i - 1][:3, 3], o
            u = b - a
            L2 = (u.T * u)[0]
            out.append((m, (a + b) / 2, m / 12 * (L2 * sp.eye(3) - u * u.T)))
        elif bodies == "table":
            com = sp.Matrix(j.com or [0, 0, 0])
            I = sp.Matrix(3, 3, j.inertia) if j.inertia is not None else sp.zeros(3, 3)  # noqa: E741
            out.append((m, o + R * com, R * I * R.T))
        else:
            from .errors import OptionError

            raise OptionError("bodies", bodies, ("point", "rod", "table"))
    return out


def mass_matrix(table, bodies: str = "point"):
    """M(q) = sum over links of m J_v^T J_v + J_w^T I J_w (notes, chapter 6), simplified.

    Args:
        bodies: ``"point"`` (mass m_i at the origin of frame i, the notes' two-link model), ``"rod"``
            (a uniform rod from o_{i-1} to o_i) or ``"table"`` (the table's masses, centres of mass and
            inertias); masses not in the table are symbols m1, m2, ...
    """
    sp = _sympy()
    t = _table(table)
    F = frames(t)
    M = sp.zeros(t.n, t.n)
    for k, (m, c, I) in enumerate(_bodies(t, bodies, F)):  # noqa: E741
        Jv, Jw = _com_jacobian(t, F, k, c)
        M += m * Jv.T * Jv + Jw.T * I * Jw
    return M.applyfunc(_tidy)


def _com_jacobian(t, F, k, c):
    sp = _sympy()
    Jv, Jw = sp.zeros(3, t.n), sp.zeros(3, t.n)
    axes = _axes(t, F)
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
    sp = _sympy()
    t = _table(table)
    F = frames(t)
    M = mass_matrix(t, bodies)
    q = t.q
    qd = [sp.Symbol(f"{v.name}_dot", real=True) for v in q]
    qdd = [sp.Symbol(f"{v.name}_ddot", real=True) for v in q]
    P = -sum((m * (t.gravity.T * c)[0] for m, c, _ in _bodies(t, bodies, F)), sp.Integer(0))
    K = (sp.Matrix(qd).T * M * sp.Matrix(qd))[0] / 2
    L = K - P
    tau = []
    for k in range(t.n):
        dL_dqd = sp.diff(L, qd[k])
        ddt = sum(sp.diff(dL_dqd, q[i]) * qd[i] + sp.diff(dL_dqd, qd[i]) * qdd[i] for i in range(t.n))
        tau.append(_tidy(ddt - sp.diff(L, q[k])))
    G = sp.Matrix([_tidy(sp.diff(P, v)) for v in q])
    C = sp.zeros(t.n, t.n)
    for k in range(t.n):
        for j in range(t.n):
            C[k, j] = _tidy(sum(
                sp.Rational(1, 2) * (sp.diff(M[k, j], q[i]) + sp.diff(M[k, i], q[j]) - sp.diff(M[i, j], q[k])) * qd[i]
                for i in range(t.n)))  # fmt: skip
    return EquationsOfMotion(M, C, G, sp.Matrix(tau), q, qd, qdd)


def shorthand(expr) -> str:
    """The expression printed with the notes' shorthand: cos(theta1) -> c1, sin(theta1 + theta2) -> s12."""
    sp = _sympy()
    expr = sp.sympify(expr)
    subs = {}
    for f in expr.atoms(sp.cos, sp.sin):
        arg = f.args[0]
        terms = sp.Add.make_args(arg)
        idx = []
        for term in terms:
            m = re.fullmatch(r"theta(\d+)", str(term))
            if not m:
                break
            idx.append(m.group(1))
        else:
            subs[f] = sp.Symbol(("c" if isinstance(f, sp.cos) else "s") + "".join(sorted(idx, key=int)))
    return str(expr.xreplace(subs))


def to_numeric(table: SymTable, values: dict):
    """A numeric :class:`~manip.dh.DHTable` with the table's symbols replaced by ``values``
    {name: number} (for checks against Pinocchio)."""
    from .dh import DHJoint, DHTable

    sp = _sympy()
    sub = {sp.Symbol(k, real=True): v for k, v in values.items()}
    sub.update({sp.Symbol(k, positive=True): v for k, v in values.items()})

    def num(x):
        return None if x is None else float(sp.sympify(x).xreplace(sub))

    joints = []
    for j in table.joints:
        kw = {}
        if j.mass is not None:
            kw["mass"] = num(j.mass)
            kw["com"] = tuple(num(c) for c in (j.com or (0, 0, 0)))
            if j.inertia is not None:
                I = [num(x) for x in j.inertia]  # noqa: E741
                kw["inertia"] = (tuple(I[0:3]), tuple(I[3:6]), tuple(I[6:9]))
        joints.append(DHJoint(j.type, a=num(j.a), alpha=num(j.alpha), d=num(j.d), theta=num(j.theta), **kw))
    g = tuple(num(x) for x in table.gravity)
    return DHTable(tuple(joints), convention=table.convention, gravity=g, inertia_check="psd")


__all__ = [
    "SymTable", "from_dict", "load", "from_table", "fk", "frames", "jacobian", "det", "manipulability",
    "singularities", "mass_matrix", "equations_of_motion", "EquationsOfMotion", "shorthand", "to_numeric",
]  # fmt: skip
