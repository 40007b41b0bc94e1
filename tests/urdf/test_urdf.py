"""manip.urdf: DH -> URDF -> Pinocchio equals the DH product; URDF -> DH; strict reading."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from manip import urdf
from manip.dh import DHJoint, DHTable
from manip.errors import URDFError
from manip.robot import Robot, bundled_robots

ROOT = Path(__file__).resolve().parents[2]
# DH's well-conditioned domain: lengths exactly 0 or >= 1 mm; twists exactly 0, +-90 or 180 deg, or
# >= 0.01 rad away from parallel (nearly parallel axes make DH ill-conditioned; see manip.urdf.extract).
length = st.one_of(st.just(0.0), st.floats(1e-3, 1.0), st.floats(-1.0, -1e-3))
angle = st.floats(-np.pi, np.pi)
twist = st.one_of(
    st.sampled_from([0.0, np.pi / 2, -np.pi / 2, np.pi]),
    st.floats(0.01, np.pi - 0.01),
    st.floats(-np.pi + 0.01, -0.01),
)
row = st.builds(
    lambda kind, a, alpha, d, theta, zero_a, zero_d: DHJoint(
        kind, a=0.0 if zero_a else a, alpha=alpha, d=0.0 if zero_d else d, theta=theta
    ),
    st.sampled_from(["revolute", "prismatic"]),
    length,
    twist,
    length,
    angle,
    st.booleans(),
    st.booleans(),
)


def _pose(draw_angles, draw_xyz):
    T = np.eye(4)
    T[:3, :3] = pin.rpy.rpyToMatrix(*draw_angles)
    T[:3, 3] = draw_xyz
    return T


pose = st.builds(_pose, st.tuples(angle, angle, angle), st.tuples(*[st.floats(-1.0, 1.0)] * 3))
tables = st.builds(
    lambda joints, conv, base, tool: DHTable(tuple(joints), convention=conv, base=base, tool=tool),
    st.lists(row, min_size=1, max_size=7),
    st.sampled_from(["standard", "modified"]),
    pose,
    pose,
)


def pinocchio_fk(model, data, q, frame):
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId(frame)].homogeneous


@settings(max_examples=500)
@given(table=tables, seed=st.integers(0, 2**31))
def test_random_tables_round_trip_through_urdf_and_back(table, seed):
    xml = urdf.from_dh(table)
    model = urdf.load(xml)
    data = model.createData()
    rng = np.random.default_rng(seed)
    extracted = urdf.to_dh(xml, tip_link="tool")
    assert extracted.n == table.n
    for q in rng.uniform(-1.0, 1.0, size=(3, table.n)):
        T = table.fk(q)
        np.testing.assert_allclose(pinocchio_fk(model, data, q, "tool"), T, atol=1e-10)
        np.testing.assert_allclose(extracted.fk(q), T, atol=1e-10)
        for i, Ti in enumerate(table.frames(q)[:-1]):  # every DH frame is a URDF link
            np.testing.assert_allclose(pinocchio_fk(model, data, q, f"link{i}"), Ti, atol=1e-10)


def test_a_tool_whose_z_lies_almost_along_x_n_extracts_to_a_rotation():
    """A tool turned 1.2e-7 rad about y on a last joint twisted by 90 deg: the tool's z lies within 1.2e-7
    of x_n, where fitting z_n to it amplified rounding to 2e-9 (and the table then refused the tool)."""
    table = DHTable(
        (DHJoint("revolute", theta=1.0), DHJoint("revolute", alpha=np.pi / 2)),
        tool=[[1, 0, 1.1920929e-07, 0], [0, 1, 0, 0], [-1.1920929e-07, 0, 1, 1], [0, 0, 0, 1]],
    )
    back = urdf.to_dh(urdf.from_dh(table), tip_link="tool")
    for q in np.random.default_rng(0).uniform(-1.0, 1.0, size=(5, 2)):
        np.testing.assert_allclose(back.fk(q), table.fk(q), atol=1e-12)


@pytest.mark.parametrize("name", bundled_robots())
def test_course_robots_round_trip_and_extract(name):
    table = DHTable.load(ROOT / "urdf" / f"{name}.dh.yaml")
    assert urdf.check_round_trip(table) < 1e-12
    back = urdf.to_dh(ROOT / "urdf" / f"{name}.urdf", tip_link="tool")
    rng = np.random.default_rng(0)
    robot = Robot.from_dh(table)
    for q in robot.random_q(rng, 20):
        np.testing.assert_allclose(back.fk(q), table.fk(q), atol=1e-10)
    # dynamics carried over: same link masses
    assert sum(j.mass or 0 for j in back.joints) == pytest.approx(robot.mass, rel=1e-9)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_to_dh_of_example_robot_data_arms(name):
    robot = Robot.load(name)
    table = urdf.to_dh(robot.model, tip_link=robot.ee)
    idx = [robot.model.joints[robot.model.getJointId(j.name)].idx_q for j in table.joints]
    assert len(idx) == (6 if name == "ur5" else 7)
    for q in robot.random_q(np.random.default_rng(1), 50):
        np.testing.assert_allclose(table.fk(q[idx]), robot.fk(q), atol=1e-10)
    # the table is itself convertible: DH -> URDF -> Pinocchio again
    assert urdf.check_round_trip(table, n=10) < 1e-12


def test_generated_urdfs_are_up_to_date():
    import importlib.util

    spec = importlib.util.spec_from_file_location("regen", ROOT / "tools" / "regen_urdf.py")
    regen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(regen)
    assert regen.stale() == [], "run: python tools/regen_urdf.py"
    assert len(regen.expected()) == len(bundled_robots()) == 9


@pytest.mark.parametrize("name", bundled_robots())
def test_yourdfpy_agrees_with_pinocchio(name):
    """An independent parser of the same file."""
    import yourdfpy

    path = ROOT / "urdf" / f"{name}.urdf"
    y = yourdfpy.URDF.load(str(path), build_scene_graph=True, load_meshes=False)
    assert y.joint_names  # not the empty robot of its forgiving fallback
    model = urdf.load(path)
    data = model.createData()
    rng = np.random.default_rng(3)
    names = [model.names[j] for j in range(1, model.njoints)]
    for q in rng.uniform(model.lowerPositionLimit, model.upperPositionLimit, size=(10, model.nq)):
        y.update_cfg(dict(zip(names, q)))
        for frame in ("tool", "link1", f"link{len(names)}"):
            np.testing.assert_allclose(y.get_transform(frame, "base"), pinocchio_fk(model, data, q, frame), atol=1e-10)


def test_urdf_has_limits_inertials_and_visuals_everywhere():
    from lxml import etree

    table = DHTable((DHJoint("revolute", a=0.5), DHJoint("prismatic", alpha=0.3)))
    root = etree.fromstring(urdf.from_dh(table).encode())
    movable = [j for j in root.iter("joint") if j.get("type") != "fixed"]
    assert len(movable) == 2 and all(j.find("limit") is not None for j in movable)
    assert [float(j.find("limit").get("upper")) for j in movable] == [pytest.approx(np.pi), 1.0]
    comments = " ".join(c.text for c in root.iter(etree.Comment))
    assert "no limits in the table" in comments and "no mass in the table" in comments
    assert root.find("link[@name='link1']/inertial/mass") is not None
    assert len(root.findall(".//visual/geometry/cylinder")) >= 2
    model = urdf.load(urdf.from_dh(table))
    data = model.createData()
    M = pin.crba(model, data, np.zeros(2))
    assert np.all(np.linalg.eigvalsh(M) > 0)  # the default inertials keep dynamics well-posed


# ---------------------------------------------------------------------------- strict reading

GOOD = """<robot name="r"><link name="a"/><link name="b"/>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""


