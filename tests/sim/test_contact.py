"""manip.sim contact: closed forms for a point mass on a plane (equilibrium, friction, energy), the
contact force through J^T on the Puma, several spheres, the stiff-step refusal and bad input."""

import math

import numpy as np
import pytest

from manip import Robot, sim
from manip.collision import Scene
from manip.errors import ArgumentError, FrameNotFound, OptionError, ShapeError

from .robots import point_mass

G, M = 9.81, 2.0


@pytest.fixture(scope="module")
def drop():
    robot = point_mass("z", M)
    scene = Scene(robot, samples=0)
    scene.add_plane("table")
    return robot, scene


def test_a_mass_at_rest_on_a_plane_sinks_by_m_g_over_k(drop):
    robot, scene = drop
    k = 1e4
    contact = sim.Contact(scene, stiffness=k, damping=2 * math.sqrt(k * M))  # critically damped
    res = sim.simulate(robot, None, 2.0, 1e-3, [0.05], friction=False, contact=contact)
    rec = res.contact
    assert not rec.in_contact[0] and rec.in_contact[-1] and np.isnan(rec.point[0]).all()
    assert rec.penetration[-1] == pytest.approx(M * G / k, rel=1e-9)
    assert rec.normal_force[-1] == pytest.approx(M * G, rel=1e-9)
    np.testing.assert_allclose(rec.wrench_world[-1], [0, 0, M * G, 0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(rec.point[-1], [0, 0, -M * G / k], atol=1e-12)
    np.testing.assert_allclose(rec.normal[-1], [0, 0, 1])
    assert res.q[-1, 0] == pytest.approx(-M * G / k, rel=1e-9)
    first = int(np.argmax(rec.in_contact))  # free fall until the first contact sample: t = sqrt(2 h / g)
    assert res.t[first - 1] < math.sqrt(2 * 0.05 / G) <= res.t[first]


def test_a_sliding_mass_decelerates_at_mu_g_and_sticks_within_the_band():
    robot = point_mass("xz", M)
    scene = Scene(robot, samples=0)
    scene.add_plane("table")
    k, mu, vs = 1e5, 0.5, 1e-3
    contact = sim.Contact(scene, stiffness=k, damping=2 * math.sqrt(k * M), friction=mu, stick_velocity=vs)
    d = M * G / k  # start at rest vertically at the equilibrium penetration, sliding at 1 m/s along x
    res = sim.simulate(robot, None, 0.4, 2e-4, [0.0, -d], v0=[1.0, 0.0], friction=False, contact=contact)
    sliding = np.abs(res.v[:, 0]) > vs
    assert sliding[0] and not sliding[-1]
    np.testing.assert_allclose(res.a[sliding, 0], -mu * G, rtol=1e-9)  # Coulomb beyond the band
    stop = 1.0 / (mu * G)  # v = 1 - mu g t
    assert res.t[sliding][-1] == pytest.approx(stop - vs / (mu * G), abs=2e-4)
    assert (res.v[:, 0] > -1e-12).all()  # within the band it is viscous: it creeps to rest, never back
    slip = res.contact.slip[:, 0]
    np.testing.assert_allclose(slip, res.v[:, 0], atol=1e-12)
    ft = -res.contact.wrench_world[:, 0]
    assert (ft <= mu * res.contact.normal_force * (1 + 1e-12)).all()
    np.testing.assert_allclose(ft[~sliding], mu * M * G * res.v[~sliding, 0] / vs, rtol=1e-6, atol=1e-12)


def _total_energy(robot, res, k):
    return sim.energy(robot, res) + 0.5 * k * res.contact.penetration**2  # + the spring's energy


def test_undamped_contact_keeps_the_energy_to_the_integrators_order(drop):
    """Pressed (never leaving the surface, a smooth linear oscillator) rk4's energy error falls as
    dt^4 or faster (dt^5 measured: the harmonic oscillator's); bouncing, each switch at d = 0 (where
    the force's rate jumps) costs one less accurate step: second order at least, stated and tested."""
    robot, scene = drop
    k = 1e4
    contact = sim.Contact(scene, stiffness=k)
    scale = M * G * 0.1

    def drift(q0, v0, dt):
        res = sim.simulate(robot, None, 1.0, dt, [q0], v0=[v0], friction=False, contact=contact)
        E = _total_energy(robot, res, k)
        return np.abs(E - E[0]).max() / scale, res.contact.in_contact

    (a, on), (b, _) = drift(-M * G / k, 0.05, 1e-3), drift(-M * G / k, 0.05, 5e-4)
    assert on.all() and a / b > 16.0
    (a, on), (b, _) = drift(0.1, 0.0, 1e-3), drift(0.1, 0.0, 2.5e-4)
    assert on.any() and not on.all()
    assert a / b > 16.0 and b < 2e-5


def test_the_contact_force_enters_through_the_jacobian_transpose():
    """On the Puma, with two spheres on the tool (one offset), friction and damping: the joint torque
    the forward dynamics saw is tau + J^T wrench (J the tool's world Jacobian, the wrench about its
    origin), and the wrench is the sum of the spheres' forces computed by hand from the kinematics."""
    puma = Robot.load("puma560")
    q0 = np.radians([10, 30, -60, 20, 40, 10])
    tool = puma.fk(q0)[:3, 3]
    scene = Scene(puma, samples=0)
    scene.add_plane("table", offset=tool[2] - 0.005)
    spheres = [sim.ContactSphere(puma.ee, 0.01), sim.ContactSphere(puma.ee, 0.005, (0.03, 0.0, 0.0))]
    k, c = 2e4, 50.0
    contact = sim.Contact(scene, spheres, stiffness=k, damping=c, friction=0.3, stick_velocity=0.01)
    res = sim.simulate(puma, None, 0.05, 1e-4, q0, v0=np.full(6, 0.3), friction=False, contact=contact)
    rec = res.contact
    rows = np.flatnonzero(rec.in_contact)[::20]
    assert len(rows) > 5
    for i in rows:
        q, v = res.q[i], res.v[i]
        J = puma.jacobian(q)
        np.testing.assert_allclose(
            puma.inverse_dynamics(q, v, res.a[i], friction=False) - res.tau[i], J.T @ rec.wrench_world[i], atol=1e-8
        )
        T = puma.fk(q)
        F, moment, deepest = np.zeros(3), np.zeros(3), 0.0
        for s in spheres:
            centre = T[:3, 3] + T[:3, :3] @ np.array(s.offset)
            depth = s.radius - (centre[2] - (tool[2] - 0.005))
            if depth <= 0:
                continue
            p = centre - [0, 0, s.radius]
            vp = (J[:3] + _skew(p - T[:3, 3]).T @ J[3:]) @ v  # v_o + w x r
            fn = max(0.0, k * depth - c * vp[2])
            vt = vp - [0, 0, vp[2]]
            f = fn * np.array([0, 0, 1.0]) - 0.3 * fn * vt / max(np.linalg.norm(vt), 0.01)
            F, moment, deepest = F + f, moment + np.cross(p - T[:3, 3], f), max(deepest, depth)
        np.testing.assert_allclose(rec.wrench_world[i], np.r_[F, moment], atol=1e-9)
        np.testing.assert_allclose(rec.wrench_tool[i], np.r_[T[:3, :3].T @ F, T[:3, :3].T @ moment], atol=1e-9)
        assert rec.penetration[i] == pytest.approx(deepest, abs=1e-12)


def _skew(r):
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


def test_a_step_too_large_for_the_contact_is_refused_with_the_stable_step(drop):
    robot, scene = drop
    calls = []

    def counting(t, q, v):
        calls.append(t)
        return np.zeros(1)

    k = 1e7
    omega = math.sqrt(k / M)  # m_eff = M along the normal
    contact = sim.Contact(scene, stiffness=k)
    with pytest.raises(ArgumentError, match=r"rings at 355.9 Hz") as info:
        sim.simulate(robot, counting, 0.01, 1e-3, [0.05], contact=contact)
    assert info.value.argument == "dt" and f"use dt <= {2.0 / omega:.3g} s" in str(info.value)
    with pytest.raises(ArgumentError, match=f"dt <= {1.0 / omega:.3g} s"):
        sim.simulate(robot, counting, 0.01, 1e-3, [0.05], contact=contact, integrator="semi-implicit")
    damped = sim.Contact(scene, stiffness=1e3, damping=1e4)  # dt c / m = 5
    with pytest.raises(ArgumentError, match="less damping"):
        sim.simulate(robot, counting, 0.01, 1e-3, [0.05], contact=damped)
    assert not calls
    dt = 0.99 * 2.0 / omega  # just inside: runs
    sim.simulate(robot, counting, 10 * dt, dt, [0.05], contact=contact)
    assert calls


def test_bad_contact_input_is_refused_by_name(drop, tmp_path):
    robot, scene = drop
    for kwargs, error, argument in (
        ({"stiffness": -1.0}, ArgumentError, "stiffness"),
        ({"stiffness": math.nan}, ShapeError, "stiffness"),
        ({"damping": -1.0}, ArgumentError, "damping"),
        ({"damping": math.nan}, ShapeError, "damping"),
        ({"friction": -0.5}, ArgumentError, "friction"),
        ({"friction": math.nan}, ShapeError, "friction"),
        ({"stick_velocity": 0.0}, ArgumentError, "stick_velocity"),
        ({"law": "rigid"}, OptionError, "law"),
        ({"obstacles": ["floor"]}, ArgumentError, "obstacles"),
    ):
        with pytest.raises(error) as info:
            sim.Contact(scene, **kwargs)
        assert info.value.argument == argument, kwargs
    with pytest.raises(FrameNotFound, match="wrist"):
        sim.Contact(scene, [sim.ContactSphere("wrist")])
    with pytest.raises(ArgumentError, match="radius"):
        sim.ContactSphere("tool", -0.01)
    with pytest.raises(ArgumentError, match="contact requested with no obstacle in the scene"):
        sim.Contact(Scene(robot, samples=0))
    meshed = Scene(robot, samples=0)
    stl = tmp_path / "tri.stl"
    stl.write_text(
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
        "endloop\nendfacet\nendsolid t\n"
    )
    meshed.add_mesh("rock", stl)
    with pytest.raises(ArgumentError, match="obstacle 'rock' is a mesh"):
        sim.Contact(meshed)


def test_the_contact_is_of_the_simulated_robot(drop):
    _, scene = drop
    with pytest.raises(ArgumentError, match="not of the simulated"):
        sim.simulate(Robot.load("planar2"), None, 0.01, 1e-3, [0.0, 0.0], contact=sim.Contact(scene))
