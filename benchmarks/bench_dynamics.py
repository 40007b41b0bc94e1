"""Dynamics benchmark: each Robot dynamics call against the raw Pinocchio call it wraps (medians of
10,000 calls, timed in groups of 10 and in turns with the raw call, same process; Panda and
Puma 560; the dynamics derivatives against computeRNEADerivatives / computeABADerivatives), the
Robotics Toolbox on the same Puma when it is installed, and a 10 s closed-loop
simulation at 1 kHz of the Panda under computed torque.

What the raw call of a row includes: what a user of Pinocchio alone does to get the same arrays.
``pin.rnea``, ``pin.aba``, ``pin.crba`` ... return new arrays, so their raw call is the bare call.
``computeRNEADerivatives`` / ``computeABADerivatives`` return their tuple as three views of the
Data (data.dtau_dq, data.dtau_dv, data.M; data.ddq_dq, ...), overwritten by the next call, and the
Python binding has no overload that writes into arrays of one's own: a user who keeps the three
matrices copies them, so the derivative rows' raw call is the call plus a ``copy()`` of each view
(plus, with friction, the friction arithmetic on floats, whose result is new already). Those rows
also time the bare call ("raw_views", ``ratio_vs_views``): the copies' share of manip's figure.

    python benchmarks/bench_dynamics.py

Targets: wrapper <= 1.5x raw; >= 10x faster than the Toolbox on every dynamics call; simulation
>= 50x real time (semi-implicit Euler) and >= 15x (rk4), within 1.5x of a bare loop of the same calls.
"""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin
from _harness import print_rows, timeit_interleaved, toolbox, write

from manip import Robot, sim

N = 10000


def bare_friction(robot):
    """tau_f(v) as a user computes it from the model's numbers, without manip's validation: the same
    float arithmetic as manip's (G^2 B v + |G| Tc(sign v)), so that the raw rows of the friction calls
    time Pinocchio plus that arithmetic, not Pinocchio plus a validated manip call."""
    b = robot.viscous_friction
    one = np.ones(robot.nv)
    terms = list(zip(b.tolist(), (robot.friction(one) - b).tolist(), (robot.friction(-one) + b).tolist()))
    return lambda v: np.array(
        [g * x + (p if x > 0.0 else (n if x < 0.0 else 0.0)) for x, (g, p, n) in zip(v.tolist(), terms)]
    )


def aba_derivatives_with_friction(m, d, q, v, tau, friction, viscous):
    """The raw call with the motor friction, copied: ABA's derivatives at tau - tau_f(v), and d qdd/d v
    less M^-1 diag(G^2 B) (a new array)."""
    dq, dv, minv = pin.computeABADerivatives(m, d, q, v, tau - friction(v))
    return dq.copy(), dv - minv * viscous, minv.copy()


def rnea_derivatives_copied(m, d, q, v, a):
    """The raw call and a copy of each view it returns: the three matrices as a user keeps them."""
    dq, dv, M = pin.computeRNEADerivatives(m, d, q, v, a)
    return dq.copy(), dv.copy(), M.copy()


def aba_derivatives_copied(m, d, q, v, tau):
    """The raw call and a copy of each view it returns."""
    dq, dv, minv = pin.computeABADerivatives(m, d, q, v, tau)
    return dq.copy(), dv.copy(), minv.copy()


def rnea_derivatives_with_friction(m, d, q, v, a, viscous):
    """The raw call with the motor friction, copied: d tau/d v plus diag(G^2 B) (a new array)."""
    dq, dv, M = pin.computeRNEADerivatives(m, d, q, v, a)
    return dq.copy(), dv + viscous, M.copy()


