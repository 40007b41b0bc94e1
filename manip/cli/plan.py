"""``manip plan``: plan a collision-free motion among a scene file's obstacles, print the result,
write the animation page and the trajectory (JSON). A sub-command module of :mod:`manip.cli`."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from .._util import report as rp
from .._util.io import OutputSet, write_atomic
from ..errors import ArgumentError

MAX_SAMPLES = 100_000


def add_parser(sub) -> argparse.ArgumentParser:
    """The sub-command's parser, added to ``sub`` (registered in :data:`manip.cli.app.COMMANDS`)."""
    p = sub.add_parser(
        "plan",
        help="plan a collision-free motion among obstacles (OMPL), retime it, write the page and JSON",
        description="Plan from --start to --goal (joint values, or a named pose: a DH configuration, an SRDF "
        "group state) or to "
        "--goal-pose (x y z roll pitch yaw of the end effector) among the obstacles of a scene file; "
        "the retimed trajectory is re-checked densely and certified free between its samples before it is "
        "called a success. Exit status: 0 "
        "planned, 1 no plan (the reason is printed), 2 bad input.",
    )
    p.add_argument("robot", metavar="ROBOT", help="a robot name, a URDF or a DH YAML file")
    p.add_argument(
        "--scene",
        required=True,
        metavar="SCENE.yaml",
        help="the obstacles, attached objects, allowed pairs (see the README)",
    )
    p.add_argument(
        "--start", nargs="+", metavar="Q", help="start: joint values or a pose name (default: the home pose)"
    )
    p.add_argument("--goal", nargs="+", metavar="Q", help="goal: joint values or a pose name")
    p.add_argument(
        "--goal-pose",
        nargs=6,
        type=float,
        metavar=("X", "Y", "Z", "ROLL", "PITCH", "YAW"),
        help="goal pose of the end effector [m; rad, or deg with --deg; X-Y-Z fixed angles]",
    )
    p.add_argument("--deg", action="store_true", help="angles are in degrees")
    p.add_argument("--planner", default="RRTConnect", help="an OMPL planner (default RRTConnect)")
    p.add_argument(
        "--time-limit",
        type=float,
        default=None,
        help="search budget [s] (default 1, 10 with path constraints, none with --max-checks)",
    )
    p.add_argument(
        "--max-checks",
        type=int,
        default=None,
        metavar="N",
        help="search budget in collision checks: the same --seed then gives the same plan under any load",
    )
    p.add_argument("--seed", type=int, default=0, help="OMPL's seed (default 0)")
    p.add_argument(
        "--group",
        default=None,
        help="plan the joints of this SRDF group only (the Panda's arm), the others stay at the start",
    )
    p.add_argument("--out", default="out", metavar="DIR", help="where to write plan.html and plan.json")
    p.add_argument("--force", action="store_true", help="overwrite existing outputs")
    p.set_defaults(run=run)
    return p


def _q(robot, tokens, deg: bool, what: str) -> np.ndarray:
    from .args import configuration  # (a sub-command's import, see run)

    if tokens is None:
        return robot.home()  # the neutral pose with any coordinate outside its limits moved inside (the Panda's)
    if len(tokens) == 1 and not _number(tokens[0]):
        return configuration(robot, None, deg, tokens[0])
    if not all(_number(t) for t in tokens):
        raise ArgumentError(
            argument=f"--{what}", value=" ".join(tokens[:8]), expected=f"{robot.nq} numbers or one pose name"
        )
    # a start or goal outside the joint limits cannot be planned: refused as input, naming --deg if it helps
    return configuration(robot, [float(t) for t in tokens], deg, None, argument=f"--{what}", refuse=True)


def _number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def split(res) -> dict:
    """The plan's seconds by step: search, simplify, retime (toppra and the corner repairs), certify
    (the dense re-check and the certificates), setup (first-use costs: toppra's import, numba's
    compilation; never inside the others), and the checker the search used. Read with defaults where a
    PlanResult carries no such field: an older result times search and simplification together
    (``time_s`` as search_s, simplify_s None) and its certification inside ``retime_s`` (certify_s None)."""
    certify_s = getattr(res, "certify_s", None)
    return {
        "search_s": float(getattr(res, "search_s", res.time_s)),
        "simplify_s": None if getattr(res, "simplify_s", None) is None else float(res.simplify_s),
        "retime_s": float(res.retime_s - (certify_s or 0.0)),
        "certify_s": None if certify_s is None else float(certify_s),
        "setup_s": float(res.setup_s),
        "checker": str(getattr(res, "checker", "meshes")),
    }


def split_text(res) -> str:
    """:func:`split` in words: "search 0.9 ms, simplify 0.3 ms, retime 3.1 ms, certify 2.0 ms (checker:
    spheres)", the first-use setup apart when there was one."""
    t = split(res)
    certify = "in retime" if t["certify_s"] is None else f"{1e3 * t['certify_s']:.1f} ms"
    search = (
        f"search and simplify {1e3 * t['search_s']:.1f} ms"
        if t["simplify_s"] is None
        else f"search {1e3 * t['search_s']:.1f} ms, simplify {1e3 * t['simplify_s']:.1f} ms"
    )
    text = f"{search}, retime {1e3 * t['retime_s']:.1f} ms, certify {certify} (checker: {t['checker']})"
    if t["setup_s"] >= 0.005:
        text += f"; first use apart: {t['setup_s']:.2f} s (toppra's import, numba's compilation: once per process)"
    return text


