"""Point clouds as obstacles (issue 29): the octree and the sphere set hold every inflated point and
reach no farther than the stated bound; a box sampled into points gives the box's verdicts on 1,000
Panda and PUMA 560 configurations (coal and the sphere checker); the depth image; the API's refusals."""

from __future__ import annotations

import math
import warnings

import coal
import numpy as np
import pytest
from scipy.spatial import cKDTree

from manip import Robot
from manip.collision import Scene
from manip.collision import pointcloud as pc
from manip.errors import SceneError, ShapeError, SizeLimitError
from tests.support.guard import within

I = coal.Transform3s()
DOT = coal.Sphere(1e-9)


def _inside(tree, x: np.ndarray) -> bool:
    """Raw coal: does the point x touch the octree's occupied cells?"""
    res = coal.CollisionResult()
    return bool(coal.collide(tree, I, DOT, coal.Transform3s(np.eye(3), x), coal.CollisionRequest(), res))


@pytest.mark.parametrize("radius, resolution", [(0.01, 0.01), (0.004, 0.01), (0.025, 0.01), (0.003, 0.002)])
def test_the_octree_holds_every_ball_and_reaches_no_farther_than_the_bound(radius, resolution):
    rng = np.random.default_rng(3)
    P = rng.uniform(-0.1, 0.1, (300, 3)) + [0.3, -0.2, 0.5]
    tree = pc.octree(P, radius, resolution)
    # inside a ball B(p, radius) about a point: always in the octree (uniform in the ball, and on its sphere)
    d = rng.normal(size=(3000, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    u = np.concatenate([rng.uniform(size=2000) ** (1 / 3), np.ones(1000) * (1 - 1e-9)])
    X = P[rng.integers(0, len(P), 3000)] + d * (radius * u)[:, None]
    assert all(_inside(tree, x) for x in X)
    # beyond radius + sqrt(3) resolution of every point: never in it
    lim = pc.bound(radius, resolution)
    assert math.isclose(lim, radius + math.sqrt(3) * resolution)
    Y = rng.uniform(P.min(0) - 2 * lim, P.max(0) + 2 * lim, (6000, 3))
    far = cKDTree(P).query(Y)[0] > lim + 1e-9
    assert far.sum() > 500
    assert not any(_inside(tree, y) for y in Y[far])
    # the sphere checker's spheres hold every occupied cell (coal's own boxes) and stay within the bound
    boxes = np.asarray(tree.toBoxes())  # [cx, cy, cz, side, occupancy, threshold]
    assert np.allclose(boxes[:, 3], resolution)
    C, R = pc.spheres(P, radius, resolution)
    assert len(C) == len(boxes)
    corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]) * resolution / 2
    Z = (boxes[:, None, :3] + corners[None]).reshape(-1, 3)
    dist, k = cKDTree(C).query(Z)
    assert (dist <= R[k] + 1e-12).all()
    assert (cKDTree(P).query(C)[0] + R <= lim + 1e-9).all()


def _box_cloud(spacing: float):
    T = np.eye(4)
    T[:3, 3] = [0.45, 0.0, 0.35]
    size = np.array([0.3, 0.3, 0.3])
    axes = [np.arange(-s / 2, s / 2 + 1e-9, spacing) for s in size]
    P = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3) + T[:3, 3]
    return T, size, P


