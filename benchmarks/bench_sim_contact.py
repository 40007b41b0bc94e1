"""Simulation with contact: the Panda (9 joints with the fingers) at 1 kHz pressing its tool on the
demo's table (a plane 2 mm under the tool, k_e = 5e4 N/m, damping 200 N s/m, friction 0.2:
manip.cli.demo_force), against the same simulation without the table, with both integrators.

    python benchmarks/bench_sim_contact.py

Target (issue 25): >= 20x real time with contact (50 us per 1 ms step: the integrator and the
contact). The controller's own cost is apart: the first rows run a cheap one (gravity compensation
plus a constant J^T push and a little joint damping, ~4 numpy/Pinocchio calls), timed alone over the
run's states and subtracted for ``real_time_x_sim_only``; the last rows run the demo's
HybridForcePosition (its cost, a task-space dynamics per step, included).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from _harness import print_rows, timeit, timeit_interleaved, write

from manip import Robot, control, sim, taskspace
from manip.cli import demo_force
from manip.collision import Scene

DURATION, DT = 0.5, 1e-3
OFFSET = -0.002  # [m] the table under the tool


def _setup():
    panda = Robot.load("panda")
    q0, T0 = demo_force._start(panda)  # the demo's tool-down start over the table
    scene = Scene(panda, samples=0)
    scene.add_plane("table", offset=T0[2, 3] + OFFSET)
    contact = sim.Contact(
        scene, stiffness=demo_force.STIFFNESS, damping=demo_force.DAMPING, friction=demo_force.FRICTION
    )
    return panda, q0, T0, contact


def _cheap(panda, q0):
    model, data, fid = panda.model, panda.model.createData(), panda.frame_id()
    J = pin.computeFrameJacobian(model, data, q0, fid, pin.LOCAL_WORLD_ALIGNED)
    push = J.T @ np.array([0.0, 0.0, -10.0, 0.0, 0.0, 0.0])

    def ctrl(t, q, v):
        return pin.computeGeneralizedGravity(model, data, q) + push - 2.0 * v

    return ctrl


def _row(name, run_with, run_without=None, ctrl=None):
    res = run_with()
    touching = float(res.contact.in_contact.mean())
    fns = {"manip": run_with} if run_without is None else {"manip": run_with, "raw": run_without}
    times = timeit_interleaved(fns, dict.fromkeys(fns, 7), rounds=7, warmup=1, batch=1)
    row = {"name": name, "manip": times["manip"], "real_time_x": round(DURATION / times["manip"]["median"], 1)}
    if run_without is not None:
        row["raw"] = times["raw"]
        row["ratio"] = times["manip"]["median"] / times["raw"]["median"]
        row["real_time_x_without_contact"] = round(DURATION / times["raw"]["median"], 1)
    row["in_contact"] = round(touching, 3)
    if ctrl is not None:  # the controller alone over the run's states
        states = list(zip(res.t, res.q, res.v))
        c = timeit(lambda: [ctrl(t, q, v) for t, q, v in states], n=5, warmup=1)["median"]
        row["controller_us_per_step"] = round(1e6 * c / len(states), 2)
        row["real_time_x_sim_only"] = round(DURATION / (times["manip"]["median"] - c), 1)
    return row


def run() -> list[dict]:
    panda, q0, T0, contact = _setup()
    ctrl = _cheap(panda, q0)
    rows = []
    for integrator in ("semi-implicit", "rk4"):
        kw = dict(friction=False, progress=False, integrator=integrator)
        rows.append(
            _row(
                f"panda 1 kHz {DURATION:g} s on the demo's table, {integrator}, cheap controller",
                lambda kw=kw: sim.simulate(panda, ctrl, DURATION, DT, q0, contact=contact, **kw),
                lambda kw=kw: sim.simulate(panda, ctrl, DURATION, DT, q0, **kw),
                ctrl,
            )
        )
    m_z = taskspace.task_mass(panda, q0, [0.0, 0.0, 1.0])
    k_e = demo_force.STIFFNESS
    gains = control.force_gains(m_z, k_e, wn=1.5 * (k_e / m_z) ** 0.5, zeta=1.0, dt=DT)
    line = control.pose_line(T0, T0, 1.0)  # the demo's pressing phase: the pose held
    hybrid = demo_force._controllers(panda, q0, T0, line, gains)["hybrid position/force"][0]
    for integrator in ("semi-implicit", "rk4"):
        kw = dict(friction=False, progress=False, integrator=integrator)
        rows.append(
            _row(
                f"panda 1 kHz {DURATION:g} s on the demo's table, {integrator}, HybridForcePosition",
                lambda kw=kw: sim.simulate(panda, hybrid, DURATION, DT, q0, contact=contact, **kw),
                None,
            )
        )
    return rows


if __name__ == "__main__":
    rows = run()
    print_rows("simulation with contact (manip = with the table, raw = the same without it)", rows)
    write("sim_contact", rows)
