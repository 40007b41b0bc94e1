"""The compiled sphere checker (manip.collision.fast, manip.collision._sphere_kernel) against
independent computations: Pinocchio's forward kinematics, coal's distances, coal's collision checks
at random configurations and densely along certified edges."""

from __future__ import annotations

import warnings

import coal
import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.collision import Scene
from manip.collision import _sphere_kernel as K
from manip.collision.fast import SphereChecker, sphere_grids
from manip.errors import ArgumentError, RobotError, ShapeError
from manip.spatial import transform
from tests.collision.shapes import convex_mesh, write_obj
from tests.support.recheck import BENCH_BOXES

BOXES = BENCH_BOXES  # benchmarks/bench_planning.py's scene (tests/support/recheck.py)

# continuous (RUBZ), unaligned revolute, a -z revolute, aligned and unaligned prismatic joints
ODD_URDF = """<robot name="odd">
  <link name="base"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.03" length="0.4"/></geometry></collision></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.04 0.04"/></geometry></collision></link>
  <link name="c"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="d"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><capsule radius="0.02" length="0.1"/></geometry></collision></link>
  <link name="e"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.05 0.05 0.05"/></geometry></collision></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0.4" rpy="0.3 0.2 0.1"/>
    <axis xyz="0.6 0 0.8"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="b"/><child link="c"/><origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.2" effort="1" velocity="1"/></joint>
  <joint name="j4" type="revolute"><parent link="c"/><child link="d"/><origin xyz="0 0.1 0"/><axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j5" type="prismatic"><parent link="d"/><child link="e"/><origin xyz="0 0 0.1"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-0.05" upper="0.05" effort="1" velocity="1"/></joint>
</robot>"""


def _quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*args, **kwargs)


def _panda_scene() -> Scene:
    s = _quiet(Scene, _quiet(Robot.load, "panda"))
    for name, size, T in BOXES:
        s.add_box(name, size, T)
    return s


@pytest.fixture(scope="module")
def panda():
    s = _panda_scene()
    return s, s.sphere_checker()


@pytest.mark.parametrize("name", ["panda", "ur5", "puma560", "stanford", "cylindrical", "odd"])
def test_forward_kinematics_is_pinocchios(name):
    robot = _quiet(Robot.from_urdf, ODD_URDF) if name == "odd" else _quiet(Robot.load, name)
    w = _quiet(SphereChecker, _quiet(Scene, robot, samples=0)).world
    model = robot.model
    data = model.createData()
    oR, op = np.empty((model.njoints, 3, 3)), np.empty((model.njoints, 3))
    if name == "odd":
        assert [model.joints[k].shortname() for k in range(1, 6)] == [
            "JointModelRUBZ",
            "JointModelRevoluteUnaligned",
            "JointModelPX",
            "JointModelRevoluteUnaligned",
            "JointModelPrismaticUnaligned",
        ]
    for q in robot.random_q(np.random.default_rng(1), 40):
        K.forward(q, w, oR, op)
        pin.forwardKinematics(model, data, q)
        for k in range(model.njoints):
            assert np.allclose(oR[k], data.oMi[k].rotation, atol=1e-12)
            assert np.allclose(op[k], data.oMi[k].translation, atol=1e-12)


def _coal_shape(kind, size):
    if kind == "box":
        return coal.Box(*size)
    if kind == "sphere":
        return coal.Sphere(size[0])
    if kind == "cylinder":
        return coal.Cylinder(*size)
    if kind == "capsule":
        return coal.Capsule(*size)
    return coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)


