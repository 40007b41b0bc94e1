"""Attached objects (issue 29): the object moves with its link in every query, is checked against every
obstacle kind (mplib#124: attached objects ignoring primitives) and the robot's other links, its touch
links may touch it, detach leaves it where the hand put it, and a plan holding it is free on a dense
re-check written here with plain Pinocchio + coal (the box added by this file as a geometry of the hand)."""

import math
import warnings

import coal
import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.collision import Scene
from manip.errors import SceneError
from manip.planning import plan
from manip.spatial import transform

ROD = transform(p=[0.35, 0.0, 0.0])  # a capsule along link2's x axis beyond its tip (T_link_object)
FINGERS = ["panda_leftfinger", "panda_rightfinger"]


@pytest.fixture(scope="module")
def panda():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Robot.load("panda")


def _world(robot, link, q):
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return data.oMf[robot.model.getFrameId(link)].homogeneous


def _collide(shape_a, Ta, shape_b, Tb) -> bool:
    req = coal.CollisionRequest()
    req.enable_contact = True
    res = coal.CollisionResult()
    tf = [coal.Transform3s(T[:3, :3].copy(), T[:3, 3].copy()) for T in (Ta, Tb)]
    return coal.collide(shape_a, tf[0], shape_b, tf[1], req, res) > 0


def _rod():
    return coal.Capsule(0.03, 0.2), np.array(ROD) @ transform(R=[[0, 0, 1], [0, 1, 0], [-1, 0, 0]])


def test_the_held_object_is_checked_against_every_obstacle_kind(tmp_path):
    """planar2 holds a rod beyond its tip; for each kind an obstacle only the rod can reach: the scene's
    verdict on (rod, obstacle) equals coal's on the rod placed by Pinocchio's FK, on 300 configurations."""
    robot = Robot.load("planar2")
    stl = tmp_path / "tri.stl"
    v = np.array([[0, 0, 0], [0.2, 0, 0], [0, 0.2, 0], [0, 0, 0.2]])
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    stl.write_text(
        "solid t\n"
        + "".join(
            "facet normal 0 0 0\nouter loop\n"
            + "".join(f"vertex {' '.join(map(str, v[i]))}\n" for i in f)
            + "endloop\nendfacet\n"
            for f in faces
        )
        + "endsolid t\n"
    )
    kinds = {
        "box": lambda s: s.add_box("o", [0.1, 0.1, 0.1], transform(p=[0.0, 2.3, 0.0])),
        "sphere": lambda s: s.add_sphere("o", 0.08, transform(p=[-2.3, 0.0, 0.0])),
        "cylinder": lambda s: s.add_cylinder("o", 0.05, 0.3, transform(p=[0.0, -2.3, 0.0])),
        "capsule": lambda s: s.add_capsule("o", 0.05, 0.3, transform(p=[1.6, 1.6, 0.0])),
        "plane": lambda s: s.add_plane("o", [-1.0, 0.0, 0.0], -2.3),  # solid where x > 2.3
        "mesh": lambda s: s.add_mesh("o", stl, transform(p=[-1.6, -1.7, -0.1])),
    }
    Q = robot.random_q(np.random.default_rng(0), 300)
    shape, T_link_rod = _rod()
    for kind, add in kinds.items():
        s = Scene(robot, samples=0)
        ob = add(s)
        s.attach("rod", "link2", coal.Capsule(0.03, 0.2), T_link_rod)
        geo = {o.name: o.geometry for o in s.geometry_model.geometryObjects}["o"]
        ours = np.array([("rod", "o") in s.collisions(q) for q in Q])
        theirs = np.array([_collide(shape, _world(robot, "link2", q) @ T_link_rod, geo, np.array(ob.T)) for q in Q])
        assert (ours == theirs).all(), kind
        assert 0 < theirs.sum() < len(Q), f"{kind}: the rod must reach the obstacle at some configurations only"
        links = {b for q in Q for pair in s.collisions(q) for b in pair}
        assert links <= {"rod", "o"}, f"{kind}: only the rod reaches it ({links})"


