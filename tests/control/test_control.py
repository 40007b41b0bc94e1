"""manip.control: design formulas, measured metrics, controllers and their bad input."""

import warnings

import numpy as np
import pytest

from manip import Robot, control, sim
from manip.errors import ManipError, ShapeError


@pytest.mark.parametrize("zeta", [0.2, 0.5, 0.7, 1.0, 1.5])
def test_second_order_figures(zeta):
    wn = 3.0
    r = control.second_order(zeta, wn)
    assert r.settling_time_notes == pytest.approx(4 / (zeta * wn))
    t = np.linspace(0, 40, 400001)
    y = control.step_response(zeta, wn, t)
    m = control.response_metrics(t, y, 1.0)
    assert m.settling_time == pytest.approx(r.settling_time, abs=2e-4)
    assert m.rise_time == pytest.approx(r.rise_time, abs=2e-4)
    if zeta < 1:
        assert r.overshoot == pytest.approx(np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2)))
        assert m.overshoot == pytest.approx(r.overshoot, rel=1e-4)
        assert r.damped_frequency == pytest.approx(wn * np.sqrt(1 - zeta**2))
    else:
        assert r.overshoot == 0.0 and m.overshoot < 1e-9


def test_step_response_solves_the_ode():
    zeta, wn = 0.4, 5.0
    t = np.linspace(0, 3, 30001)
    y = control.step_response(zeta, wn, t)
    yd, ydd = np.gradient(y, t), np.gradient(np.gradient(y, t), t)
    np.testing.assert_allclose((ydd + 2 * zeta * wn * yd + wn**2 * y)[100:-100], wn**2, rtol=1e-3)


