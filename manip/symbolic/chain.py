"""The chain of link transforms of a symbolic table: its frames, ^0T_n and the geometric Jacobian
(notes, chapters 3 and 5)."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from tqdm import tqdm

from .table import SymJoint, SymTable, as_table, shorthand, sympy_module  # noqa: F401 - shorthand: the doctest

_BARS: list[Any] = []  # the bars of the progress() blocks running: each simplified entry advances them


@contextmanager
def progress(desc: str, file: Any = None, disable: bool | None = None, delay: float = 1.0) -> Iterator[Any]:
    """Show the progress of the derivations run in the block: a bar on ``file`` (default stderr)
    counting the simplified entries, with the step it is at ("frame 3 of 6", "C row 2 of 6"); shown
    after ``delay`` seconds, on a terminal unless ``disable`` is False. A six-row --eom takes minutes.

    Example:
        >>> import io
        >>> out = io.StringIO()
        >>> with progress("fk", file=out, disable=False, delay=0.0):
        ...     _ = fk({"joints": [{"type": "revolute", "a": "a1"}]})
        >>> "entries" in out.getvalue()
        True
    """
    bar = tqdm(desc=desc, unit=" entries", file=file or sys.stderr, disable=disable, delay=delay, leave=False)
    _BARS.append(bar)
    try:
        yield bar
    finally:
        _BARS.remove(bar)
        bar.close()


def step(text: str) -> None:
    """Name the step the derivations are at on the progress bars (see :func:`progress`)."""
    for bar in _BARS:
        bar.set_postfix_str(text, refresh=False)


def tidy(e):
    """An expression expanded, then fully simplified when small (the notes' examples print as the
    notes do); a large expression is left expanded, as simplify() costs seconds on it."""
    sympy = sympy_module()
    ex = sympy.expand(e)
    out = sympy.simplify(ex) if sympy.count_ops(ex) <= 60 else ex
    for bar in _BARS:
        bar.update(1)
    return out


def link_transform(joint: SymJoint, qi, convention: str):
    """^{i-1}T_i of a row: Rz(theta) Tz(d) Tx(a) Rx(alpha) (standard) or Rx(alpha) Tx(a) Rz(theta) Tz(d)."""
    sympy = sympy_module()
    theta = joint.theta + qi if joint.type == "revolute" else joint.theta
    d = joint.d + qi if joint.type == "prismatic" else joint.d
    ct, st, ca, sa = sympy.cos(theta), sympy.sin(theta), sympy.cos(joint.alpha), sympy.sin(joint.alpha)
    a = joint.a
    if convention == "standard":
        return sympy.Matrix(
            [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]
        )
    return sympy.Matrix(
        [[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d], [st * sa, ct * sa, ca, ca * d], [0, 0, 0, 1]]
    )


def frames(table) -> list:
    """The frames base @ ^0T_i, i = 0..n (sympy matrices, simplified; computed once per table)."""
    sympy = sympy_module()
    t = as_table(table)
    if t.frames is not None:
        return t.frames
    T = t.base
    out = [T]
    for i, (j, qi) in enumerate(zip(t.joints, t.q), start=1):
        step(f"frame {i} of {t.n}")
        T = (T * link_transform(j, qi, t.convention)).applyfunc(lambda e: tidy(sympy.expand_trig(e)))
        out.append(T)
    t.frames = out
    return out


def joint_axes(t: SymTable, F: list) -> list:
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
    t = as_table(table)
    T = frames(t)[-1] * t.tool
    return T.applyfunc(tidy) if simplify else T


def jacobian(table, simplify: bool = True):
    """The geometric Jacobian [6 x n] of the tool origin in the base frame: rows [v; w]; column i is
    [z_{i-1} x (p - o_{i-1}); z_{i-1}] (revolute) or [z_{i-1}; 0] (prismatic) (notes, chapter 5)."""
    sympy = sympy_module()
    t = as_table(table)
    F = frames(t)
    p = (F[-1] * t.tool)[:3, 3]
    cols = []
    for A, j in zip(joint_axes(t, F), t.joints):
        z, o = A[:3, 2], A[:3, 3]
        cols.append(z.cross(p - o).col_join(z) if j.type == "revolute" else z.col_join(sympy.zeros(3, 1)))
    J = sympy.Matrix.hstack(*cols)
    step("the Jacobian's entries")
    return J.applyfunc(tidy) if simplify else J
