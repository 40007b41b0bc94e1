"""Symbolic DH tables: the DH file format with names for parameters, read into sympy; the notes'
shorthand (c1, s12) for printing."""

from __future__ import annotations

import math
import re
import unicodedata
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..dh import file as dhfile
from ..dh.table import DHJoint, DHTable
from ..errors import ArgumentTypeError, DHTableError, MissingDependency


def sympy_module():
    """The sympy module, imported on first use (the optional ``symbolic`` extra).

    Raises:
        MissingDependency: sympy is not installed (the message says how to install it).
    """
    try:
        import sympy
    except ImportError:  # pragma: no cover - an optional extra
        raise MissingDependency(
            "symbolic derivations need sympy: pip install 'manip[symbolic]' (or pip install sympy)", package="sympy"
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
    #: the frames base @ ^0T_i, computed once by :func:`manip.symbolic.frames` (None until then)
    frames: list | None = field(default=None, compare=False, repr=False)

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


MAX_EXPR = 200  # characters of one symbolic entry
MAX_POWER = 12  # the largest integer exponent
#: the largest degree of an entry in its symbols, powers of powers multiplied ((x**12)**12 is x**144)
MAX_DEGREE = 24
#: the largest size of an entry's numbers [bits] (about the float range, 1.8e308), bounded as it is parsed
MAX_BITS = 1024
#: rows of a symbolic table: its derivations grow with the rows (six rows: --eom takes minutes)
MAX_SYMBOLIC_ROWS = 12
_NUMBER = r"[0-9]+\.?[0-9]*(?:[eE][-+]?[0-9]+)?|\.[0-9]+(?:[eE][-+]?[0-9]+)?"
_TOKEN = re.compile(rf"\s*(?:({_NUMBER})|([A-Za-z_][A-Za-z0-9_]*)|(\*\*|[-+*/^()]))", re.ASCII)
_FUNCTIONS = ("sin", "cos")


def parse_expr(text: str, row, field: str):
    """A symbolic entry as sympy, without evaluating arbitrary arithmetic: numbers, names (symbols),
    pi, + - * /, parentheses, integer powers up to 12 (``**`` or ``^``), sin and cos; at most 200
    characters. Each sub-expression's degree in its symbols and the size of its numbers are bounded
    as it is parsed, before sympy builds it: powers of powers multiply (``(((x**12)**12)**12)**12``
    is x**20736, ``((2**12)**12)**12`` is 2**1728), so an entry of degree over :data:`MAX_DEGREE`
    or with numbers over :data:`MAX_BITS` bits is refused, as are numbers outside the float range
    (``1e-999999999``), digits that are not ASCII (a full-width ``１``) and a division by zero.

    Raises:
        DHTableError: naming the row and the field.
    """
    sympy = sympy_module()
    if len(text) > MAX_EXPR:
        raise DHTableError(row, field, text, f"a symbolic entry of more than {MAX_EXPR} characters")
    parser = _Parser(sympy, _tokens(text, row, field), text, row, field)
    if not parser.tokens:
        raise parser.error("an empty expression")
    out = parser.expr(0).value
    if parser.at != len(parser.tokens):
        raise parser.error(f"unexpected {parser.tokens[parser.at][1]!r} after a complete expression")
    return out


def _tokens(text: str, row, field: str) -> list[tuple[str, str]]:
    """The (kind, text) tokens of an entry: ``num``, ``name`` or ``op``."""
    tokens, pos = [], 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            if text[pos:].strip() == "":
                break
            bad = text[pos:].lstrip()[:1]
            what = f" ({unicodedata.name(bad, f'U+{ord(bad):04X}')}: not ASCII)" if bad and not bad.isascii() else ""
            raise DHTableError(
                row,
                field,
                text,
                f"unexpected {text[pos : pos + 10].strip()!r}{what}: use ASCII numbers and names, + - * /, "
                f"powers up to {MAX_POWER}, pi, sin, cos",
            )
        tokens.append(m.group(1) and ("num", m.group(1)) or m.group(2) and ("name", m.group(2)) or ("op", m.group(3)))
        pos = m.end()
    return tokens


@dataclass(frozen=True)
class _Node:
    """A parsed sub-expression: its sympy value, a bound on its degree in its symbols and a bound on
    the size of its numbers [bits] (both found before sympy builds the next step)."""

    value: Any
    degree: int
    bits: int


class _Parser:
    """Recursive descent over the tokens of one entry, building the sympy expression:

    expr = term {(+ | -) term};  term = factor {(* | /) factor}
    factor = (+ | -) factor | atom [(** | ^) [-] integer]
    atom = number | pi | name | sin(expr) | cos(expr) | (expr)

    Bounds: a sum has the larger degree of its terms (and a bit more in its numbers), a product or
    a quotient the sum of its factors', a power n times its base's; each is checked against
    :data:`MAX_DEGREE` and :data:`MAX_BITS` before the operation runs.
    """

    def __init__(self, sympy, tokens: list[tuple[str, str]], text: str, row, field: str):
        self.sympy, self.tokens, self.text, self.row, self.field = sympy, tokens, text, row, field
        self.at = 0  # the next token

    def error(self, reason: str) -> DHTableError:
        return DHTableError(self.row, self.field, self.text, reason)

    def bounded(self, degree: int, bits: int) -> tuple[int, int]:
        """(degree, bits) when within the bounds, else the error saying which is too large."""
        if degree > MAX_DEGREE:
            raise self.error(
                f"an expression of degree {degree} in its symbols (at most {MAX_DEGREE}; powers of powers multiply)"
            )
        if bits > MAX_BITS:
            raise self.error(f"numbers of more than {MAX_BITS} bits (about 1e308; powers of powers multiply)")
        return degree, bits

    def peek(self):
        return self.tokens[self.at] if self.at < len(self.tokens) else (None, None)

    def take(self, kind=None, value=None):
        tok = self.peek()
        if tok[0] is None or (kind and tok[0] != kind) or (value and tok[1] != value):
            raise self.error(f"incomplete or malformed expression at token {self.at + 1}")
        self.at += 1
        return tok

    def expr(self, depth: int) -> _Node:
        if depth > 20:
            raise self.error("nested too deeply")
        out = self.term(depth)
        while self.peek() in (("op", "+"), ("op", "-")):
            plus = self.take()[1] == "+"
            rhs = self.term(depth)
            degree, bits = self.bounded(max(out.degree, rhs.degree), max(out.bits, rhs.bits) + 1)
            out = _Node(out.value + rhs.value if plus else out.value - rhs.value, degree, bits)
        return out

    def term(self, depth: int) -> _Node:
        out = self.factor(depth)
        while self.peek() in (("op", "*"), ("op", "/")):
            op = self.take()[1]
            rhs = self.factor(depth)
            if op == "/" and rhs.value == 0:
                raise self.error("a division by zero")
            degree, bits = self.bounded(out.degree + rhs.degree, out.bits + rhs.bits)
            out = _Node(out.value * rhs.value if op == "*" else out.value / rhs.value, degree, bits)
        return out

    def factor(self, depth: int) -> _Node:
        if self.peek() in (("op", "+"), ("op", "-")):
            plus = self.take()[1] == "+"
            inner = self.factor(depth)
            return inner if plus else _Node(-inner.value, inner.degree, inner.bits)
        base = self.atom(depth)
        if self.peek() in (("op", "**"), ("op", "^")):
            self.take()
            sign = -1 if self.peek() == ("op", "-") and self.take() else 1
            kind, value = self.take("num")
            if not value.isdigit() or int(value) > MAX_POWER:
                raise self.error(f"only integer powers up to {MAX_POWER}")
            if base.value == 0 and sign < 0:
                raise self.error("a division by zero")
            n = int(value)
            degree, bits = self.bounded(base.degree * n, base.bits * n)
            base = _Node(base.value ** (sign * n), degree, bits)
        return base

    def atom(self, depth: int) -> _Node:
        sympy = self.sympy
        kind, value = self.take()
        if kind == "num":
            return self.number(value)
        if kind == "name":
            if value == "pi":
                return _Node(sympy.pi, 0, 2)
            if value in _FUNCTIONS and self.peek() == ("op", "("):
                self.take()
                inner = self.expr(depth + 1)
                self.take("op", ")")
                return _Node(getattr(sympy, value)(inner.value), 1, 1)  # bounded by 1, of degree 1 at most
            return _Node(sympy.Symbol(value, real=True), 1, 0)
        if (kind, value) == ("op", "("):
            inner = self.expr(depth + 1)
            self.take("op", ")")
            return inner
        raise self.error(f"unexpected {value!r}")

    def number(self, text: str) -> _Node:
        """A number token: an exact integer, or a float within the float range (not 1e-999999999)."""
        if "." not in text and "e" not in text.lower():
            n = int(text)
            return _Node(self.sympy.Integer(n), 0, self.bounded(0, n.bit_length())[1])
        x = float(text)
        mantissa = re.split("[eE]", text)[0]
        if not math.isfinite(x) or (x == 0.0 and mantissa.strip("0.") != ""):
            raise self.error(f"{text}: a number outside the float range (1e-308 to 1e308)")
        bits = 1 if x == 0.0 else max(1, abs(math.frexp(x)[1]))
        return _Node(self.sympy.Float(text), 0, self.bounded(0, bits)[1])


def _value(x, row, field, scale=None):
    """A number or a name / small expression -> sympy; numbers are scaled by ``scale`` (exactly)."""
    sympy = sympy_module()
    if isinstance(x, bool) or x is None:
        raise DHTableError(row, field, x, "expected a number or a symbol name")
    if isinstance(x, (int, float)):
        v = sympy.nsimplify(x) if float(x).is_integer() or scale is not None else sympy.Float(x)
        return v * scale if scale is not None else v
    if isinstance(x, str):
        return parse_expr(x, row, field)  # an expression is in the file's units as written (not scaled)
    raise DHTableError(row, field, x, "expected a number or a symbol name")


#: names of sympy's constants as they print (a parameter so named could not be told from them)
_CONSTANTS = frozenset({"I", "E", "oo", "zoo", "nan", "sin", "cos"})


def _reserved(name: str, row, field: str, prismatic: frozenset) -> str | None:
    """Why ``name`` may not name a parameter of row ``row``'s ``field`` (None: it may). Reserved are the
    symbols manip makes itself, which a parameter of the same name would silently become: the joint
    variables (theta<k> of any row, d<k> of a prismatic row k: ``prismatic`` holds those k), the
    printed shorthand c<k...> / s<k...> of cos / sin(theta...) (:func:`shorthand`), the velocity and
    acceleration symbols <name>_dot / <name>_ddot and the link masses m<k> of
    :func:`~manip.symbolic.equations_of_motion` (m<k> is row k's ``mass`` only), the gravity
    symbol g (``gravity`` only) and the names of sympy's constants and functions."""
    if m := re.fullmatch(r"theta(\d+)", name):
        return f"theta{m.group(1)} is the name of joint {m.group(1)}'s angle variable"
    if (m := re.fullmatch(r"d(\d+)", name)) and int(m.group(1)) in prismatic:
        return f"{name} is the variable of prismatic joint {m.group(1)}"
    if m := re.fullmatch(r"([cs])(\d+)", name):
        fn = "cos" if m.group(1) == "c" else "sin"
        return f"{name} is the printed shorthand of {fn}(theta{'+theta'.join(m.group(2))})"
    if re.fullmatch(r"\w+_d?dot", name):
        return f"{name} reads as a joint velocity or acceleration of equations_of_motion"
    if (m := re.fullmatch(r"m(\d+)", name)) and (field != "mass" or int(m.group(1)) != row):
        return f"{name} is the symbol of link {m.group(1)}'s mass (row {m.group(1)}'s mass only)"
    if name == "g" and field != "gravity":
        return "g is the gravity symbol"
    if name in _CONSTANTS:
        return f"{name} prints as sympy's {name}"
    return None


def _check_names(expr, row, field: str, text, prismatic: frozenset) -> None:
    """DHTableError naming the row and the field when ``expr`` uses a reserved name (:func:`_reserved`)."""
    for sym in sorted(getattr(expr, "free_symbols", ()), key=str):
        why = _reserved(str(sym), row, field, prismatic)
        if why is not None:
            raise DHTableError(row, field, text, f"{why}: reserved, name the parameter otherwise")


def _placeholders(d):
    """The table with each symbolic entry (a string) replaced by a number that passes the numeric
    checks, so that the one DH validator (:func:`manip.dhfile.table_from_dict`) checks the structure,
    units, keys, numbers and limits of a symbolic table too."""
    if not isinstance(d, dict):
        return d
    out = dict(d)
    if isinstance(d.get("gravity"), list):
        out["gravity"] = [0.0 if isinstance(x, str) else x for x in d["gravity"]]
    if isinstance(d.get("joints"), list):
        rows = []
        for r in d["joints"]:
            if not isinstance(r, dict):
                rows.append(r)
                continue
            r = dict(r)
            for f in ("a", "alpha", "d", "theta"):
                if isinstance(r.get(f), str):
                    r[f] = 0.1 if f in ("a", "d") else 0.0
            if isinstance(r.get("mass"), str):
                r["mass"] = 1.0
            if isinstance(r.get("com"), list):
                r["com"] = [0.0 if isinstance(c, str) else c for c in r["com"]]
            if isinstance(r.get("inertia"), dict) and any(isinstance(v, str) for v in r["inertia"].values()):
                r["inertia"] = {k: 0.0 for k in r["inertia"]}
            rows.append(r)
        out["joints"] = rows
    return out


def from_dict(d: dict) -> SymTable:
    """A symbolic table from the DH file format (see the module doc); names become symbols.

    The table is first checked by the DH format's one validator (:func:`manip.dhfile.table_from_dict`)
    with its symbolic entries standing in as numbers: unknown keys, units, types, shapes, negative
    masses or NaN are refused as for a numeric table; then each symbolic entry is parsed by
    :func:`parse_expr`.
    """
    sympy = sympy_module()
    rows = d.get("joints") if isinstance(d, dict) else None
    if isinstance(rows, list) and len(rows) > MAX_SYMBOLIC_ROWS:  # before any row is read
        raise DHTableError(None, "joints", f"{len(rows)} rows", f"at most {MAX_SYMBOLIC_ROWS} rows in a symbolic table")
    dhfile.table_from_dict(_placeholders(d))
    units = d.get("units") or {}
    deg = sympy.pi / 180 if units.get("angle") == "deg" else None
    mm = sympy.Rational(1, 1000) if units.get("length") == "mm" else None
    convention = d.get("convention", "standard")
    if convention not in ("standard", "modified"):
        raise DHTableError(None, "convention", convention, "expected standard or modified")
    joints, q = [], []
    rows = d["joints"]
    prismatic = frozenset(
        i for i, r in enumerate(rows, start=1) if isinstance(r, dict) and r.get("type") == "prismatic"
    )

    def value(x, i, f, scale=None):  # a parsed entry whose names are not manip's own (reserved)
        out = _value(x, i, f, scale)
        _check_names(out, i, f, x, prismatic)
        return out

    for i, r in enumerate(rows, start=1):
        if not isinstance(r, dict) or r.get("type") not in ("revolute", "prismatic"):
            raise DHTableError(i, "type", r.get("type") if isinstance(r, dict) else r, "expected revolute or prismatic")
        vals = {
            f: value(r.get(f, 0), i, f, deg if f in ("alpha", "theta") else mm) for f in ("a", "alpha", "d", "theta")
        }
        mass = value(r["mass"], i, "mass") if r.get("mass") is not None else None
        com = [value(c, i, "com", mm) for c in r["com"]] if r.get("com") is not None else None
        inertia = None
        if isinstance(r.get("inertia"), dict):
            v = {
                k: value(r["inertia"].get(k, 0), i, f"inertia.{k}") for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
            }
            inertia = [v["ixx"], v["ixy"], v["ixz"], v["ixy"], v["iyy"], v["iyz"], v["ixz"], v["iyz"], v["izz"]]
        joints.append(SymJoint(r["type"], mass=mass, com=com, inertia=inertia, **vals))
        q.append(sympy.Symbol(f"theta{i}" if r["type"] == "revolute" else f"d{i}", real=True))
    g = d.get("gravity", [0, 0, "-g"])
    gravity = sympy.Matrix([value(x, None, "gravity") for x in g])
    poses = []
    for key in ("base", "tool"):  # numeric poses, read as in the DH file format, made exact where they are
        if d.get(key) is None:
            poses.append(sympy.eye(4))
            continue
        L, A = dhfile.units(units or None)
        T = dhfile.read_pose(d[key], key, L, A)
        assert T is not None  # d[key] is not None
        poses.append(sympy.Matrix(4, 4, [sympy.nsimplify(x, tolerance=1e-12, rational=True) for x in T.ravel()]))
    return SymTable(joints, convention, q, gravity, poses[0], poses[1])


def load(path: str | Path) -> SymTable:
    """Read a DH YAML file whose parameters may be names (see :func:`from_dict`)."""
    return from_dict(dhfile.read_yaml(path))


def from_table(table) -> SymTable:
    """A numeric :class:`~manip.dh.DHTable` as a symbolic table (numbers kept as floats)."""
    d = table.to_dict()
    for key in ("base", "tool"):
        d.pop(key, None)
    sym = from_dict(d)
    sympy = sympy_module()
    sym.base, sym.tool = sympy.Matrix(table.base), sympy.Matrix(table.tool)
    return sym


def as_table(t) -> SymTable:
    """The symbolic table of ``t``: a SymTable itself, a numeric :class:`~manip.dh.DHTable`, a mapping
    in the DH file format or the path of a DH file (every function of :mod:`manip.symbolic` takes these)."""
    if isinstance(t, SymTable):
        return t
    if isinstance(t, DHTable):
        return from_table(t)
    if isinstance(t, dict):
        return from_dict(t)
    if isinstance(t, (str, Path)):
        return load(t)
    raise ArgumentTypeError("table", "a symbolic table, a DHTable, a mapping or a path", type(t).__name__)


def shorthand(expr) -> str:
    """The expression printed with the notes' shorthand: cos(theta1) -> c1, sin(theta1 + theta2) -> s12."""
    sympy = sympy_module()
    expr = sympy.sympify(expr)
    subs = {}
    for f in expr.atoms(sympy.cos, sympy.sin):
        arg = f.args[0]
        terms = sympy.Add.make_args(arg)
        idx = []
        for term in terms:
            m = re.fullmatch(r"theta(\d+)", str(term))
            if not m:
                break
            idx.append(m.group(1))
        else:
            subs[f] = sympy.Symbol(("c" if isinstance(f, sympy.cos) else "s") + "".join(sorted(idx, key=int)))
    return str(expr.xreplace(subs))


def to_numeric(table: SymTable, values: dict):
    """A numeric :class:`~manip.dh.DHTable` with the table's symbols replaced by ``values``
    {name: number} (for checks against Pinocchio)."""
    sympy = sympy_module()
    sub = {sympy.Symbol(k, real=True): v for k, v in values.items()}
    sub.update({sympy.Symbol(k, positive=True): v for k, v in values.items()})

    def num(x):
        return None if x is None else float(sympy.sympify(x).xreplace(sub))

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
