"""manip.control force control: the notes' 1-DOF mass against a spring under ForceControl against the
closed-form second-order response, Figure 1.14's hybrid task on the Panda, admittance, the gain design
and its sampled-loop bound, and bad input.

The 1-DOF checks and the tilted press use a contact written by hand (a frictionless half-space of
stiffness k_e acting on the tool point, applied as the disturbance J^T F_ext, and an ideal sensor
reading the same wrench in tool axes): a reference independent of manip.sim's contact model. The
Figure 1.14 slide runs under sim.simulate's own contact (a Scene plane, Coulomb friction), as a user's
would; the contact model's closed-form checks are in tests/sim/.
"""

import numpy as np
import pytest
import yaml

from manip import DHTable, Robot, control, sim
from manip.collision import Scene
from manip.errors import ArgumentError, ControlRateWarning, FrameNotFound, NotARotation, ShapeError
from manip.robot.robot import robots_dir


class Wall:
    """The half-space n . (x - x0) > 0 is solid for the tool point: F_ext = -k_e d n (d: penetration)."""

    def __init__(self, robot, point, normal, stiffness):
        self.robot, self.point, self.k = robot, np.asarray(point, float), stiffness
        self.n = np.asarray(normal, float)  # pointing out of the solid, towards the robot

    def world(self, q):
        d = max(0.0, -self.n @ (self.robot.fk(q)[:3, 3] - self.point))
        return np.r_[self.k * d * self.n, 0.0, 0.0, 0.0]

    def disturbance(self, t, q, v):
        return self.robot.jacobian(q).T @ self.world(q)

    def sensed(self, q):
        R = self.robot.fk(q)[:3, :3]
        F = self.world(q)
        return np.r_[R.T @ F[:3], R.T @ F[3:]]

    def loop(self, controller):
        return lambda t, q, v: controller(t, q, v, self.sensed(q))


@pytest.fixture(scope="module")
def slider():
    """The course's Cartesian (PPP) robot with link masses 6, 3 and 1 kg: its third joint moves the
    tool along world x alone, a 1 kg prismatic axis (the notes' mass against a spring)."""
    d = yaml.safe_load((robots_dir() / "cartesian.dh.yaml").read_text())
    for j, m in zip(d["joints"], (6.0, 3.0, 1.0)):
        j.update(mass=m, com=[0, 0, 0], inertia={"ixx": 0.01, "iyy": 0.01, "izz": 0.01, "ixy": 0, "ixz": 0, "iyz": 0})
    return Robot.from_dh(DHTable.from_dict(d))


Q_SLIDER = np.array([0.3, 0.3, 0.3])


@pytest.mark.parametrize("zeta", [0.5, 0.7, 1.0])
def test_one_dof_force_step_is_the_closed_form_second_order(slider, zeta):
    """ForceControl along x against a wall of k_e = 1e4 N/m touched at t = 0, gains from force_gains:
    the simulated force f(t) = f_d y(t) (control.step_response) within 1.5% of f_d at 5 kHz (the
    sampled loop departs by about wn dt / 4 = 0.75%), overshoot and settling time as predicted, and
    no steady-state error (the feed-forward)."""
    J = slider.jacobian(Q_SLIDER)[:3]
    m = 1.0 / (J @ np.linalg.inv(slider.mass_matrix(Q_SLIDER)) @ J.T)[0, 0]
    assert m == pytest.approx(1.0)  # the third link's mass alone
    ke, fd, dt = 1e4, 10.0, 2e-4
    g = control.force_gains(m, ke, wn=150.0, zeta=zeta, dt=dt)
    wall = Wall(slider, slider.fk(Q_SLIDER)[:3, 3], [-1.0, 0.0, 0.0], ke)
    c = control.ForceControl(slider, [1.0, 0.0, 0.0], fd, kp=g.kp, kd=g.kd, task="position", pose_kp=400.0)
    res = sim.simulate(slider, wall.loop(c), 0.3, dt, Q_SLIDER, disturbance=wall.disturbance)
    f = np.array([-wall.world(q)[0] for q in res.q])
    np.testing.assert_allclose(f, fd * control.step_response(zeta, g.wn, res.t), atol=0.015 * fd)
    met = control.response_metrics(res.t, f, fd, 0.0)
    assert met.overshoot == pytest.approx(g.response.overshoot, abs=0.01)
    assert met.settling_time == pytest.approx(g.response.settling_time, rel=0.1)
    assert abs(met.steady_state_error) < 1e-6 * fd


