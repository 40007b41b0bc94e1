"""Record reference dynamics of the Puma 560 from Peter Corke's Robotics Toolbox for Python.

    python tools/refresh_toolbox_reference.py   # needs roboticstoolbox-python (the `bench` extra)

Writes tests/data/puma560_toolbox.json: rne (with friction and rotor inertia), inertia, gravload,
coriolis and accel of rtb.models.DH.Puma560 at fixed configurations, and the operational-space
terms inertia_x, coriolis_x, gravload_x (with the geometric world Jacobian jacob0, recorded too).
The values are the toolbox's, computed independently of manip; tests/course/test_ch6_dynamics.py
and tests/test_taskspace.py compare manip's against them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import roboticstoolbox as rtb

OUT = Path(__file__).resolve().parent.parent / "tests" / "data" / "puma560_toolbox.json"


def main() -> None:
    puma = rtb.models.DH.Puma560()
    rng = np.random.default_rng(560)
    cases = []
    for _ in range(5):
        q = rng.uniform(-2.0, 2.0, 6)
        qd = rng.uniform(-1.5, 1.5, 6)
        qdd = rng.uniform(-3.0, 3.0, 6)
        tau = rng.uniform(-20.0, 20.0, 6)
        cases.append(
            {
                "q": q.tolist(),
                "qd": qd.tolist(),
                "qdd": qdd.tolist(),
                "tau": tau.tolist(),
                "rne": np.asarray(puma.rne(q, qd, qdd)).tolist(),
                "inertia": np.asarray(puma.inertia(q)).tolist(),
                "gravload": np.asarray(puma.gravload(q)).tolist(),
                "coriolis": np.asarray(puma.coriolis(q, qd)).tolist(),
                "accel": np.asarray(puma.accel(q, qd, tau)).tolist(),
                # task space (geometric Jacobian: representation=None), for manip.taskspace
                "jacob0": np.asarray(puma.jacob0(q)).tolist(),
                "jacob0_dot": np.asarray(puma.jacob0_dot(q, qd)).tolist(),
                "inertia_x": np.asarray(puma.inertia_x(q, representation=None)).tolist(),
                "coriolis_x": np.asarray(puma.coriolis_x(q, qd, representation=None)).tolist(),
                "gravload_x": np.asarray(puma.gravload_x(q, representation=None)).tolist(),
            }
        )
    meta = {
        "source": "roboticstoolbox-python " + rtb.__version__ + ", rtb.models.DH.Puma560()",
        "gravity": list(puma.gravity),
    }
    OUT.write_text(json.dumps({"meta": meta, "cases": cases}, indent=1) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
