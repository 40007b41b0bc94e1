"""The main job behind ``manip demo`` (and ``make demo``): the course's pipeline on one robot.

On the bundled PUMA 560 by default (``--robot`` for any other): its DH table to URDF and back, FK at
the named poses, every closed-form IK solution of a target and the numerical one, a planned path
around a box that the straight path runs into (retimed, tracked, re-checked), the Jacobian and
manipulability with the nearest singularity along a path, a via-point trajectory retimed
time-optimally under the robot's limits, closed-loop tracking of it under computed torque and
PD, and the tool sliding across a table at 10 N under hybrid position/force control (against
impedance and position control alone). Every number is computed at run time. Outputs go to
``out/``: the animation, planning and force pages, the plots and ``summary.json``.
"""

from __future__ import annotations

import json
import math
import sys
import threading
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from .. import control, ik, kinematics, sim
from .. import trajectory as tr
from .._util import report as rp
from .._util.io import OutputSet, check_path, check_target, safe_name, write_atomic
from ..control import max_inertia
from ..errors import FileError, ManipError, RobotError
from ..robot.robot import Robot
from ..spatial import rot_to_euler
from ..trajectory.timeopt import MARGIN
from ..urdf import check_round_trip, to_dh
from ..viewer import plot
from ..viewer.viewer import Viewer
from . import demo_force as _demo_force
from . import demo_planning as _demo_planning


class _Steps:
    """Timed steps with a progress bar on stderr (shown on a terminal). The bar is redrawn twice a
    second while a step runs, so its clock keeps going through a long step (and a simulation longer
    than a second adds its own bar below it)."""

    def __init__(self, names: list[str]):
        self.bar = tqdm(total=len(names), desc="manip demo", unit="step", file=sys.stderr, disable=None, leave=False)
        self.timings: dict[str, float] = {}

    def run(self, name: str, fn, *args):
        self.bar.set_postfix_str(name)
        done = threading.Event()
        if not self.bar.disable:
            threading.Thread(target=self._redraw, args=(done,), daemon=True).start()
        t0 = time.perf_counter()
        try:
            out = fn(*args)
        finally:
            done.set()
        self.timings[name] = round(time.perf_counter() - t0, 3)
        self.bar.update(1)
        return out

    def _redraw(self, done: threading.Event, every: float = 0.5):
        while not done.wait(every):
            self.bar.refresh()

    def close(self):
        self.bar.close()


def _dh(robot):
    table = robot.table
    lines = [rp.section(f"1. {robot.name}: DH table -> URDF -> Pinocchio (course ch. 3)")]
    if table is None:
        table = to_dh(robot.model, tip_link=robot.ee, name=robot.name)
        lines.append(f"URDF -> standard DH table of the chain to {robot.ee!r} ({table.n} joints)")
    rows = [
        [j.name, j.type, rp.num(j.a), rp.num(np.degrees(j.alpha), 1), rp.num(j.d), rp.num(np.degrees(j.theta), 1)]
        for j in table.joints
    ]
    lines.append(f"{table.convention} DH table [m, deg]")
    lines.append(rp.table(["joint", "type", "a", "alpha", "d", "theta"], rows))
    err = check_round_trip(table, n=100)
    lines.append(
        f"round trip: Pinocchio FK of the generated URDF vs the DH product, 100 random q, "
        f"{table.n + 2} frames each: largest error {err:.1e}"
    )
    dh_robot = robot if robot.table is not None else Robot.from_dh(table)
    poses = dict(table.configurations) or {"zero": tuple(np.zeros(table.n))}
    rows, fk = [], {}

    for name, q in poses.items():
        T = dh_robot.fk(q)
        rpy = rot_to_euler(T[:3, :3], "xyz", on_degenerate="ignore")
        fk[name] = (T[:3, 3].round(6) + 0.0).tolist()
        rows.append([name, *(rp.num(x) for x in T[:3, 3]), *(rp.num(np.degrees(a), 1) for a in rpy)])
    lines.append("FK of the tool at the named poses [m, deg; rpy = X-Y-Z fixed angles]")
    lines.append(rp.table(["pose", "x", "y", "z", "roll", "pitch", "yaw"], rows))
    return lines, {"dh_joints": table.n, "round_trip_error": err, "fk": fk}, table