def test_one_dof_force_step_under_the_simulated_contact(slider):
    """The same step with manip.sim's own contact (a Scene plane, Kelvin-Voigt without damping, the
    sensor simulate builds) in place of the hand-written wall: the same closed form, the same bounds."""
    ke, fd, dt, zeta = 1e4, 10.0, 2e-4, 0.7
    g = control.force_gains(1.0, ke, wn=150.0, zeta=zeta, dt=dt)
    x0 = slider.fk(Q_SLIDER)[0, 3]
    scene = Scene(slider)
    scene.add_plane("wall", normal=(-1.0, 0.0, 0.0), offset=-x0)  # solid beyond x = x0
    c = control.ForceControl(slider, [1.0, 0.0, 0.0], fd, kp=g.kp, kd=g.kd, task="position", pose_kp=400.0)
    res = sim.simulate(slider, c, 0.3, dt, Q_SLIDER, contact=sim.Contact(scene, stiffness=ke))
    f = res.contact.normal_force
    np.testing.assert_allclose(f, fd * control.step_response(zeta, g.wn, res.t), atol=0.015 * fd)
    met = control.response_metrics(res.t, f, fd, 0.0)
    assert met.overshoot == pytest.approx(g.response.overshoot, abs=0.01)
    assert met.settling_time == pytest.approx(g.response.settling_time, rel=0.1)
    assert abs(met.steady_state_error) < 1e-6 * fd
    np.testing.assert_allclose(res.contact.wrench_world[-1], [-fd, 0, 0, 0, 0, 0], atol=1e-6 * fd)


def test_integral_removes_the_error_of_a_wrong_feed_forward(slider):
    """With a disturbance force of 2 N along the normal (a model error the feed-forward does not know)
    the P law leaves an error (1 + kp) f = (1 + kp) f_d + 2 N; the integral term removes it."""
    ke, fd = 1e4, 10.0
    g = control.force_gains(1.0, ke, wn=150.0, zeta=1.0)
    ends = []
    for ki in (0.0, 20.0):
        wall = Wall(slider, slider.fk(Q_SLIDER)[:3, 3], [-1.0, 0.0, 0.0], ke)
        c = control.ForceControl(slider, [1, 0, 0], fd, kp=g.kp, ki=ki, kd=g.kd, task="position")

        def push(t, q, v, wall=wall):
            return wall.disturbance(t, q, v) + slider.jacobian(q).T @ np.r_[2.0, 0, 0, 0, 0, 0]

        res = sim.simulate(slider, wall.loop(c), 2.0, 1e-3, Q_SLIDER, disturbance=push)
        ends.append(-wall.world(res.q[-1])[0])
    assert ends[0] == pytest.approx(fd + 2.0 / (1 + g.kp), rel=1e-3)
    assert ends[1] == pytest.approx(fd, abs=0.02)


@pytest.fixture(scope="module")
def panda():
    return Robot.load("panda")


Q_PANDA = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785, 0.02, 0.02])