def calls(robot):
    m, d = robot.model, robot.data
    rng = np.random.default_rng(0)
    q, v, a = robot.random_q(rng), rng.uniform(-1, 1, robot.nv), rng.uniform(-1, 1, robot.nv)
    fid = robot.frame_id(None)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    viscous, b, friction = np.diag(robot.viscous_friction), robot.viscous_friction, bare_friction(robot)
    return (
        q,
        v,
        a,
        [
            (
                "fk",
                lambda: robot.fk(q),
                lambda: (pin.forwardKinematics(m, d, q), pin.updateFramePlacement(m, d, fid).homogeneous),
            ),
            ("jacobian", lambda: robot.jacobian(q), lambda: pin.computeFrameJacobian(m, d, q, fid, lwa)),
            ("mass_matrix", lambda: robot.mass_matrix(q), lambda: pin.crba(m, d, q)),
            ("gravity", lambda: robot.gravity(q), lambda: pin.computeGeneralizedGravity(m, d, q)),
            ("nonlinear_effects", lambda: robot.nonlinear_effects(q, v), lambda: pin.nonLinearEffects(m, d, q, v)),
            ("coriolis", lambda: robot.coriolis(q, v), lambda: pin.computeCoriolisMatrix(m, d, q, v)),
            ("inverse_dynamics", lambda: robot.inverse_dynamics(q, v, a, None, False), lambda: pin.rnea(m, d, q, v, a)),
            ("forward_dynamics", lambda: robot.forward_dynamics(q, v, a, False), lambda: pin.aba(m, d, q, v, a)),
            # the derivatives: manip returns new arrays, Pinocchio's call views its Data (overwritten by
            # the next call): the raw call copies the views, and the bare call is timed too (views() below)
            (
                "inverse_dynamics_derivatives",
                lambda: robot.inverse_dynamics_derivatives(q, v, a, False),
                lambda: rnea_derivatives_copied(m, d, q, v, a),
            ),
            (
                "forward_dynamics_derivatives",
                lambda: robot.forward_dynamics_derivatives(q, v, a, False),
                lambda: aba_derivatives_copied(m, d, q, v, a),
            ),
        ]
        + (
            [
                (
                    "inverse_dynamics + friction",
                    lambda: robot.inverse_dynamics(q, v, a),
                    lambda: pin.rnea(m, d, q, v, a) + friction(v),
                ),
                (
                    "forward_dynamics + friction",
                    lambda: robot.forward_dynamics(q, v, a),
                    lambda: pin.aba(m, d, q, v, a - friction(v)),
                ),
                (  # raw: the call, copies, and the viscous G^2 B added to dtau/dv's diagonal
                    "inverse_dynamics_derivatives + friction",
                    lambda: robot.inverse_dynamics_derivatives(q, v, a),
                    lambda: rnea_derivatives_with_friction(m, d, q, v, a, viscous),
                ),
                (
                    "forward_dynamics_derivatives + friction",
                    lambda: robot.forward_dynamics_derivatives(q, v, a),
                    lambda: aba_derivatives_with_friction(m, d, q, v, a, friction, b),
                ),
            ]
            if robot.has_friction
            else []
        ),
    )


def views(robot, q, v, a):
    """The derivative rows' bare calls: Pinocchio's tuple of views of its Data, not copied (with
    friction, the friction arithmetic on them), timed beside the raw call to show the copies' share."""
    m, d = robot.model, robot.data
    b, friction = robot.viscous_friction, bare_friction(robot)
    rnea_d, aba_d = pin.computeRNEADerivatives, pin.computeABADerivatives
    out = {
        "inverse_dynamics_derivatives": lambda: rnea_d(m, d, q, v, a),
        "forward_dynamics_derivatives": lambda: aba_d(m, d, q, v, a),
    }
    if robot.has_friction:
        viscous = np.diag(b)

        def aba_friction():
            dq, dv, minv = aba_d(m, d, q, v, a - friction(v))
            return dq, dv - minv * b, minv

        out["inverse_dynamics_derivatives + friction"] = lambda: rnea_d(m, d, q, v, a)[1] + viscous
        out["forward_dynamics_derivatives + friction"] = aba_friction
    return out


def toolbox_calls(rtb, q, v, a):
    """The Toolbox's call for each row, computing the same thing: manip's rows without friction
    against its ``nofriction()`` copy of the Puma, the row with friction against its full model."""
    p = rtb.models.DH.Puma560()
    pn = p.nofriction()
    z = np.zeros_like(a)
    return {
        "fk": lambda: p.fkine(q),
        "jacobian": lambda: p.jacob0(q),
        "mass_matrix": lambda: p.inertia(q),
        "gravity": lambda: p.gravload(q),
        "coriolis": lambda: p.coriolis(q, v),
        "inverse_dynamics": lambda: pn.rne(q, v, a),
        "forward_dynamics": lambda: pn.accel(q, v, a),
        "nonlinear_effects": lambda: pn.rne(q, v, z),
        "inverse_dynamics + friction": lambda: p.rne(q, v, a),
        "forward_dynamics + friction": lambda: p.accel(q, v, a),
    }