def _ik(robot, table, quick):
    lines = [rp.section("2. Inverse kinematics (course ch. 4)")]
    q_target = np.array(table.configurations["qn"]) if "qn" in (table.configurations or {}) else _inner(robot, 0.3)
    T = robot.fk(q_target)
    lines.append(f"target: the tool pose at q = {rp.joint_values(q_target, robot.prismatic)}")
    summary = {}
    if robot.table is not None:
        try:
            sols = ik.analytic(table, T)
            rows = [
                [
                    s.branch,
                    rp.joint_values(s.q, robot.prismatic, width=6),
                    "yes" if s.within_limits else "no",
                    f"{s.position_error:.1e}",
                ]
                for s in sols
            ]
            lines.append(f"closed form: {len(sols)} solutions, each verified by FK")
            lines.append(rp.table(["branch", "q", "in limits", "pos. error [m]"], rows))
            summary["analytic_solutions"] = len(sols)
        except ManipError as exc:
            lines.append(f"closed form: not available ({exc})")
    else:
        lines.append("closed form: a URDF robot has no DH closed form here; numerical IK only")
    res = ik.solve(robot, T)
    lines.append(
        f"numerical (LM on Pinocchio): success {res.success}, position error {res.position_error:.1e} m, "
        f"rotation error {res.rotation_error:.1e} rad, {res.iterations} iterations, {res.reason}"
    )
    n = 200 if quick else 2000
    Ts = np.array([robot.fk(q) for q in robot.random_q(np.random.default_rng(4), n)])
    t0 = time.perf_counter()  # the first batch pays numba's compile (first run) or cache load: timed apart
    ik.solve_batch(robot, Ts, progress=False)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    batch = ik.solve_batch(robot, Ts, progress=False)
    dt = time.perf_counter() - t0
    lines.append(
        f"batch: {n} random reachable targets, verified success {100 * batch.success_rate:.2f}% "
        f"({n / dt:,.0f} targets/s warm; the first batch, with its one-time setup, took {first:.2f} s)"
    )
    summary.update(
        numeric_success=res.success,
        numeric_position_error=res.position_error,
        batch_targets=n,
        batch_success_rate=batch.success_rate,
        batch_targets_per_s=n / dt,
        batch_first_s=first,
    )
    return lines, summary


def _inner(robot, fraction):
    lo, hi = robot.lower, robot.upper
    return (lo + hi) / 2 + fraction * (hi - lo) / 2 * np.sin(np.arange(robot.nq) + 1.0)


def _jacobian(robot, table, outs):
    lines = [rp.section("4. Jacobian, manipulability and singularities (course ch. 5)")]
    poses = table.configurations or {}
    qa = np.array(poses.get("qn", _inner(robot, 0.3)))
    qb = qa.copy()
    if robot.table is not None and robot.nq == 6:
        qb[4] = -qa[4]  # turn the wrist through theta5 = 0, where axes 4 and 6 align
    else:
        qb = np.clip(_inner(robot, -0.3), robot.lower, robot.upper)
    J = robot.jacobian(qa)
    lines.append(f"q_a = {rp.joint_values(qa, robot.prismatic)}")
    lines.append("geometric Jacobian at q_a [rows vx vy vz wx wy wz; world axes]:")
    lines.append(rp.matrix(J, digits=3))
    w_a = kinematics.manipulability(J)
    s = np.linspace(0.0, 1.0, 201)
    path = qa + s[:, None] * (qb - qa)
    w = np.array([kinematics.manipulability(robot.jacobian(q)) for q in path])
    k = int(np.argmin(w))
    lost = kinematics.singular_directions(robot.jacobian(path[k]), tol=1e-3)
    lines.append(
        f"manipulability at q_a: {w_a:.4g}; along the joint-space line q_a -> q_b (q_b = "
        f"{rp.joint_values(qb, robot.prismatic)}) its minimum is {w[k]:.3g} at s = {s[k]:.3f}"
    )
    if len(lost):
        lines.append(f"  nearest singularity there: lost task direction {rp.vector(lost[0], 3)}")
    png = plot.manipulability(
        s,
        w,
        outs.path("manipulability.png"),
        title=f"{robot.name}: manipulability along q_a -> q_b",
        xlabel="path parameter s (q = q_a + s (q_b - q_a))",
    )
    return lines, {"manipulability": w_a, "min_manipulability": float(w[k]), "min_at_s": float(s[k])}, [png]