def run(args) -> int:
    # a sub-command's imports: loaded when the command runs, not whenever the parser is built
    from ..collision import scene_from_spec, scenefile
    from ..robot.robot import Robot
    from ..spatial import euler_to_rot, transform

    robot = Robot.load(args.robot)
    spec = scenefile.read(args.scene)  # once: its obstacles (and point clouds) and its constraints
    scene = scene_from_spec(robot, spec)
    start = _q(robot, args.start, args.deg, "start")
    if (args.goal is None) == (args.goal_pose is None):
        raise ArgumentError(
            "give one goal: --goal (joint values or a pose name) or --goal-pose X Y Z ROLL PITCH YAW",
            argument="--goal, --goal-pose",
        )
    if args.goal_pose is not None:
        xyz, rpy = np.array(args.goal_pose[:3]), np.array(args.goal_pose[3:])
        goal = transform(euler_to_rot("xyz", np.radians(rpy) if args.deg else rpy), xyz)
    else:
        goal = _q(robot, args.goal, args.deg, "goal")
    outs = OutputSet(Path(args.out), ["plan.json", "plan.html"], force=args.force)  # refused before planning
    with outs:
        return _plan_and_write(robot, scene, start, goal, args, outs, spec.get("constraints", []))


def _plan_and_write(robot, scene, start, goal, args, outs: OutputSet, constraints: list) -> int:
    # One function of 60-odd lines on purpose: the command's report in the order it prints it (plan,
    # re-check, plan.json, page), each step reading the results of the previous one.
    from .._util.checks import integer
    from ..planning.constraints import from_spec
    from ..planning.planner import MAX_CHECKS, plan

    if args.max_checks is not None:  # refused under the option's name
        integer(args.max_checks, "--max-checks", 1, MAX_CHECKS)
    res = plan(
        robot,
        scene,
        start,
        goal,
        planner=args.planner,
        time_limit=args.time_limit,
        seed=args.seed,
        max_checks=args.max_checks,
        constraints=[from_spec(c) for c in constraints],  # the scene file's entries, built by planning
        group=args.group,
    )
    held = "".join(f", holding {a.name} ({a.obstacle.kind} on {a.link})" for a in scene.attached.values())
    print(
        f"{robot.name} among {len(scene.obstacles)} obstacles ({', '.join(scene.obstacles) or 'none'}){held}, "
        f"{scene.n_checked_pairs} pairs checked at {scene.resolution:g} rad or m"
    )
    straight = scene.first_collision(np.stack([start, res.goal if res.goal is not None else start]))
    if straight is not None:
        print("straight joint-space path: collides (" + ", ".join(f"{a} with {b}" for a, b in straight.pairs) + ")")
    goal_q = res.goal if res.goal is not None else (goal if np.ndim(goal) == 1 else None)
    print(
        f"start q = {rp.joint_values(start, robot.prismatic)}"
        + (f"; goal q = {rp.joint_values(goal_q, robot.prismatic)}" if goal_q is not None else "")
    )
    print(f"{res.planner}: {'success' if res.success else 'FAILED'}: {res.reason}")
    if not res.success:
        return 1
    traj, path = res.trajectory, res.path
    assert traj is not None and path is not None  # a successful plan has both
    print(f"  {len(path)} waypoints, path length {res.path_length:.3f}, {res.checks} collision checks")
    print(f"  time: {split_text(res)}")
    print(
        f"  trajectory {traj.duration:.3f} s; dense re-check: {res.dense_checks} configurations, all free; "
        f"certified free between its samples by {res.certify_checks} clearance checks; "
        f"peak velocity {res.velocity_ratio:.3f} and torque {res.torque_ratio:.3f} of the limits"
    )
    from ..viewer.viewer import Viewer

    t = np.linspace(0.0, traj.duration, min(MAX_SAMPLES, max(2, int(traj.duration * 100) + 1)))
    Q = traj(t)[0]
    record = {
        "robot": robot.name,
        "planner": res.planner,
        "joints": robot.joint_names,
        "waypoints": path.tolist(),
        "t": t.tolist(),
        "q": Q.tolist(),
        "duration": traj.duration,
        "planning_s": res.time_s,
        "retime_s": res.retime_s,
        "setup_s": res.setup_s,
        "split": split(res),  # search, simplify, retime (toppra), certify [s]; setup apart; the checker
        "checker": split(res)["checker"],
        "checks": res.checks,
        "dense_checks": res.dense_checks,
        "certify_checks": res.certify_checks,
    }
    write_atomic(outs.path("plan.json"), json.dumps(record) + "\n")
    with Viewer(robot, verbose=False) as viewer:
        viewer.show_scene(scene)
        viewer.play(traj, fps=30)
        viewer.trace(np.array([robot.fk(q)[:3, 3] for q in Q[:: max(1, len(Q) // 200)]]))
        viewer.save_html(outs.path("plan.html"))
    data, page = outs.commit()
    print(f"wrote {page} and {data}")
    return 0
