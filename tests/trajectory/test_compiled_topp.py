"""TOPP-RA's passes compiled (manip/trajectory/_topp_kernel.py) against toppra's own Python loop and
seidel solver on the same grid and constraints (time_optimal with COMPILED = False): the same
parametrization to rounding, on random paths of three robots with the torque limits and with
acceleration limits, within the limits at the 9 points a piece, and the same refusal (Infeasible) of
a path whose torque limits cannot hold the arm against gravity."""

from __future__ import annotations

import numpy as np
import pytest

import manip.trajectory.timeopt as timeopt
from manip import Robot
from manip.errors import Infeasible
from manip.trajectory import time_optimal


def _paths(robot, n, seed):
    rng = np.random.default_rng(seed)
    return [np.array(list(robot.random_q(rng, int(rng.integers(2, 6))))) for _ in range(n)]


def _limits(robot):
    return {
        "velocity": np.column_stack([-robot.velocity_limit, robot.velocity_limit]),
        "torque": np.column_stack([-robot.effort_limit, robot.effort_limit]),
    }


@pytest.mark.parametrize("name", ["planar2", "puma560", "panda"])
def test_compiled_passes_give_toppras_parametrization(name, monkeypatch):
    robot = Robot.load(name)
    for k, P in enumerate(_paths(robot, 4, 11)):
        grid = 30 + 10 * k
        for kw in ({"torque": True}, {"acc": np.full(robot.nv, 3.0)}):
            monkeypatch.setattr(timeopt, "COMPILED", True)
            fast = time_optimal(robot, P, gridpoints=grid, **kw)
            monkeypatch.setattr(timeopt, "COMPILED", False)
            ref = time_optimal(robot, P, gridpoints=grid, **kw)
            assert fast.duration == pytest.approx(ref.duration, rel=1e-9)
            t = np.linspace(0.0, ref.duration, 101)
            assert np.abs(fast(t)[0] - ref(t)[0]).max() < 1e-7
            if "torque" in kw:
                over = timeopt.peak_ratios(robot, fast, _limits(robot))
                assert max(over.values()) <= 1.0


def test_a_path_the_torques_cannot_hold_is_infeasible_both_ways(monkeypatch):
    robot = Robot.load("puma560")
    robot.model.effortLimit[1] = 1e-3  # the shoulder cannot hold the arm against gravity
    P = np.array([[0.0, 0.3, 0.2, 0.0, 0.0, 0.0], [0.5, 0.6, 0.4, 0.0, 0.0, 0.0]])
    for compiled in (True, False):
        monkeypatch.setattr(timeopt, "COMPILED", compiled)
        with pytest.raises(Infeasible):
            time_optimal(robot, P, torque=True, gridpoints=40)
