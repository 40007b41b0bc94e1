"""Shallow overlaps (0.05-5 mm) of every primitive pair: the yes/no queries are never looser than the
signed distance (issue 26, "a false 'free' from coal").

The reference is closed-form geometry (tests/collision/shapes.py), not coal: a second shape is placed
so that its extreme point lies a known depth inside the first one's (a point inside both is checked
by the shapes' signed distance functions), or a known gap outside it (separated by a plane). The link's
pose is Pinocchio's placement of its geometry (checked against the closed-form rotation of its single
joint): face-to-face cases need the very numbers coal is given, as nearly aligned frames are GJK's trap.
"""

from __future__ import annotations

from types import SimpleNamespace

import coal
import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.collision import Scene
from tests.collision import shapes
from tests.support.limited import limited

ROBOT_KINDS = ("box", "sphere", "cylinder", "mesh")
OBSTACLE_KINDS = ("box", "sphere", "cylinder", "capsule", "mesh", "plane")
LINK_XYZ = np.array([0.3, 0.1, 0.2])

URDF = """<robot name="one_{kind}">
  <link name="base"/>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="{xyz}" rpy="{rpy}"/><geometry>{geometry}</geometry></collision>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>
</robot>
"""


def _rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx


def _shape_size(kind, rng, folder, tag):
    """(size as shapes.py takes it, the obstacle keyword arguments or the URDF geometry element)."""
    if kind == "box":
        s = [float(x) for x in rng.uniform(0.03, 0.3, 3)]
        return tuple(s), f'<box size="{s[0]!r} {s[1]!r} {s[2]!r}"/>'
    if kind == "sphere":
        r = float(rng.uniform(0.02, 0.2))
        return (r,), f'<sphere radius="{r!r}"/>'
    if kind in ("cylinder", "capsule"):
        r, length = float(rng.uniform(0.02, 0.15)), float(rng.uniform(0.03, 0.5))
        return (r, length), f'<cylinder radius="{r!r}" length="{length!r}"/>'
    vertices, faces, planes = shapes.convex_mesh(rng)
    path = folder / f"{tag}.obj"
    shapes.write_obj(path, vertices, faces)
    return (vertices, planes, path), f'<mesh filename="{path}"/>'


def _robot(kind, rng, folder):
    size, element = _shape_size(kind, rng, folder, f"link_{kind}")
    rpy = rng.uniform(-np.pi, np.pi, 3)
    path = folder / f"one_{kind}.urdf"
    xyz = " ".join(repr(float(x)) for x in LINK_XYZ)
    path.write_text(URDF.format(kind=kind, xyz=xyz, rpy=" ".join(repr(float(x)) for x in rpy), geometry=element))
    return Robot.from_urdf(str(path)), size, _rpy_matrix(*rpy)


def _add(scene, kind, size, R, p, n, depth):
    """The obstacle ``ob`` of ``kind``; a plane is placed by its own rule (its solid side beyond the link)."""
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    if kind == "plane":  # solid where n . x > n . s - depth: its surface depth inside the link's extreme point s
        s = p  # here p is the link's extreme point along n
        return scene.add_plane("ob", -n, float(-n @ (s - depth * n)))
    if kind == "box":
        return scene.add_box("ob", size, T)
    if kind == "sphere":
        return scene.add_sphere("ob", size[0], T)
    if kind == "mesh":
        return scene.add_mesh("ob", size[2], T)
    return getattr(scene, f"add_{kind}")("ob", size[0], size[1], T)


def _one_case(scene, link, ob_kind, rng, folder, depth, ob_mesh, face_on):
    """Place one obstacle against the link at a random q; the answers of every query (overlap when
    depth > 0, else a gap of -depth). Returns ok = False when no point lies depth / 4 inside both
    (then the overlap is not proved independently and the case is skipped)."""
    kind, size, R_local, placement = link
    q = np.array([rng.uniform(-3.0, 3.0)])
    c, s = np.cos(q[0]), np.sin(q[0])
    Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    R, p = placement(q)  # Pinocchio's placement of the link's geometry, bit for bit what coal is given
    assert np.allclose(R, Rz @ R_local, atol=1e-12) and np.allclose(p, Rz @ LINK_XYZ, atol=1e-12)
    a = (kind, size, R, p)
    n = shapes.axis_direction(rng, a[2]) if face_on else shapes.unit(rng)
    if ob_kind == "plane":
        extreme = shapes.support(*a, n)
        _add(scene, "plane", None, None, extreme, n, depth)
        ok = depth <= 0 or shapes.sdf(*a, extreme - 0.5 * depth * n) < -depth / 4
    else:
        ob_size = _shape_size(ob_kind, rng, folder, "ob")[0] if ob_kind != "mesh" else ob_mesh
        if face_on:
            R = shapes.aligned(rng, a[2])
            p, witness = shapes.place_face_on(a, ob_kind, ob_size, R, n, depth, rng)
        else:
            R = shapes.random_rotation(rng)
            p, witness = shapes.place(a, ob_kind, ob_size, R, n, depth)
        ok = depth <= 0 or max(shapes.sdf(*a, witness), shapes.sdf(ob_kind, ob_size, R, p, witness)) < -depth / 4
        _add(scene, ob_kind, ob_size, R, p, n, depth)
    try:
        answers = (
            scene.in_collision(q),
            bool(scene.in_collision_batch(q[None])[0]),
            ("arm", "ob") in scene.collisions(q),
            not scene.path_free(q, q),
            scene.first_collision(q[None]) is not None,
        )
        return ok, answers, scene.distance(q).distance
    finally:
        scene.remove("ob")


