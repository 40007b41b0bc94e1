"""The command line's argument readers (private): joint values, named poses, bundled table names and
joint-sample files, each checked and refused with a ManipError naming the problem; and the one rule
for empty arguments (:func:`refuse_empty`)."""

from __future__ import annotations

import argparse
import io
import os
import sys
from pathlib import Path

import numpy as np

from .._util import report as rp
from .._util.io import open_input, read_input, read_npy
from ..errors import ArgumentError, FileError
from ..robot.robot import robots_dir
from ..trajectory import via_points

MAX_SAMPLE_FILE = 64 << 20  # a joint-sample file for manip show --traj [bytes]


def refuse_empty(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """The one rule for empty arguments: an empty (or blank) string given to any option or positional
    of a sub-command is refused, naming it, as argparse refuses a bad value (usage, exit status 2).
    An empty value is never "not given": ``--html ""`` is not the live server, ``-o ""`` not standard
    output, ``--frame ""`` not the end effector."""
    for action in parser._actions:  # argparse's list of the parser's arguments (no public accessor)
        value = getattr(args, action.dest, None) if action.dest != argparse.SUPPRESS else None
        values = value if isinstance(value, list) else [value]
        if any(isinstance(v, str) and not v.strip() for v in values):
            name = "/".join(action.option_strings) or str(action.metavar or action.dest)
            parser.error(f"argument {name}: an empty value {value!r}: give a value, or leave the argument out")


def table_path(name: str) -> str:
    """A DH file path, or the bundled table of that name (``manip dh2urdf puma560``)."""
    bundled = robots_dir() / f"{name}.dh.yaml"
    return str(bundled) if not Path(name).exists() and os.sep not in name and bundled.exists() else name


#: how far past a joint limit a value given on the command line may lie unnoticed [rad or m]: the
#: rounding of a limit printed in degrees (``manip info``) and typed back
TYPED_SLACK = 1e-6


def outside_limits(robot, q, given, deg: bool, argument: str, refuse: bool = False) -> list[int]:
    """The one rule for joint values typed on the command line (``fk``, ``show --q``, ``plan --start
    / --goal``, ``ik --seed``): each of the coordinates ``given`` (indices into q) is checked against
    its joint's limits. Outside them: one line on stderr naming the joints, their values and limits
    (in deg, or rad, and m) or, with ``refuse``, an ArgumentError saying the same; when the values
    read as degrees would all be inside, the line names ``--deg``. Returns the indices outside.
    Robots with several coordinates per joint (nq != nv) are not checked (their q is not in deg)."""
    if robot.nq != robot.nv:
        return []
    lo, hi = robot.lower, robot.upper
    given = list(given)
    finite = [i for i in given if np.isfinite(q[i])]  # NaN and inf: refused by the call that reads q, named there
    out = [i for i in finite if not lo[i] - TYPED_SLACK <= q[i] <= hi[i] + TYPED_SLACK]
    if not out:
        return []
    metres = robot.prismatic
    unit = "deg" if deg else "rad"

    def shown(x, i):
        return f"{rp.short(x, 6)} m" if metres[i] else f"{rp.short(np.degrees(x) if deg else x, 4)} {unit}"

    names = robot.joint_names
    parts = [f"{names[i]} = {shown(q[i], i)} not in [{shown(lo[i], i)}, {shown(hi[i], i)}]" for i in out[:4]]
    text = f"{argument}: {'; '.join(parts)}{' ...' if len(out) > 4 else ''}: outside the joint limits"
    if not deg and any(not metres[i] for i in out):
        as_deg = np.array(q, dtype=float)
        rev = [i for i in given if not metres[i]]
        as_deg[rev] = np.radians(as_deg[rev])
        if all(lo[i] - TYPED_SLACK <= as_deg[i] <= hi[i] + TYPED_SLACK for i in given):
            text += " (the values are read in rad; in degrees they would be inside: did you mean --deg?)"
    if refuse:
        raise ArgumentError(text, argument=argument)
    print(f"warning: {text}", file=sys.stderr)
    return out


def configuration(robot, values, deg: bool, pose: str | None, argument: str = "q", refuse: bool = False):
    """q from --pose NAME or from joint values (degrees for revolute joints with --deg); values outside
    the joint limits are said on stderr (:func:`outside_limits`; the caller refuses them if it must)."""
    if pose is not None:
        poses = robot.named_poses  # a DH table's configurations and the SRDF's group states
        if pose not in poses:
            named = f"one of the named poses: {', '.join(poses)}" if poses else f"a named pose ({robot.name} has none)"
            raise ArgumentError(argument="--pose", value=pose, expected=named)
        return np.array(poses[pose])
    q = np.array(values, dtype=float)
    if q.shape != (robot.nq,):
        chain = robot.chain_joints(None) if robot.nq == robot.nv else []
        also = f" (or {len(chain)} for the chain to {robot.ee})" if chain and len(chain) != robot.nq else ""
        raise ArgumentError(argument="q", value=values, expected=f"{robot.nq} joint values for {robot.name}{also}")
    if deg:
        if robot.nq != robot.nv:
            raise ArgumentError(
                f"--deg needs one value per joint velocity (nq = nv); {robot.name} has nq = {robot.nq}",
                argument="--deg",
            )
        q[~robot.prismatic] = np.radians(q[~robot.prismatic])
    outside_limits(robot, q, range(robot.nq), deg, argument, refuse)
    return q


def chain_configuration(robot, values, deg: bool, pose, frame: str):
    """q from the values of all joints, or of the joints of the chain to ``frame`` (the Panda's seven
    arm joints without its fingers): the others at their neutral values, which is said on stderr."""
    chain = robot.chain_joints(frame) if values is not None and robot.nq == robot.nv else []
    if values is not None and len(values) != robot.nq and len(values) == len(chain):
        q = robot.neutral()
        sub = np.array(values, dtype=float)
        if deg:
            sub[~robot.prismatic[chain]] = np.radians(sub[~robot.prismatic[chain]])
        q[chain] = sub
        outside_limits(robot, q, chain, deg, "q")
        rest = [n for i, n in enumerate(robot.joint_names) if i not in set(chain)]
        print(
            f"({len(chain)} values for the chain to {frame}; {', '.join(rest)} at their neutral values)",
            file=sys.stderr,
        )
        return q
    return configuration(robot, values, deg, pose)


def read_samples(path: str, robot, fps: float):
    """A Trajectory through joint samples of a CSV (t, q1..qn; a header line allowed) or .npy (N x nq
    at fps) file: a regular file of at most :data:`MAX_SAMPLE_FILE` bytes (:func:`~manip._util.io.open_input`),
    at least 2 samples, every value finite (FileError naming the file and the line otherwise)."""
    if str(path).endswith(".npy"):
        with open_input(path, "joint samples (--traj)", MAX_SAMPLE_FILE) as f:
            Q = read_npy(f, f"--traj {path}", MAX_SAMPLE_FILE, kinds="iuf").astype(float)
        if Q.ndim != 2 or Q.shape[1] != robot.nq or len(Q) < 2:
            raise FileError(
                f"--traj {path}: expected at least 2 samples of {robot.nq} joint values, got shape {Q.shape}"
            )
        bad = np.flatnonzero(~np.isfinite(Q).all(axis=1))
        if bad.size:
            raise FileError(f"--traj {path}: sample {bad[0] + 1} holds a value that is not finite", path=path)
        return via_points(Q, np.arange(len(Q)) / fps, velocities="spline")
    data = _csv_rows(path, robot.nq)
    bad = np.flatnonzero(~np.isfinite(data).all(axis=1))
    if bad.size:
        raise FileError(f"--traj {path}: sample {bad[0] + 1} holds a value that is not finite", path=path)
    if len(data) < 2:
        raise FileError(f"--traj {path}: expected at least 2 samples (t, q1..q{robot.nq}), got {len(data)}", path=path)
    return via_points(data[:, 1:], data[:, 0] - data[0, 0], velocities="spline")


def _csv_rows(path: str, nq: int) -> np.ndarray:
    """The numbers of a joint-sample CSV [N x (nq + 1)] (one header line skipped, ``#`` comments)."""
    raw = read_input(path, "joint samples (--traj)", MAX_SAMPLE_FILE)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileError(f"--traj {path}: not UTF-8 text (byte {exc.start})", path=path) from None
    lines = text.splitlines()
    first = next((k for k, ln in enumerate(lines) if ln.strip() and not ln.lstrip().startswith("#")), None)
    if first is None:
        raise FileError(f"--traj {path}: no samples (expected rows of t, q1..q{nq})", path=path)
    try:
        [float(c) for c in lines[first].split(",")]
    except ValueError:
        first += 1  # a header line
    if not any(ln.strip() and not ln.lstrip().startswith("#") for ln in lines[first:]):
        return np.zeros((0, nq + 1))  # a header alone
    try:
        data = np.loadtxt(io.StringIO("\n".join(lines[first:])), delimiter=",", comments="#", ndmin=2, dtype=float)
    except ValueError as exc:
        raise FileError(f"--traj {path}: not a table of numbers after line {first} ({exc})", path=path) from None
    if data.shape[1] != nq + 1 and data.size:
        raise FileError(f"--traj {path}: expected {nq + 1} columns (t, q1..q{nq}), got {data.shape[1]}", path=path)
    return data
