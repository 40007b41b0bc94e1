"""Course notes, chapter 8 (control): PD design of one link, the two-link PD example, computed torque."""

from dataclasses import replace

import numpy as np
import pytest

from manip import Robot, control, sim
from manip import trajectory as tr
from manip.dh import DHJoint, DHTable


def one_link(m=1.0, L=1.0):
    """A link of length L with its mass m at the end, turning in a horizontal plane (no gravity torque)."""
    return Robot.from_dh(DHTable((DHJoint("revolute", a=L, mass=m, com=(0, 0, 0), effort=1e4),)))


def test_one_link_pd_design_of_the_notes():
    m, L = 1.0, 1.0
    assert control.pd_gains(m * L**2, zeta=1.0, wn=10.0) == (100.0, 20.0)


def test_settling_time_design_for_the_two_link_arm():
    arm = Robot.load("planar2")  # m1 = m2 = 1 kg at the link ends, l1 = l2 = 1 m
    m11max = 1.0 * 1.0**2 + 1.0 * (1.0 + 1.0 + 2 * 1.0 * 1.0)  # m11 at theta2 = 0, full extension
    m_max, where = control.max_inertia(arm)
    assert m_max[0] == pytest.approx(m11max, rel=1e-9)
    assert abs(np.remainder(where[0, 1] + np.pi, 2 * np.pi) - np.pi) < 1e-9  # found at theta2 = 0
    ts = 0.8
    kp, kd = control.independent_joint_gains(arm, settling_time=ts)
    assert kp[0] == pytest.approx(16 * m11max / ts**2) and kd[0] == pytest.approx(2 * np.sqrt(m11max * kp[0]))


def test_pd_step_response_is_critically_damped_with_the_exact_settling_time():
    link = one_link()
    kp, kd = control.pd_gains(1.0, zeta=1.0, wn=10.0)
    res = sim.simulate(link, control.PD(kp, kd, [1.0]), duration=2.0, dt=1e-4, q0=[0.0])
    m = control.response_metrics(res.t, res.q[:, 0], 1.0)
    exact = control.second_order(1.0, 10.0)
    assert m.overshoot < 0.005
    assert exact.settling_time == pytest.approx(5.834 / 10.0, abs=1e-3)  # not the envelope's 4 / wn
    assert m.settling_time == pytest.approx(exact.settling_time, rel=0.05)
    assert abs(m.steady_state_error) < 1e-6


def test_p_only_control_oscillates_at_the_natural_frequency():
    link = one_link(m=2.0, L=0.5)  # m L^2 = 0.5
    kp = 50.0
    res = sim.simulate(link, control.PD(kp, 0.0, [np.pi / 2]), duration=3.0, dt=1e-4, q0=[0.0])
    e = res.q[:, 0] - np.pi / 2
    ups = np.flatnonzero((e[:-1] < 0) & (e[1:] >= 0))  # upward zero crossings, one per period
    period = np.diff(res.t[ups]).mean()
    assert 2 * np.pi / period == pytest.approx(np.sqrt(kp / 0.5), rel=0.01)
    assert np.ptp(res.q[-10000:, 0]) > 2.5  # undamped: it keeps swinging about pi/2


@pytest.fixture(scope="module")
def two_link_runs():
    arm = Robot.load("planar2")  # vertical plane, gravity along -y
    q0, q1 = np.zeros(2), np.radians([60.0, -45.0])
    ref = tr.quintic(q0, q1, 2.0)
    kp, kd = control.independent_joint_gains(arm, settling_time=0.5)
    pd = sim.simulate(arm, control.PD(kp, kd, ref), 3.0, 1e-3, q0)
    ct = sim.simulate(arm, control.ComputedTorque(arm, 256.0, 32.0, ref), 3.0, 1e-3, q0)  # wn = 16, zeta = 1
    return arm, q1, kp, kd, pd, ct


def test_two_link_computed_torque_tracks_at_least_10x_better_than_pd(two_link_runs):
    _, _, _, _, pd, ct = two_link_runs
    pd_peak = np.abs(pd.tracking_error).max()
    ct_peak = np.abs(ct.tracking_error).max()
    assert ct_peak * 10 <= pd_peak, (ct_peak, pd_peak)


def test_gravity_compensation_removes_the_steady_state_error(two_link_runs):
    arm, q1, kp, kd, _, _ = two_link_runs
    plain = sim.simulate(arm, control.PD(kp, kd, q1), 4.0, 1e-3, np.zeros(2))
    comp = sim.simulate(arm, control.GravityCompensatedPD(arm, kp, kd, q1), 4.0, 1e-3, np.zeros(2))
    e_plain = control.response_metrics(plain.t, plain.q, q1).steady_state_error
    e_comp = control.response_metrics(comp.t, comp.q, q1).steady_state_error
    assert np.abs(e_plain).max() > 1e-2  # gravity sags the plain PD: e = K^-1 g
    np.testing.assert_allclose(e_plain, np.linalg.solve(np.diag(kp), arm.gravity(plain.q[-1])), rtol=2e-2)  # Kp e = g
    assert np.abs(e_comp).max() < 1e-6


@pytest.fixture(scope="module")
def puma_runs():
    puma = Robot.load("puma560")
    P = np.radians(
        [[0, 45, -180, 0, 45, 0], [20, 60, -150, 30, 30, 20], [-10, 30, -120, -20, 60, 40], [0, 45, -180, 0, 45, 0]]
    )
    ref = tr.via_points(P, [0.0, 1.0, 2.0, 3.0], velocities="spline")
    exact = sim.simulate(puma, control.ComputedTorque(puma, 400.0, 40.0, ref), 3.0, 1e-3, P[0])
    heavy = replace(
        puma.table,
        joints=tuple(
            replace(j, mass=1.2 * j.mass, inertia=tuple(tuple(1.2 * x for x in r) for r in j.inertia))
            for j in puma.table.joints
        ),
    )
    wrong = sim.simulate(
        puma, control.ComputedTorque(puma, 400.0, 40.0, ref, model=Robot.from_dh(heavy)), 3.0, 1e-3, P[0]
    )
    return exact, wrong


def test_puma_computed_torque_tracks_a_via_point_trajectory(puma_runs):
    exact, _ = puma_runs
    assert np.abs(exact.tracking_error).max() < 1e-3


def test_puma_with_a_20_percent_mass_error_tracks_worse(puma_runs):
    """The notes' point about imperfect models: with 20% too much link mass (and inertia) in the model,
    the peak tracking error grows by more than 10x, yet the feedback keeps it below 0.05 rad."""
    exact, wrong = puma_runs
    e_exact, e_wrong = np.abs(exact.tracking_error).max(), np.abs(wrong.tracking_error).max()
    assert e_wrong > 10 * e_exact
    assert e_wrong < 0.05
