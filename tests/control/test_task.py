"""manip.control task space: the per-step terms against their definitions, OperationalSpace's closed loop
against the closed-form second-order response, the Panda's null-space posture, Cartesian impedance."""

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot, control, ik, sim
from manip.control.terms import TaskTerms
from manip.errors import ArgumentError, FrameNotFound, NotARotation, OptionError, ShapeError

Q_PANDA = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8, 0.02, 0.02])


@pytest.fixture(scope="module")
def panda():
    return Robot.load("panda")


@pytest.mark.parametrize("name", ["panda", "puma560"])
def test_terms_obey_the_task_space_dynamics(name):
    """Lambda xdd + mu + p = F for tau = J^T F: the task acceleration that Pinocchio's own forward
    dynamics (ABA) and the finite difference of J v give equals the commanded one (independent of the
    terms' closed form)."""
    robot = Robot.load(name)
    rng = np.random.default_rng(3)
    tt = TaskTerms(robot, None, [0, 1, 2, 3, 4, 5])
    for _ in range(3):
        q, v = robot.random_q(rng), rng.uniform(-1, 1, robot.nv)
        a_cmd = rng.uniform(-2, 2, 6)
        tt.update(q, v)
        tau = tt.torque(a_cmd)
        a = pin.aba(robot.model, pin.Data(robot.model), q, v, tau)
        h = 1e-6  # xdd = d/dt (J v) along the motion, central differences
        J = [robot.jacobian(q + s * h * v) @ (v + s * h * a) for s in (1.0, -1.0)]
        np.testing.assert_allclose((J[0] - J[1]) / (2 * h), a_cmd, atol=2e-5 * (1 + np.abs(a_cmd).max()))
        M = robot.mass_matrix(q)
        J6 = robot.jacobian(q)
        np.testing.assert_allclose(tt.inertia(), np.linalg.inv(J6 @ np.linalg.inv(M) @ J6.T), rtol=1e-6, atol=1e-8)


def test_null_space_torque_leaves_the_task_alone(panda):
    rng = np.random.default_rng(1)
    tt = TaskTerms(panda, None, [0, 1, 2, 3, 4, 5])
    q, v = Q_PANDA, rng.uniform(-1, 1, panda.nv)
    tt.update(q, v)
    a_cmd = rng.uniform(-1, 1, 6)
    xdd = []
    for tau0 in (np.zeros(panda.nv), rng.uniform(-20, 20, panda.nv)):
        a = pin.aba(panda.model, pin.Data(panda.model), q, v, tt.torque(a_cmd, None, tau0))
        xdd.append(tt.J @ a + tt.dJv)
    np.testing.assert_allclose(xdd[0], a_cmd, atol=1e-9)
    np.testing.assert_allclose(xdd[1], a_cmd, atol=1e-9)


@pytest.mark.parametrize("zeta", [0.7, 1.0])
def test_operational_space_step_is_the_closed_form_second_order(panda, zeta):
    """A 5 cm step of the Panda's tool along x (no contact) follows x(t) = 0.05 y(t) of
    control.step_response(zeta, wn) within 0.5% of the step at 1 kHz (the zero-order hold's
    departure is about wn dt / 4 ~ 0.25%); the other directions stay within 10 um."""
    wn = 10.0
    T0 = panda.fk(Q_PANDA)
    T = T0.copy()
    T[0, 3] += 0.05
    c = control.OperationalSpace(panda, T, kp=wn**2, kd=2 * zeta * wn)
    res = sim.simulate(panda, c, 1.5, 1e-3, Q_PANDA)
    P = np.array([panda.fk(q)[:3, 3] for q in res.q]) - T0[:3, 3]
    np.testing.assert_allclose(P[:, 0], 0.05 * control.step_response(zeta, wn, res.t), atol=0.005 * 0.05)
    assert np.abs(P[:, 1:]).max() < 1e-5
    m = control.response_metrics(res.t, P[:, 0], 0.05, 0.0)
    ref = control.second_order(zeta, wn)
    assert m.overshoot == pytest.approx(ref.overshoot, abs=0.005)
    assert m.settling_time == pytest.approx(ref.settling_time, abs=0.01)