def _trajectory(robot, table, outs, quick):
    lines = [rp.section("5. A via-point trajectory, retimed time-optimally (course ch. 7; toppra)")]
    poses = table.configurations or {}
    P = np.array([poses[k] for k in ("qz", "qn", "qs") if k in poses]) if len(poses) >= 3 else None
    if P is None:
        P = np.array([_inner(robot, 0.0), _inner(robot, 0.4), _inner(robot, -0.4)])
    P = np.clip(P, robot.lower, robot.upper)
    path = tr.via_points(P, np.arange(len(P), dtype=float), velocities="spline")
    grid = 200 if quick else 1000
    try:
        fast, limits = tr.time_optimal(robot, path, torque=True, acc=None, gridpoints=grid), "velocity and torque"
    except tr.Infeasible as e:  # e.g. a path on which gravity alone comes close to a joint's effort limit
        acc = robot.effort_limit / max_inertia(robot, 200)[0]
        lines.append(
            f"under the torque limits: {e}; retimed instead under the velocity limits and accelerations "
            "of effort limit / largest m_ii (the torques below may then exceed the limits)"
        )
        fast = tr.time_optimal(robot, path, torque=False, acc=acc, gridpoints=grid)
        limits = "velocity and acceleration"
    report = fast.limits_report(robot, dt=fast.duration / (500 if quick else 2000))
    mixed = robot.prismatic.any()  # then each row carries its units: rad/s and N m, or m/s and N
    rows = [
        [
            name,
            rp.num(report["peak_velocity"][j], 3),
            rp.num(report["velocity_limit"][j], 3),
            rp.num(report["peak_torque"][j], 1),
            rp.num(report["torque_limit"][j], 1),
        ]
        + ([("m/s, N" if robot.prismatic[j] else "rad/s, N m")] if mixed else [])
        for j, name in enumerate(robot.joint_names)
    ]
    lines.append(
        f"through {len(P)} via points; time-optimal under the {limits} limits: "
        f"{fast.duration:.3f} s (the via-point spline took {path.duration:.1f} s)"
    )
    head = (
        ["peak |qd|", "limit", "peak |tau|", "limit", "units"]
        if mixed
        else ["peak |qd| [rad/s]", "limit", "peak |tau| [N m]", "limit"]
    )
    lines.append(rp.table(["joint", *head], rows))
    lines.append(
        f"worst ratios to the limits: velocity {report['velocity_ratio']:.4f}, torque {report['torque_ratio']:.4f} "
        f"(<= 1: time_optimal plans at {1 - MARGIN:g} of the limits and checks every piece against them)"
    )
    png = plot.trajectory(
        fast,
        outs.path("trajectory.png"),
        robot=robot,
        title=f"{robot.name}: time-optimal trajectory",
        via=_via_times(fast, P),
        note=_pulse_note(robot, fast, limits),
    )
    summary = {
        "duration": fast.duration,
        "velocity_ratio": report["velocity_ratio"],
        "torque_ratio": report["torque_ratio"],
    }
    return lines, summary, fast, [png]


def _via_times(traj, P) -> list[float]:
    """The times [s] at which the retimed trajectory passes the inner via points P[1:-1] (nearest sample)."""
    t = np.linspace(0.0, traj.duration, 4001)
    Q = traj(t)[0]
    return [float(t[np.argmin(np.linalg.norm(Q - p, axis=1))]) for p in P[1:-1]]


