"""The demo's force-control step (notes, ch. 1, Figure 1.14): slide the tool across a table at 10 N.

"In order for a manipulator to slide across a surface while applying a constant force, a hybrid
position-force control system must be used." The robot, its tool pointing down, touches a table (a
slab of stiffness k_e, Coulomb friction), presses with 10 N along the table's normal and moves
0.3 m across it at 0.1 m/s. Side by side, under the same contact:

* hybrid position/force (Raibert and Craig, decoupled through Lambda): force along the normal, position
  along the others, the force loop's gains from :func:`manip.control.force_gains`;
* Cartesian impedance only: a spring reference 10 N / K_z below the surface, no force sensor;
* position control only (operational-space PD on the path at the 10 N depth of the modelled table),
  with the real table 5 mm higher than modelled, and 5 mm lower: the notes' reason for force
  control, a huge force or none.

For each: peak and RMS force error while sliding, the peak position error across the surface (in its
plane, against the path), and the time out of contact (lift-off) after the first touch.
"""

from __future__ import annotations

import math

import numpy as np

from .. import control, ik, sim
from .. import taskspace as ts
from .._util import report as rp
from .._util.io import safe_name
from ..collision import Scene
from ..robot.robot import Robot
from ..spatial import transform
from ..viewer import plot
from ..viewer.viewer import Viewer

FORCE = 10.0  # [N] the robot presses on the table
STIFFNESS = 2e4  # [N/m] the table's k_e: 10 N presses it 0.5 mm
DAMPING = 200.0  # [N s/m] the table's contact damping (Kelvin-Voigt)
FRICTION = 0.2  # Coulomb's mu between tool and table
SLIDE, SPEED = 0.3, 0.1  # [m], [m/s]: across the table along world y
PRESS, HOLD = 0.6, 0.4  # [s] pressing before the slide, holding after it
OFFSET = 0.005  # [m] the position-only runs' table error
APPROACH = 0.01  # [m] the position-only runs start this far above the modelled table
TABLE_THICKNESS = 0.05  # [m]
KP = 2500.0  # [1/s^2] the position loop: omega_n = 50 rad/s, zeta = 1
DOWN = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])  # tool z axis along -world z
#: where the bundled arms start: the tool point over the table (other robots: the tool's position at
#: their mid-range configuration)
STARTS = {"puma560": (0.5, -0.15, 0.1), "panda": (0.45, -0.15, 0.25)}
PANDA_READY = (0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4, 0.02, 0.02)


def run(robot: Robot, outs, quick: bool):
    """(report lines, summary, the hybrid run's page and plot paths) of the step; a robot that cannot
    do it (fewer than six joints, no tool-down start) gets a line saying why, nothing else."""
    lines = [rp.section("7. Force control: slide across a table at 10 N (course ch. 1, Fig. 1.14)")]
    start = _start(robot)
    if isinstance(start, str):
        lines.append(f"skipped: {start}")
        return lines, {"skipped": start}, []
    q0, T0 = start
    T1 = T0.copy()
    T1[1, 3] += SLIDE
    # 0.5 s blends at both ends; the line leaves T0 after the press
    line = control.pose_line(T0, T1, SLIDE / SPEED + 1.0, v_max=SPEED, start=PRESS)
    duration, dt = PRESS + line.duration + HOLD, 1e-3
    m_z = ts.task_mass(robot, q0, [0.0, 0.0, 1.0])
    gains = control.force_gains(m_z, STIFFNESS, wn=_force_wn(m_z, dt), zeta=1.0, dt=dt)
    table_z = T0[2, 3]
    runs = {}
    for name, (controller, offset, q_start) in _controllers(robot, q0, T0, line, gains).items():
        scene = _table_scene(robot, T0, offset)
        contact = sim.Contact(scene, stiffness=STIFFNESS, damping=DAMPING, friction=FRICTION)
        integrator = "semi-implicit" if quick else "rk4"
        runs[name] = sim.simulate(robot, controller, duration, dt, q_start, contact=contact, integrator=integrator)
    lines.append(
        f"{robot.name}: tool down on a table at z = {rp.num(table_z, 3)} m (k_e = {STIFFNESS:g} N/m, damping "
        f"{DAMPING:g} N s/m, mu = {FRICTION}); press {FORCE:g} N, then {SLIDE} m along y at {SPEED} m/s; "
        f"{duration:.2f} s at {1 / dt:g} Hz"
    )
    lines.append(
        f"force loop: task mass along the normal {m_z:.2f} kg, the contact alone rings at "
        f"{gains.contact_frequency:.1f} rad/s; wn = {gains.wn:.1f} rad/s, zeta = {gains.zeta:g}: "
        f"force kp = {gains.kp:.3f}, kd = {gains.kd:.1f} N s/m (control.force_gains)"
    )
    errors = _errors(robot, runs, line)  # the tool against the path, once: for the table and the plot
    table, summary = _table(runs, errors)
    lines += [
        table,
        "(errors while sliding, from the slide's start; position error: in the table's plane, against the path)",
    ]
    png = plot.contact_forces(runs, FORCE, outs.path("force.png"), errors, title=f"{robot.name}: sliding at 10 N")
    page = _page(robot, runs["hybrid position/force"], _table_scene(robot, T0, 0.0), outs)
    summary["task_mass"], summary["force_gains"] = m_z, {"kp": gains.kp, "kd": gains.kd, "wn": gains.wn}
    return lines, summary, [page, png]