@pytest.mark.parametrize(
    "xml, message",
    [
        ('<!DOCTYPE robot [<!ENTITY x "1">]>' + GOOD, "DOCTYPE"),
        ('<?xml version="1.0"?><!DOCTYPE robot SYSTEM "http://x/robot.dtd">' + GOOD, "DOCTYPE"),
        (GOOD.replace('lower="-1"', 'lower="&x;"'), "malformed XML"),
        (GOOD.replace("</robot>", ""), "malformed XML"),
        ("<model name='r'/>", "expected <robot>"),
        (
            GOOD.replace('<limit lower="-1" upper="1" effort="1" velocity="1"/>', ""),
            "does not specify limits",
        ),
        (GOOD.replace('<child link="b"/>', '<child link="zz"/>'), "child link [zz]"),
        (
            GOOD.replace('<axis xyz="0 0 1"/>', '<origin xyz="0 0 x"/>'),
            "joint 'j' origin: xyz='0 0 x'",
        ),  # named before Pinocchio
        ('<robot name="r"></robot>', "No link elements"),
    ],
)
def test_bad_urdfs_raise_with_the_parser_detail(xml, message):
    with pytest.raises(URDFError) as info:
        urdf.load(xml)
    assert message in str(info.value)
    assert "at line" not in str(info.value)  # the C++ source locations are dropped


