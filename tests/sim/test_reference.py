"""The compliant contact converges to Pinocchio's rigid constraint dynamics as k_e grows."""

import math

import numpy as np
import pytest

from manip import Robot, sim
from manip.collision import Scene
from manip.sim.contact import ContactModel
from manip.sim.reference import rigid_contact


@pytest.mark.slow
def test_a_pressed_sliding_tool_converges_to_the_rigid_contact():
    """planar2 presses its tool on the plane y = y0 with 10 N while pushed 3 N along it (frictionless):
    from t = 0.2 s (the compliant start transient decayed) the normal force and the tool's path
    approach the rigid reference's at 1/k_e: errors fall tenfold per decade, to within 2e-5 N (of
    ~11 N) and 1.2e-5 m (the penetration F / k_e) at k_e = 1e6 N/m."""
    robot = Robot.load("planar2")
    q0 = np.array([-0.5, 1.3])
    p0 = robot.fk(q0)[:3, 3]

    def ctrl(t, q, v):
        return robot.gravity(q) + robot.jacobian(q)[:3].T @ np.array([3.0, -10.0, 0.0]) - 1.0 * v

    dt = 5e-5
    ref = rigid_contact(robot, ctrl, 0.3, dt, q0, normal=(0, 1, 0), offset=p0[1])
    assert ref.normal_force.min() > 10.0 and np.ptp(ref.point[:, 0]) > 0.05  # pressed, and sliding
    scene = Scene(robot, samples=0)
    scene.add_plane("table", normal=(0, 1, 0), offset=p0[1])
    mass, _ = ContactModel(sim.Contact(scene), robot).smallest_mass(q0)
    damping = 2 * math.sqrt(1e4 * mass)  # the same decay rate for every k_e: critical at the softest
    force, path = [], []
    for k in (1e4, 1e5, 1e6):
        res = sim.simulate(
            robot, ctrl, 0.3, dt, q0, friction=False, contact=sim.Contact(scene, stiffness=k, damping=damping)
        )
        late = res.t >= 0.2
        points = np.array([robot.fk(q)[:3, 3] for q in res.q[late]])
        force.append(np.abs(res.contact.normal_force - ref.normal_force)[late].max())
        path.append(np.abs(points - ref.point[late]).max())
    assert force[0] > 5 * force[1] > 25 * force[2] and path[0] > 5 * path[1] > 25 * path[2], (force, path)
    assert force[2] < 2e-5 and path[2] < 1.2e-5, (force, path)
