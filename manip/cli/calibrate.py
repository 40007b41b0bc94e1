"""``manip calibrate``: the kinematic calibration of a DH table from measured tool poses or positions
(:func:`manip.dh.calibrate.calibrate`); writes the calibrated DH file, a residual plot beside it and,
with --urdf, the URDF. A sub-command module of :mod:`manip.cli`.

The measurement file (CSV; ``#`` starts a comment line) has a header line, then one row per
measurement::

    q1,...,qn,x,y,z                  positions only (a laser tracker)
    q1,...,qn,x,y,z,qw,qx,qy,qz      full poses: the tool's orientation as a unit quaternion (w first)

q in rad (revolute) or m (prismatic), within the joint limits; x, y, z [m] the tool point in the
world (base) frame of the table; the quaternion is normalised (refused when its norm is not within
1e-3 of 1).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

import numpy as np

from .._util.io import OutputSet, check_target
from ..errors import ArgumentError, FileError
from .csvdata import read_columns

QUATERNION = ["qw", "qx", "qy", "qz"]


def add_parser(sub) -> argparse.ArgumentParser:
    """The sub-command's parser, added to ``sub`` (registered in :data:`manip.cli.app.COMMANDS`)."""
    p = sub.add_parser(
        "calibrate",
        help="kinematic calibration: a DH table's errors, base and tool from measured tool poses",
        description="Estimate the DH parameter errors (a, alpha, d, theta of every row) and the base and "
        "tool transforms of TABLE from MEASUREMENTS.csv (header q1..qn,x,y,z[,qw,qx,qy,qz]: q [rad or m], "
        "the tool position [m] in the world and, optionally, its orientation as a unit quaternion; "
        "positions only without it) by Levenberg-Marquardt. Parallel consecutive axes take Hayati's "
        "parameter beta; parameters the measurements cannot see are kept nominal and listed. Writes the "
        "calibrated DH file, OUT_residuals.png beside it (the error of each measurement before and after) "
        "and, with --urdf, the URDF.",
    )
    p.add_argument("table", metavar="TABLE", help="a DH file, or a bundled table's name (e.g. puma560)")
    p.add_argument("measurements", metavar="MEASUREMENTS.csv")
    p.add_argument("-o", "--output", required=True, metavar="OUT.dh.yaml", help="the calibrated DH file")
    p.add_argument("--urdf", metavar="OUT.urdf", help="also write the calibrated robot as a URDF")
    p.add_argument(
        "--rotation-weight",
        type=float,
        default=1.0,
        metavar="M_PER_RAD",
        help="weight of a rotation residual [m/rad] against a position residual: the measuring system's "
        "position noise / its rotation noise (default 1: 1 mrad counts as 1 mm)",
    )
    p.add_argument("--force", action="store_true", help="overwrite existing outputs")
    p.set_defaults(run=run)
    return p


def read_measurements(path: str, table) -> tuple[np.ndarray, np.ndarray]:
    """(q [N, n], measured: poses [N, 4, 4] or positions [N, 3]) of a measurement file (module doc)."""
    from .. import spatial

    q = [f"q{i + 1}" for i in range(table.n)]
    header, data = read_columns(path, "measurements", [[*q, "x", "y", "z"], [*q, "x", "y", "z", *QUATERNION]])
    Q, P = data[:, : table.n], data[:, table.n : table.n + 3]
    if len(header) == table.n + 3:
        return Q, P
    W = data[:, table.n + 3 :]
    norm = np.linalg.norm(W, axis=1)
    bad = np.flatnonzero(np.abs(norm - 1.0) > 1e-3)
    if bad.size:
        raise FileError(
            f"measurements {path}: row {bad[0] + 1}: the quaternion (qw, qx, qy, qz) has norm {norm[bad[0]]:.6g}, "
            "expected a unit quaternion (within 1e-3)",
            path=path,
        )
    T = np.tile(np.eye(4), (len(data), 1, 1))
    for k, (w, p) in enumerate(zip(W / norm[:, None], P)):
        T[k, :3, :3] = spatial.quat_to_rot(w)
        T[k, :3, 3] = p
    return Q, T


def run(args) -> int:
    if not (args.rotation_weight > 0 and np.isfinite(args.rotation_weight)):
        raise ArgumentError(
            argument="--rotation-weight", value=args.rotation_weight, expected="a positive weight [m/rad]"
        )
    out = Path(args.output)
    png = out.name.removesuffix(".yaml").removesuffix(".dh") + "_residuals.png"
    files = {out: out.parent / png}
    check_target(out, args.force, what="--output")
    if args.urdf is not None:
        check_target(args.urdf, args.force, what="--urdf")
        files[Path(args.urdf)] = Path(args.urdf)
    with contextlib.ExitStack() as stack:  # refused up front; written whole at the end, or nothing
        sets = {k: stack.enter_context(s) for k, s in _output_sets([out, *files.values()], args.force).items()}
        return _calibrate(args, out, png, sets)


def _calibrate(args, out: Path, png: str, sets: dict) -> int:
    from ..dh.calibrate import calibrate
    from ..dh.table import DHTable
    from ..urdf import from_dh
    from . import args as _args

    table = DHTable.load(_args.table_path(args.table))
    Q, measured = read_measurements(args.measurements, table)
    with Progress() as bar:
        c = calibrate(table, Q, measured, rotation_weight=args.rotation_weight, progress=bar.update)
    print(c.summary())
    head = (
        f"# {table.name or args.table} calibrated by manip calibrate from {Path(args.measurements).name} "
        f"({len(Q)} measurements): position RMS {c.rms_before * 1e3:.4f} mm -> {c.rms_after * 1e3:.4f} mm\n"
        f"# unidentifiable, kept nominal: {', '.join(c.fixed) or 'none'}\n"
    )
    sets[out.parent].path(out.name).write_text(head + c.table.to_yaml())
    _plot(c, sets[out.parent].path(png), args.measurements)
    if args.urdf is not None:
        urdf = Path(args.urdf)
        sets[urdf.parent].path(urdf.name).write_text(from_dh(c.table))
    written = [p for s in sets.values() for p in s.commit()]
    print(f"wrote {', '.join(map(str, written))}")
    return 0


def _output_sets(paths: list[Path], force: bool) -> dict:
    """One :class:`OutputSet` per folder of ``paths`` {folder: set}."""
    folders: dict = {}
    for p in paths:
        folders.setdefault(p.parent, []).append(p.name)
    return {folder: OutputSet(folder, names, force=force) for folder, names in folders.items()}


def _plot(c, path, source: str) -> None:
    from ..viewer import plot

    panels = [("position error [mm]", {"before": c.before * 1e3, "after": c.after * 1e3})]
    if c.rotation_before is not None:
        panels.append(
            ("rotation error [deg]", {"before": np.degrees(c.rotation_before), "after": np.degrees(c.rotation_after)})
        )
    plot.residuals(panels, path, f"calibration of {c.nominal.name or 'the table'}: {Path(source).name}")


class Progress:
    """A progress bar on stderr for a long fit (tqdm, shown after 1 s): residual evaluations so far."""

    def __init__(self, what: str = "calibrate", total: int | None = None):
        self.what, self.total = what, total

    def __enter__(self):
        from tqdm import tqdm

        self.bar = tqdm(desc=self.what, total=self.total, unit=" evaluations", file=sys.stderr, delay=1.0, leave=False)
        return self

    def update(self, count: int) -> None:
        self.bar.update(count - self.bar.n)

    def __exit__(self, *exc):
        self.bar.close()
        return False
