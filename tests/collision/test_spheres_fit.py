"""The sphere model's fit (manip.collision.spheres, spherefit): every surface point of every robot
geometry inside the union of its spheres, checked with points drawn independently of the fit's own
sampler (tests/collision/sphere_oracle.py); the covering bounds the proof rests on, against brute force;
budgets, tolerances and the closed forms."""

from __future__ import annotations

import warnings
from pathlib import Path

import coal
import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene, fit_shape, sphere_model
from manip.collision import spherefit as fit
from manip.collision.spheres import DEFAULT_TOLERANCE, mesh_arrays, robot_geometry
from tests.collision.sphere_oracle import outside, surface_points, uncovered

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = ["panda", "ur5", "puma560", "planar2", "cartesian.dh.yaml", "stanford"]


def _load(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the Panda's mimic fingers, the Stanford arm's bare link3
        robot = Robot.from_dh(ROOT / "urdf" / name) if name.endswith(".yaml") else Robot.load(name)
        return Scene(robot, samples=0)


@pytest.fixture(scope="module", params=ROBOTS)
def fitted(request, tmp_path_factory):
    scene = _load(request.param)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return request.param, scene, sphere_model(scene, cache=False)


def test_every_surface_point_of_every_geometry_is_inside_its_spheres(fitted):
    name, scene, model = fitted
    bad = uncovered(scene, model, np.random.default_rng(7))
    assert sum(bad.values()) == 0, (name, {k: v for k, v in bad.items() if v})
    assert model.geometry == tuple(o.name for o in robot_geometry(scene))
    joints = np.array([o.parentJoint for o in robot_geometry(scene)])
    assert np.array_equal(model.joint, joints[model.owner]) and (np.diff(model.owner) >= 0).all()
    assert set(model.owner.tolist()) == set(range(len(model.geometry)))
    assert (model.radius > 0).all() and np.isfinite(model.centre).all()
    assert 0 < model.margin <= 0.0025 + 1e-15
    assert not model.centre.flags.writeable


def test_the_spheres_move_with_their_joints(fitted):
    """At a random configuration the world spheres (SphereModel.world) hold the surface placed by
    Pinocchio's own geometry placements."""
    import pinocchio as pin

    name, scene, model = fitted
    robot = scene.robot
    q = robot.random_q(np.random.default_rng(3), 1)[0]
    data, g = robot.model.createData(), scene.geometry_model
    gdata = g.createData()
    pin.updateGeometryPlacements(robot.model, data, g, gdata, q)
    C, R = model.world(robot, q)
    rng = np.random.default_rng(4)
    for k, obj in enumerate(robot_geometry(scene)):
        M = gdata.oMg[k]
        P = surface_points(obj.geometry, rng, per=10) @ M.rotation.T + M.translation
        sel = model.owner == k
        assert outside(P, C[sel], R[sel]) == 0, (name, obj.name)


def test_the_panda_has_of_the_order_of_sixty_spheres():
    scene = _load("panda")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = sphere_model(scene, cache=False)
    assert 40 <= len(model) <= 120, len(model)


def _brute_cover(A, B, C, n=120):
    """The largest distance from a point of the triangle (a dense grid) to its nearest vertex."""
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    keep = i + j <= n
    u, v = i[keep] / n, j[keep] / n
    P = A + u[:, None] * (B - A) + v[:, None] * (C - A)
    return float(np.min(np.stack([np.linalg.norm(P - X, axis=1) for X in (A, B, C)]), axis=0).max())


def test_the_covering_radius_bounds_the_farthest_point_of_a_triangle():
    rng = np.random.default_rng(0)
    tris = [rng.normal(size=(3, 3)) for _ in range(60)]
    tris += [np.array([[0, 0, 0], [1, 0, 0], [0.5, h, 0]]) for h in (1e-9, 0.01, 0.2, 0.5, 0.866, 2.0)]  # obtuse..acute
    tris += [np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]]), np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]])]
    for T in tris:
        A, B, C = (np.asarray(x, dtype=float) for x in T)
        rho = float(fit.covering_radius(A[None], B[None], C[None])[0])
        brute = _brute_cover(A, B, C)
        longest = max(np.linalg.norm(A - B), np.linalg.norm(B - C), np.linalg.norm(C - A))
        assert brute <= rho * (1 + 1e-9) + 1e-12, (T, brute, rho)
        assert rho <= 2 * longest / 3 + 1e-12
        assert brute >= 0.97 * rho - 1e-9 or rho == pytest.approx(2 * longest / 3), (T, brute, rho)  # tight


def test_sampled_surfaces_lie_within_their_bound_of_every_surface_point():
    """Every point (random, independent) of a box, a cylinder (slender and flat) and a mesh lies within
    delta of a sample: the bound the growth of the radii rests on."""
    from scipy.spatial import cKDTree

    rng = np.random.default_rng(1)
    cases = [
        (coal.Box(0.3, 0.02, 0.1), fit.box_surface(np.array([0.15, 0.01, 0.05]), 0.004)),
        (coal.Cylinder(0.05, 1.0), fit.cylinder_surface(0.05, 0.5, 0.003)),
        (coal.Cylinder(0.2, 0.02), fit.cylinder_surface(0.2, 0.01, 0.005)),
    ]
    panda = robot_geometry(_load("panda"))[1].geometry
    V, F = mesh_arrays(panda)
    cases.append((panda, fit.mesh_surface(V, F, 0.004)))
    for shape, surface in cases:
        P = surface_points(shape, rng)
        d, _ = cKDTree(surface.points).query(P)
        assert d.max() <= surface.delta * (1 + 1e-9), (type(shape).__name__, d.max(), surface.delta)
        assert np.allclose(np.linalg.norm(surface.normals, axis=1), 1.0)


