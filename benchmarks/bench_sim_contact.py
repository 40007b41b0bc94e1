"""Simulation with contact: the Panda (9 joints with the fingers) at 1 kHz pressing its tool on a
table (a plane 2 mm under the tool, k_e = 1e5 N/m, friction 0.3) under gravity compensation plus a
10 N push, against the same simulation without the table.

    python benchmarks/bench_sim_contact.py

Target (issue 25): >= 20x real time with contact; the contact's cost reported as the ratio.
"""

from __future__ import annotations

import numpy as np
from _harness import print_rows, timeit_interleaved, write

from manip import Robot, sim
from manip.collision import Scene

DURATION, DT = 0.5, 1e-3


def run() -> list[dict]:
    panda = Robot.load("panda")
    q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785, 0.02, 0.02])
    T = panda.fk(q0)
    scene = Scene(panda, samples=0)
    scene.add_plane("table", offset=T[2, 3] - 0.002)
    contact = sim.Contact(scene, stiffness=1e5, damping=300.0, friction=0.3, stick_velocity=0.01)
    push = np.array([0.0, 0.0, -10.0, 0.0, 0.0, 0.0])

    def ctrl(t, q, v):
        return panda.gravity(q) + panda.jacobian(q).T @ push - 2.0 * v

    def with_contact():
        return sim.simulate(panda, ctrl, DURATION, DT, q0, friction=False, contact=contact, progress=False)

    def without():
        return sim.simulate(panda, ctrl, DURATION, DT, q0, friction=False, progress=False)

    touching = float(with_contact().contact.in_contact.mean())
    times = timeit_interleaved(
        {"manip": with_contact, "raw": without}, {"manip": 14, "raw": 14}, rounds=7, warmup=1, batch=1
    )
    row = {
        "name": f"panda 1 kHz {DURATION:g} s on a table",
        "manip": times["manip"],
        "raw": times["raw"],
        "ratio": times["manip"]["median"] / times["raw"]["median"],
        "real_time_x": round(DURATION / times["manip"]["median"], 1),
        "real_time_x_without_contact": round(DURATION / times["raw"]["median"], 1),
        "in_contact": round(touching, 3),
    }
    return [row]


if __name__ == "__main__":
    rows = run()
    print_rows("simulation with contact (manip = with the table, raw = the same without it)", rows)
    write("sim_contact", rows)