def test_figure_1_14_hybrid_press_and_slide(panda):
    """The Panda presses its tool on a table with 10 N along the normal while moving 0.3 m across it
    at 0.1 m/s (HybridForcePosition, S = z in world), under sim.simulate's own contact (the table a
    Scene plane, k_e = 2e4 N/m, frictionless; mu = 0.2 drags the tool ~5 mm behind its kp = 400 loop)
    and the ideal sensor simulate
    builds: the force stays within 0.5 N of 10 N once settled, the tool follows the line within 1 mm
    along and across the surface."""
    T0 = panda.fk(Q_PANDA)
    T1 = T0.copy()
    T1[1, 3] += 0.3
    line = control.pose_line(T0, T1, 4.0, v_max=0.1)
    ke = 2e4
    scene = Scene(panda)
    scene.add_plane("table", normal=(0.0, 0.0, 1.0), offset=T0[2, 3])
    contact = sim.Contact(scene, stiffness=ke, damping=50.0)  # frictionless: the line is tracked to 1 mm
    J = panda.jacobian(Q_PANDA)[:3]
    m = 1.0 / (J[2] @ np.linalg.inv(panda.mass_matrix(Q_PANDA)) @ J[2])
    g = control.force_gains(m, ke, wn=1.3 * np.sqrt(ke / m), zeta=1.0, dt=1e-3)
    c = control.HybridForcePosition(
        panda, line, S=[0, 0, 1, 0, 0, 0], wrench=[0, 0, -10.0, 0, 0, 0], kp=400.0,
        force_kp=g.kp, force_ki=5.0, force_kd=g.kd, posture=Q_PANDA, q0=Q_PANDA,
    )  # fmt: skip
    res = sim.simulate(panda, c, 5.0, 1e-3, Q_PANDA, contact=contact)
    f = res.contact.normal_force
    settled = res.t > 0.3
    assert np.abs(f[settled] - 10.0).max() < 0.5
    P = np.array([panda.fk(q)[:3, 3] for q in res.q])
    ref = np.array([line(t)[0][:3, 3] for t in res.t])
    assert np.abs(P[:, :2] - ref[:, :2]).max() < 1e-3
    assert P[-1, 1] - T0[1, 3] == pytest.approx(0.3, abs=1e-3)


def test_hybrid_in_a_rotated_compliance_frame_presses_along_its_z(panda):
    """The same press on a surface tilted by 0.3 rad about x, the compliance frame's z along its
    normal: the steady contact force is 8 N along that normal."""
    from pinocchio import exp3

    R = exp3(np.array([0.3, 0.0, 0.0]))
    T0 = panda.fk(Q_PANDA)
    wall = Wall(panda, T0[:3, 3], R[:, 2], 2e4)
    c = control.HybridForcePosition(
        panda, T0, S=[0, 0, 1, 0, 0, 0], wrench=[0, 0, -8.0, 0, 0, 0], kp=400.0,
        force_kp=1.0, force_ki=5.0, force_kd=300.0, compliance=R, posture=Q_PANDA,
    )  # fmt: skip
    res = sim.simulate(panda, wall.loop(c), 2.0, 1e-3, Q_PANDA, disturbance=wall.disturbance)
    F = wall.world(res.q[-1])[:3]
    np.testing.assert_allclose(F, 8.0 * R[:, 2], atol=0.05)


def test_admittance_yields_to_a_push_as_its_virtual_spring():
    """The Puma under admittance (virtual K = 2000 N/m along x), pushed by 10 N along x through the
    sensor (a real disturbance on the arm too): the compliant reference settles 10 / 2000 = 5 mm away,
    the tool beyond it by the inner loop's own compliance, x = J M^-1 J^T F / kp (the computed-torque
    loop M (kp e) balancing J^T F); reset() clears the state."""
    puma = Robot.load("puma560")
    q0 = np.array([0.0, 0.6, -0.3, 0.0, 0.5, 0.0])
    T0 = puma.fk(q0)
    Fw = np.array([10.0, 0, 0, 0, 0, 0])
    c = control.Admittance(puma, T0, mass=2.0, damping=200.0, stiffness=[2000, 2000, 2000, 100, 100, 100])

    def ctrl(t, q, v):
        R = puma.fk(q)[:3, :3]
        return c(t, q, v, np.r_[R.T @ Fw[:3], R.T @ Fw[3:]])

    res = sim.simulate(puma, ctrl, 2.0, 1e-3, q0, disturbance=lambda t, q, v: puma.jacobian(q).T @ Fw, friction=False)
    assert c.offset[0] == pytest.approx(10.0 / 2000.0, rel=1e-3)
    assert puma.fk(c.q_ref)[0, 3] - T0[0, 3] == pytest.approx(0.005, rel=1e-3)
    q = res.q[-1]
    J = puma.jacobian(q)
    inner = (J @ np.linalg.solve(puma.mass_matrix(q), J.T @ Fw))[0] / c.kp[0]
    assert puma.fk(q)[0, 3] - T0[0, 3] == pytest.approx(0.005 + inner, abs=1e-4)
    c.reset()
    assert c.q_ref is None and not c.offset.any()