def wrapper_rows() -> list[dict]:
    rows = []
    rtb = toolbox()
    for name in ("puma560", "panda"):
        robot = Robot.load(name)
        q, v, a, pairs = calls(robot)
        bare = views(robot, q, v, a)
        tb = toolbox_calls(rtb, q, v, a) if (rtb is not None and name == "puma560") else {}
        for call, ours, raw in pairs:
            # in turns, in groups of 10 calls per clock reading: the clock's own ~50 ns would otherwise
            # be 3-5% of a 1-2 us call (and of its ratio to the Toolbox)
            fns, n = {"manip": ours, "raw": raw}, {"manip": N, "raw": N}
            if call in tb:
                fns["toolbox"], n["toolbox"] = tb[call], 1000
            if call in bare:
                fns["raw_views"], n["raw_views"] = bare[call], N
            t = timeit_interleaved(fns, n)
            row = {"name": f"{call} {name}", **t, "ratio": t["manip"]["median"] / t["raw"]["median"]}
            if call in bare:  # the copies' share of the raw call, and manip against the bare call
                row["copies_ratio"] = round(t["raw"]["median"] / t["raw_views"]["median"], 3)
                row["ratio_vs_views"] = round(t["manip"]["median"] / t["raw_views"]["median"], 3)
            if call in tb:
                row["speedup_vs_toolbox"] = t["toolbox"]["median"] / t["manip"]["median"]
            rows.append(row)
    return rows


class ComputedTorque:
    """tau = M (Kp e - Kd v) + C v + g towards a fixed set point (the benchmark's own, on the Robot API)."""

    def __init__(self, robot, target, kp=100.0, kd=20.0):
        self.robot, self.target, self.kp, self.kd = robot, target, kp, kd

    def __call__(self, t, q, v):
        r = self.robot
        return r.mass_matrix(q) @ (self.kp * (self.target - q) - self.kd * v) + r.nonlinear_effects(q, v)


def bare_loop(robot, target, q, v, dt, n, rk4):
    """The same Pinocchio calls as sim.simulate + ComputedTorque, in a plain loop, no checks, no records."""
    m, d = robot.model, robot.data
    crba, nle, aba = pin.crba, pin.nonLinearEffects, pin.aba
    for _ in range(n + 1):
        tau = crba(m, d, q) @ (100.0 * (target - q) - 20.0 * v) + nle(m, d, q, v)
        if rk4:
            a1 = aba(m, d, q, v, tau)
            v2 = v + 0.5 * dt * a1
            a2 = aba(m, d, q + 0.5 * dt * v, v2, tau)
            v3 = v + 0.5 * dt * a2
            a3 = aba(m, d, q + 0.5 * dt * v2, v3, tau)
            v4 = v + dt * a3
            a4 = aba(m, d, q + dt * v3, v4, tau)
            q = q + dt / 6 * (v + 2 * v2 + 2 * v3 + v4)
            v = v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        else:
            v = v + dt * aba(m, d, q, v, tau)
            q = q + dt * v
    return q


def sim_rows() -> list[dict]:
    robot = Robot.load("panda")
    q0 = robot.neutral() + 0.1
    target = q0 + 0.3
    rows = []
    for integrator in ("semi-implicit", "rk4"):
        best, best_bare = np.inf, np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            res = sim.simulate(robot, ComputedTorque(robot, target), 10.0, 1e-3, q0, integrator=integrator)
            best = min(best, time.perf_counter() - t0)
            t0 = time.perf_counter()
            bare_loop(robot, target, q0.copy(), np.zeros(robot.nv), 1e-3, 10000, integrator == "rk4")
            best_bare = min(best_bare, time.perf_counter() - t0)
        assert np.abs(res.q[-1] - target).max() < 1e-6  # computed torque reached the set point
        rows.append(
            {
                "name": f"simulate panda 10 s @ 1 kHz, computed torque, {integrator}",
                "wall_s": round(best, 4),
                "bare_loop_s": round(best_bare, 4),
                "x_real_time": round(10.0 / best, 1),
                "ratio": best / best_bare,
            }
        )
    return rows


def run() -> list[dict]:
    return wrapper_rows() + sim_rows()


if __name__ == "__main__":
    rows = run()
    print_rows("Dynamics (median per call)", rows)
    print(f"wrote {write('dynamics', rows)}")