@pytest.mark.parametrize("kind", ["box", "sphere", "cylinder", "capsule", "plane"])
def test_sphere_to_primitive_distances_are_coals(kind):
    rng = np.random.default_rng(7)
    robot = _quiet(Robot.load, "planar2")
    for trial in range(6):
        s = Scene(robot, samples=0)
        size = rng.uniform(0.05, 0.4, {"box": 3, "sphere": 1, "cylinder": 2, "capsule": 2, "plane": 0}[kind])
        R = pin.Quaternion(rng.normal(size=4)).normalized().matrix()
        T = transform(R=R, p=rng.uniform(-0.5, 0.5, 3))
        if kind == "plane":
            s.add_plane("ob", R[:, 2], float(R[:, 2] @ T[:3, 3]))
        else:
            getattr(s, f"add_{kind}")("ob", *([size] if kind == "box" else list(size)), T)
        ob = s.obstacles["ob"]
        w = SphereChecker(s).world
        shape = _coal_shape(kind, ob.size)
        To = coal.Transform3s(np.array(ob.T[:3, :3]), np.array(ob.T[:3, 3]))
        for _ in range(40):
            c, r = rng.uniform(-1.0, 1.0, 3), rng.uniform(0.01, 0.2)
            mine = K.obstacle_distance(w, 0, c[0], c[1], c[2], r, 1e3, -1e300)
            res = coal.DistanceResult()
            coal.distance(coal.Sphere(r), coal.Transform3s(np.eye(3), c), shape, To, coal.DistanceRequest(), res)
            if res.min_distance > 0 or mine > 0:
                assert mine == pytest.approx(res.min_distance, abs=1e-6), (trial, kind, c, r)
            else:  # both overlapping: coal's penetration depth (EPA) and the closed form agree in sign
                assert mine <= 1e-9


def test_a_set_of_spheres_on_its_grid_gives_the_brute_force_distance(panda):
    rng = np.random.default_rng(3)
    c = rng.uniform(-0.5, 0.5, (20_000, 3)) * [1.0, 1.0, 0.05]
    r = rng.uniform(0.0, 0.01, len(c))
    w = panda[1].world._replace(**sphere_grids([(c, r)]))
    x = rng.uniform(-0.7, 0.7, (200, 3))
    rq = rng.uniform(0.01, 0.1, 200)
    brute = (np.linalg.norm(c[None] - x[:, None], axis=2) - r[None] - rq[:, None]).min(axis=1)
    for cap in (1e3, 0.05):
        got = np.array([K.set_distance(w, 0, *x[i], rq[i], cap, -1e300) for i in range(200)])
        assert (got <= brute + 1e-12).all()  # a lower bound
        near = brute < cap
        assert near.sum() > 20 and np.allclose(got[near], brute[near])  # exact below the cap


def test_sphere_free_configurations_are_free_on_the_meshes(panda):
    s, checker = panda
    Q = s.robot.random_q(np.random.default_rng(11), 3000)
    free = checker.free_batch(Q)
    assert free.sum() > 200  # the test can fail
    coal_hit = s.in_collision_batch(Q)
    assert not (free & coal_hit).any()
    assert list(free[:50]) == [checker.free(q) for q in Q[:50]]
    # the clearance is a lower bound of the meshes' distance
    lb = checker.clearance_batch(Q[:200])
    d = np.array([s.distance(q).distance for q in Q[:200]])
    apart = d > 0  # coal's distance of overlapping meshes is no signed distance
    assert apart.sum() > 50 and (lb[apart] <= d[apart] + 1e-9).all()
    assert ((lb > s.margin + 1e-5) == free[:200]).all()


def test_every_primitive_and_a_mesh_among_continuous_and_unaligned_joints(tmp_path):
    rng = np.random.default_rng(5)
    s = _quiet(Scene, _quiet(Robot.from_urdf, ODD_URDF), margin=0.01)
    s.add_box("box", [0.2, 0.3, 0.2], transform(p=[0.4, 0.2, 0.4]))
    s.add_sphere("ball", 0.12, transform(p=[-0.4, 0.3, 0.5]))
    s.add_cylinder("post", 0.05, 1.0, transform(p=[0.3, -0.5, 0.5]))
    s.add_capsule("bar", 0.04, 0.6, transform(R=pin.utils.rotate("x", 1.2), p=[-0.3, -0.4, 0.7]))
    s.add_plane("floor", [0, 0, 1], -0.3)
    v, f, _ = convex_mesh(rng, 40)
    inward = np.einsum("ij,ij->i", np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), v[f].mean(axis=1)) < 0
    f[inward] = f[inward][:, ::-1]  # wound outwards, as a mesh file's triangles are
    write_obj(tmp_path / "rock.obj", v * 2, f)
    s.add_mesh("rock", tmp_path / "rock.obj", transform(p=[0.0, 0.75, 0.5]))
    checker = s.sphere_checker()
    assert len(checker.world.set_cell) == 1
    Q = s.robot.random_q(rng, 1500)
    free = checker.free_batch(Q)
    hit = s.in_collision_batch(Q)
    assert free.sum() > 50 and hit.sum() > 50
    assert not (free & hit).any()
    for _ in range(20):  # and along certified edges, densely
        qa, qb = Q[free][rng.integers(free.sum(), size=2)]
        if checker.motion_free(qa, qb):
            assert not s.in_collision_batch(qa + np.linspace(0, 1, 2001)[:, None] * (qb - qa)).any()