def test_force_gains_design_and_bounds():
    g = control.force_gains(2.0, 1e4, wn=100.0, zeta=0.7)
    assert g.kp == pytest.approx(2.0 * 100.0**2 / 1e4 - 1.0) and g.kd == pytest.approx(2 * 0.7 * 100.0 * 2.0)
    assert g.response.overshoot == pytest.approx(np.exp(-0.7 * np.pi / np.sqrt(1 - 0.49)))
    with pytest.raises(ArgumentError, match="contact's own frequency"):
        control.force_gains(2.0, 1e4, wn=50.0)  # below sqrt(k_e / m) = 70.7 rad/s
    with pytest.warns(ControlRateWarning):
        control.force_gains(2.0, 1e4, wn=300.0, dt=1e-3)
    with pytest.raises(ArgumentError, match="stable"):
        control.force_gains(2.0, 1e4, wn=2000.0, dt=1e-3)
    with pytest.raises(ArgumentError):
        control.force_gains(-2.0, 1e4, wn=100.0)
    with pytest.raises(ShapeError):
        control.force_gains(2.0, float("nan"), wn=100.0)


def test_sampled_loop_radius_against_a_direct_simulation():
    """force_loop_radius is the decay rate of the sampled loop: simulate it step by step with an
    independent fine-step integration of m x'' = u - k_e x under the held command."""
    m, ke, dt = 1.0, 1e4, 2e-3
    g = control.force_gains(m, ke, wn=300.0, zeta=0.3)
    rho = control.force_loop_radius(m, ke, g.kp, g.kd, dt)
    x, xd, sub = 1e-3, 0.0, 2000
    amp = []
    for _ in range(60):
        u = -g.kp * ke * x - g.kd * xd
        for _ in range(sub):  # the held command, the spring acting continuously
            xd += (u - ke * x) / m * (dt / sub)
            x += xd * (dt / sub)
        amp.append(np.hypot(x, xd / 300.0))
    measured = (amp[-1] / amp[20]) ** (1.0 / 39)
    assert measured == pytest.approx(rho, rel=0.02)