def test_pd_gains_modes_and_warnings():
    kp, kd = control.pd_gains(2.0, settling_time=0.5, exact=True)
    wn = np.sqrt(kp / 2.0)
    assert control.second_order(1.0, wn).settling_time == pytest.approx(0.5, rel=1e-6)
    kp, kd = control.pd_gains(np.array([1.0, 4.0]), wn=2.0)
    np.testing.assert_allclose(kp, [4.0, 16.0])
    with pytest.warns(control.ResonanceWarning):
        control.pd_gains(1.0, wn=30.0, resonance=50.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        control.pd_gains(1.0, wn=20.0, resonance=50.0)
    with pytest.raises(ManipError, match="exactly one"):
        control.pd_gains(1.0, wn=2.0, settling_time=1.0)
    with pytest.raises(ManipError, match="mass"):
        control.pd_gains(-1.0, wn=2.0)


@pytest.mark.parametrize(
    "make",
    [
        lambda: control.PD(-1.0, 2.0, [0.0, 0.0]),
        lambda: control.PD([1.0, 2.0, 3.0], 2.0, [0.0, 0.0]),
        lambda: control.PD(1.0, np.nan, [0.0, 0.0]),
        lambda: control.PID(1.0, -0.1, 1.0, [0.0, 0.0], dt=1e-3),
        lambda: control.PID(1.0, 0.1, 1.0, [0.0, 0.0], dt=0.0),
        lambda: control.ComputedTorque(Robot.load("planar2"), 1.0, [1.0], [0.0, 0.0]),
        lambda: control.ComputedTorque(Robot.load("planar2"), 1.0, 1.0, [0.0, 0.0, 0.0]),
    ],
)
def test_bad_gains_and_references_raise(make):
    with pytest.raises((ManipError, ShapeError)):
        make()


def test_pid_removes_a_constant_disturbance_and_limits_windup():
    arm = Robot.load("planar2")
    target = np.array([0.4, -0.3])
    pid = control.PID(200.0, 400.0, 40.0, target, dt=1e-3)
    res = sim.simulate(arm, pid, 6.0, 1e-3, np.zeros(2))
    assert np.abs(res.q[-1] - target).max() < 1e-4  # the integral takes over gravity
    clamped = control.PID(200.0, 400.0, 40.0, target, dt=1e-3, integral_limit=0.001)
    sim.simulate(arm, clamped, 1.0, 1e-3, np.zeros(2))
    assert np.abs(clamped.integral).max() <= 0.001 + 1e-15
    clamped.reset()
    assert not clamped.integral.any()


def test_resolved_rate_controller_reaches_a_pose():
    puma = Robot.load("puma560")
    q0 = np.radians([5, 45, -170, 10, 50, 5])
    target = puma.fk(q0 + np.radians([5, -5, 5, 5, -5, 5]))
    ctrl = control.ResolvedRate(puma, target, gain=4.0, kv=80.0)
    res = sim.simulate(puma, ctrl, 3.0, 1e-3, q0)
    err = ctrl.task_error(3.0, res.q[-1])
    assert np.linalg.norm(err) < 1e-3


def test_response_metrics_shapes_and_errors():
    t = np.linspace(0, 1, 101)
    Y = np.column_stack([t, 2 * t])
    m = control.response_metrics(t, Y, [1.0, 2.0])
    assert m.overshoot.shape == (2,) and m.steady_state_error == pytest.approx([0.0, 0.0])
    with pytest.raises(ManipError, match="step"):
        control.response_metrics(t, Y, [0.0, 0.0])


def test_closed_loop_rate_of_one_link_is_kd_over_m():
    """One joint: eig(M^-1 Kd) = kd / m and sqrt(eig(M^-1 Kp)) = sqrt(kp / m), m = M(q) from CRBA."""
    import pinocchio as pin

    model = pin.Model()
    j = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "j1")
    model.appendBodyToJoint(j, pin.Inertia(2.0, np.array([0.5, 0, 0]), np.diag([0.01, 0.02, 0.03])), pin.SE3.Identity())
    model.addFrame(pin.Frame("tool", j, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    arm = Robot(model)
    m = 0.03 + 2.0 * 0.5**2  # I_zz about the axis plus m r^2
    np.testing.assert_allclose(arm.mass_matrix([0.0])[0, 0], m)
    np.testing.assert_allclose(control.closed_loop_rate(arm, [1.0], [3.0], [0.0]), 3.0 / m)
    np.testing.assert_allclose(control.closed_loop_rate(arm, [100.0], [0.1], [[0.0], [1.0]]), np.sqrt(100.0 / m))
    with pytest.raises(ShapeError):
        control.closed_loop_rate(arm, [1.0, 2.0], [1.0], [0.0])
    with pytest.raises(ManipError, match="non-negative"):
        control.closed_loop_rate(arm, [1.0], [-1.0], [0.0])


def test_closed_loop_rate_predicts_when_a_digital_pd_diverges():
    """The Panda's independent-joint gains (ts = 0.3 s) at a pose with joints 1 and 3 aligned: the rate
    is far above every kd_i / m_ii(q); a 1 kHz loop diverges, a step of 0.5 / rate holds the pose."""
    panda = Robot.load("panda")
    kp, kd = control.independent_joint_gains(panda, settling_time=0.3, samples=200)
    q0 = (panda.lower + panda.upper) / 2
    q0[[0, 1, 2]] = 0.0
    rate = control.closed_loop_rate(panda, kp, kd, q0)
    assert rate > 10 * (kd / np.diag(panda.mass_matrix(q0))).max()
    hold = control.PD(kp, kd, q0 + 0.01)
    with pytest.raises(sim.SimulationDiverged, match="closed_loop_rate"):  # the message points at the cure
        sim.simulate(panda, hold, 0.1, 1e-3, q0, integrator="semi-implicit")
    steps = int(np.ceil(rate * 1e-3 / 0.5))
    res = sim.simulate(panda, hold, 1.0, 1e-3 / steps, q0, integrator="semi-implicit")
    assert np.abs(res.v[-1]).max() < 0.01 * np.abs(res.v).max()  # dying out (PD sags under gravity, then holds)


def test_max_inertia_keeps_continuous_joints_on_the_circle():
    """A continuous base joint (cos, sin) under a revolute one: the coordinate-wise refinement moves
    only the revolute coordinate, so every maximiser is a valid configuration; m11 peaks with the
    arm stretched out (q2 = 0 for this arm along x), at m l^2 + I."""
    import pinocchio as pin

    model = pin.Model()
    j1 = model.addJoint(0, pin.JointModelRUBZ(), pin.SE3.Identity(), "base")
    j2 = model.addJoint(j1, pin.JointModelRY(), pin.SE3.Identity(), "shoulder")
    model.appendBodyToJoint(
        j2, pin.Inertia(2.0, np.array([1.0, 0, 0]), np.diag([0.01, 0.01, 0.01])), pin.SE3.Identity()
    )
    model.addFrame(pin.Frame("tool", j2, 0, pin.SE3(np.eye(3), np.array([1.0, 0, 0])), pin.FrameType.OP_FRAME))
    model.lowerPositionLimit[2], model.upperPositionLimit[2] = -1.5, 1.5
    arm = Robot(model)
    m, Q = control.max_inertia(arm, samples=100)
    np.testing.assert_allclose(np.hypot(Q[:, 0], Q[:, 1]), 1.0, atol=1e-12)
    np.testing.assert_allclose(m[0], 2.0 * 1.0**2 + 0.01, rtol=1e-9)