def _pulse_note(robot, traj, limits: str) -> str:
    """What the acceleration panel's pulses are (the largest named with its joint)."""
    t, _, _, QDD = traj.sample(traj.duration / 2000)
    j = int(np.argmax(np.abs(QDD).max(axis=0)))
    unit = "m/s^2" if robot.prismatic[j] else "rad/s^2"
    bound = "torque limits allow" if "torque" in limits else "acceleration bounds allow"
    return (
        f"acceleration pulses (up to {np.abs(QDD[:, j]).max():.0f} {unit}, {robot.joint_names[j]}): the "
        f"time-optimal retiming (toppra) speeds each joint up, turns it at a via point and stops it as hard "
        f"as the {bound}, between stretches at its velocity limit: bang-bang, the linear segments with "
        "parabolic blends of the notes' ch. 7 (trajectory.lspb) with the blends as short as the limits permit"
    )


def _control(robot, ref, outs, quick):
    # One function of 60-odd lines on purpose: the report's section 6 in the order it is printed (gains,
    # control rate, the three controllers' runs, the table, the plot); its values feed each other.
    lines = [rp.section("6. Closed-loop tracking: computed torque vs independent-joint PD (course ch. 8)")]
    q0 = ref(0.0)[0]
    ts = 0.3
    kp, kd = control.independent_joint_gains(robot, settling_time=ts, samples=200 if quick else 1000)
    wn = 4.0 / ts
    controllers = {
        "computed torque": control.ComputedTorque(robot, wn**2, 2 * wn, ref),
        "PD": control.PD(kp, kd, ref),
        "PD + gravity": control.GravityCompensatedPD(robot, kp, kd, ref),
    }
    duration = round(ref.duration + 0.5, 3)
    # the PD loop's fastest mode along the reference sets the control rate: 1 kHz, or a multiple of it
    # when the coupling in M makes the independent-joint gains too stiff for 1 ms (dt * rate <= 0.5)
    rate = control.closed_loop_rate(robot, kp, kd, ref(np.linspace(0.0, ref.duration, 25))[0])
    steps = max(1, math.ceil(rate * 1e-3 / 0.5))
    dt = 1e-3 / steps
    runs, rows, summary = {}, [], {"control_rate_hz": 1.0 / dt, "pd_loop_rate": rate}
    for name, ctrl in controllers.items():
        res = sim.simulate(robot, ctrl, duration, dt, q0, integrator="semi-implicit" if quick else "rk4")
        runs[name] = res
        err = np.abs(res.tracking_error)
        final = np.abs(res.q[-1] - ref(ref.duration)[0]).max()
        summary[name] = {
            "peak_error": float(err.max()),
            "rms_error": float(np.sqrt((err**2).mean())),
            "final_error": float(final),
        }
        rows.append(_tracking_row(robot, name, res, ref))
    hold = duration - ref.duration
    lines.append(
        f"reference: the time-optimal trajectory, then {hold:.1f} s holding; PD gains from the largest "
        f"m_ii over the workspace for ts = {ts} s; computed torque wn = {wn:.1f} rad/s, zeta = 1"
    )
    lines.append(
        f"control rate {1 / dt / 1000:g} kHz: the PD loop's fastest mode along the reference is "
        f"{rate:.0f} 1/s (control.closed_loop_rate)"
        + (
            ""
            if steps == 1
            else f": too fast for a 1 ms step (1 ms x {rate:.0f} 1/s = {rate * 1e-3:.2f}"
            " > 0.5): the gains are sized for each joint's largest m_ii on its own, and M along the"
            " path, coupling included, is lighter"
        )
    )
    fingers = ["peak error [mm]", "final error [mm]"] if robot.prismatic.any() else []
    revolute = ["peak error [deg]", "rms error [deg]", "final error [deg]"]
    tau = "peak |tau| [N m|N]" if fingers else "peak |tau| [N m]"
    lines.append(rp.table(["controller", *revolute, *fingers, tau], rows))
    lines += _gravity_note(robot, runs)
    if robot.has_friction:
        lines.append(
            "(final errors while holding are Coulomb friction's dead band, about |G| Tc / kp;"
            " PD also sags under gravity)"
        )
    png = plot.tracking(runs, outs.path("tracking.png"), title=f"{robot.name}: tracking error")
    return lines, summary, runs["computed torque"], [png]


