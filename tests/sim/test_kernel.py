"""manip.sim.kernel (the compiled contact) against plain evaluations written here: the signed distances
against manip.sim.geometry's closed forms (themselves checked against coal in test_geometry), the
generalized contact force against numpy (Robot.fk / Robot.jacobian, the laws of the module doc)."""

import numpy as np
import pytest

from manip import Robot, sim
from manip.collision import Scene, obstacles
from manip.sim import geometry, kernel
from manip.sim.contact import ContactModel
from manip.spatial import euler_to_rot, transform

POSE = transform(euler_to_rot("xyz", [0.3, -0.5, 1.1]), [0.2, -0.1, 0.4])
SHAPES = [("box", [0.4, 0.2, 0.3]), ("sphere", [0.25]), ("capsule", [0.1, 0.4]), ("cylinder", [0.15, 0.3])]


@pytest.mark.parametrize("kind,size", SHAPES)
def test_signed_distances_equal_the_closed_forms_inside_and_out(kind, size):
    ob = obstacles.make("o", kind, size, POSE)
    row, ref = np.array(geometry.encode(ob)), geometry.signed_distance(ob)
    rng = np.random.default_rng(1)
    inside = 0
    for x in POSE[:3, 3] + rng.uniform(-0.35, 0.35, (400, 3)):
        got, want = kernel.signed_distance(row, *x), ref(*x)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
        inside += want[0] < 0
    assert 10 < inside < 390  # both sides sampled


def test_a_plane_in_any_pose_is_the_half_space_below_it():
    scene = Scene(Robot.load("puma560"), samples=0)
    n = np.array([0.3, -0.4, 0.866])
    ob = scene.add_plane("p", normal=n, offset=0.2)
    row, n = np.array(geometry.encode(ob)), n / np.linalg.norm(n)
    for x in np.random.default_rng(2).uniform(-1, 1, (50, 3)):
        np.testing.assert_allclose(kernel.signed_distance(row, *x), [n @ x - 0.2, *n], atol=1e-12)


def _numpy_contact(robot, contact, q, v):
    """sum J_p^T F over the touching sphere-obstacle pairs, and the hits (depth, point, force), in numpy."""
    tau, hits = np.zeros(robot.nv), []
    for s in contact.spheres:
        T, J = robot.fk(q, s.frame), robot.jacobian(q, s.frame)
        c = T[:3, 3] + T[:3, :3] @ np.array(s.offset)
        for ob in contact.touched():
            d, *n = geometry.signed_distance(ob)(*c)
            n, depth = np.array(n), s.radius - d
            if depth <= 0:
                continue
            p = c - s.radius * n
            r = p - T[:3, 3]
            Jp = J[:3] - np.cross(r, J[3:].T).T  # v_p = v_o + w x r = v_o - r x w
            vp = Jp @ v
            rate = -n @ vp
            if contact.law == "hunt-crossley":
                fn = contact.stiffness * depth * (1 + contact.damping * rate)
            else:
                fn = contact.stiffness * depth + contact.damping * rate
            fn = max(fn, 0.0)
            vt = vp - (n @ vp) * n
            F = fn * n - contact.friction * fn * vt / max(np.linalg.norm(vt), contact.stick_velocity)
            tau += Jp.T @ F
            hits.append((depth, p, F))
    return tau, hits


@pytest.mark.parametrize("law,damping", [("kelvin-voigt", 300.0), ("hunt-crossley", 2.0)])
def test_the_contact_force_equals_a_numpy_evaluation_on_random_states(law, damping):
    panda = Robot.load("panda")
    rng = np.random.default_rng(3)
    spheres = [
        sim.ContactSphere(panda.ee, 0.0),
        sim.ContactSphere(panda.ee, 0.03, (0.01, -0.02, 0.05)),
        sim.ContactSphere("panda_link5", 0.06, (0.0, 0.05, -0.1)),
    ]
    touching = 0
    for _ in range(12):
        q = panda.random_q(rng)
        v = rng.normal(0, 0.5, panda.nv)
        scene = Scene(panda, samples=0)
        tool, elbow = panda.fk(q)[:3, 3], panda.fk(q, "panda_link5")[:3, 3]
        scene.add_plane("table", normal=rng.normal(size=3) * 0.2 + [0, 0, 1], offset=tool[2] + rng.uniform(-0.03, 0.01))
        scene.add_box(
            "box", [0.1, 0.2, 0.15], transform(euler_to_rot("xyz", rng.normal(size=3)), elbow + rng.normal(0, 0.08, 3))
        )
        scene.add_sphere("ball", 0.05, transform(np.eye(3), tool + rng.normal(0, 0.05, 3)))
        scene.add_capsule(
            "bar", 0.04, 0.3, transform(euler_to_rot("xyz", rng.normal(size=3)), tool + rng.normal(0, 0.05, 3))
        )
        scene.add_cylinder(
            "can", 0.05, 0.2, transform(euler_to_rot("xyz", rng.normal(size=3)), elbow + rng.normal(0, 0.08, 3))
        )
        contact = sim.Contact(
            scene, spheres, stiffness=5e4, damping=damping, law=law, friction=0.4, stick_velocity=0.02
        )
        model = ContactModel(contact, panda)
        got = model.evaluate(q, v)
        want, hits = _numpy_contact(panda, contact, q, v)
        assert model.count == len(hits)
        if not hits:
            assert got is None
            continue
        touching += len(hits)
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)
        rows = sorted(model.hit_rows[: model.count].tolist(), key=lambda r: r[1])
        for row, (depth, p, F) in zip(rows, sorted(hits, key=lambda h: h[0])):
            np.testing.assert_allclose(row[1:5], [depth, *p], atol=1e-12)
            np.testing.assert_allclose(row[8:11], F, rtol=1e-9, atol=1e-9)
    assert touching >= 12  # the random scenes do touch