def test_certified_edges_are_free_densely_on_the_meshes(panda):
    s, checker = panda
    rng = np.random.default_rng(4)
    Q = s.robot.random_q(rng, 2000)
    F = Q[checker.free_batch(Q)]
    certified = 0
    for _ in range(60):
        qa = F[rng.integers(len(F))]
        qb = np.clip(qa + rng.normal(0, 0.4, s.robot.nq), s.robot.lower, s.robot.upper)
        if checker.motion_free(qa, qb):
            certified += 1
            n = int(np.ceil(np.abs(qb - qa).max() / 1e-3))
            Qd = qa + np.linspace(0, 1, n + 1)[:, None] * (qb - qa)
            assert not s.in_collision_batch(Qd).any()
    assert certified >= 10
    # a path whose second segment is not certified: first_unsafe names it
    i, j = next((i, j) for i in range(len(F)) for j in range(i + 1, len(F)) if not checker.motion_free(F[i], F[j]))
    assert checker.first_unsafe(np.stack([F[i], F[i], F[j]])) == 1
    assert checker.first_unsafe(F[i][None]) is None


def test_an_edge_crossing_an_obstacle_is_not_certified():
    robot = _quiet(Robot.load, "planar2")
    s = Scene(robot)
    s.add_box("wall", [0.2, 0.6, 0.3], transform(p=[1.4, 0, 0]))
    checker = s.sphere_checker()
    a, b = np.array([-0.7, 0.0]), np.array([0.7, 0.0])
    assert checker.free(a) and checker.free(b)
    assert not checker.motion_free(a, b)  # 2 rad apart: the ends are free, the middle is not
    assert checker.motion_free([1.0, 0.0], [2.0, 0.0])
    assert checker.first_unsafe([[1.0, 0.0], [2.0, 0.0], [0.7, 0.0], [-0.7, 0.0]]) == 2


def test_the_scene_keeps_one_checker_until_its_obstacles_change():
    s = Scene(_quiet(Robot.load, "planar2"))
    c1 = s.sphere_checker()
    assert s.sphere_checker() is c1
    s.add_box("wall", [0.2, 0.6, 0.3], transform(p=[1.4, 0, 0]))
    c2 = s.sphere_checker()
    assert c2 is not c1 and len(c2.world.okind) == 1
    assert not c2.free([0.0, 0.0])
    s.remove("wall")
    assert s.sphere_checker().free([0.0, 0.0])


def test_bad_input_is_named(panda):
    s, checker = panda
    q = s.robot.neutral()
    for bad, name in [(q[:3], "q"), (np.full(9, np.nan), "q"), ("abc", "q")]:
        with pytest.raises(ShapeError) as err:
            checker.free(bad)
        assert err.value.argument == name
    with pytest.raises(ShapeError) as err:
        checker.free_batch(np.zeros((3, 4)))
    assert err.value.argument == "Q"
    with pytest.raises(ShapeError) as err:
        checker.motion_free(q, [np.inf] * 9)
    assert err.value.argument == "qb"
    with pytest.raises(ShapeError):
        checker.first_unsafe(np.zeros((0, 9)))
    with pytest.raises(ArgumentError) as err:
        SphereChecker(s, delta=0.0)
    assert err.value.argument == "delta"
    # the compiled functions read NaN as a collision, never as free
    assert not K.config_free(np.full(9, np.nan), checker.world)
    assert not K.motion_free(q, np.full(9, np.nan), checker.world)


def test_a_joint_the_kernel_cannot_express_is_refused_by_name():
    robot = _quiet(Robot.from_urdf, ODD_URDF, root_joint=pin.JointModelFreeFlyer())
    s = _quiet(Scene, robot, samples=0)
    with pytest.raises(RobotError, match="free flyer .* sphere checker"):
        s.sphere_checker()
