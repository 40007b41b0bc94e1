"""Collision scenes: answers against direct Pinocchio + coal calls, pair rules, paths, bad input."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.collision import Scene, load_scene
from manip.errors import ArgumentError, ManipError, SceneError
from manip.spatial import transform


def _at(x, y, z):
    return transform(p=[x, y, z])


@pytest.fixture(scope="module")
def panda():
    return Robot.load("panda")


@pytest.fixture(scope="module")
def panda_scene(panda):
    s = Scene(panda, samples=200)
    s.add_box("table", [1.0, 1.2, 0.04], _at(0.5, 0.0, -0.03))
    s.add_box("wall", [0.05, 0.8, 0.6], _at(0.45, 0.0, 0.3))
    s.add_sphere("ball", 0.08, _at(0.0, 0.45, 0.6))
    return s


def _raw_collides(robot, scene, q, pairs):
    """Collision of the given geometry-index pairs at q, each by its own coal.collide call."""
    g = scene.geometry_model
    data, gdata = robot.model.createData(), g.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    pin.updateGeometryPlacements(robot.model, data, g, gdata)
    out = []
    for i, j in pairs:
        req, res = coal.CollisionRequest(), coal.CollisionResult()
        a, b = g.geometryObjects[i], g.geometryObjects[j]
        hit = coal.collide(
            a.geometry,
            coal.Transform3s(gdata.oMg[i].homogeneous[:3, :3], gdata.oMg[i].translation),
            b.geometry,
            coal.Transform3s(gdata.oMg[j].homogeneous[:3, :3], gdata.oMg[j].translation),
            req,
            res,
        )
        out.append(hit > 0)
    return out


def test_answers_agree_with_direct_coal_calls(panda, panda_scene):
    s = panda_scene
    names = [o.name for o in s.geometry_model.geometryObjects]
    checked = [(names.index(p.a), names.index(p.b)) for p in s.pairs if p.checked]
    assert len(checked) == s.n_checked_pairs
    Q = panda.random_q(np.random.default_rng(7), 150)
    hits = 0
    for q in Q:
        raw = _raw_collides(panda, s, q, checked)
        assert s.in_collision(q) == any(raw)
        expected = {(p.body_a, p.body_b) for p, h in zip([p for p in s.pairs if p.checked], raw) if h}
        assert set(s.collisions(q)) == expected
        hits += any(raw)
    assert 10 < hits < 140  # both kinds of configuration were tested
    assert (s.in_collision_batch(Q) == [s.in_collision(q) for q in Q]).all()


def test_self_pairs_are_pinocchios_srdf_pairs_less_adjacent_links(panda):
    s = Scene(panda, samples=0)
    ref = pin.buildGeomFromUrdfString(panda.model, panda.urdf, pin.GeometryType.COLLISION, None, panda.package_dirs)
    ref.addAllCollisionPairs()
    pin.removeCollisionPairs(panda.model, ref, panda.srdf)
    parents = panda.model.parents
    joint = [o.parentJoint for o in ref.geometryObjects]
    expected = {
        (ref.geometryObjects[p.first].name, ref.geometryObjects[p.second].name)
        for p in ref.collisionPairs
        if parents[joint[p.first]] != joint[p.second] and parents[joint[p.second]] != joint[p.first]
    }
    ours = {(p.a, p.b) for p in s.pairs if p.checked}
    assert ours == expected
    rules = {p.rule.split(":")[0] for p in s.pairs}
    assert rules == {"checked", "same body", "adjacent", "srdf"}


def test_always_in_collision_rule_removes_a_built_in_contact():
    # a DH robot's generated geometry keeps non-neighbour links apart (tests/dh/test_clearance.py): give
    # link1 of planar3 a ball that holds the whole arm, so that link3 touches it in every configuration
    xml = Robot.load("planar3").urdf
    ball = '<collision name="ball"><origin xyz="0 0 0"/><geometry><sphere radius="3.0"/></geometry></collision>'
    at = xml.index("<visual>", xml.index('<link name="link1_root">'))
    robot = Robot.from_urdf(xml[:at] + ball + xml[at:], name="planar3_ball")
    s = Scene(robot, samples=300)
    always = [p for p in s.pairs if p.rule.startswith("always in collision")]
    assert always and all(not p.checked for p in always)
    # exactly the ball (link1_root's first geometry) against each of link 3's three
    assert sorted((p.a, p.b) for p in always) == [
        ("link1_root_0", g) for g in ("link3_0", "link3_root_0", "link3_root_1")
    ]
    Q = s.robot.random_q(np.random.default_rng(0), 100)
    assert not s.in_collision_batch(Q).all()


def test_distance_sign_and_witness_points():
    robot = Robot.load("planar2")
    s = Scene(robot)
    s.add_sphere("ball", 0.1, _at(1.0, 1.0, 0.0))
    d = s.distance([0.0, 0.0])
    assert d.distance > 0 and {d.a, d.b} >= {"ball"}
    assert np.linalg.norm(d.point_a - d.point_b) == pytest.approx(d.distance, abs=1e-9)
    # the ball's witness point lies on its surface, 0.1 m from its centre
    ball_point = d.point_a if d.a == "ball" else d.point_b
    assert np.linalg.norm(ball_point - [1.0, 1.0, 0.0]) == pytest.approx(0.1, abs=1e-9)
    q_hit = [np.pi / 4, 0.0]  # the arm points at the ball
    assert s.in_collision(q_hit) and s.distance(q_hit).distance <= 0


def test_path_free_finds_a_thin_obstacle_at_the_stated_resolution():
    robot = Robot.load("planar2")
    s = Scene(robot)
    wall = transform(R=np.eye(3), p=[1.5 * np.cos(0.5), 1.5 * np.sin(0.5), 0.0]) @ transform(
        R=np.array([[np.cos(0.5), -np.sin(0.5), 0], [np.sin(0.5), np.cos(0.5), 0], [0, 0, 1]])
    )
    s.add_box("sheet", [0.6, 0.002, 0.3], wall)  # 2 mm thick, radial at 0.5 rad
    q0, q1 = np.array([0.0, 0.0]), np.array([1.0, 0.0])
    assert not s.in_collision(q0) and not s.in_collision(q1)
    assert not s.path_free(q0, q1, resolution=0.01)
    hit = s.first_collision(np.stack([q0, q1]), resolution=0.01)
    assert hit.segment == 0 and 0.3 < hit.s < 0.7 and ("link2", "sheet") in hit.pairs
    # a step as coarse as the whole segment would see only its free ends: refused (limits.MAX_RESOLUTION)
    with pytest.raises(ArgumentError, match=r"resolution = 2.0: expected a step in \(0, 0.1\]"):
        s.path_free(q0, q1, resolution=2.0)


def test_bad_input_is_named_and_leaves_the_scene_unchanged(tmp_path, panda_scene):
    s = panda_scene
    before = (dict(s.obstacles), s.n_checked_pairs)
    bad = tmp_path / "bad.stl"
    bad.write_text("not a mesh")
    cases = [
        (lambda: s.add_box("table", [1, 1, 1]), "name"),
        (lambda: s.add_box("", [1, 1, 1]), "name"),
        (lambda: s.add_box("b", [1, 0, 1]), "box"),
        (lambda: s.add_box("b", [1, -1, 1]), "box"),
        (lambda: s.add_sphere("b", float("nan")), "sphere"),
        (lambda: s.add_cylinder("b", 0.1, 0.0), "cylinder"),
        (lambda: s.add_box("b", [1, 1, 1], np.full((4, 4), np.nan)), "T"),
        (lambda: s.add_box("b", [1, 1, 1], 2 * np.eye(4) - np.diag([0, 0, 0, 1])), "T"),
        (lambda: s.add_mesh("b", tmp_path / "missing.stl"), "mesh"),
        (lambda: s.add_mesh("b", bad), "mesh"),
        (lambda: s.add_box("panda_link3", [1, 1, 1]), "name"),
        (lambda: s.remove("nothing"), "name"),
    ]
    for call, field in cases:
        with pytest.raises(SceneError) as exc:
            call()
        assert exc.value.field == field, exc.value
        assert (dict(s.obstacles), s.n_checked_pairs) == before
    with pytest.raises(ValueError):
        s.in_collision(np.zeros(3))


def test_mesh_obstacle_and_remove(tmp_path):
    robot = Robot.load("planar2")
    # a unit cube as ASCII STL, scaled to 0.2 m and centred on (1.5, 0, 0)
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]) - 0.5
    faces = [
        (0, 2, 1),
        (0, 3, 2),
        (4, 5, 6),
        (4, 6, 7),
        (0, 1, 5),
        (0, 5, 4),
        (1, 2, 6),
        (1, 6, 5),
        (2, 3, 7),
        (2, 7, 6),
        (3, 0, 4),
        (3, 4, 7),
    ]
    lines = ["solid cube"]
    for f in faces:
        lines += [
            "facet normal 0 0 0",
            "outer loop",
            *(f"vertex {x} {y} {z}" for x, y, z in v[list(f)]),
            "endloop",
            "endfacet",
        ]
    (tmp_path / "cube.stl").write_text("\n".join(lines + ["endsolid cube"]) + "\n")
    s = Scene(robot)
    s.add_mesh("cube", tmp_path / "cube.stl", _at(1.5, 0.0, 0.0), scale=0.2)
    assert s.in_collision([0.0, 0.0]) and not s.in_collision([1.2, 0.0])
    s.remove("cube")
    assert not s.in_collision([0.0, 0.0]) and "cube" not in s.obstacles


def test_scene_file(tmp_path):
    robot = Robot.load("planar2")
    f = tmp_path / "scene.yaml"
    f.write_text(
        "units: {length: mm, angle: deg}\nresolution: 0.005\nobstacles:\n"
        "  - {name: wall, box: [200, 2000, 200], xyz: [1500, 0, 0], rpy: [0, 0, 0]}\n"
        "  - {name: post, cylinder: [50, 400], xyz: [0, 1500, 0]}\n"
        "  - {name: bar, capsule: [20, 300], xyz: [-1500, 0, 0], rpy: [90, 0, 0]}\n"
        "  - {name: ball, sphere: 100, xyz: [0, -1500, 0]}\n"
    )
    s = load_scene(robot, f)
    assert list(s.obstacles) == ["wall", "post", "bar", "ball"] and s.resolution == 0.005
    assert s.obstacles["wall"].size == pytest.approx((0.2, 2.0, 0.2))
    assert s.obstacles["bar"].T[:3, :3] == pytest.approx(np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]]))
    for angle, name in ((0.0, "wall"), (np.pi / 2, "post"), (np.pi, "bar"), (-np.pi / 2, "ball")):
        assert s.collisions([angle, 0.0]) == [("link2", name)]
    for text, field in (
        ("obstacles: [{name: a, box: [1, 1]}]", "box"),
        ("obstacles: [{name: a, box: [1, 1, 1], sphere: 1}]", "shape"),
        ("obstacles: [{name: a, cube: 1}]", "cube"),
        ("obstacles: [{name: a, box: [1, 1, 1], xyz: [0, 0]}]", "xyz"),
        ("obstacles: [{name: a, box: [1, 1, 1]}, {name: a, sphere: 1}]", "name"),
        ("units: {length: furlong}\nobstacles: []", "units.length"),
        ("obstacles: [{name: a, box: [1, 1, 1]}]\nobstacles: []", "obstacles"),
        ("walls: []", "walls"),
    ):
        f.write_text(text)
        with pytest.raises(SceneError) as exc:
            load_scene(robot, f)
        assert exc.value.field == field, (text, exc.value)


def test_a_robot_without_collision_geometry_is_refused():
    xml = (
        '<robot name="bare"><link name="a"/><link name="b"/><joint name="j" type="revolute"><parent link="a"/>'
        '<child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    with pytest.raises(ManipError, match="no <collision>"):
        Scene(Robot.from_urdf(xml))


def test_margin_counts_near_misses_as_collisions():
    robot = Robot.load("planar2")
    for margin, expected in ((0.0, False), (0.2, True)):
        s = Scene(robot, margin=margin)
        s.add_sphere("ball", 0.1, _at(1.0, 0.3, 0.0))  # its surface 0.2 m from the link axis at q = 0
        d = s.distance([0.0, 0.0]).distance
        assert 0.0 < d < 0.2
        assert s.in_collision([0.0, 0.0]) is expected and s.in_collision_batch([[0.0, 0.0]])[0] == expected
        assert (not s.path_free([0.0, 0.0], [0.1, 0.0])) is expected
