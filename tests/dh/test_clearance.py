"""A DH robot's generated collision geometry leaves clearance at its joints (issue 26).

Where joints meet at one point (the Puma's shoulder and wrist, every spherical wrist) the generated
housings and rods of links that are not neighbours used to overlap in every configuration, so the
"always in collision" rule dropped those pairs and the arm could fold into itself unseen. Checked
here with raw coal on geometry pairs built from the GeometryModel (not manip's pair rules), for every
course robot: the bundled tables of urdf/ and the tables of the notebooks and of the notes' examples.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.collision import Scene
from manip.collision.pairs import ALWAYS
from manip.dh import DHJoint, DHTable
from manip.robot.robot import bundled_robots
from manip.spatial import transform
from tests.course.test_ch3_dh import two_link
from tests.course.test_ch6_dynamics import cart_pendulum


def _course_tables() -> dict[str, DHTable]:
    out = {name: Robot.load(name).table for name in bundled_robots()}
    deg = np.radians
    out["notes_puma"] = DHTable(  # tests/course/test_ch3_dh.py: the notes' symbolic Puma in the bundled sizes
        (
            DHJoint("revolute", alpha=deg(90), d=0.67183),
            DHJoint("revolute", a=0.4318, d=0.15005),
            DHJoint("revolute", alpha=deg(-90)),
            DHJoint("revolute", alpha=deg(90), d=0.4318),
            DHJoint("revolute", alpha=deg(-90)),
            DHJoint("revolute"),
        )
    )
    out["notes_stanford"] = DHTable(  # tests/course/test_ch4_ik.py: the notes' Stanford arm, d2 = 0.154
        (
            DHJoint("revolute", alpha=-np.pi / 2),
            DHJoint("revolute", alpha=np.pi / 2, d=0.154),
            DHJoint("prismatic"),
            DHJoint("revolute", alpha=-np.pi / 2),
            DHJoint("revolute", alpha=np.pi / 2),
            DHJoint("revolute", d=0.263),
        )
    )
    out["two_link"] = DHTable([DHJoint("revolute", a=1.0), DHJoint("revolute", a=1.0)], name="two_link")  # ch3
    out["ring"] = DHTable(  # ch4 notebook
        [DHJoint("revolute", a=1.0, limits=(-np.pi, np.pi)), DHJoint("revolute", a=0.5, limits=(-np.pi, np.pi))]
    )
    out["two_link_notes"] = two_link(0.7, 0.4)
    out["cart_pendulum"] = cart_pendulum(2.0, 0.5, 0.8)
    return out


COURSE = _course_tables()


def _geometry(robot):
    model = robot.model
    geom = pin.buildGeomFromUrdfString(model, robot.urdf, pin.GeometryType.COLLISION)
    return model, geom


def _non_adjacent_pairs(model, geom) -> list[tuple[int, int]]:
    """Geometry pairs on different joints that are not parent and child (built here, not by manip)."""
    joint = [o.parentJoint for o in geom.geometryObjects]
    par = model.parents
    n = len(joint)
    return [
        (i, k)
        for i in range(n)
        for k in range(i + 1, n)
        if joint[i] != joint[k] and par[joint[i]] != joint[k] and par[joint[k]] != joint[i]
    ]


def _hit_fraction(robot, n: int, seed: int) -> dict[tuple[str, str], float]:
    """{(geometry, geometry): fraction of n random configurations (within the limits) in which raw coal
    with a contact request says the pair collides}, over the non-adjacent pairs."""
    model, geom = _geometry(robot)
    pairs = _non_adjacent_pairs(model, geom)
    data, gdata = model.createData(), geom.createData()
    objs = geom.geometryObjects
    req = coal.CollisionRequest()
    req.enable_contact = True
    Q = np.random.default_rng(seed).uniform(model.lowerPositionLimit, model.upperPositionLimit, (n, model.nq))
    hits = np.zeros(len(pairs))
    for q in Q:
        pin.framesForwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, geom, gdata)
        tf = [coal.Transform3s(M.rotation, M.translation) for M in gdata.oMg]
        for p, (i, k) in enumerate(pairs):
            hits[p] += coal.collide(objs[i].geometry, tf[i], objs[k].geometry, tf[k], req, coal.CollisionResult()) > 0
    return {(objs[i].name, objs[k].name): h / n for (i, k), h in zip(pairs, hits)}


@pytest.mark.parametrize("name", sorted(COURSE))
def test_no_non_adjacent_pair_of_a_course_robot_is_always_in_collision(name):
    robot = Robot.from_dh(COURSE[name])
    frac = _hit_fraction(robot, 300, seed=1)
    stuck = {pair: f for pair, f in frac.items() if f >= ALWAYS}
    assert not stuck, f"{name}: pairs colliding in >= {ALWAYS:.0%} of configurations: {stuck}"


def test_the_puma_shoulder_and_wrist_pairs_are_checked_and_can_collide():
    """The pairs the old geometry lost (pedestal - upper arm, forearm - wrist) are checked now, and the
    arm folding onto itself is seen: the pairs collide in some configurations, not in all."""
    robot = Robot.load("puma560")
    frac = _hit_fraction(robot, 300, seed=2)
    assert max(frac.values()) < ALWAYS
    scene = Scene(robot, samples=300)
    checked = {frozenset((p.body_a, p.body_b)) for p in scene.pairs if p.checked}
    assert frozenset(("link0", "link2")) in checked  # pedestal - upper arm
    # the upper arm folded down onto the pedestal (q2 = -90 deg, outside the Puma's limits but a
    # configuration of the model) collides with it
    assert ("link0", "link2") in scene.collisions(np.radians([0, -90, 0, 0, 0, 0]))
    # the wrist's three housings are one ball on link 6 (the hand), and the forearm keeps clear of it:
    # forearm - hand is a checked pair, and a box at the hand is reported on link6
    assert frozenset(("link3", "link6")) in checked
    scene.add_box("box", [0.05, 0.05, 0.05], transform(p=robot.fk(np.zeros(6))[:3, 3]))
    assert ("link6", "box") in scene.collisions(np.zeros(6))


@pytest.mark.parametrize("name", sorted(COURSE))
def test_only_same_body_and_adjacent_pairs_are_excluded(name):
    robot = Robot.from_dh(COURSE[name])
    scene = Scene(robot, samples=300)
    model, geom = _geometry(robot)
    index = {o.name: k for k, o in enumerate(geom.geometryObjects)}
    joint = [o.parentJoint for o in geom.geometryObjects]
    for p in scene.pairs:
        i, k = joint[index[p.a]], joint[index[p.b]]
        expected = (
            "same body" if i == k else "adjacent" if model.parents[i] == k or model.parents[k] == i else "checked"
        )
        assert p.rule == expected, (name, p)
        assert p.checked == (expected == "checked")


def test_collision_geometry_still_holds_every_joint_point():
    """Nothing vanished at the joints: a 1 mm ball at every joint's point touches the robot's collision
    geometry (the cluster's ball or the joint's own housing), for every course robot."""
    req = coal.CollisionRequest()
    req.enable_contact = True
    for name, table in COURSE.items():
        robot = Robot.from_dh(table)
        model, geom = _geometry(robot)
        data, gdata = model.createData(), geom.createData()
        q = np.random.default_rng(3).uniform(model.lowerPositionLimit, model.upperPositionLimit)
        pin.framesForwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, geom, gdata)
        probe = coal.Sphere(1e-3)
        for i, j in enumerate(table.joints, start=1):
            if not j.revolute:
                continue  # a prismatic joint has no housing in <collision> (its stroke rod slides through)
            P = data.oMf[model.getFrameId(f"link{i}_root" if table.convention == "standard" else f"link{i}")]
            at = coal.Transform3s(np.eye(3), P.translation)
            touching = [
                coal.collide(
                    o.geometry, coal.Transform3s(M.rotation, M.translation), probe, at, req, coal.CollisionResult()
                )
                for o, M in zip(geom.geometryObjects, gdata.oMg)
            ]
            assert any(touching), (name, j.name)


def test_joints_meeting_at_a_point_get_clearance_in_random_tables():
    """Siblings: random serial arms (both conventions) whose links are either of zero length or at least
    0.2 m (four link radii or more), so that joints meet at points in every arrangement; before the
    clearance rule most of them had a pair colliding in every configuration. (A d < 0 after a d > 0 on
    parallel axes folds a link back inside the one before: an overlap the table itself describes.)"""
    rng = np.random.default_rng(11)
    worst = {}
    for t in range(8):
        rows = []
        for _ in range(int(rng.integers(3, 7))):
            kind = "prismatic" if rng.random() < 0.15 else "revolute"
            a = float(rng.choice([0.0, 0.0, 0.2, 0.4]) * rng.choice([1, -1]))
            d = float(rng.choice([0.0, 0.0, 0.2, 0.4]))  # d >= 0: no link runs back along the axis before it
            limits = (-np.pi, np.pi) if kind == "revolute" else (0.1, 0.5)
            rows.append(DHJoint(kind, a=a, d=d, alpha=float(rng.choice([0, np.pi / 2, -np.pi / 2])), limits=limits))
        table = DHTable(rows, convention=str(rng.choice(["standard", "modified"])))
        frac = _hit_fraction(Robot.from_dh(table), 120, seed=t)
        worst[t] = max(frac.values(), default=0.0)
    assert max(worst.values()) < ALWAYS, worst


def test_the_links_inside_a_cluster_ball_are_named():
    from manip.urdf.clearance import covered_links
    from manip.urdf.write import link_radius

    puma = Robot.load("puma560").table
    assert covered_links(puma, link_radius(puma)) == {"link1": "link2", "link4": "link6", "link5": "link6"}
    model, geom = _geometry(Robot.load("puma560"))
    bare = {model.names[j] for j in range(1, model.njoints)} - {
        model.names[o.parentJoint] for o in geom.geometryObjects
    }
    assert bare == {"j1", "j4", "j5"}  # the joints of link1, link4 and link5
