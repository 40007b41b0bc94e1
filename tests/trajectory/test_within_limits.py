"""A time-optimal trajectory stays within its limits (issue 26: up to 1.9e-4 over before).

Checked independently of manip's derivatives: the positions q(t) are sampled densely and
differentiated by central differences (a difference quotient is an average of the derivative over
its interval, so it never exceeds the true peak), and the torques come from Pinocchio's rnea on
those differences. The only slack is the rounding of the differences (1e-7 of the limit).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip import trajectory as tr

ROUNDING = 1e-7  # central differences of positions at h ~ 1e-4 s: rounding ~ 1e-12 / h^2 relative


def _independent_ratios(robot, traj, samples=20001):
    """(velocity, acceleration, torque) ratios of ``traj`` from its sampled positions alone."""
    t = np.linspace(0.0, traj.duration, samples)
    h = t[1] - t[0]
    Q = traj(t)[0]
    QD = (Q[2:] - Q[:-2]) / (2 * h)
    QDD = (Q[2:] - 2 * Q[1:-1] + Q[:-2]) / (h * h)
    model, data = robot.model, robot.model.createData()
    tau = np.array([pin.rnea(model, data, q, v, a) for q, v, a in zip(Q[1:-1:4], QD[::4], QDD[::4])])
    return (
        float((np.abs(QD) / robot.velocity_limit).max()),
        QDD,
        float((np.abs(tau) / robot.effort_limit).max()),
    )


def _random_paths(robot, rng, count):
    lo, hi = robot.lower, robot.upper
    mid, span = (lo + hi) / 2, np.minimum(hi - lo, 2.0)
    for _ in range(count):
        m = int(rng.integers(2, 7))
        yield mid + rng.uniform(-0.45, 0.45, (m, robot.nq)) * span


@pytest.mark.parametrize("name", ["puma560", "panda"])
def test_time_optimal_within_velocity_torque_and_acceleration_limits(name):
    """Dozens of random multi-waypoint paths (2-6 waypoints), with torque limits and with acceleration
    limits: every ratio <= 1 when sampled densely, and a limit is reached (still time-optimal)."""
    robot = Robot.load(name)
    model, data = robot.model, robot.model.createData()
    q0, v0, a0 = robot.neutral(), np.full(robot.nv, 0.3), np.full(robot.nv, 0.2)
    # the reference rnea is the one time_optimal bounds (rotor inertia in, friction out)
    np.testing.assert_allclose(pin.rnea(model, data, q0, v0, a0), robot.inverse_dynamics(q0, v0, a0, friction=False))
    rng = np.random.default_rng(26)
    worst = [0.0, 0.0, 0.0]
    for k, W in enumerate(_random_paths(robot, rng, 24)):
        acc = np.full(robot.nv, 3.0) if k % 2 else None
        traj = tr.time_optimal(robot, W, acc=acc, torque=acc is None, gridpoints=int(rng.integers(50, 400)))
        vel, QDD, torque = _independent_ratios(robot, traj)
        accel = float((np.abs(QDD) / acc).max()) if acc is not None else 0.0
        assert vel <= 1.0 + ROUNDING, (k, vel)
        assert accel <= 1.0 + ROUNDING, (k, accel)
        if acc is None:
            assert torque <= 1.0 + ROUNDING, (k, torque)
        reached = max(vel, accel, torque if acc is None else 0.0)
        assert reached >= 0.99, (k, reached)  # still time-optimal: some limit is ridden
        worst = [max(w, x) for w, x in zip(worst, (vel, accel, torque if acc is None else 0.0))]
    assert max(worst) <= 1.0 + ROUNDING


class _Free:
    """A scene with no obstacles (planning.retime's dense check then always passes)."""

    checks = 0

    def first_collision(self, Q, resolution):
        return None


@pytest.mark.parametrize("name", ["puma560", "panda"])
def test_retimed_plans_within_their_limits(name):
    """planning.retime (time_optimal on the waypoints, or segment by segment) under the torque limits:
    within them, and the planner certifies without slack (RATIO_SLACK = 0)."""
    from manip.planning import planner
    from manip.planning.retime import retime

    assert planner.RATIO_SLACK == 0.0
    robot = Robot.load(name)
    rng = np.random.default_rng(49)
    for W in _random_paths(robot, rng, 8):
        traj, info = retime(robot, _Free(), W, 0.05, certified=False)  # limits only: no scene to certify
        vel, _, torque = _independent_ratios(robot, traj)
        assert vel <= 1.0 + ROUNDING and torque <= 1.0 + ROUNDING, (vel, torque, info)