def _force_wn(m_z: float, dt: float) -> float:
    """The force loop's omega_n: 1.4 times the contact's own sqrt(k_e / m) (a positive force gain),
    kept within a tenth of the control rate (force_gains warns beyond it) when the contact allows."""
    contact = math.sqrt(STIFFNESS / m_z)
    return max(1.05 * contact, min(1.4 * contact, 0.095 / dt))


def _table(runs: dict, errors: dict) -> tuple[str, dict]:
    """The side-by-side table of the runs' figures, and the figures by run."""
    summary, rows = {}, []
    for name, res in runs.items():
        figures = summary[name] = _figures(res, *errors[name])
        rows.append(
            [
                name,
                rp.num(figures["peak_force_error"], 2),
                rp.num(figures["rms_force_error"], 2),
                rp.num(1000 * figures["peak_position_error"], 2),
                rp.num(figures["lift_off"], 3),
            ]
        )
    headers = ["controller", "peak |f - 10 N| [N]", "rms [N]", "peak error in the plane [mm]", "lift-off [s]"]
    return rp.table(headers, rows), summary


def _start(robot: Robot):
    """(q0, T0): the tool pointing down with its point on the table, or the reason there is none."""
    if robot.nv < 6:
        return f"{robot.name} has {robot.nv} joints; pressing while sliding needs a 6-joint arm or more"
    named = dict(robot.table.configurations) if robot.table is not None else {}
    seed = np.array(named["qn"]) if "qn" in named else (np.array(PANDA_READY) if robot.name == "panda" else None)
    if seed is None:
        seed = np.clip((robot.lower + robot.upper) / 2, robot.lower, robot.upper)
    p0 = STARTS.get(robot.name, tuple(robot.fk(seed)[:3, 3]))
    q = seed
    for y in (0.0, SLIDE):  # the slide's end must be reachable too; the start's solution is kept
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = DOWN, np.add(p0, (0.0, y, 0.0))
        res = ik.solve(robot, T, q0=q)
        if not res.success:
            return f"no tool-down configuration reaches {rp.vector(T[:3, 3], 3)} ({res.reason})"
        if y == 0.0:
            q0, T0 = res.q, robot.fk(res.q)
        q = res.q
    return q0, T0


