"""CSV files of named columns for ``manip calibrate`` and ``manip identify`` (private): a header line
of column names, then one row of numbers per sample; ``#`` starts a comment line. Every problem is a
FileError naming the file, the line and the column: not UTF-8, no header, a name the command does not
take, a row with the wrong number of columns, a value that is not a number, NaN or infinity."""

from __future__ import annotations

import math

import numpy as np

from .._util.io import read_input
from ..errors import FileError

MAX_CSV_BYTES = 64 << 20  #: a measurement or sample file [bytes]
MAX_CSV_ROWS = 100_000  #: its rows


def read_columns(path: str, what: str, layouts: list[list[str]]) -> tuple[list[str], np.ndarray]:
    """(the header, the numbers [N, columns]) of a CSV whose header is one of ``layouts`` (the column
    names in order); ``what`` names the input in every error."""
    raw = read_input(path, what, MAX_CSV_BYTES)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileError(f"{what} {path}: not UTF-8 text (byte {exc.start})", path=path) from None
    lines = [
        (k + 1, ln.strip()) for k, ln in enumerate(text.splitlines()) if ln.strip() and not ln.lstrip().startswith("#")
    ]
    shown = " or ".join(",".join(layout) for layout in layouts)
    if not lines:
        raise FileError(f"{what} {path}: empty (expected a header line {shown}, then rows of numbers)", path=path)
    header = [c.strip() for c in lines[0][1].split(",")]
    if header not in layouts:
        raise FileError(
            f"{what} {path}: line {lines[0][0]}: header {','.join(header)[:120]!r}: expected {shown[:400]}", path=path
        )
    if len(lines) - 1 > MAX_CSV_ROWS:
        raise FileError(f"{what} {path}: {len(lines) - 1} rows: at most {MAX_CSV_ROWS}", path=path)
    data = np.empty((len(lines) - 1, len(header)))
    for r, (number, line) in enumerate(lines[1:]):
        cells = line.split(",")
        if len(cells) != len(header):
            raise FileError(
                f"{what} {path}: line {number}: {len(cells)} columns, expected {len(header)} ({','.join(header)})",
                path=path,
            )
        for c, cell in enumerate(cells):
            try:
                x = float(cell)
            except ValueError:
                raise FileError(
                    f"{what} {path}: line {number}, column {header[c]}: {cell.strip()[:40]!r} is not a number",
                    path=path,
                ) from None
            if not math.isfinite(x):
                raise FileError(
                    f"{what} {path}: line {number}, column {header[c]}: {x} (expected a finite number)", path=path
                )
            data[r, c] = x
    return header, data


def write_columns(
    header: list[str], data: np.ndarray, comments: tuple[str, ...] = (), digits: int | None = None
) -> str:
    """The CSV text of ``data`` [N, columns] under ``header``, comment lines first: exact floats (repr),
    or ``digits`` significant digits."""
    lines = [f"# {c}" for c in comments] + [",".join(header)]
    cell = repr if digits is None else (lambda x: f"{x:.{digits}g}")
    lines += [",".join(cell(float(x)) for x in row) for row in data]
    return "\n".join(lines) + "\n"
