"""manip.sim ForceSensor and the reads_wrench controller protocol: noise statistics, the filter's
step response in closed form, the frame transform by hand, what the controller is given."""

import math

import numpy as np
import pytest

from manip import Robot, sim
from manip.collision import Scene
from manip.errors import ArgumentError, ArgumentTypeError, FrameNotFound, ShapeError

from .robots import point_mass

G, M, K = 9.81, 2.0, 1e4


@pytest.fixture(scope="module")
def resting():
    """A point mass at rest on a table at its equilibrium penetration: the contact force is m g from t = 0."""
    robot = point_mass("z", M)
    scene = Scene(robot, samples=0)
    scene.add_plane("table")
    contact = sim.Contact(scene, stiffness=K, damping=2 * math.sqrt(K * M))
    return robot, contact, [-M * G / K]


def test_noise_has_the_stated_deviation_and_is_seeded(resting):
    robot, contact, q0 = resting
    sensor = sim.ForceSensor(noise=(0.5, 0.05), seed=3)
    res = sim.simulate(robot, None, 4.0, 1e-3, q0, friction=False, contact=contact, sensor=sensor)
    err = res.wrench - [0, 0, M * G, 0, 0, 0]
    np.testing.assert_allclose(err.std(axis=0), [0.5] * 3 + [0.05] * 3, rtol=0.05)  # 4001 samples: ~1.1 % each
    assert np.abs(err.mean(axis=0)).max() < 0.05
    again = sim.simulate(robot, None, 4.0, 1e-3, q0, friction=False, contact=contact, sensor=sensor)
    np.testing.assert_array_equal(again.wrench, res.wrench)
    other = sim.simulate(robot, None, 4.0, 1e-3, q0, friction=False, contact=contact, sensor=sim.ForceSensor(noise=0.5))
    assert not np.allclose(other.wrench, res.wrench)
    np.testing.assert_allclose(res.contact.wrench_world[:, 2], M * G, rtol=1e-9)  # the record stays the truth


def test_the_filter_steps_as_one_minus_exp(resting):
    robot, contact, q0 = resting
    fc = 5.0
    res = sim.simulate(robot, None, 0.5, 1e-3, q0, friction=False, contact=contact, sensor=sim.ForceSensor(cutoff=fc))
    np.testing.assert_allclose(res.wrench[:, 2], M * G * (1 - np.exp(-2 * math.pi * fc * res.t)), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(res.wrench[:, [0, 1, 3, 4, 5]], 0.0, atol=1e-12)


def test_the_reading_is_in_the_sensor_frame_about_its_origin():
    """A sensor at the Puma's wrist frame link5 while its tool sphere touches a table: the reading is
    the contact force F at the point p, R^T F and R^T ((p - o) x F), R and o from robot.fk."""
    puma = Robot.load("puma560")
    q0 = np.radians([10, 30, -60, 20, 40, 10])
    scene = Scene(puma, samples=0)
    scene.add_plane("table", offset=puma.fk(q0)[2, 3] - 0.004)
    contact = sim.Contact(scene, [sim.ContactSphere(puma.ee, 0.01)], stiffness=2e4, damping=50.0, friction=0.3)
    sensor = sim.ForceSensor("link5")
    res = sim.simulate(puma, None, 0.02, 1e-4, q0, v0=np.full(6, 0.3), friction=False, contact=contact, sensor=sensor)
    rows = np.flatnonzero(res.contact.in_contact)
    assert len(rows) > 50
    for i in rows[::25]:
        T = puma.fk(res.q[i], frame="link5")
        R, o = T[:3, :3], T[:3, 3]
        F, p = res.contact.wrench_world[i, :3], res.contact.point[i]
        np.testing.assert_allclose(res.wrench[i], np.r_[R.T @ F, R.T @ np.cross(p - o, F)], atol=1e-9)


class Reader:
    reads_wrench = True

    def __init__(self, frame="tool"):
        self.sensor_frame, self.seen, self.resets = frame, [], 0

    def reset(self):
        self.resets += 1
        self.seen.clear()

    def __call__(self, t, q, v, wrench):
        self.seen.append(np.array(wrench))
        return np.array([-5.0 * v[0]])


def test_a_controller_that_reads_the_wrench_gets_the_sensor_reading(resting):
    robot, contact, q0 = resting
    ctrl = Reader()
    ctrl.seen.append("stale")  # reset() runs before the run
    res = sim.simulate(robot, ctrl, 0.05, 1e-3, q0, friction=False, contact=contact, sensor=sim.ForceSensor(noise=0.1))
    assert ctrl.resets == 1
    np.testing.assert_array_equal(np.array(ctrl.seen), res.wrench)
    ideal = sim.simulate(robot, Reader(), 0.05, 1e-3, q0, friction=False, contact=contact)  # an ideal sensor is built
    np.testing.assert_allclose(ideal.wrench, np.tile([0, 0, M * G, 0, 0, 0], (51, 1)), atol=1e-9)
    free = sim.simulate(robot, Reader(), 0.05, 1e-3, [1.0], friction=False)  # no contact: zero wrench
    assert (free.wrench == 0).all() and free.contact is None
    plain = sim.simulate(robot, lambda t, q, v: np.zeros(1), 0.05, 1e-3, q0, friction=False, contact=contact)
    assert plain.wrench is None and plain.contact is not None


def test_sensor_mistakes_are_refused_before_anything_runs(resting):
    robot, contact, q0 = resting
    ctrl = Reader()
    with pytest.raises(ArgumentError, match="the controller reads one at 'tool'"):
        sim.simulate(robot, ctrl, 0.01, 1e-3, q0, contact=contact, sensor=sim.ForceSensor("body"))
    with pytest.raises(FrameNotFound, match="flange"):
        sim.simulate(robot, Reader("flange"), 0.01, 1e-3, q0, contact=contact)
    with pytest.raises(FrameNotFound, match="flange"):
        sim.simulate(robot, None, 0.01, 1e-3, q0, contact=contact, sensor=sim.ForceSensor("flange"))
    assert ctrl.resets == 0 and not ctrl.seen
    for kwargs, error in (
        ({"noise": -1.0}, ArgumentError),
        ({"noise": math.nan}, ShapeError),
        ({"noise": [1.0, 2.0, 3.0]}, ArgumentError),
        ({"cutoff": 0.0}, ArgumentError),
        ({"cutoff": math.nan}, ShapeError),
        ({"frame": 3}, ArgumentTypeError),
    ):
        with pytest.raises(error):
            sim.ForceSensor(**kwargs)