@pytest.mark.parametrize(
    "shape",
    [
        coal.Sphere(0.1),
        coal.Capsule(0.05, 0.4),
        coal.Capsule(0.2, 0.01),
        coal.Box(0.4, 0.1, 0.02),
        coal.Cylinder(0.03, 0.5),
    ],
    ids=["sphere", "capsule", "fat-capsule", "box", "cylinder"],
)
def test_fit_shape_holds_the_shape_in_the_frame_of_T(shape):
    from manip.spatial import transform

    T = transform(p=[0.3, -0.2, 1.0]) @ np.array(
        [[0.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
    )
    C, R = fit_shape(shape, T)
    P = surface_points(shape, np.random.default_rng(2)) @ T[:3, :3].T + T[:3, 3]
    assert outside(P, C, R) == 0
    if isinstance(shape, coal.Sphere):
        assert len(R) == 1 and R[0] == 0.1 and np.allclose(C[0], T[:3, 3])


def test_a_capsule_chain_holds_the_whole_solid():
    shape = coal.Capsule(0.05, 0.4)
    C, R = fit_shape(shape, tolerance=0.01)
    rng = np.random.default_rng(3)
    X = rng.uniform([-0.05, -0.05, -0.25], [0.05, 0.05, 0.25], size=(20000, 3))
    r = np.hypot(X[:, 0], X[:, 1])
    z = np.maximum(np.abs(X[:, 2]) - 0.2, 0.0)
    solid = X[np.hypot(r, z) <= 0.05]
    assert outside(solid, C, R) == 0
    assert R.max() - 0.05 <= 0.01 + 1e-12  # the chain reaches at most the tolerance beyond the side


def test_fit_shape_of_an_obstacle_uses_its_pose():
    scene = Scene(Robot.load("planar2"), samples=0)
    from manip.spatial import transform

    ob = scene.add_box("crate", [0.2, 0.3, 0.1], transform(p=[1.0, 0.5, 0.2]))
    C, R = fit_shape(ob)
    P = surface_points(coal.Box(0.2, 0.3, 0.1), np.random.default_rng(5)) + [1.0, 0.5, 0.2]
    assert outside(P, C, R) == 0


def test_a_budget_per_link_bounds_the_count_and_keeps_the_cover():
    scene = _load("puma560")
    free = sphere_model(scene, cache=False)
    for n in (1, 2, 4):
        model = sphere_model(scene, per_link=n, cache=False)
        assert sum(uncovered(scene, model, np.random.default_rng(n)).values()) == 0
        links = {}
        for k, obj in enumerate(robot_geometry(scene)):
            link = scene.robot.model.frames[obj.parentFrame].name.removesuffix("_root")
            links.setdefault(link, []).append(int((model.owner == k).sum()))
        for link, counts in links.items():
            assert sum(counts) <= max(n, len(counts)), (n, link, counts)
        assert len(model) <= len(free) or n >= 4


def test_a_smaller_tolerance_gives_more_spheres_that_hold_the_surface():
    scene = _load("planar2")
    coarse = sphere_model(scene, tolerance=0.05, cache=False)
    fine = sphere_model(scene, tolerance=0.01, cache=False)
    assert len(fine) > len(coarse)
    assert sum(uncovered(scene, fine, np.random.default_rng(0)).values()) == 0


def _reach(shape, X):
    """Distance [m] from points X (shape frame) to the solid box or cylinder (0 inside), closed form."""
    if isinstance(shape, coal.Box):
        return np.linalg.norm(np.maximum(np.abs(X) - np.asarray(shape.halfSide), 0.0), axis=1)
    radial = np.maximum(np.hypot(X[:, 0], X[:, 1]) - shape.radius, 0.0)
    return np.hypot(radial, np.maximum(np.abs(X[:, 2]) - shape.halfLength, 0.0))


@pytest.mark.parametrize(
    "shape",
    [coal.Box(0.3, 0.1, 0.05), coal.Box(0.02, 0.02, 0.3), coal.Cylinder(0.05, 1.0), coal.Cylinder(0.08, 0.2)],
    ids=["box", "stick", "slender-cylinder", "short-cylinder"],
)
@pytest.mark.parametrize("tol", [0.01, 0.025])
def test_no_sphere_reaches_farther_than_the_tolerance_and_twice_the_margin(shape, tol):
    """The tightness bound of the module doc: a point of the union's boundary lies within
    tolerance + 2 delta of the solid (delta = min(tol / 4, 2.5 mm), the shapes' sampling bound)."""
    C, R = fit_shape(shape, tolerance=tol)
    rng = np.random.default_rng(0)
    u = rng.normal(size=(400, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    X = (C[:, None, :] + R[:, None, None] * u[None]).reshape(-1, 3)
    delta = min(tol / 4, 0.0025)
    assert _reach(shape, X).max() <= tol + 2 * delta + 1e-9


def test_default_tolerance_is_stated():
    assert DEFAULT_TOLERANCE == 0.025
