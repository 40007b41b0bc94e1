"""``manip identify``: the inertial parameters of a robot identified from joint samples
(:mod:`manip.identify`); prints the base parameters with their standard deviations and the torque
residual, writes the identified robot (URDF, or a DH file for a DH robot) and a residual plot beside
it. A sub-command module of :mod:`manip.cli`.

The sample file (CSV; ``#`` starts a comment line) has a header line, then one row per sample::

    q1,...,qn,v1,...,vn,a1,...,an,tau1,...,taun      positions, velocities, accelerations, torques
    t,q1,...,qn,tau1,...,taun                        times [s]: v and a by central differences of q

q [rad or m] within the joint limits, v [rad/s or m/s], a [rad/s^2 or m/s^2], tau [N m or N]
(the joint torques, motor friction included); with ``t`` the samples must be equally spaced.
"""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

import numpy as np

from .._util.io import OutputSet, check_target
from ..errors import ArgumentError, FileError
from .csvdata import read_columns

#: the relative spread of the time steps of a ``t`` column accepted as equally spaced
EVEN_STEPS = 1e-6


def add_parser(sub) -> argparse.ArgumentParser:
    """The sub-command's parser, added to ``sub`` (registered in :data:`manip.cli.app.COMMANDS`)."""
    p = sub.add_parser(
        "identify",
        help="inertial-parameter identification: base parameters from joint samples (q, v, a, tau)",
        description="Identify the inertial parameters (and motor friction and rotor inertia) of ROBOT "
        "from SAMPLES.csv (header q1..qn,v1..vn,a1..an,tau1..taun, or t,q1..qn,tau1..taun with v and a "
        "from central differences) by least squares on the joint-torque regressor: prints the base "
        "parameters (the identifiable combinations, as formulas of the named standard parameters) with "
        "their standard deviations and the torque residual, writes the identified robot to OUT (a URDF, "
        "or a DH file when OUT ends in .dh.yaml and ROBOT is a DH table) and OUT_residuals.png beside it.",
    )
    p.add_argument("robot", metavar="ROBOT", help="a robot name, a URDF or a DH YAML file (the nominal model)")
    p.add_argument("samples", metavar="SAMPLES.csv")
    p.add_argument("-o", "--output", required=True, metavar="OUT.urdf", help="the identified robot")
    p.add_argument("--weighted", action="store_true", help="weighted least squares (each joint by its noise)")
    p.add_argument(
        "--physical", action="store_true", help="enforce physical consistency (positive masses, valid inertias)"
    )
    p.add_argument("--force", action="store_true", help="overwrite existing outputs")
    p.set_defaults(run=run)
    return p


def read_samples(path: str, robot) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(q, v, a, tau) [N, n] of a sample file (module doc), q within the joint limits."""
    n = robot.nv
    if robot.nq != n:
        raise ArgumentError(argument="ROBOT", value=robot.name, expected="a robot with one coordinate per joint")
    cols = {c: [f"{c}{i + 1}" for i in range(n)] for c in ("q", "v", "a", "tau")}
    full, timed = [*cols["q"], *cols["v"], *cols["a"], *cols["tau"]], ["t", *cols["q"], *cols["tau"]]
    header, data = read_columns(path, "samples", [full, timed])
    if header == timed:
        t, Q, tau = data[:, 0], data[:, 1 : n + 1], data[:, n + 1 :]
        V, A = _differentiate(path, t, Q)
    else:
        Q, V, A, tau = (data[:, k * n : (k + 1) * n] for k in range(4))
    outside = (Q < robot.lower - 1e-9) | (Q > robot.upper + 1e-9)
    if outside.any():
        k, j = (int(x) for x in np.argwhere(outside)[0])
        raise FileError(
            f"samples {path}: sample {k + 1}: {robot.joint_names[j]} = {Q[k, j]:.6g} outside its limits "
            f"[{robot.lower[j]:.6g}, {robot.upper[j]:.6g}] ({int(outside.any(axis=1).sum())} samples outside): "
            "the trajectory leaves the joint limits",
            path=path,
        )
    return Q, V, A, tau


def _differentiate(path: str, t: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(v, a) of equally spaced samples by central differences (one-sided at the ends)."""
    if len(t) < 3:
        raise FileError(f"samples {path}: {len(t)} samples: at least 3 to differentiate q", path=path)
    dt = np.diff(t)
    if not dt.min() > 0 or np.ptp(dt) > EVEN_STEPS * dt.mean():
        raise FileError(f"samples {path}: the times t are not increasing in equal steps", path=path)
    V = np.gradient(Q, dt.mean(), axis=0, edge_order=2)
    return V, np.gradient(V, dt.mean(), axis=0, edge_order=2)


def run(args) -> int:
    out = Path(args.output)
    stem = out.name.removesuffix(".urdf").removesuffix(".yaml").removesuffix(".dh")
    png = f"{stem}_residuals.png"
    check_target(out, args.force, what="--output")
    with contextlib.ExitStack() as stack:  # refused up front; written whole at the end, or nothing
        files = stack.enter_context(OutputSet(out.parent, [out.name, png], force=args.force))
        return _identify(args, out, png, files)


def _identify(args, out: Path, png: str, files) -> int:
    raise NotImplementedError  # filled in on the identify module's API