def _tracking_row(robot, name, res, ref) -> list:
    """One row of section 6's table: the errors of the revolute joints in deg (peak, rms, final at the
    end of the hold) and, for a robot with prismatic joints, theirs in mm (peak, final)."""
    rev = ~robot.prismatic
    err = np.abs(res.tracking_error)
    final = np.abs(res.q[-1] - ref(ref.duration)[0])
    row = [
        name,
        rp.num(np.degrees(err[:, rev].max()), 4),
        rp.num(np.degrees(np.sqrt((err[:, rev] ** 2).mean())), 4),
        rp.num(np.degrees(final[rev].max()), 5),
    ]
    if robot.prismatic.any():
        row += [rp.num(1e3 * err[:, ~rev].max(), 3), rp.num(1e3 * final[~rev].max(), 3)]
    return [*row, rp.num(np.abs(res.tau).max(), 1)]


def _gravity_note(robot, runs) -> list[str]:
    """Why PD + gravity can peak higher than PD (the Panda's wrist), when it does: said, with the joint."""
    pd, pdg = (np.abs(runs[k].tracking_error[:, ~robot.prismatic]) for k in ("PD", "PD + gravity"))
    if pdg.max() <= pd.max():
        return []
    j = robot.joint_names[int(np.flatnonzero(~robot.prismatic)[np.argmax(pdg.max(axis=0))])]
    return [
        f"(PD + gravity peaks higher than PD here, on {j}: g(q) removes the sag PD holds at rest (the"
        " final errors), not the inertial and coupling torques of the motion, which set independent-joint"
        " PD's peak; with g(q) the heavy joints follow another path and load that softly tuned joint more)"
    ]


def _animation(robot, result, outs):
    with Viewer(robot, verbose=False) as viewer:
        if robot.table is not None:
            viewer.show_frames()
        viewer.play(result, fps=30)
        tool = np.array([robot.fk(q)[:3, 3] for q in result.q[::20]])
        viewer.trace(tool)
        page = viewer.save_html(outs.path(f"{safe_name(robot.name)}_animation.html"))
    return page


def output_names(name: str) -> list[str]:
    """The files the demo writes for robot ``name`` (made a file name by :func:`safe_name`), in its
    output folder."""
    name = safe_name(name)
    return [
        f"{name}_planning.html",
        "manipulability.png",
        "trajectory.png",
        "tracking.png",
        f"{name}_force.html",
        "force.png",
        f"{name}_animation.html",
        "summary.json",
    ]


def _check_robot(bot) -> None:
    """RobotError unless the demo can run on ``bot``: a fixed-base chain of 1-DoF joints (DH extraction,
    the IK and the simulation need one) with lower < upper limits (the via points, the IK seeds and the
    gain design sample within them)."""
    m = bot.model
    other = [f"{m.names[i]!r} ({j.shortname()})" for i, j in enumerate(m.joints) if i > 0 and (j.nq != 1 or j.nv != 1)]
    if other:
        raise RobotError(
            f"manip demo needs a fixed-base robot with revolute and prismatic joints only; {bot.name} has "
            + ", ".join(other[:3])
            + (" ..." if len(other) > 3 else ""),
            robot=bot.name,
        )
    stuck = [n for n, lo, hi in zip(bot.joint_names, bot.lower, bot.upper) if not hi > lo]
    if stuck:
        raise RobotError(
            f"manip demo needs joint limits with lower < upper; {bot.name} has none for "
            + ", ".join(repr(n) for n in stuck),
            robot=bot.name,
        )