def test_force_controllers_refuse_bad_input(panda):
    T0 = panda.fk(Q_PANDA)
    H = control.HybridForcePosition
    w = [0, 0, -10.0, 0, 0, 0]
    with pytest.raises(ArgumentError):
        H(panda, T0, S=[0, 0, 0.5, 0, 0, 0], wrench=w)
    with pytest.raises(ShapeError):
        H(panda, T0, S=[0, 0, 1], wrench=w)
    with pytest.raises(ArgumentError):
        H(panda, T0, S=np.ones((6, 6)), wrench=w)  # not diagonal
    with pytest.raises(NotARotation):
        H(panda, T0, S=[0, 0, 1, 0, 0, 0], wrench=w, compliance=np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(NotARotation):
        H(panda, T0, S=[0, 0, 1, 0, 0, 0], wrench=w, compliance=np.eye(3) + 1e-4)
    with pytest.raises(ArgumentError):
        H(panda, T0, S=[0, 0, 1, 0, 0, 0], wrench=w, force_kp=-1.0)
    with pytest.raises(ShapeError):
        H(panda, T0, S=[0, 0, 1, 0, 0, 0], wrench=w, force_kd=float("nan"))
    with pytest.raises(FrameNotFound):
        H(panda, T0, S=[0, 0, 1, 0, 0, 0], wrench=w, sensor_frame="nowhere")
    with pytest.raises(ShapeError):
        H(panda, T0, S=[0, 0, 1, 0, 0, 0], wrench=[0, 0, -10.0])
    with pytest.raises(ArgumentError, match="effort limit"):  # 5 kN down: beyond the Panda's joints
        H(panda, T0, S=[0, 0, 1, 0, 0, 0], wrench=[0, 0, -5000.0, 0, 0, 0], q0=Q_PANDA)
    with pytest.raises(ArgumentError):
        control.ForceControl(panda, [0, 0, 2.0], 10.0)  # not a unit vector
    with pytest.raises(ArgumentError):
        control.ForceControl(panda, "w", 10.0)
    with pytest.raises(ArgumentError):
        control.ForceControl(panda, "-z", 10.0, kd=-3.0)
    with pytest.raises(ShapeError):
        control.ForceControl(panda, "-z", float("nan"))
    with pytest.raises(ArgumentError):
        control.Admittance(panda, T0, mass=0.0, damping=10.0, stiffness=100.0)
    with pytest.raises(ArgumentError):
        control.Admittance(panda, T0, mass=1.0, damping=-10.0, stiffness=100.0)
    with pytest.raises(ShapeError):
        control.Admittance(panda, T0, mass=1.0, damping=10.0, stiffness=[1.0, 2.0])
    with pytest.raises(FrameNotFound):
        control.Admittance(panda, T0, mass=1.0, damping=10.0, stiffness=100.0, frame="nowhere")


def test_effort_check_names_the_joint():
    puma = Robot.load("puma560")
    q0 = np.array([0.0, 0.6, -0.3, 0.0, 0.5, 0.0])
    c = control.ForceControl(puma, [0, 0, -1.0], 20.0)
    tau = c.check_effort(q0)
    np.testing.assert_allclose(tau, puma.gravity(q0) + puma.jacobian(q0)[:3].T @ np.array([0, 0, -20.0]), atol=1e-9)
    with pytest.raises(ArgumentError, match="joint '") as err:
        control.ForceControl(puma, [0, 0, -1.0], 2000.0, q0=q0)
    assert err.value.argument == "wrench"


def test_a_one_joint_robot_presses_with_the_commanded_force():
    """nv = 1 (Pinocchio returns its 6 x 1 Jacobian as a vector): a 2 kg slider against a wall of
    1e4 N/m under ForceControl settles at the commanded 5 N (the feed-forward: no steady error), both
    on the compiled step and on the numpy path."""
    from manip import DHJoint

    table = DHTable([DHJoint("prismatic", limits=(-1.0, 1.0), mass=2.0, effort=100.0)], name="slider")
    robot = Robot.from_dh(table)
    axis = robot.fk([0.0])[:3, 2]  # the slide's direction, the wall's inward normal
    scene = Scene(robot)
    scene.add_plane("wall", normal=-axis, offset=0.0)
    gains = control.force_gains(2.0, 1e4, wn=100.0, dt=1e-3)
    ctrl = control.ForceControl(robot, list(axis), 5.0, kp=gains.kp, kd=gains.kd, task="position")
    res = sim.simulate(robot, ctrl, 1.0, 1e-3, [-0.01], contact=sim.Contact(scene, stiffness=1e4))
    assert res.contact.normal_force[-1] == pytest.approx(5.0, abs=1e-6)
    assert res.contact.penetration[-1] == pytest.approx(5.0 / 1e4, rel=1e-6)
    q, v = res.q[-1], res.v[-1]
    np.testing.assert_allclose(ctrl.reference_torque(res.t[-1], q, v, res.wrench[-1]), res.tau[-1], atol=1e-6)
