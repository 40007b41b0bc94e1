"""manip.sim: passive energy conservation, divergence, torque limits, references."""

import numpy as np
import pytest

from manip import Robot, sim
from manip.errors import ManipError, OptionError, ShapeError


@pytest.mark.parametrize("name", ["planar2", "puma560"])
def test_passive_simulation_conserves_energy(name):
    robot = Robot.load(name)
    q0 = np.radians([30, -20]) if name == "planar2" else np.radians([10, 30, -60, 20, 40, 10])
    res = sim.simulate(robot, None, duration=2.0, dt=1e-3, q0=q0, v0=np.full(robot.nv, 0.5), friction=False)
    E = sim.energy(robot, res)
    drift = np.abs(E - E[0]).max() / abs(E[0])
    assert drift < 1e-6, drift
    assert np.ptp(res.q[:, 0]) > 0.1  # it did move
    assert res.t[-1] == pytest.approx(2.0) and res.q.shape == (2001, robot.nq)


def test_semi_implicit_euler_stays_close_and_friction_dissipates():
    robot = Robot.load("puma560")
    q0 = np.radians([10, 30, -60, 20, 40, 10])
    a = sim.simulate(robot, None, 0.5, 1e-3, q0, integrator="semi-implicit", friction=False)
    b = sim.simulate(robot, None, 0.5, 1e-3, q0, friction=False)
    assert np.abs(a.q - b.q).max() < 2e-2
    c = sim.simulate(robot, None, 1.0, 1e-3, q0, v0=np.full(6, 1.0))  # with friction: energy decreases
    E = sim.energy(robot, c)
    assert E[-1] < E[0]


def test_accelerations_are_the_forward_dynamics():
    robot = Robot.load("planar2")
    res = sim.simulate(robot, lambda t, q, v: np.array([1.0, -0.5]), 0.1, 0.01, [0.2, 0.3])
    for k in (0, 5, 10):
        np.testing.assert_allclose(res.a[k], robot.forward_dynamics(res.q[k], res.v[k], res.tau[k]), atol=1e-12)


def test_torque_limits_are_applied_and_reported():
    robot = Robot.load("planar2")  # effort limits 50 N m
    res = sim.simulate(robot, lambda t, q, v: np.array([80.0, 10.0]), 0.05, 0.01, [0.0, 0.0], torque_limits=True)
    assert (res.tau[:, 0] == 50.0).all() and res.limited[:, 0].all() and not res.limited[:, 1].any()


def test_disturbance_and_reference_recording():
    robot = Robot.load("planar2")

    class Hold:
        def __init__(self, target):
            self.target = np.asarray(target, float)

        def reference_q(self, t):
            return self.target

        def __call__(self, t, q, v):
            return robot.gravity(q) + 100 * (self.target - q) - 20 * v

    res = sim.simulate(robot, Hold([0.5, -0.2]), 3.0, 1e-3, [0.0, 0.0], disturbance=[0.0, 0.0])
    assert res.q_ref.shape == res.q.shape
    np.testing.assert_allclose(res.tracking_error[-1], 0.0, atol=2e-3)  # still settling (zeta ~ 0.45)
    pushed = sim.simulate(robot, Hold([0.5, -0.2]), 3.0, 1e-3, [0.0, 0.0], disturbance=lambda t, q, v: [5.0, 0.0])
    assert abs(pushed.tracking_error[-1, 0]) > 1e-3  # a steady push leaves a steady error under PD


def test_divergence_is_reported_with_the_step():
    robot = Robot.load("planar2")
    with pytest.raises(sim.SimulationDiverged, match=r"at step \d+ \(t = "):
        sim.simulate(robot, lambda t, q, v: 1e4 * v + 1.0, 2.0, 1e-2, [0.0, 0.0])  # positive velocity feedback
    with pytest.raises(sim.SimulationDiverged, match="non-finite"):
        sim.simulate(robot, lambda t, q, v: np.array([np.nan, 0.0]), 0.1, 0.01, [0.0, 0.0])


def test_bad_arguments():
    robot = Robot.load("planar2")
    with pytest.raises(OptionError, match="integrator"):
        sim.simulate(robot, None, 1.0, 0.01, [0, 0], integrator="euler")
    with pytest.raises(ManipError, match="whole number"):
        sim.simulate(robot, None, 1.0, 0.3, [0, 0])
    with pytest.raises(ShapeError, match="q0"):
        sim.simulate(robot, None, 1.0, 0.01, [0, 0, 0])
    with pytest.raises(ManipError, match="dt = -0.01: expected a finite number > 0"):
        sim.simulate(robot, None, 1.0, -0.01, [0, 0])


def test_progress_bar(capsys):
    """progress=True draws a tqdm bar over the steps on stderr and changes nothing in the result;
    the default shows none off a terminal (pytest's captured stderr is not one)."""
    robot = Robot.load("planar2")
    q0 = np.array([0.3, -0.2])
    quiet = sim.simulate(robot, None, 0.5, 1e-3, q0)
    assert capsys.readouterr().err == ""
    shown = sim.simulate(robot, None, 0.5, 1e-3, q0, progress=True)
    err = capsys.readouterr().err
    assert "simulate" in err and "/500" in err, err
    np.testing.assert_array_equal(shown.q, quiet.q)
    # a run that diverges still closes its bar (and raises as before)
    with pytest.raises(sim.SimulationDiverged):
        sim.simulate(robot, lambda t, q, v: np.full(2, 1e9), 1.0, 1e-3, q0, runaway=10.0, progress=True)
    from tqdm import tqdm

    assert not [b for b in tqdm._instances if b.desc.startswith("simulate")]
    # labelled with the controller's class
    from manip import control

    sim.simulate(robot, control.PD([10.0, 10.0], [1.0, 1.0], q0), 0.1, 1e-3, q0, progress=True)
    assert "simulate PD:" in capsys.readouterr().err
    with pytest.raises(OptionError) as info:
        sim.simulate(robot, None, 0.1, 1e-3, q0, progress="yes")
    assert info.value.argument == "progress"