def test_the_held_object_moves_in_every_query():
    robot = Robot.load("planar2")
    s = Scene(robot, samples=0)
    s.add_box("post", [0.1, 0.1, 0.5], transform(p=[0.0, 2.3, 0.0]))
    shape, T = _rod()
    s.attach("rod", "link2", shape, T)
    q = np.array([math.pi / 2, 0.0])  # the arm along +y: the rod reaches the post
    assert s.in_collision(q) and s.collisions(q) == [("rod", "post")]
    assert s.distance(q).distance <= 0 and {s.distance(q).a, s.distance(q).b} == {"rod", "post"}
    assert not s.path_free([0.0, 0.0], q) and s.first_collision([[0.0, 0.0], q]).pairs == [("rod", "post")]
    assert s.in_collision_batch([q, [0.0, 0.0]]).tolist() == [True, False]
    np.testing.assert_allclose(s.attached_pose("rod", q), _world(robot, "link2", q) @ T, atol=1e-12)
    checker = s.sphere_checker()  # the rod's spheres move with link2: never free where the meshes collide
    Q = robot.random_q(np.random.default_rng(1), 500)
    assert not (checker.free_batch(Q) & s.in_collision_batch(Q)).any()
    assert not checker.free(q)


def test_sphere_checker_with_a_held_box_is_conservative(panda):
    s = Scene(panda, samples=0)
    s.add_box("table", [0.8, 1.2, 0.04], transform(p=[0.5, 0, 0.18]))
    s.attach("box", "panda_hand", coal.Box(0.04, 0.04, 0.2), transform(p=[0, 0, 0.2]), touch_links=FINGERS)
    Q = panda.random_q(np.random.default_rng(0), 400)
    Q[:, 7:] = 0.02
    free, hit = s.sphere_checker().free_batch(Q), s.in_collision_batch(Q)
    assert not (free & hit).any() and free.sum() > 100
    assert any(("box", "table") in s.collisions(q) for q in Q[hit][:60])


def test_a_held_object_inside_a_touch_link_is_not_a_collision(panda):
    q = np.array([0, -0.785, 0, -2.356, 0, 1.571, 0.785, 0.02, 0.02])
    box = coal.Box(0.02, 0.06, 0.03)  # 6 cm wide between fingers 4 cm apart: into both
    T = transform(p=[0, 0, 0.09])  # between the finger pads
    s = Scene(panda, samples=0)
    s.attach("part", "panda_hand", box, T, touch_links=FINGERS)
    assert not s.in_collision(q)
    rules = {p.body_a: p.rule for p in s.pairs if p.b == "part"}
    assert rules["panda_hand"] == rules["panda_leftfinger"] == rules["panda_rightfinger"] == "touch link"
    assert rules["panda_link7"] == "same body" and rules["panda_link5"] == "checked"
    s2 = Scene(panda, samples=0)
    s2.attach("part", "panda_hand", box, T)  # the fingers not allowed: the same overlap collides
    assert s2.in_collision(q) and set(s2.collisions(q)) == {("panda_leftfinger", "part"), ("panda_rightfinger", "part")}


def test_detach_leaves_it_where_the_hand_put_it(panda):
    q = np.array([0.3, -0.4, 0.1, -2.2, 0.0, 1.9, 0.6, 0.02, 0.02])
    s = Scene(panda, samples=0)
    T_world = transform(p=[0.55, 0.1, 0.3])
    s.add_box("part", [0.03, 0.03, 0.12], T_world)
    at = s.attach("part", "panda_hand", "part", q=q, touch_links=FINGERS)  # grasped where it stands
    assert "part" not in s.obstacles and s.attached["part"] is at
    np.testing.assert_allclose(_world(panda, "panda_hand", q) @ at.T_link_object, T_world, atol=1e-12)
    q2 = q + np.r_[0.5, 0.2, 0.0, 0.3, 0.0, -0.2, 0.0, 0.0, 0.0]
    ob = s.detach("part", q=q2)
    np.testing.assert_allclose(ob.T, _world(panda, "panda_hand", q2) @ at.T_link_object, atol=1e-12)
    assert s.obstacles["part"] is ob and not s.attached
    s.attach("part", "panda_hand", "part", q=q2)
    assert s.detach("part") is None and "part" not in s.obstacles and not s.attached
    s.attach("cup", "panda_hand", coal.Sphere(0.03))
    np.testing.assert_allclose(s.detach("cup", T_world=T_world).T, T_world)


def test_attach_refuses_bad_input_by_name(panda):
    s = Scene(panda, samples=0)
    s.add_sphere("ball", 0.05, transform(p=[0.5, 0.5, 0.5]))
    cases = [
        (("x", "no_such_link", coal.Sphere(0.1)), {}, "link"),
        (("x", "panda_link0", coal.Sphere(0.1)), {}, "fixed to the world"),
        (("ball", "panda_hand", coal.Sphere(0.1)), {}, "already in the scene"),
        (("panda_hand", "panda_hand", coal.Sphere(0.1)), {}, "robot's links"),
        (("x", "panda_hand", "nothing"), {}, "no such obstacle"),
        (("x", "panda_hand", coal.Sphere(0.1)), {"touch_links": ["nope"]}, "touch_links"),
        (("x", "panda_hand", coal.Sphere(0.1), np.full((4, 4), np.nan)), {}, "T"),
        (("x", "panda_hand", coal.Halfspace(np.array([0.0, 0, 1]), 0.0)), {}, "shape_or_obstacle"),
    ]
    for args, kw, match in cases:
        with pytest.raises(SceneError, match=match):
            s.attach(*args, **kw)
    assert not s.attached and list(s.obstacles) == ["ball"]
    with pytest.raises(SceneError, match="no such attached object"):
        s.detach("ball")