def test_panda_takes_the_asked_elbow_posture_while_holding_the_tool(panda):
    """Posture q_a: another arm configuration with the same tool pose (IK from a seed with the elbow
    swung). With the posture task the arm moves to it in the null space while the tool stays put;
    without, it stays where it started."""
    T0 = panda.fk(Q_PANDA)
    res = ik.solve(panda, T0, q0=Q_PANDA + np.r_[0.4, 0, -0.4, 0, 0, 0, 0, 0, 0], restarts=0)
    assert res.success and np.abs(res.q - Q_PANDA).max() > 0.2
    q_a = res.q
    ends = {}
    for posture in (None, q_a):
        c = control.OperationalSpace(panda, T0, kp=100.0, posture=posture, posture_kp=20.0)
        out = sim.simulate(panda, c, 4.0, 1e-3, Q_PANDA)
        tool = np.array([panda.fk(q)[:3, 3] for q in out.q[::100]])
        assert np.abs(tool - T0[:3, 3]).max() < 2e-4  # the tool holds while the arm swings
        ends[posture is None] = out.q[-1]
    assert np.abs(ends[False] - q_a).max() < 0.02  # the asked posture, reached
    assert np.abs(ends[True] - Q_PANDA).max() < 0.02  # no posture task: nothing moves it


def test_posture_task_limits_the_drift_while_tracking(panda):
    """The tool follows a 10 cm line. At rest, N^T tau0 = 0 means kp (q_n - q) has no component in
    J's null space: with the posture task the end configuration's null-space offset from q_n,
    (I - J^+ J)(q - q_n), vanishes; without, the null space drifts freely."""
    T0 = panda.fk(Q_PANDA)
    T1 = T0.copy()
    T1[1, 3] += 0.1
    line = control.pose_line(T0, T1, 2.0)
    drift = {}
    for posture in (None, Q_PANDA):
        c = control.OperationalSpace(panda, line, kp=100.0, posture=posture, posture_kp=20.0)
        out = sim.simulate(panda, c, 5.0, 1e-3, Q_PANDA)
        err = max(np.abs(panda.fk(q)[:3, 3] - line(t)[0][:3, 3]).max() for t, q in zip(out.t[::20], out.q[::20]))
        assert err < 1e-4
        J = panda.jacobian(out.q[-1])
        N = np.eye(panda.nv) - np.linalg.pinv(J) @ J
        drift[posture is None] = np.linalg.norm(N @ (out.q[-1] - Q_PANDA))
    assert drift[False] < 2e-3 and drift[True] > 0.05, drift


def test_impedance_is_a_spring_at_rest():
    """The Puma under Cartesian impedance, pushed by a constant external wrench (a disturbance
    J^T F), settles where K e = -F: the displacement is F / k per direction (world axes)."""
    puma = Robot.load("puma560")
    q0 = np.array([0.0, 0.6, -0.3, 0.0, 0.5, 0.0])
    T0 = puma.fk(q0)
    K = np.array([2000.0, 1000.0, 3000.0, 50.0, 50.0, 50.0])
    F = np.array([10.0, -5.0, 6.0, 0.0, 0.0, 0.0])
    c = control.CartesianImpedance(puma, T0, stiffness=K)
    out = sim.simulate(puma, c, 3.0, 1e-3, q0, disturbance=lambda t, q, v: puma.jacobian(q).T @ F, friction=False)
    dp = puma.fk(out.q[-1])[:3, 3] - T0[:3, 3]
    np.testing.assert_allclose(dp, F[:3] / K[:3], rtol=0.02, atol=2e-5)


def test_impedance_with_inertia_shaping_has_the_asked_mass():
    """With inertia shaping Lambda_d = 4 kg and the sensor reading a constant push F along x, the tool
    starts off with x'' = F / Lambda_d (not F / Lambda(q)), and its response along x is the mass-spring-
    damper's closed form."""
    puma = Robot.load("puma560")
    q0 = np.array([0.0, 0.6, -0.3, 0.0, 0.5, 0.0])
    T0 = puma.fk(q0)
    k, lam, zeta, F = 400.0, 4.0, 1.0, 8.0
    c = control.CartesianImpedance(puma, T0, stiffness=[k, k, k, 50, 50, 50], inertia=[lam, lam, lam, 1, 1, 1])
    assert c.reads_wrench and c.sensor_frame == puma.ee
    Fw = np.array([F, 0, 0, 0, 0, 0])

    def ctrl(t, q, v):
        R = puma.fk(q)[:3, :3]
        return c(t, q, v, np.concatenate((R.T @ Fw[:3], R.T @ Fw[3:])))

    out = sim.simulate(puma, ctrl, 1.5, 1e-3, q0, disturbance=lambda t, q, v: puma.jacobian(q).T @ Fw, friction=False)
    x = np.array([puma.fk(q)[0, 3] for q in out.q]) - T0[0, 3]
    wn = np.sqrt(k / lam)
    np.testing.assert_allclose(x, F / k * control.step_response(zeta, wn, out.t), atol=0.01 * F / k)