def test_load_from_path_names_the_file(tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text(GOOD.replace('<child link="b"/>', '<child link="zz"/>'))
    with pytest.raises(URDFError, match=str(path)):
        urdf.load(path)
    with pytest.raises(URDFError, match="cannot read"):
        urdf.load(tmp_path / "missing.urdf")
    path.write_text(GOOD)
    assert urdf.load(path).nq == 1


def test_to_dh_rejects_bad_chains():
    table = DHTable((DHJoint("revolute", a=0.5), DHJoint("revolute", a=0.5)))
    xml = urdf.from_dh(table)
    with pytest.raises(URDFError, match="tip_link 'hand' not found"):
        urdf.to_dh(xml, tip_link="hand")
    with pytest.raises(URDFError, match="moved by joint"):
        urdf.to_dh(xml, base_link="link1", tip_link="tool")
    with pytest.raises(URDFError, match="no movable joint"):
        urdf.to_dh(xml, base_link="base", tip_link="link0")


def test_the_joint_kind_table_agrees_with_pinocchio():
    """Every joint type Pinocchio builds has a kind whose nq and nv are the joint's, and whose
    velocity slots in metres are those the joint's motion subspace translates along alone (its
    linear rows, where the angular rows are zero); a kind is compared as an enum member."""
    from manip.urdf.joints import JointKind, joint_kind

    axis = np.array([0.0, 0.6, 0.8])
    joints = [
        pin.JointModelRX(),
        pin.JointModelRY(),
        pin.JointModelRZ(),
        pin.JointModelRevoluteUnaligned(axis),
        pin.JointModelPX(),
        pin.JointModelPY(),
        pin.JointModelPZ(),
        pin.JointModelPrismaticUnaligned(axis),
        pin.JointModelRUBX(),
        pin.JointModelRUBY(),
        pin.JointModelRUBZ(),
        pin.JointModelRevoluteUnboundedUnaligned(),
        pin.JointModelHX(0.1),
        pin.JointModelHY(0.1),
        pin.JointModelHZ(0.1),
        pin.JointModelHelicalUnaligned(axis, 0.1),
        pin.JointModelUniversal(np.array([1.0, 0, 0]), np.array([0, 1.0, 0])),
        pin.JointModelSpherical(),
        pin.JointModelSphericalZYX(),
        pin.JointModelPlanar(),
        pin.JointModelTranslation(),
        pin.JointModelFreeFlyer(),
        pin.JointModelEllipsoid(0.1, 0.2, 0.3),
    ]
    seen = set()
    for joint in joints:
        kind = joint_kind(joint)
        assert kind is not JointKind.OTHER, joint.shortname()
        assert (kind.nq, kind.nv, len(kind.units)) == (joint.nq, joint.nv, joint.nv), joint.shortname()
        model = pin.Model()
        model.addJoint(0, joint, pin.SE3.Identity(), "j")
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        S = np.asarray(data.joints[1].S).reshape(6, -1)
        metres = [bool(np.abs(S[3:, k]).max() == 0 and np.abs(S[:3, k]).max() > 0) for k in range(joint.nv)]
        assert [u == "m" for u in kind.units] == metres, joint.shortname()
        seen.add(kind)
    assert seen == set(JointKind) - {JointKind.OTHER}
    assert joint_kind(pin.JointModelComposite()) is JointKind.OTHER and JointKind.OTHER.nq is None
    assert JointKind.FREE_FLYER.label == "free flyer" and JointKind.CONTINUOUS.normalized == 2