def _setup(robot_kind, rng, folder):
    robot, size, R_local = _robot(robot_kind, rng, folder)
    g = pin.buildGeomFromUrdfString(robot.model, robot.urdf, pin.GeometryType.COLLISION)
    data, gdata = robot.model.createData(), g.createData()

    def placement(q):
        pin.updateGeometryPlacements(robot.model, data, g, gdata, q)
        return gdata.oMg[0].rotation.copy(), gdata.oMg[0].translation.copy()

    return Scene(robot, samples=0), (robot_kind, size, R_local, placement)


@pytest.mark.parametrize("robot_kind", ROBOT_KINDS)
def test_shallow_overlaps_collide_and_shallow_gaps_do_not(robot_kind, tmp_path):
    rng = np.random.default_rng(ROBOT_KINDS.index(robot_kind))
    scene, link = _setup(robot_kind, rng, tmp_path)
    ob_mesh = _shape_size("mesh", rng, tmp_path, "ob_mesh")[0]  # one obstacle mesh per test
    misses, false_hits, checked = [], [], 0
    for ob_kind in OBSTACLE_KINDS:
        for k in range(100):
            depth = rng.uniform(5e-5, 5e-3) * (1 if k % 3 else -1)  # two overlaps for one gap
            ok, answers, distance = _one_case(scene, link, ob_kind, rng, tmp_path, depth, ob_mesh, k % 2 == 0)
            if not ok:
                continue
            checked += 1
            if depth > 0 and not all(answers):
                misses.append((ob_kind, depth, answers, distance))
            if depth > 0 and distance > 1e-9:
                misses.append((ob_kind, depth, "distance", distance))
            if depth < 0 and any(answers):
                false_hits.append((ob_kind, depth, answers, distance))
    assert checked > 200
    assert not misses, misses[:5]
    assert not false_hits, false_hits[:5]


@pytest.mark.parametrize("robot_kind, ob_kind", [("box", "cylinder"), ("cylinder", "box")])
def test_face_to_face_box_cylinder_overlaps_collide(robot_kind, ob_kind, tmp_path):
    """The pair where coal's GJK without penetration said "free" for 6 % of face-to-face overlaps."""
    rng = np.random.default_rng(11)
    misses, checked = [], 0
    for _ in range(5):  # robots of several sizes
        scene, link = _setup(robot_kind, rng, tmp_path)
        for _ in range(80):
            depth = rng.uniform(5e-5, 5e-3)
            ok, answers, distance = _one_case(scene, link, ob_kind, rng, tmp_path, depth, None, True)
            checked += ok
            if ok and not all(answers):
                misses.append((depth, answers, distance))
    assert checked > 100
    assert not misses, (len(misses), misses[:3])


