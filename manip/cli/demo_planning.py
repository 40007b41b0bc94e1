"""The demo's obstacle-avoidance step (course notes, chapter 4 "the presence of obstacles" and chapter 7
"via points ... could be obstacles"): a box between two poses, the straight joint-space path into it,
a planned path around it, retimed, tracked by computed torque, and every motion checked."""

from __future__ import annotations

import numpy as np

from .. import control, sim
from .._util import report as rp
from .._util.io import safe_name
from ..collision import Scene
from ..errors import ManipError
from ..planning.planner import plan
from ..spatial import transform
from ..viewer.viewer import Viewer
from .plan import split, split_text


def _poses(robot):
    """Start and goal: a working pose (the table's ``qn`` where it has one, else one well inside the
    limits) with the base joint turned by -/+ 45% of its half range: the straight joint-space path
    swings the tool through the working pose, where the box will stand."""
    lo, hi = robot.lower, robot.upper
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    poses = robot.table.configurations if robot.table is not None and robot.table.configurations else {}
    q = np.array(poses["qn"]) if "qn" in poses else mid + 0.35 * half * np.sin(np.arange(robot.nq) + 1.0)
    qa, qb = q.copy(), q.copy()
    qa[0], qb[0] = q[0] - 0.45 * half[0], q[0] + 0.45 * half[0]
    return np.clip(qa, lo, hi), np.clip(qb, lo, hi)


def _box_between(robot, qa, qb):
    """A scene with a box around the tool at the middle of the straight path, shrunk until the start
    and the goal are free (None if no such box)."""
    reach = max(float(np.linalg.norm(robot.fk(q)[:3, 3])) for q in (qa, qb))
    centre = robot.fk(0.5 * (qa + qb))[:3, 3]
    try:
        scene = Scene(robot)
    except ManipError:  # e.g. a URDF without <collision> elements
        return None
    if scene.in_collision(qa) or scene.in_collision(qb):
        return None
    size = 0.25 * reach
    for _ in range(8):
        scene.add_box("box", [size, size, size], transform(p=centre))
        if not scene.in_collision(qa) and not scene.in_collision(qb) and not scene.path_free(qa, qb):
            return scene
        scene.remove("box")
        size *= 0.75
    return None


def run(robot, outs, quick: bool):
    """(report lines, summary, output paths) of the planning step; its page goes to ``outs`` (an OutputSet)."""
    # One function of 70-odd lines on purpose: the report's section 3, printed in the order it runs
    # (the scene, the straight path's hit, the plan, the re-check, the tracking, the page); each part
    # adds lines and summary entries that the next ones refer to.
    lines = [rp.section("3. Obstacle avoidance planning (course ch. 4 and 7; RRTConnect, certified on coal)")]
    qa, qb = _poses(robot)
    scene = _box_between(robot, qa, qb)
    if scene is None:
        lines.append("skipped: the robot has no collision geometry, or no box fits between two free poses of it")
        return lines, {"skipped": True}, []
    box = scene.obstacles["box"]
    hit = scene.first_collision(np.stack([qa, qb]))
    lines.append(
        f"a {box.size[0]:.3f} m box at {rp.vector(box.T[:3, 3], 3)} m, between q_start = "
        f"{rp.joint_values(qa, robot.prismatic)} and q_goal = {rp.joint_values(qb, robot.prismatic)} "
        f"({scene.n_checked_pairs} pairs checked at {scene.resolution:g} rad)"
    )
    lines.append(
        f"straight joint-space path q_start -> q_goal: collides at s = {hit.s:.3f}: "
        + ", ".join(f"{a} with {b}" for a, b in hit.pairs)
    )
    res = plan(robot, scene, qa, qb, seed=0, time_limit=2.0)
    summary = {
        "planner": res.planner,
        "success": res.success,
        "reason": res.reason,
        "planning_s": res.time_s,
        "retime_s": res.retime_s,
        "split": split(res),
        "checker": split(res)["checker"],
        "checks": res.checks,
        "dense_checks": res.dense_checks,
        "straight_path_collides": [list(p) for p in hit.pairs],
    }
    if not res.success:
        lines.append(f"{res.planner}: {res.reason}")
        return lines, summary, []
    traj, path = res.trajectory, res.path
    assert traj is not None and path is not None  # a successful plan has both
    straight = float(np.linalg.norm(qb - qa))
    lines.append(
        f"{res.planner}: {len(path)} waypoints after simplification, joint-space length "
        f"{res.path_length:.3f} {'rad' if not robot.prismatic.any() else '(rad and m)'} (straight {straight:.3f}); "
        f"{res.checks} collision checks"
    )
    lines.append(f"time: {split_text(res)}")
    lines.append(
        f"retimed time-optimally (toppra, velocity and torque limits): {traj.duration:.3f} s; dense "
        f"re-check of the timed trajectory: {res.dense_checks} configurations, all free"
        + (f" after {res.repairs} repair(s) of the corners" if res.repairs else "")
        + f"; certified free between its samples by {res.certify_checks} clearance checks"
    )
    wn = 4.0 / 0.3
    ct = control.ComputedTorque(robot, wn**2, 2 * wn, traj)
    run_ = sim.simulate(
        robot, ct, round(traj.duration + 0.3, 3), 1e-3, qa, integrator="semi-implicit" if quick else "rk4"
    )
    track_err = run_.tracking_error
    assert track_err is not None  # computed torque follows a reference
    err = float(np.abs(track_err).max())
    tracked = scene.first_collision(run_.q)
    verdict = "collision-free" if tracked is None else "IN COLLISION: " + ", ".join(map(str, tracked.pairs))
    lines.append(
        f"tracked by computed torque (simulated, 1 kHz): peak error {rp.peak_text(track_err, robot.prismatic)}; the "
        f"executed motion ({len(run_.q)} states) is {verdict}"
    )
    summary.update(
        waypoints=len(path),
        path_length=res.path_length,
        duration=traj.duration,
        tracking_peak_error=err,
        tracked_collision_free=tracked is None,
    )
    with Viewer(robot, verbose=False) as viewer:
        viewer.set_camera(target=0.5 * box.T[:3, 3])
        viewer.show_scene(scene)
        viewer.play(run_, fps=30)
        viewer.trace(np.array([robot.fk(q)[:3, 3] for q in run_.q[::20]]))
        page = viewer.save_html(outs.path(f"{safe_name(robot.name)}_planning.html"))
    return lines, summary, [page]