def _check_out(out: str | Path, names: list[str], force: bool) -> None:
    """FileError, before anything runs, if ``out`` is a file or holds any of ``names`` without ``force``
    (a folder or a device of one of those names is refused, ``force`` or not)."""
    for name in names:  # a name too long for the file system: named, before any stat says ENAMETOOLONG
        check_path(Path(out) / name, "--out")
    for part in (Path(out), *Path(out).parents):  # a file below a file too, before the demo runs (not at its end)
        if part.exists() and not part.is_dir():
            where = "a file, not a folder" if part == Path(out) else f"below the file {part}, not in a folder"
            raise FileError(f"--out {out}: {where}", path=out)
    there = [n for n in names if (Path(out) / n).exists() or (Path(out) / n).is_symlink()]
    for n in there:
        check_target(Path(out) / n, force=True)
    if there and not force:
        listed = ", ".join(there[:3]) + (", ..." if len(there) > 3 else "")
        message = f"{out} holds the outputs of an earlier run ({listed}); pass --force to overwrite them"
        raise FileError(message, path=out)


def run(quick: bool = False, robot: str = "puma560", out: str | Path = "out", force: bool = False) -> int:
    """Run the demo on ``robot`` and print the report; outputs go to ``out``. Returns the exit status.

    Raises:
        ManipError: ``out`` is a file or below one, or holds outputs of an earlier run and ``force`` is False.
    """
    t_start = time.perf_counter()
    bot = Robot.load(robot)
    _check_robot(bot)
    _check_out(out, output_names(bot.name), force)
    with OutputSet(out, output_names(bot.name), force=force) as outs:  # all files, or none on an error or signal
        return _run(bot, outs, quick, t_start)


def _run(bot, outs: OutputSet, quick: bool, t_start: float) -> int:
    # One function of 60-odd lines on purpose: the demo's steps in the order they print, each one's
    # results (the table, the reference trajectory, the tracked run) feeding the next ones.
    print(
        f"manip demo on {bot.name}: {bot.nq} joints, {bot.mass:.2f} kg, end effector {bot.ee!r}"
        + (" (quick)" if quick else "")
    )
    steps = _Steps(["DH and URDF", "IK", "planning", "Jacobian", "trajectory", "control", "force", "animation"])
    summary: dict = {"robot": bot.name, "dof": bot.nq, "quick": quick}
    outputs = []
    try:
        lines, summary["dh"], table = steps.run("DH and URDF", _dh, bot)
        print("\n".join(lines))
        lines, summary["ik"] = steps.run("IK", _ik, bot, table, quick)
        print("\n".join(lines))
        lines, summary["planning"], pages = steps.run("planning", _demo_planning.run, bot, outs, quick)
        print("\n".join(lines))
        outputs += pages
        lines, summary["jacobian"], pngs = steps.run("Jacobian", _jacobian, bot, table, outs)
        print("\n".join(lines))
        outputs += pngs
        lines, summary["trajectory"], ref, pngs = steps.run("trajectory", _trajectory, bot, table, outs, quick)
        print("\n".join(lines))
        outputs += pngs
        lines, summary["control"], ct_run, pngs = steps.run("control", _control, bot, ref, outs, quick)
        print("\n".join(lines))
        outputs += pngs
        lines, summary["force"], files = steps.run("force", _demo_force.run, bot, outs, quick)
        print("\n".join(lines))
        outputs += files
        outputs.append(steps.run("animation", _animation, bot, ct_run, outs))
    finally:
        steps.close()
    summary["timings_s"] = steps.timings
    summary["outputs"] = [str(outs.final(p)) for p in outputs]
    write_atomic(outs.path("summary.json"), json.dumps(summary, indent=2, default=_json) + "\n")
    outs.commit()
    print(rp.section("Outputs"))
    for p in [*outputs, "summary.json"]:
        print(f"  {outs.final(p)}")
    timing = ", ".join(f"{k} {v:.1f} s" for k, v in steps.timings.items())
    print(f"done in {time.perf_counter() - t_start:.1f} s ({timing}); open the animation page in a browser")
    return 0


def _json(x):
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    return str(x)