def test_spec_rebuilds_the_attached_objects_and_entries(panda):
    s = Scene(panda, samples=0)
    s.add_box("table", [0.8, 1.2, 0.04], transform(p=[0.5, 0, 0.18]))
    s.attach("box", "panda_hand", coal.Box(0.04, 0.04, 0.2), transform(p=[0, 0, 0.2]), touch_links=FINGERS)
    s.allow("box", "table")
    t = s.spec().build()
    assert [(p.a, p.b, p.rule) for p in t.pairs] == [(p.a, p.b, p.rule) for p in s.pairs]
    assert s.spec().key != Scene(panda, samples=0).spec().key


# the held box's problem: both ends free, the robot's straight path free, the box's hitting the table
Q_A = np.array([1.989, -0.509, 1.555, -2.55, 1.717, 1.259, 0.278, 0.02, 0.02])
Q_B = np.array([-1.41, 1.578, -2.332, -0.559, 0.874, 0.455, 1.896, 0.02, 0.02])
TABLE = ([0.8, 1.2, 0.04], transform(p=[0.5, 0, 0.18]))
T_HAND_BOX = transform(p=[0, 0, 0.2])


def _recheck(robot, traj, resolution=0.01) -> tuple[int, int]:
    """(colliding samples, samples) of traj with the held box as a geometry of the hand, written here:
    the box against the table and the links but the hand and fingers (and link7, welded to the hand),
    every moving link against the table; consecutive samples <= resolution / 2 apart in every joint."""
    model = robot.model
    geom = pin.buildGeomFromUrdfString(model, robot.urdf, pin.GeometryType.COLLISION, None, robot.package_dirs)
    n = geom.ngeoms
    fid = model.getFrameId("panda_hand")
    frame = model.frames[fid]
    box = geom.addGeometryObject(
        pin.GeometryObject(
            "held", frame.parentJoint, fid, frame.placement * pin.SE3(T_HAND_BOX), coal.Box(0.04, 0.04, 0.2)
        )
    )
    table = geom.addGeometryObject(pin.GeometryObject("table", 0, 0, pin.SE3(TABLE[1]), coal.Box(*TABLE[0])))
    skip = {"panda_hand", "panda_leftfinger", "panda_rightfinger", "panda_link7", "panda_link8"}
    for i in range(n):
        o = geom.geometryObjects[i]
        if o.parentJoint != 0:
            geom.addCollisionPair(pin.CollisionPair(i, table))
        if model.frames[o.parentFrame].name not in skip:
            geom.addCollisionPair(pin.CollisionPair(i, box))
    geom.addCollisionPair(pin.CollisionPair(box, table))
    data, gdata = model.createData(), geom.createData()
    for req in gdata.collisionRequests:
        req.enable_contact = True
    step = np.abs(np.diff(traj.sample(0.001)[1], axis=0)).max(axis=0).max()  # the fastest joint per ms
    m = max(2, math.ceil(traj.duration / 0.001 * step / (resolution / 2)) + 1)
    Q = traj(np.linspace(0.0, traj.duration, m))[0]
    return sum(bool(pin.computeCollisions(model, data, geom, gdata, q, True)) for q in Q), len(Q)


def test_a_held_box_is_planned_around_the_table(panda):
    bare = Scene(panda)
    bare.add_box("table", *TABLE)
    assert bare.path_free(Q_A, Q_B)  # the robot alone goes straight
    s = Scene(panda)
    s.add_box("table", *TABLE)
    s.attach("box", "panda_hand", coal.Box(0.04, 0.04, 0.2), T_HAND_BOX, touch_links=FINGERS)
    hit = s.first_collision([Q_A, Q_B])
    assert hit is not None and hit.pairs == [("box", "table")]
    res = plan(panda, s, Q_A, Q_B, seed=0, max_checks=50_000)
    assert res.success, res.reason
    assert res.checker == "spheres", res.checker_reason
    bad, n = _recheck(panda, res.trajectory)
    assert n > 100 and bad == 0
