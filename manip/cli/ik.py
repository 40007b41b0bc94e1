"""``manip ik``: the joint values that put the end effector (or ``--frame``) at a pose: every
closed-form solution of a DH robot that has one (:func:`manip.ik.analytic`), else numerical IK
(:func:`manip.ik.solve`); each printed with its FK residual. A sub-command module of :mod:`manip.cli`.

Exit status: 0 solved (at least one solution inside the joint limits), 1 no solution (out of reach, or
none inside the limits; the reason is printed), 2 bad input.
"""

from __future__ import annotations

import argparse

import numpy as np

from ..errors import ArgumentError, ShapeError
from ..limits import BOUNDS

#: the largest |x|, |y|, |z| of a target [m]: the bound on every length (manip.limits.BOUNDS["length"])
MAX_TARGET = BOUNDS["length"].limit
#: the largest |roll|, |pitch|, |yaw| of a target [rad]
MAX_ANGLE = 1e4


def add_parser(sub) -> argparse.ArgumentParser:
    """The sub-command's parser, added to ``sub`` (registered in :data:`manip.cli.app.COMMANDS`)."""
    p = sub.add_parser(
        "ik",
        help="the joint values that reach a pose (closed form for DH robots that have one, else numerical)",
        description="Print the joint values that put the end effector (or --frame) at the pose X Y Z "
        "[m] ROLL PITCH YAW (X-Y-Z fixed angles, as manip fk prints them; rad, or deg with --deg), or at "
        "the position X Y Z alone: every closed-form solution of a DH robot with one, else the numerical "
        "one from --q0, each with its FK residual. Exit status: 0 solved, 1 out of reach or no solution "
        "inside the joint limits, 2 bad input.",
        usage="%(prog)s [-h] [--deg] [--frame FRAME] [--q0 Q [Q ...]] [--seed SEED]\n"
        "                ROBOT X Y Z [ROLL PITCH YAW]",
    )
    p.add_argument("robot", metavar="ROBOT", help="a robot name, a URDF or a DH YAML file")
    p.add_argument(
        "pose", nargs="+", type=float, metavar="POSE", help="X Y Z [m] of the target, then (optional) ROLL PITCH YAW"
    )
    p.add_argument("--deg", action="store_true", help="ROLL PITCH YAW, --q0 and the printed q in degrees")
    p.add_argument("--frame", help="the frame to place (default: the end effector)")
    p.add_argument("--q0", nargs="+", type=float, metavar="Q", help="initial guess of numerical IK (joint values)")
    p.add_argument("--seed", type=int, default=0, help="seed of numerical IK's random restarts (default 0)")
    p.set_defaults(run=run, command="ik")  # command: set again when main() parses ik intermixed
    return p


def target(values, deg: bool) -> np.ndarray:
    """The 4x4 target of X Y Z [ROLL PITCH YAW] (X-Y-Z fixed angles; identity rotation for 3 values)."""
    from ..spatial import euler_to_rot, transform

    v = np.array(values, dtype=float)
    if len(v) not in (3, 6):
        raise ArgumentError(
            argument="pose", value=list(values), expected="3 values (X Y Z) or 6 (X Y Z ROLL PITCH YAW)"
        )
    if not np.isfinite(v).all():
        raise ShapeError("pose", "finite numbers", value=list(values))
    if np.abs(v[:3]).max() > MAX_TARGET:
        raise ArgumentError(argument="pose", value=list(values), expected=f"X, Y, Z within +-{MAX_TARGET:g} m")
    rpy = np.radians(v[3:]) if deg else v[3:]
    if len(rpy) and np.abs(rpy).max() > MAX_ANGLE:
        raise ArgumentError(argument="pose", value=list(values), expected=f"angles within +-{MAX_ANGLE:g} rad")
    return transform(euler_to_rot("xyz", rpy) if len(rpy) else np.eye(3), v[:3])


