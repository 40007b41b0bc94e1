"""Plain-text report helpers for the CLI and the demo: sections, aligned tables, matrices, and joint
values with the unit of each joint's type.

One rounding rule for every number printed (:func:`num`): fixed decimals, half away from zero, of the
number's value to 12 significant digits, and never a ``-0.0``. The same -0.15005 then prints alike
wherever it comes from (FK's -0.15005000000000002 and -0.15004999999999999 both print -0.1501: the
float's own binary value, which :func:`round` and ``format`` use, tips them apart), and a value that
rounds to zero prints 0.0000.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from decimal import ROUND_HALF_UP, Decimal

import numpy as np

#: significant digits a printed number keeps before its rounding to the decimals asked for: the
#: last bits of a float, which differ between two computations of the same value, do not tip it
SIGNIFICANT = 12


def num(x: float, digits: int = 4) -> str:
    """``x`` with ``digits`` fixed decimals (see the module doc): no "-0.000", -0.15005 -> -0.1501."""
    x = float(x)
    if not math.isfinite(x):
        return f"{x}"  # nan, inf, -inf
    if abs(x) >= 1e15:  # past float's exact decimals anyway: 6 significant digits, 1e+308 not 309 of them
        return f"{x:.6g}"
    d = Decimal(f"{x:.{SIGNIFICANT}g}").quantize(Decimal(1).scaleb(-digits), rounding=ROUND_HALF_UP)
    return f"{abs(d) if d == 0 else d:.{digits}f}"


def short(x: float, digits: int = 6) -> str:
    """:func:`num` without trailing zeros (one decimal kept): 0.44905, 0.0, -180.0."""
    text = num(x, digits)
    if "." not in text or not math.isfinite(float(x)):
        return text
    text = text.rstrip("0")
    return text + "0" if text.endswith(".") else text


def vector(values: Iterable[float], digits: int = 6) -> str:
    """A list of numbers as ``[0.44905, 0.0, 0.715497]`` (:func:`short`: no -0.0)."""
    return "[" + ", ".join(short(x, digits) for x in np.asarray(values, dtype=float).ravel()) + "]"


def joint_values(q, prismatic, angles: str = "deg", digits: int = 1, metre_digits: int = 4, width: int = 0) -> str:
    """Joint values with the unit of each joint's type: revolute ones in ``angles`` ("deg" or "rad",
    ``digits`` decimals), prismatic ones (``prismatic``: a bool mask, :attr:`manip.Robot.prismatic`)
    in m (``metre_digits``). One unit: ``[0.0, 45.0] deg``; mixed, each run of one unit ends with
    it: ``[41.9, 32.7 deg, 0.0269, 0.0229 m]``. A q whose size is not the mask's (several
    coordinates per joint: quaternions, cos/sin) is printed as it is, "(rad and m)". ``width``: each
    value right-aligned to that many characters (the rows of a table)."""
    q = np.asarray(q, dtype=float).ravel()
    mask = np.asarray(prismatic, dtype=bool).ravel()
    if angles not in ("deg", "rad"):
        raise ValueError(f"joint_values: angles = {angles!r}: expected 'deg' or 'rad'")
    if len(mask) != len(q):
        return vector(q, max(digits, metre_digits)) + " (rad and m)"
    shown = [
        short(x, metre_digits) if p else short(math.degrees(x) if angles == "deg" else x, digits)
        for x, p in zip(q, mask)
    ]
    shown = [v.rjust(width) for v in shown]
    units = ["m" if p else angles for p in mask]
    if len(set(units)) <= 1:
        return "[" + ", ".join(shown) + "]" + (f" {units[0]}" if units else "")
    cells = [
        f"{v} {u}" if k + 1 == len(units) or units[k + 1] != u else v for k, (v, u) in enumerate(zip(shown, units))
    ]
    return "[" + ", ".join(cells) + "]"


def peaks(err, prismatic) -> tuple[float | None, float | None]:
    """(largest |err| over the revolute joints [deg], over the prismatic ones [mm]) of errors [..., nv]
    in rad and m; None for a kind the robot has not (``prismatic``: the bool mask of the joints)."""
    e = np.abs(np.asarray(err, dtype=float)).reshape(-1, len(prismatic))
    mask = np.asarray(prismatic, dtype=bool)
    deg = float(np.degrees(e[:, ~mask].max())) if (~mask).any() and len(e) else None
    mm = float(1e3 * e[:, mask].max()) if mask.any() and len(e) else None
    return deg, mm


def peak_text(err, prismatic, digits: int = 4) -> str:
    """:func:`peaks` as text: ``0.0653 deg``, or ``0.0653 deg (revolute), 0.0012 mm (prismatic)``."""
    deg, mm = peaks(err, prismatic)
    if deg is not None and mm is not None:
        return f"{num(deg, digits)} deg (revolute joints), {num(mm, digits)} mm (prismatic)"
    return f"{num(deg, digits)} deg" if deg is not None else f"{num(mm or 0.0, digits)} mm"


def section(title: str) -> str:
    return f"\n{title}\n{'=' * len(title)}"


def matrix(M, digits: int = 3, indent: str = "  ") -> str:
    """A matrix (or vector) with aligned columns and fixed decimals."""
    A = np.atleast_2d(np.asarray(M, dtype=float))
    cells = [[num(x, digits) for x in row] for row in A]
    width = max(len(c) for row in cells for c in row)
    return "\n".join(indent + "[" + "  ".join(c.rjust(width) for c in row) + "]" for row in cells)


def table(headers: Sequence[str], rows: Iterable[Sequence], indent: str = "  ") -> str:
    """Rows under headers, each column as wide as its widest cell; numbers right-aligned."""
    rows = [[_cell(c) for c in r] for r in rows]
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(headers)]
    numeric = [bool(rows) and all(_numeric(r[i]) for r in rows) for i in range(len(headers))]
    line = indent + "  ".join(h.rjust(w) if n else h.ljust(w) for h, w, n in zip(headers, widths, numeric))
    rule = indent + "  ".join("-" * w for w in widths)
    body = [indent + "  ".join(c.rjust(w) if _numeric(c) else c.ljust(w) for c, w in zip(r, widths)) for r in rows]
    return "\n".join(text.rstrip() for text in [line, rule, *body])  # no trailing blanks after a text column


def _cell(c) -> str:
    if isinstance(c, float):
        return f"{c + 0.0:.4g}"  # + 0.0: no "-0"
    return str(c)


def _numeric(s: str) -> bool:
    try:
        float(s.split()[0])
    except (ValueError, IndexError):
        return False
    return True