@pytest.mark.parametrize("name", ["panda", "puma560"])
def test_a_box_sampled_into_points_gives_the_box_verdicts_on_1000_configurations(name):
    """The box's volume sampled on a 1 cm grid (its faces included), inflated by 1 cm (>= the grid's
    half diagonal, 0.87 cm): a configuration colliding with the box collides with the cloud; one that
    collides with the cloud but not the box is within radius + sqrt(3) resolution of the box; a
    configuration free on the cloud's spheres is free on its octree."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = Robot.load(name)
    T, size, P = _box_cloud(0.01)
    boxed, cloud = Scene(robot, samples=0), Scene(robot, samples=0)
    boxed.add_box("box", size, T)
    ob = cloud.add_point_cloud("cloud", P, radius=0.01)
    assert ob.kind == "point_cloud" and ob.size == (0.01, 0.01) and len(ob.points) == 31**3
    Q = robot.random_q(np.random.default_rng(1), 1000)
    hit_box, hit_cloud = boxed.in_collision_batch(Q), cloud.in_collision_batch(Q)
    assert 50 < hit_box.sum() < 900  # both verdicts are represented
    assert not (hit_box & ~hit_cloud).any()
    extra = np.flatnonzero(hit_cloud & ~hit_box)
    lim = pc.bound(0.01, 0.01)
    assert all(boxed.distance(Q[k]).distance <= lim + 1e-9 for k in extra)
    free = cloud.sphere_checker().free_batch(Q)
    assert not (free & hit_cloud).any() and free.sum() > 300
    # the pairs carry the cloud like any obstacle
    assert {b for p in cloud.pairs() for b in (p.body_a, p.body_b) if p.checked} >= {"cloud"}


def test_100000_points_are_added_under_a_timeout_and_the_spec_rebuilds_them():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = Robot.load("planar2")
    rng = np.random.default_rng(0)
    P = rng.uniform(-0.5, 0.5, (100_000, 3)) + [1.5, 0.0, 0.0]
    scene = Scene(robot, samples=0)
    pc.cells(P[:10], 0.01, 0.01)  # the kernel's compile, apart
    ob = within(60, lambda: scene.add_point_cloud("scan", P))
    assert ob.size == (pc.DEFAULT_RESOLUTION, pc.DEFAULT_RESOLUTION)
    assert not ob.points.flags.writeable and np.array_equal(ob.points, P)
    spec = scene.spec()
    assert spec.build().obstacles["scan"].points.shape == (100_000, 3)
    other = Scene(robot, samples=0)
    other.add_point_cloud("scan", P[:-1])
    assert other.spec().key != spec.key


def test_the_cloud_is_given_in_a_frame_and_its_sizes_default_as_stated():
    scene = Scene(Robot.load("planar2"), samples=0)
    T = np.eye(4)
    T[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    T[:3, 3] = [1.0, 2.0, 3.0]
    ob = scene.add_point_cloud("c", [[1.0, 0.0, 0.0]], T=T)
    assert np.allclose(ob.points, [[1.0, 3.0, 3.0]]) and ob.size == (0.01, 0.01)
    assert scene.add_point_cloud("r", [[5.0, 5, 5]], radius=0.03).size == (0.03, 0.03)
    assert scene.add_point_cloud("s", [[5.0, 5, 6]], resolution=0.02).size == (0.02, 0.02)
    assert scene.add_point_cloud("t", [[5.0, 6, 6]], radius=0.002, resolution=0.01).size == (0.002, 0.01)
    assert "1 points" in repr(ob)


@pytest.mark.parametrize(
    "points, error, match",
    [
        ([[0.0, 0.0, float("nan")], [1, 1, 1]], ShapeError, "row 0"),
        ([[0.0, 0.0, 1.0], [1, 1, float("inf")]], ShapeError, "row 1"),
        (np.zeros((4, 2)), ShapeError, r"\(N, 3\)"),
        (np.zeros((0, 3)), ShapeError, "empty"),
        ("not a file.txt", Exception, "point cloud"),
        ([["a", "b", "c"]], ShapeError, "points"),
        ([[2e3, 0, 0]], SceneError, "unit mistake"),
    ],
)
def test_bad_points_are_refused_by_name(points, error, match):
    scene = Scene(Robot.load("planar2"), samples=0)
    with pytest.raises(error, match=match):
        scene.add_point_cloud("c", points)
    assert not scene.obstacles


@pytest.mark.parametrize(
    "radius, resolution, match",
    [
        (0.0, None, "radius"),
        (float("nan"), None, "radius"),
        (2.0, None, "radius"),
        (None, 1e-4, "resolution"),
        (0.05, 0.01, "at most 4 x"),
        (True, None, "radius"),
        ("1", None, "radius"),
    ],
)
def test_bad_sizes_are_refused_by_name(radius, resolution, match):
    scene = Scene(Robot.load("planar2"), samples=0)
    with pytest.raises(SceneError, match=match):
        scene.add_point_cloud("c", [[1.0, 1.0, 1.0]], radius=radius, resolution=resolution)


def test_a_cloud_beyond_the_octree_keys_and_too_many_points_are_refused():
    scene = Scene(Robot.load("planar2"), samples=0)
    with pytest.raises(SceneError, match="octree"):
        scene.add_point_cloud("far", [[400.0, 0, 0]], resolution=0.01)
    assert scene.add_point_cloud("coarse", [[400.0, 0, 0]], resolution=0.1).size == (0.1, 0.1)
    with pytest.raises(SizeLimitError, match="at most 2,000,000"):
        scene.add_point_cloud("huge", np.zeros((pc.MAX_POINTS + 1, 3)))


def test_a_depth_image_gives_the_points_it_sees():
    K = np.array([[500.0, 0, 32], [0, 400.0, 24], [0, 0, 1]])
    D = np.full((48, 64), 2.0)
    D[0, 0], D[1, 1], D[2, 2], D[3, 3], D[4, 4] = np.nan, 0.0, np.inf, -1.0, 50.0
    P = pc.points_from_depth(D, K, max_depth=10.0)
    assert len(P) == 48 * 64 - 5  # NaN, 0, inf, negative and beyond max_depth dropped
    # projected back through K: every point lands on its own pixel centre at its depth
    u, v = K[0, 0] * P[:, 0] / P[:, 2] + K[0, 2], K[1, 1] * P[:, 1] / P[:, 2] + K[1, 2]
    assert np.allclose(P[:, 2], 2.0)
    assert np.allclose(u, np.round(u)) and np.allclose(v, np.round(v))
    pixels = {(int(round(a)), int(round(b))) for a, b in zip(v, u)}
    assert len(pixels) == len(P) and (0, 0) not in pixels and (4, 4) not in pixels and (5, 5) in pixels
    T = np.eye(4)
    T[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]  # a camera looking along the world's x
    T[:3, 3] = [0.1, 0.2, 0.3]
    W = pc.points_from_depth(D, K, T, max_depth=10.0)
    assert np.allclose(W, P @ T[:3, :3].T + T[:3, 3]) and np.allclose(W[:, 0], 2.1)


@pytest.mark.parametrize(
    "depth, K, error",
    [
        (np.zeros(5), np.eye(3), ShapeError),
        (np.full((2, 2), np.nan), np.eye(3), ShapeError),
        (np.ones((2, 2)), np.eye(2), ShapeError),
        (np.ones((2, 2)), np.diag([-1.0, 1.0, 1.0]), ShapeError),
        (np.ones((2, 2)), [[1.0, 0, 0], [0, 1, 0], [0, 0, np.nan]], ShapeError),
        ([["a", "b"]], np.eye(3), ShapeError),
    ],
)
def test_bad_depth_images_are_refused_by_name(depth, K, error):
    with pytest.raises(error, match="depth|K"):
        pc.points_from_depth(depth, K)


def test_fit_shape_of_a_cloud_gives_its_spheres():
    from manip.collision import fit_shape

    scene = Scene(Robot.load("planar2"), samples=0)
    ob = scene.add_point_cloud("c", [[1.0, 1.0, 1.0], [1.1, 1.0, 1.0]])
    C, R = fit_shape(ob)
    assert len(C) == len(R) > 0 and (cKDTree(ob.points).query(C)[0] + R <= pc.bound(*ob.size) + 1e-9).all()
