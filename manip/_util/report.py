"""Plain-text report helpers for the CLI and the demo: sections, aligned tables, matrices."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np


def num(x: float, digits: int = 4) -> str:
    """Fixed decimals without a "-0.000"."""
    return f"{round(float(x), digits) + 0.0:.{digits}f}"


def section(title: str) -> str:
    return f"\n{title}\n{'=' * len(title)}"


def matrix(M, digits: int = 3, indent: str = "  ") -> str:
    """A matrix (or vector) with aligned columns and fixed decimals."""
    A = np.atleast_2d(np.asarray(M, dtype=float))
    A = np.where(np.abs(A) < 0.5 * 10.0**-digits, 0.0, A)  # no "-0.000"
    cells = [[f"{x:.{digits}f}" for x in row] for row in A]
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
    return "\n".join([line, rule, *body])


def _cell(c) -> str:
    if isinstance(c, float):
        return f"{c:.4g}"
    return str(c)


def _numeric(s: str) -> bool:
    try:
        float(s.split()[0])
    except (ValueError, IndexError):
        return False
    return True