def test_pose_line_moves_at_the_asked_speed():
    T0, T1 = np.eye(4), np.eye(4)
    T1[:3, 3] = [0.3, 0.0, 0.0]
    T1[:3, :3] = pin.exp3(np.array([0.0, 0.0, 0.5]))
    line = control.pose_line(T0, T1, 4.0, v_max=0.1)
    T, tw, acc = line(2.0)
    assert tw[0] == pytest.approx(0.1) and T[0, 3] == pytest.approx(0.15)
    assert tw[5] == pytest.approx(0.1 * 0.5 / 0.3)  # the rotation keeps pace with s
    np.testing.assert_allclose(line(5.0)[0], T1, atol=1e-12)
    from manip import trajectory

    s_ref = trajectory.lspb([0.0], [1.0], 4.0, v_max=0.1 / 0.3)  # the closed form is the library's profile
    for t in np.linspace(0.0, 4.0, 41):
        np.testing.assert_allclose(line.timing(t), [x[0] for x in s_ref(t)], atol=1e-12)
    h = 1e-6  # the twist is the derivative of the pose
    Ta, Tb = line(1.5 + h)[0], line(1.5 - h)[0]
    np.testing.assert_allclose((Ta[:3, 3] - Tb[:3, 3]) / (2 * h), line(1.5)[1][:3], atol=1e-6)
    np.testing.assert_allclose(pin.log3(Ta[:3, :3] @ Tb[:3, :3].T) / (2 * h), line(1.5)[1][3:], atol=1e-6)


def test_task_controllers_refuse_bad_input(panda):
    T0 = panda.fk(Q_PANDA)
    with pytest.raises(ArgumentError):
        control.OperationalSpace(panda, T0, kp=-1.0)
    with pytest.raises(ShapeError):
        control.OperationalSpace(panda, T0, kp=np.nan)
    with pytest.raises(ShapeError):
        control.OperationalSpace(panda, T0, kp=[1.0, 2.0])  # 6 directions
    with pytest.raises(FrameNotFound):
        control.OperationalSpace(panda, T0, frame="nowhere")
    with pytest.raises(OptionError):
        control.OperationalSpace(panda, T0, task="sideways")
    with pytest.raises(ShapeError):
        control.OperationalSpace(panda, np.eye(3))
    with pytest.raises(ShapeError):
        control.OperationalSpace(panda, T0, posture=[0.0])
    with pytest.raises(ArgumentError):
        control.CartesianImpedance(panda, T0, stiffness=[100, 100, -1, 10, 10, 10])
    with pytest.raises(ShapeError):
        control.CartesianImpedance(panda, T0, stiffness=100.0, damping=float("nan"))
    with pytest.raises(ArgumentError):
        control.CartesianImpedance(panda, T0, stiffness=100.0, inertia=0.0)
    with pytest.raises(NotARotation):
        control.CartesianImpedance(panda, T0, stiffness=100.0, axes=np.diag([1.0, 1.0, 2.0]))
    with pytest.raises(ArgumentError):
        control.CartesianImpedance(panda, T0, stiffness=100.0, axes="sideways")
    with pytest.raises(FrameNotFound):
        control.CartesianImpedance(panda, T0, stiffness=100.0, sensor_frame="nowhere")


def test_terms_agree_with_taskspace_task_dynamics():
    """The controllers' per-step kernel and manip.taskspace (written separately, on the same Pinocchio
    calls' definitions): tau = J^T (Lambda a + mu + p) for the non-redundant Puma, and Lambda."""
    from manip import taskspace

    puma = Robot.load("puma560")
    rng = np.random.default_rng(7)
    tt = TaskTerms(puma, None, [0, 1, 2, 3, 4, 5])
    for _ in range(3):
        q, v, a = puma.random_q(rng), rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)
        td = taskspace.task_dynamics(puma, q, v)
        tt.update(q, v)
        np.testing.assert_allclose(tt.inertia(), td.Lambda, rtol=1e-8, atol=1e-8)
        np.testing.assert_allclose(tt.torque(a), td.J.T @ (td.Lambda @ a + td.mu + td.p), rtol=1e-7, atol=1e-7)
