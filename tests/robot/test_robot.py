"""manip.robot.Robot: loaders, properties, FK and Jacobians on Pinocchio, bad input."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.errors import FrameNotFound, ManipError, OptionError, ShapeError
from manip.robot import bundled_robots, default_ee

ROOT = Path(__file__).resolve().parents[2]


def test_bundled_course_robots():
    assert bundled_robots() == sorted(
        [
            "planar2",
            "planar3",
            "cartesian",
            "cylindrical",
            "spherical",
            "scara",
            "elbow",
            "stanford",
            "puma560",
        ]
    )
    for name in bundled_robots():
        robot = Robot.load(name)
        assert robot.ee == "tool" and robot.table is not None and robot.nq == robot.table.n


@pytest.mark.parametrize("source", ["urdf/puma560.dh.yaml", "urdf/puma560.urdf"])
def test_load_from_files_gives_the_same_robot(source):
    robot = Robot.load(ROOT / source)
    reference = Robot.load("puma560")
    q = reference.random_q(0)
    np.testing.assert_allclose(robot.fk(q, "tool"), reference.fk(q), atol=1e-15)


def test_example_robot_data_names():
    panda = Robot.load("panda")
    assert panda.nq == 9 and panda.ee == "panda_hand_tcp"
    assert default_ee(panda.model) == "panda_hand"  # the deepest link shared by both fingers
    # two arms of equal length part at the torso: the first arm's hand, not the torso (no joint would
    # move it relative to the base) and not one finger of a multi-joint hand
    assert default_ee(Robot.load("baxter").model) == "left_gripper_base_link"
    assert default_ee(Robot.load("tiago_dual").model) == "hand_left_palm_link"
    assert default_ee(Robot.load("tiago").model) == "hand_palm_link"
    ur5 = Robot.load("ur5")
    assert ur5.nq == 6 and ur5.ee == "tool0"
    with pytest.raises(ManipError, match="unknown robot 'nosuchbot'.*planar2"):
        Robot.load("nosuchbot")


def test_properties_are_copies():
    robot = Robot.load("puma560")
    lower = robot.lower
    lower[:] = 0
    assert robot.lower[0] == pytest.approx(np.radians(-160))
    assert robot.joint_names == ["j1", "j2", "j3", "j4", "j5", "j6"]
    assert robot.upper[1] == pytest.approx(np.radians(225))
    assert robot.velocity_limit.shape == robot.effort_limit.shape == (6,)
    assert robot.effort_limit[1] == pytest.approx(186.4)
    assert robot.mass == pytest.approx(0 + 17.4 + 4.8 + 0.82 + 0.34 + 0.09)
    assert "link3" in robot.frame_names and "link3" in robot.link_names


def test_model_passed_in_is_not_shared():
    model = Robot.load("planar2").model
    robot = Robot(model)
    assert robot.model is not model


def test_fk_equals_the_dh_product_and_poses():
    robot = Robot.load("stanford")
    rng = np.random.default_rng(5)
    for q in robot.random_q(rng, 20):
        np.testing.assert_allclose(robot.fk(q), robot.table.fk(q), atol=1e-14)
        poses = robot.poses(q)
        for i, T in enumerate(robot.table.frames(q)[:-1]):
            np.testing.assert_allclose(poses[f"link{i}"], T, atol=1e-14)


@pytest.mark.parametrize("name", ["puma560", "stanford", "scara", "ur5", "panda"])
def test_jacobians_against_finite_differences_of_fk(name):
    robot = Robot.load(name)
    q = robot.random_q(np.random.default_rng(2))
    h = 1e-6
    J = robot.jacobian(q)
    T0 = robot.fk(q)
    for k in range(robot.nv):
        dq = np.zeros(robot.nq)
        dq[k] = h
        Tp, Tm = robot.fk(q + dq), robot.fk(q - dq)
        v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ T0[:3, :3].T  # = [w]x
        w = [dR[2, 1], dR[0, 2], dR[1, 0]]
        np.testing.assert_allclose(J[:3, k], v, atol=1e-7)
        np.testing.assert_allclose(J[3:, k], w, atol=1e-7)
    # local = the same twist in the frame's own axes
    R = T0[:3, :3]
    J_local = robot.jacobian(q, reference="local")
    np.testing.assert_allclose(J_local[:3], R.T @ J[:3], atol=1e-12)
    np.testing.assert_allclose(J_local[3:], R.T @ J[3:], atol=1e-12)


def test_one_joint_jacobian_is_6_by_1():
    from manip.dh import DHJoint, DHTable

    robot = Robot.from_dh(DHTable((DHJoint("revolute", a=1.0),)))
    assert robot.jacobian([0.3]).shape == (6, 1)


def test_bad_input():
    robot = Robot.load("planar2")
    with pytest.raises(FrameNotFound) as info:
        robot.fk([0, 0], frame="hand")
    assert "tool" in str(info.value) and "link1" in str(info.value)
    with pytest.raises(ShapeError, match="q = .*: expected shape \\(2,\\)"):
        robot.fk([0, 0, 0])
    with pytest.raises(ShapeError, match="finite"):
        robot.jacobian([0, np.nan])
    with pytest.raises(OptionError, match="reference.*world"):
        robot.jacobian([0, 0], reference="LOCAL_WORLD_ALIGNED")
    with pytest.raises(FrameNotFound):
        Robot.from_dh(ROOT / "urdf" / "planar2.dh.yaml", ee="gripper")


def test_gravity_of_the_table_reaches_the_model():
    robot = Robot.load("planar2")
    np.testing.assert_allclose(robot.model.gravity.linear, [0, -9.81, 0])
    g = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), np.zeros(2))
    # point masses of 1 kg at 1 m and 2 m from joint 1, arm horizontal: tau1 = 9.81 * (1 + 2)
    assert g[0] == pytest.approx(9.81 * 3)


@pytest.mark.slow
def test_bundled_robots_load_from_an_installed_wheel(tmp_path):
    """Build the wheel, install it away from the checkout, load a course robot from it."""
    wheel_dir, target = tmp_path / "wheel", tmp_path / "site"
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "-q"]
    subprocess.run(pip + ["wheel", "--no-deps", "-w", str(wheel_dir), str(ROOT)], check=True)
    (wheel,) = wheel_dir.glob("manip-*.whl")
    subprocess.run(pip + ["install", "--no-deps", "--target", str(target), str(wheel)], check=True)
    assert (target / "manip" / "robots" / "puma560.dh.yaml").exists()
    code = "import manip.robot as r; print(r.robots_dir()); print(r.Robot.load('puma560').nq)"
    env = dict(os.environ, PYTHONPATH=str(target) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    robots_dir, nq = out.stdout.split()
    assert Path(robots_dir).resolve() == (target / "manip" / "robots").resolve() and nq == "6"


def test_random_q_samples_each_joint_in_its_own_space():
    """Continuous joints get (cos, sin) on the unit circle, every joint stays inside its limits, and a
    robot whose limits do not bound a coordinate (a free flyer's translation) is refused by name."""
    tiago = Robot.load("tiago")  # two continuous wheel joints (nq = 2, nv = 1), the rest 1-DoF
    Q = tiago.random_q(np.random.default_rng(0), 500)
    assert Q.shape == (500, tiago.nq)
    wheels = [j.idx_q for j in tiago.model.joints[1:] if j.nq == 2]
    assert len(wheels) == 2
    for i in wheels:
        np.testing.assert_allclose(np.hypot(Q[:, i], Q[:, i + 1]), 1.0, atol=1e-12)
        assert np.ptp(np.arctan2(Q[:, i + 1], Q[:, i])) > 6.0  # the whole circle
    m = tiago.model
    assert ((Q >= m.lowerPositionLimit) & (Q <= m.upperPositionLimit)).all()
    np.testing.assert_array_equal(tiago.random_q(5), tiago.random_q(5))  # reproducible from a seed
    with pytest.raises(ManipError, match="root_joint"):
        Robot.load("solo12").random_q(0)


def _one_body(joint) -> pin.Model:
    """A model of one box on ``joint`` (from the world), with a "tool" frame on it."""
    model = pin.Model()
    j = model.addJoint(0, joint, pin.SE3.Identity(), "base")
    model.appendBodyToJoint(j, pin.Inertia.FromBox(1.0, 0.1, 0.1, 0.1), pin.SE3.Identity())
    model.addFrame(pin.Frame("tool", j, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    return model


def test_random_q_quaternions_are_unit_and_uniform():
    """A free flyer with bounded translation: unit quaternions, evenly spread (mean near zero)."""
    model = _one_body(pin.JointModelFreeFlyer())
    model.lowerPositionLimit[:3], model.upperPositionLimit[:3] = -1.0, 2.0
    Q = Robot(model).random_q(1, 4000)
    np.testing.assert_allclose(np.linalg.norm(Q[:, 3:], axis=1), 1.0, atol=1e-12)
    assert (Q[:, :3] >= -1).all() and (Q[:, :3] <= 2).all()
    assert np.abs(Q[:, 3:].mean(axis=0)).max() < 0.05


def test_random_q_planar_joint():
    """A planar joint (x, y, cos, sin): bounded translation, a rotation on the unit circle."""
    model = _one_body(pin.JointModelPlanar())
    model.lowerPositionLimit[:2], model.upperPositionLimit[:2] = -1.0, 2.0
    Q = Robot(model).random_q(2, 1000)
    np.testing.assert_allclose(np.hypot(Q[:, 2], Q[:, 3]), 1.0, atol=1e-12)
    assert (Q[:, :2] >= -1).all() and (Q[:, :2] <= 2).all() and np.ptp(Q[:, 0]) > 2.9


def test_package_meshes_of_a_urdf_file_are_found_as_ros_would(tmp_path):
    """A URDF file inside its package, meshes as package://mypkg/...: Robot.from_urdf finds the
    package root above the file, so the viewer's mesh loading works without package_dirs. A package is
    a folder with a package.xml, as ROS defines it (tests/urdf/test_paths.py: without it, refused)."""
    from manip.viewer.viewer import _visual_model

    urdf = (ROOT / "urdf" / "planar2.urdf").read_text()
    mesh = '<mesh filename="package://mypkg/meshes/tri.stl"/>'
    urdf = urdf.replace('<cylinder radius="0.05" length="1.0"/>', mesh, 1)
    assert mesh in urdf
    pkg = tmp_path / "ws" / "src" / "mypkg"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    (pkg / "meshes" / "tri.stl").write_text(
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"
    )
    (pkg / "urdf" / "arm.urdf").write_text(urdf)
    (pkg / "package.xml").write_text("<package><name>mypkg</name></package>")
    robot = Robot.from_urdf(pkg / "urdf" / "arm.urdf")
    assert str((tmp_path / "ws" / "src").resolve()) in robot.package_dirs
    geoms = _visual_model(robot, pin)
    assert any(g.meshPath.endswith("tri.stl") for g in geoms.geometryObjects)
    with pytest.raises(ManipError, match="not a file inside the URDF's folder or its package roots"):
        _visual_model(Robot.from_urdf(urdf), pin)  # XML text: no file, so no folder to search


def test_prismatic_marks_the_slots_in_metres():
    """Prismatic joints, and the translation of a free flyer or planar joint, are in metres."""
    assert Robot.load("cylindrical").prismatic.tolist() == [False, True, True]
    solo = Robot.load("solo12").prismatic
    assert solo[:3].all() and not solo[3:].any()  # base x y z, then its rotation and 12 revolute joints
    model = _one_body(pin.JointModelPlanar())
    assert Robot(model).prismatic.tolist() == [True, True, False]  # x, y, then the angle