def _controllers(robot, q0, T0, line, gains):
    """{name: (controller, table offset [m], initial q)}: the schemes of the module doc. The position
    loop is stiff (omega_n = 50 rad/s), as a position-controlled arm's is; the position-only runs start
    with the tool APPROACH above the modelled table and come down onto it while pressing."""
    press = lambda t: FORCE * _ramp(t / 0.3)  # noqa: E731  the desired force rises over 0.3 s
    ref = line  # T0 while pressing, the line, then T1
    posture = q0 if robot.nv > 6 else None
    hybrid = control.HybridForcePosition(
        robot,
        line,
        S=[0, 0, 1, 0, 0, 0],
        wrench=lambda t: np.array([0.0, 0.0, -press(t), 0.0, 0.0, 0.0]),
        kp=KP,
        force_kp=gains.kp,
        force_kd=gains.kd,
        force_ki=20.0,
        posture=posture,
        q0=q0,
    )
    kz = 1000.0
    sunk = lambda t: _shift(ref(t), -press(t) / kz)  # noqa: E731  the spring's rest 10 N / K_z deep
    impedance = control.CartesianImpedance(
        robot, sunk, stiffness=[4000.0, 4000.0, kz, 300.0, 300.0, 300.0], posture=posture
    )
    # the modelled 10 N depth, reached from APPROACH above the surface during the press
    depth = lambda t: _shift(ref(t), APPROACH * (1.0 - _ramp(t / PRESS)) - press(t) / STIFFNESS)  # noqa: E731
    position = control.OperationalSpace(robot, depth, kp=KP, posture=posture)
    up = T0.copy()
    up[2, 3] += APPROACH
    q_up = ik.solve(robot, up, q0=q0).q
    return {
        "hybrid position/force": (hybrid, 0.0, q0),
        "impedance only": (impedance, 0.0, q0),
        "position only, table +5 mm": (position, OFFSET, q_up),
        "position only, table -5 mm": (position, -OFFSET, q_up),
    }


def _ramp(s: float) -> float:
    """0 -> 1 smoothly (3 s^2 - 2 s^3) for s in [0, 1]."""
    s = min(max(s, 0.0), 1.0)
    return s * s * (3.0 - 2.0 * s)


def _shift(ref, dz: float):
    T, twist, accel = ref
    T = T.copy()
    T[2, 3] += dz
    return T, twist, accel


def _figures(res, along: np.ndarray, across: np.ndarray) -> dict:
    """Peak and RMS |f_n - FORCE| and the peak in-plane position error while sliding, and the time out
    of contact after the first touch."""
    c = res.contact
    sliding = res.t >= PRESS
    err = np.abs(c.normal_force[sliding] - FORCE)
    touched = np.flatnonzero(c.in_contact)
    lift = float((~c.in_contact[touched[0] :]).sum() * res.dt) if touched.size else float(res.t[-1])
    return {
        "peak_force_error": float(err.max()),
        "rms_force_error": float(np.sqrt((err**2).mean())),
        "peak_force": float(c.normal_force.max()),
        "peak_position_error": float(np.hypot(along, across)[sliding].max()),
        "lift_off": lift,
    }


def _errors(robot, runs: dict, line) -> dict:
    """{name: (along, across)} [N+1, m]: the tool's position error against the path, along the slide
    (world y) and across it in the table's plane (world x)."""
    t = next(iter(runs.values())).t  # every run samples the same times
    goal = np.array([line(tk)[0][:3, 3] for tk in t])
    out = {}
    for name, res in runs.items():
        error = np.array([robot.fk(q)[:3, 3] for q in res.q]) - goal
        out[name] = (error[:, 1], error[:, 0])
    return out


def _table_scene(robot, T0, offset: float) -> Scene:
    """The table: a slab in front of the robot whose top is ``offset`` above the tool point at T0,
    reaching 0.25 m around the slide (a half-space would cut through the robot's base)."""
    scene = Scene(robot)
    size = (0.5, SLIDE + 0.5, TABLE_THICKNESS)
    centre = T0[:3, 3] + (0.0, SLIDE / 2, offset - TABLE_THICKNESS / 2)
    scene.add_box("table", size, transform(p=centre))
    return scene


def _page(robot, res, scene: Scene, outs):
    """The hybrid run's animation page: the table, the contact point and the force arrow."""
    centre = np.array(scene.obstacles["table"].T[:3, 3])
    with Viewer(robot, verbose=False) as viewer:
        viewer.show_scene(scene, opacity=0.6)
        viewer.set_camera(position=centre + (1.0, -1.2, 0.8), target=centre)  # the table, from the side
        viewer.play(res, fps=30)
        return viewer.save_html(outs.path(f"{safe_name(robot.name)}_force.html"))