def run(args) -> int:
    from ..robot.robot import Robot
    from . import args as _args

    robot = Robot.load(args.robot)
    T = target(args.pose, args.deg)
    frame = args.frame if args.frame is not None else robot.ee
    robot.frame_id(frame)  # FrameNotFound (a ManipError) lists the frames
    q0 = _args.configuration(robot, args.q0, args.deg, None, "--q0") if args.q0 is not None else None
    position_only = len(args.pose) == 3
    what = "position" if position_only else "pose"
    print(f"target {what} of {frame}: {_target_text(T, position_only)}")
    closed = _closed_form(robot, T, frame, position_only)
    if closed is not None:
        return _print_closed(robot, closed, args.deg, q0, position_only)
    return _numerical(robot, T, frame, position_only, q0, args)


def _target_text(T, position_only: bool) -> str:
    from .._util import report as rp
    from ..spatial import rot_to_euler

    text = f"position {rp.vector(T[:3, 3], 6)} m"
    if position_only:
        return text + " (any orientation)"
    rpy = np.degrees(rot_to_euler(T[:3, :3], "xyz", on_degenerate="ignore"))
    return text + f", rpy (X-Y-Z fixed) {rp.vector(rpy, 4)} deg"


def _closed_form(robot, T, frame: str, position_only: bool):
    """The closed-form solutions (a list; an Unreachable when out of reach), or None where no closed
    form applies here: not a DH robot, another frame than its tool, a pose for a 3-joint arm (whose
    closed form places the position only) or a position for a 6-joint one."""
    from .. import ik
    from ..errors import ManipError, Unreachable

    table = robot.table
    if table is None or frame != robot.ee or (table.n == 3) != position_only or table.n not in (3, 6):
        return None
    try:
        return ik.analytic(table, T)
    except Unreachable as exc:
        return exc
    except ManipError:  # no closed form for this table: numerical IK says the rest
        return None


def _print_closed(robot, closed, deg: bool, q0, position_only: bool) -> int:
    from .._util import report as rp

    if isinstance(closed, Exception):
        print(f"unreachable: {closed}")
        return 1
    if q0 is not None:  # nearest to the initial guess first
        closed = sorted(closed, key=lambda s: float(np.linalg.norm(s.q - q0)))
    unit = "deg" if deg else "rad"
    rows = [
        [
            str(k),
            rp.joint_values(s.q, robot.prismatic, unit, 4 if deg else 6, 6, width=9),
            "yes" if s.within_limits else "no",
            f"{s.position_error:.1e}",
            "-" if position_only else f"{s.rotation_error:.1e}",  # a 3-joint arm's rotation is free
            s.branch,
        ]
        for k, s in enumerate(closed, 1)
    ]
    inside = sum(s.within_limits for s in closed)
    print(f"closed form (ik.analytic): {len(closed)} solutions, {inside} inside the joint limits")
    print(rp.table(["", "q", "in limits", "residual [m]", "[rad]", "branch"], rows))
    print(f"(residual: FK of each q against the target, position{'' if position_only else ' and rotation'})")
    if not inside:
        print("no solution inside the joint limits")
        return 1
    return 0


def _numerical(robot, T, frame: str, position_only: bool, q0, args) -> int:
    from .. import ik
    from .._util import report as rp

    res = ik.solve(robot, T, q0=q0, frame=frame, task="position" if position_only else None, seed=args.seed)
    unit = "deg" if args.deg else "rad"
    how = f"numerical (ik.solve, Levenberg-Marquardt, from {'--q0' if q0 is not None else 'the seed library'})"
    if not res.success:
        print(f"{how}: no solution: {res.reason}")
        print(
            f"unreachable: no joint values inside the limits place {frame} at the target (best residual "
            f"{res.position_error:.2e} m, {res.rotation_error:.2e} rad); numerical IK cannot prove it out of "
            "reach: try --q0 or another --seed"
        )
        return 1
    print(f"{how}: {res.reason} after {res.iterations} iterations, {res.restarts} restarts")
    print(f"q = {rp.joint_values(res.q, robot.prismatic, unit, 4 if args.deg else 6, 6)}")
    rot = "" if position_only else f", rotation {res.rotation_error:.1e} rad"
    print(f"residual (FK of q against the target): position {res.position_error:.1e} m{rot}")
    return 0
