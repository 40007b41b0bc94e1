"""The command line's argument readers (private): joint values, named poses, bundled table names and
joint-sample files, each checked and refused with a ManipError naming the problem."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from .._util import report as rp
from ..errors import ArgumentError, FileError
from ..robot.robot import robots_dir
from ..trajectory import via_points

MAX_SAMPLE_FILE = 64 << 20  # a joint-sample file for manip show --traj [bytes]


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
        poses = robot.table.configurations if robot.table is not None else {}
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
    """A Trajectory through joint samples of a CSV (t, q1..qn) or .npy (N x nq at fps) file."""
    p = Path(path)
    if p.is_file() and p.stat().st_size > MAX_SAMPLE_FILE:
        raise FileError(f"{p}: larger than the limit of {MAX_SAMPLE_FILE >> 20} MiB for joint samples", path=p)
    try:
        if p.suffix == ".npy":
            Q = np.load(p, allow_pickle=False)
            t = np.arange(len(Q)) / fps
        else:
            data = np.genfromtxt(p, delimiter=",", dtype=float)
            data = data[~np.isnan(data).any(axis=1)] if data.ndim == 2 else data  # a header line reads as NaN
            if data.ndim != 2 or data.shape[1] != robot.nq + 1:
                raise FileError(
                    f"{p}: expected {robot.nq + 1} columns (t, q1..q{robot.nq}), got shape {data.shape}", path=p
                )
            t, Q = data[:, 0] - data[0, 0], data[:, 1:]
    except OSError as exc:
        raise FileError(f"cannot read {p}: {exc}", path=p) from None
    except ValueError as exc:
        raise FileError(f"{p}: not a table of numbers ({exc})", path=p) from None
    if Q.ndim != 2 or Q.shape[1] != robot.nq or len(Q) < 2:
        raise FileError(f"{p}: expected at least 2 samples of {robot.nq} joint values, got shape {Q.shape}", path=p)
    return via_points(Q, t, velocities="spline")
