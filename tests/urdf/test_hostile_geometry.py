"""Collision geometry never vanishes silently, and absurd physical values are refused at load (issue 26).

Each hostile URDF either loads into a Scene whose GeometryModel holds every <collision> element of the
file (counted here on the file with lxml and on raw Pinocchio objects, not through manip), or is refused
by a URDFError naming the link (or joint) and the element. The references are raw coal queries with
contact requests, not manip's own answers.
"""

from __future__ import annotations

import json

import coal
import numpy as np
import pinocchio as pin
import pytest
from lxml import etree

from manip import Robot
from manip.collision import Scene
from manip.errors import URDFError
from tests.support.limited import limited

ARM = """<robot name="r"><link name="base"/>
<link name="l1">{inertial}
  <collision><origin xyz="0 0 0.5"/><geometry>{shape}</geometry></collision>
  <collision><origin xyz="0 0 1.5"/><geometry><sphere radius="0.1"/></geometry></collision>
</link>
<joint name="j1" type="revolute"><origin xyz="{jxyz}"/><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""
INERTIAL = '<inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>'


def arm(shape='<box size="0.2 0.2 1"/>', inertial=INERTIAL, jxyz="0 0 0") -> str:
    return ARM.format(shape=shape, inertial=inertial, jxyz=jxyz)


# every case: (shape, inertial, words the error must hold: link, element, attribute)
REFUSED = {
    "box nan": ('<box size="nan 1 1"/>', INERTIAL, ["'l1'", "collision 1", "size"]),
    "box inf": ('<box size="1 inf 1"/>', INERTIAL, ["'l1'", "collision 1", "size"]),
    "box 2 numbers": ('<box size="1 1"/>', INERTIAL, ["'l1'", "collision 1", "size"]),
    "box negative": ('<box size="-1 1 1"/>', INERTIAL, ["'l1'", "collision 1", "size", "negative"]),
    "box zero": ('<box size="0 1 1"/>', INERTIAL, ["'l1'", "collision 1", "size"]),
    "box huge": ('<box size="1e308 1 1"/>', INERTIAL, ["'l1'", "collision 1", "size"]),
    "box no size": ("<box/>", INERTIAL, ["'l1'", "collision 1", "size"]),
    "sphere negative": ('<sphere radius="-1"/>', INERTIAL, ["'l1'", "collision 1", "radius"]),
    "sphere zero": ('<sphere radius="0"/>', INERTIAL, ["'l1'", "collision 1", "radius"]),
    "sphere 1e-300": ('<sphere radius="1e-300"/>', INERTIAL, ["'l1'", "collision 1", "radius"]),
    "cylinder negative": ('<cylinder radius="-0.1" length="1"/>', INERTIAL, ["'l1'", "collision 1", "radius"]),
    "cylinder zero length": ('<cylinder radius="0.1" length="0"/>', INERTIAL, ["'l1'", "collision 1", "length"]),
    "cylinder no length": ('<cylinder radius="0.1"/>', INERTIAL, ["'l1'", "collision 1", "length"]),
    "capsule negative": ('<capsule radius="-0.1" length="1"/>', INERTIAL, ["'l1'", "collision 1", "radius"]),
    "capsule nan": ('<capsule radius="0.1" length="nan"/>', INERTIAL, ["'l1'", "collision 1", "length"]),
    "empty geometry": ("", INERTIAL, ["'l1'", "collision 1", "<geometry> holds nothing"]),
    "unknown geometry": ('<torus radius="1"/>', INERTIAL, ["'l1'", "collision 1", "<torus>"]),
    "two shapes": ('<box size="1 1 1"/><sphere radius="1"/>', INERTIAL, ["'l1'", "collision 1", "<box>, <sphere>"]),
    "mesh no file": ("<mesh/>", INERTIAL, ["'l1'", "collision 1", "filename"]),
    "mesh scale 0": ('<mesh filename="x.stl" scale="0 1 1"/>', INERTIAL, ["'l1'", "collision 1", "scale"]),
    "mesh scale nan": ('<mesh filename="x.stl" scale="nan 1 1"/>', INERTIAL, ["'l1'", "collision 1", "scale"]),
    "inertial origin nan": (
        '<box size="1 1 1"/>',
        INERTIAL.replace("<mass", '<origin xyz="nan 0 0"/><mass'),
        ["'l1'", "inertial origin", "xyz"],
    ),
    "inertial rpy nan": (
        '<box size="1 1 1"/>',
        INERTIAL.replace("<mass", '<origin rpy="0 nan 0"/><mass'),
        ["'l1'", "inertial origin", "rpy"],
    ),
    "inertia without ixy": ('<box size="1 1 1"/>', INERTIAL.replace(' ixy="0"', ""), ["'l1'", "<inertia>", "ixy"]),
    "inertia without iyz": ('<box size="1 1 1"/>', INERTIAL.replace(' iyz="0"', ""), ["'l1'", "<inertia>", "iyz"]),
    "inertial without inertia": (
        '<box size="1 1 1"/>',
        '<inertial><mass value="1"/></inertial>',
        ["'l1'", "<inertia>"],
    ),
    "mass without value": ('<box size="1 1 1"/>', INERTIAL.replace('value="1"', ""), ["'l1'", "<mass>", "value"]),
    "mass 1e308": ('<box size="1 1 1"/>', INERTIAL.replace('value="1"', 'value="1e308"'), ["'l1'", "mass", "1e+308"]),
    "inertia 1e300": ('<box size="1 1 1"/>', INERTIAL.replace('ixx="1"', 'ixx="1e300"'), ["'l1'", "inertia", "ixx"]),
}


def test_every_hostile_collision_element_is_refused_by_name():
    """Each case, which raw Pinocchio builds with the link's collision geometry missing or never
    colliding, is a URDFError naming the link, the element and the attribute, at load."""
    for label, (shape, inertial, words) in REFUSED.items():
        with pytest.raises(URDFError) as info:
            Robot.from_urdf(arm(shape, inertial))
        for w in words:
            assert w in str(info.value), (label, str(info.value))


def test_raw_pinocchio_drops_or_misbuilds_these_so_the_checks_matter():
    """The premise, on raw Pinocchio: a capsule, a NaN size and a NaN inertial origin drop the link's
    every collision object; a negative radius is built as given."""
    for shape, inertial, n in [
        ('<capsule radius="0.1" length="0.5"/>', INERTIAL, 0),
        ('<box size="nan 1 1"/>', INERTIAL, 0),
        ('<box size="1 1 1"/>', INERTIAL.replace("<mass", '<origin xyz="nan 0 0"/><mass'), 0),
    ]:
        xml = arm(shape, inertial)
        model = pin.buildModelFromXML(xml)
        assert pin.buildGeomFromUrdfString(model, xml, pin.GeometryType.COLLISION, None, []).ngeoms == n
    xml = arm('<sphere radius="-1"/>')
    geom = pin.buildGeomFromUrdfString(pin.buildModelFromXML(xml), xml, pin.GeometryType.COLLISION, None, [])
    assert geom.geometryObjects[0].geometry.radius == -1.0


def _link_counts(xml: str) -> dict[str, int]:
    root = etree.fromstring(xml.encode())
    return {link.get("name"): len(link.findall("collision")) for link in root.findall("link")}


def test_a_capsule_becomes_coals_capsule_and_collides_where_it_is():
    """A <capsule radius length> is coal's Capsule (a cylinder of ``length`` capped by half-spheres):
    every element of the file is an object of the scene, and a sphere at the cap's tip collides,
    checked by raw coal with a contact request."""
    xml = arm('<capsule radius="0.1" length="0.6"/>')
    scene = Scene(Robot.from_urdf(xml), samples=0)
    geom = scene.geometry_model
    built: dict[str, int] = {}
    for o in geom.geometryObjects:
        name = scene.robot.model.frames[o.parentFrame].name
        built[name] = built.get(name, 0) + 1
    assert built == {k: v for k, v in _link_counts(xml).items() if v}
    cap = geom.geometryObjects[0].geometry
    assert isinstance(cap, coal.Capsule) and cap.radius == 0.1 and cap.halfLength == pytest.approx(0.3)
    # the cap's tip is at z = 0.5 + 0.3 + 0.1 = 0.9: a ball of 0.05 at z = 0.93 overlaps it by 0.02
    ball, where = coal.Sphere(0.05), coal.Transform3s(np.eye(3), np.array([0.0, 0.0, 0.93]))
    capsule_at = coal.Transform3s(np.eye(3), np.array([0.0, 0.0, 0.5]))
    req, res = coal.CollisionRequest(), coal.CollisionResult()
    req.enable_contact = True
    assert coal.collide(cap, capsule_at, ball, where, req, res) > 0  # the independent answer
    scene.add_sphere("ball", 0.05, np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.93], [0, 0, 0, 1.0]]))
    assert scene.in_collision([0.0])
    scene2 = Scene(Robot.from_urdf(xml), samples=0)
    scene2.add_sphere("ball", 0.05, np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 1.03], [0, 0, 0, 1.0]]))
    assert not scene2.in_collision([0.0])  # 0.03 beyond the tip: apart (a cylinder would end at 0.8)


def test_every_collision_element_of_the_course_robots_is_built():
    """The per-link count, made here with lxml on the file, holds on the bundled robots."""
    for name in ("planar2", "puma560", "stanford"):  # the Panda and the UR5: test_paths.py
        robot = Robot.load(name)
        geom = Scene(robot, samples=0).geometry_model
        built: dict[str, int] = {}
        for o in geom.geometryObjects:
            f = robot.model.frames[o.parentFrame].name
            built[f] = built.get(f, 0) + 1
        assert built == {k: v for k, v in _link_counts(robot.urdf).items() if v}, name


@pytest.mark.parametrize(
    "jxyz, words",
    [("1e308 0 0", ["'j1'", "origin", "xyz"]), ("0 nan 0", ["'j1'", "origin"]), ("0 0 1e5", ["'j1'", "origin"])],
)
def test_absurd_joint_origins_are_refused_naming_the_joint(jxyz, words):
    with pytest.raises(URDFError) as info:
        Robot.from_urdf(arm(jxyz=jxyz))
    for w in words:
        assert w in str(info.value)


def test_a_fixed_joint_at_1e308_and_its_link_are_refused():
    xml = arm().replace(
        "</robot>",
        '<link name="far"/><joint name="weld" type="fixed"><origin xyz="0 1e308 0"/>'
        '<parent link="l1"/><child link="far"/></joint></robot>',
    )
    with pytest.raises(URDFError, match="joint 'weld' origin"):
        Robot.from_urdf(xml)


def test_the_built_model_is_checked_too():
    """check_built on a model whose values did not come through the XML checks (a model edited by
    hand): a placement at 1e308, a body of 1e308 kg, reversed limits."""
    from manip.urdf.read import check_built

    model = Robot.from_urdf(arm()).model
    for edit, word in [
        (lambda m: setattr(m.jointPlacements[1], "translation", np.array([1e308, 0, 0])), "origin"),
        (lambda m: m.inertias.__setitem__(1, pin.Inertia(1e308, np.zeros(3), np.eye(3))), "mass"),
        (lambda m: m.lowerPositionLimit.__setitem__(0, 2.0), "lower limit"),
    ]:
        m = pin.Model(model)
        edit(m)
        with pytest.raises(URDFError, match=word):
            check_built(m)


def test_hostile_urdfs_under_a_memory_limit():
    """The refusals hold in a child under 2 GiB and a timeout, including 2,000 namespaced links (which
    once passed the count limit and exhausted memory) and a namespaced zero axis and reversed limit."""
    links = "".join(f'<link xmlns="urn:x" name="l{k}"/>' for k in range(2000))
    cases = [
        arm('<box size="nan 1 1"/>'),
        arm('<capsule radius="0.1" length="1e300"/>'),
        f'<robot name="r"><link name="base"/>{links}</robot>',
        arm().replace('<axis xyz="0 0 1"/>', '<axis xmlns="urn:x" xyz="0 0 0"/>'),
        arm().replace('<limit lower="-1" upper="1"', '<limit xmlns="urn:y" lower="1" upper="-1"'),
        arm().replace("<joint ", '<joint xmlns="urn:z" '),
    ]
    out = limited(
        f"""
        import json
        from manip import Robot
        from manip.errors import URDFError
        msgs = []
        for xml in {cases!r}:
            try:
                Robot.from_urdf(xml)
                msgs.append("LOADED")
            except URDFError as exc:
                msgs.append(str(exc))
        print(json.dumps(msgs))
        """,
        timeout=120,
    )
    msgs = json.loads(out)
    assert "LOADED" not in msgs, msgs
    assert "collision 1" in msgs[0] and "size" in msgs[0]
    assert "length" in msgs[1]
    assert all("namespace" in m for m in msgs[2:]), msgs


def test_a_link_or_joint_pinocchio_did_not_build_is_named():
    """check_counts compares the file's <link> and <joint> elements with the built frames: a model that
    lacks one (here: built from the file less its last link and joint) is refused."""
    from manip.urdf.read import check_counts, parse_strict

    full = arm().replace(
        "</robot>",
        '<link name="tip"/><joint name="weld" type="fixed"><parent link="l1"/><child link="tip"/></joint></robot>',
    )
    check_counts(parse_strict(full), pin.buildModelFromXML(full))
    with pytest.raises(URDFError, match="3 <link> and 2 <joint> elements, but Pinocchio built 2 links and 1 joints"):
        check_counts(parse_strict(full), pin.buildModelFromXML(arm()))
