"""Frozen value types are immutable all the way down (issue 18): a DHTable's base, tool and configurations,
the arrays of results (IK, simulation, plans), a Cartesian line's knots; the caller's own arrays
stay writable, and a table still pickles (it travels to worker processes)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from manip import ik, sim, trajectory
from manip.collision.obstacles import make
from manip.dh import DHJoint, DHTable, Motor
from manip.robot import Robot


def _table():
    base = np.eye(4)
    base[2, 3] = 0.5
    return DHTable(
        (DHJoint("revolute", a=1.0), DHJoint("revolute", a=1.0)), base=base, configurations={"home": [0.1, 0.2]}
    ), base


def test_a_dh_table_is_immutable_all_the_way_down():
    table, base = _table()
    with pytest.raises(ValueError):
        table.base[0, 3] = 1.0
    with pytest.raises(ValueError):
        table.tool[0, 3] = 1.0
    with pytest.raises(TypeError):
        table.configurations["home"] = (0.0, 0.0)
    with pytest.raises(AttributeError):
        table.joints[0].a = 2.0
    base[0, 3] = 9.0  # the caller's array is the caller's
    assert table.base[0, 3] == 0.0
    copy = pickle.loads(pickle.dumps(table))
    assert (
        copy == table
        and np.array_equal(copy.base, table.base)
        and dict(copy.configurations) == dict(table.configurations)
    )
    with pytest.raises(ValueError):
        copy.base[0, 3] = 1.0


def test_a_motor_checks_itself_and_cannot_be_changed():
    m = Motor(inertia=1e-4, gear=-50, viscous=1e-3, coulomb=0.2)
    assert m.coulomb == (0.2, -0.2) and m.gear == -50.0
    with pytest.raises(AttributeError):
        m.gear = 1.0
    with pytest.raises(ValueError, match="gear"):
        Motor(gear=0)


def test_result_arrays_are_read_only():
    robot = Robot.load("planar2")
    T = robot.fk([0.3, 0.4])
    res = ik.solve(robot, T, task=[1, 1, 0, 0, 0, 1])
    batch = ik.solve_batch(robot, np.stack([T, T]), task=[1, 1, 0, 0, 0, 1])
    out = sim.simulate(robot, lambda t, q, v: np.zeros(2), 0.01, 0.001, np.zeros(2))
    puma = Robot.load("puma560")
    q0 = np.radians([5, 45, -170, 10, 50, 5])
    T0 = puma.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.05, -0.05, 0.0]
    line = trajectory.cartesian_line(puma, T0, T1, 1.0, n=4, q0=q0)
    pose = np.eye(4)
    box = make("b", "box", [0.1, 0.1, 0.1], pose)
    for arr in (res.q, batch.q, batch.success, out.q, out.tau, line.knot_times, line.knot_q, box.T):
        with pytest.raises(ValueError):
            arr[...] = 0
    pose[0, 3] = 1.0  # still the caller's, and the obstacle kept its own copy
    assert box.T[0, 3] == 0.0
    assert isinstance(line, trajectory.CartesianLine) and line.name == "cartesian line"