@pytest.mark.filterwarnings("ignore::manip.errors.CollisionCoverageWarning")  # some also cross the pedestal
def test_a_shallow_overlap_with_a_puma_link_is_reported():
    """The issue's case: a Puma link cylinder (its world pose from Pinocchio's own placement of the URDF's
    geometry) overlapped by 0.05-5 mm by a cylinder or a box, at random and face to face."""
    puma = Robot.load("puma560")
    scene = Scene(puma, samples=0)
    g = pin.buildGeomFromUrdfString(puma.model, puma.urdf, pin.GeometryType.COLLISION)
    data, gdata = puma.model.createData(), g.createData()
    rng = np.random.default_rng(7)
    misses, tried = [], 0
    for q in puma.random_q(rng, 30):  # 30: the DH clearance leaves the Puma fewer link cylinders
        pin.updateGeometryPlacements(puma.model, data, g, gdata, q)
        for k, obj in enumerate(g.geometryObjects):
            if obj.parentJoint == 0 or not isinstance(obj.geometry, coal.Cylinder):
                continue
            M = gdata.oMg[k]
            a = ("cylinder", (obj.geometry.radius, 2 * obj.geometry.halfLength), M.rotation, M.translation)
            for kind, face_on in (("cylinder", False), ("cylinder", True), ("box", True), ("box", False)):
                size = (rng.uniform(0.02, 0.1), rng.uniform(0.05, 0.4))
                if kind == "box":
                    size = tuple(rng.uniform(0.03, 0.4, 3))
                depth = rng.uniform(5e-5, 5e-3)
                if face_on:
                    R, n = shapes.aligned(rng, M.rotation), shapes.axis_direction(rng, M.rotation)
                    p, witness = shapes.place_face_on(a, kind, size, R, n, depth, rng)
                else:
                    R, n = shapes.random_rotation(rng), shapes.unit(rng)
                    p, witness = shapes.place(a, kind, size, R, n, depth)
                if max(shapes.sdf(*a, witness), shapes.sdf(kind, size, R, p, witness)) >= -depth / 4:
                    continue
                T = np.eye(4)
                T[:3, :3], T[:3, 3] = R, p
                ob = scene.add_box("ob", size, T) if kind == "box" else scene.add_cylinder("ob", *size, T)
                tried += 1
                body = next(p.body_a for p in scene.pairs if (p.a, p.b) == (obj.name, ob.name))
                if (body, "ob") not in scene.collisions(q) or scene.path_free(q, q):
                    misses.append((obj.name, kind, face_on, depth))
                scene.remove("ob")
    assert tried > 150
    assert not misses, misses[:5]


def test_yes_no_never_looser_than_the_signed_distance_at_random_configurations():
    """Whatever the configuration: distance < 0 implies in_collision (Puma, obstacles near the arm)."""
    puma = Robot.load("puma560")
    scene = Scene(puma, samples=200)
    scene.add_cylinder("post", 0.05, 0.8, _T([0.45, 0.1, 0.6]))
    scene.add_box("shelf", [0.3, 0.3, 0.02], _T([0.3, -0.35, 0.7]))
    scene.add_sphere("ball", 0.07, _T([0.0, 0.45, 0.8]))
    scene.add_capsule("bar", 0.03, 0.5, _T([-0.3, 0.0, 1.0]))
    bad = []
    for q in puma.random_q(np.random.default_rng(3), 400):
        d = scene.distance(q).distance
        if d < 0 and not scene.in_collision(q):
            bad.append((q.round(3).tolist(), d))
    assert not bad, bad[:3]


def _T(p):
    T = np.eye(4)
    T[:3, 3] = p
    return T


def face_to_face_counts() -> tuple[int, int, int]:
    """(overlaps proved by closed form, missed by the scene's request, missed by Pinocchio's default)
    over 700 random face-to-face box-cylinder placements."""
    from manip.collision import pairs

    req = coal.CollisionRequest()
    pairs.configure(SimpleNamespace(collisionRequests=[req]), 0.0)
    default = coal.CollisionRequest()
    default.enable_contact = False  # Pinocchio's default
    rng = np.random.default_rng(0)
    missed_by_default, missed, proved = 0, 0, 0
    for _ in range(700):
        sa, sb = tuple(rng.uniform(0.02, 0.5, 3)), (rng.uniform(0.02, 0.15), rng.uniform(0.03, 0.6))
        Ra, pa = shapes.random_rotation(rng), rng.uniform(-1, 1, 3)
        Rb, n = shapes.aligned(rng, Ra), shapes.axis_direction(rng, Ra)
        depth = rng.uniform(5e-5, 5e-3)
        a = ("box", sa, Ra, pa)
        pb, w = shapes.place_face_on(a, "cylinder", sb, Rb, n, depth, rng)
        if max(shapes.sdf(*a, w), shapes.sdf("cylinder", sb, Rb, pb, w)) >= -depth / 4:
            continue
        proved += 1
        for request in (default, req):
            result = coal.CollisionResult()
            coal.collide(
                coal.Box(*sa), coal.Transform3s(Ra, pa), coal.Cylinder(*sb), coal.Transform3s(Rb, pb), request, result
            )
            if not result.isCollision():
                missed_by_default += request is default
                missed += request is req
    return proved, missed, missed_by_default


def test_the_scene_request_catches_face_to_face_overlaps_that_the_default_request_misses():
    """Why the scene's requests compute contacts (manip.collision.pairs.configure): coal's GJK without
    penetration answers "free" for some face-to-face box-cylinder overlaps proved by closed form.

    In a fresh process: after other libraries are loaded (the planning tests' OMPL), the default request
    was seen to miss none of them, so the premise is checked where nothing else has changed coal's
    floating-point environment."""
    out = limited("""
        from tests.collision.test_shallow import face_to_face_counts
        print(*face_to_face_counts())
    """)
    proved, missed, missed_by_default = map(int, out.split())
    assert proved > 120
    assert missed == 0
    assert missed_by_default > 0  # the premise: if coal fixes its GJK, this line may go
