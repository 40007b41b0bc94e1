"""The sphere model is refined for the scene's checked self pairs (issue 28): where a fit at one
tolerance makes the spheres of a checked pair meet at (nearly) every configuration while the meshes
are apart, those geometries are fitted again, tighter, so that a checker on spheres can say free.

The Puma 560 is the case: its pedestal ``link0_0`` and shoulder sphere ``link2_root_0`` are 10.7 mm
apart on the meshes at every configuration, ``link3_0`` and ``link6_root_0`` too; at 2.5 cm their
spheres met always and no configuration read free on spheres. The references are the scene's own
coal queries (``Scene.in_collision_batch``) and the meshes' vertices.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene
from manip.collision import spheres as sp
from manip.collision.fast import SphereChecker
from manip.collision.spheres import sphere_model

FREE_SHARE = 0.90  #: the Puma, no obstacles: at least this share of random configurations free on spheres
N = 2000


@pytest.fixture(scope="module")
def puma():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = Scene(Robot.load("puma560"))
    return scene, sphere_model(scene, cache=False)


def test_the_puma_reads_free_on_spheres_and_nothing_free_collides(puma):
    """With no obstacles, >= FREE_SHARE of random configurations are free on the spheres (it was 0 %),
    every one of them free on the meshes; no checked pair is left unseparated."""
    scene, model = puma
    assert model.unseparated == ()
    Q = scene.robot.random_q(np.random.default_rng(11), N)
    free = SphereChecker(scene, spheres=model).free_batch(Q)  # the planners' query (compiles once)
    mesh_colliding = scene.in_collision_batch(Q)
    assert not (free & mesh_colliding).any(), np.flatnonzero(free & mesh_colliding)[:5]
    assert free.mean() >= FREE_SHARE, free.mean()
    assert free.mean() <= (~mesh_colliding).mean()


def test_the_refined_pairs_separate_where_the_meshes_do(puma):
    """At the configuration where the robot is at rest, the two always-close Puma pairs are apart on
    the meshes and on their spheres."""
    scene, model = puma
    q = scene.robot.home()
    C, R = model.world(scene.robot, q)
    index = {n: k for k, n in enumerate(model.geometry)}
    for a, b in (("link0_0", "link2_root_0"), ("link3_0", "link6_root_0")):
        A, B = model.owner == index[a], model.owner == index[b]
        gap = np.linalg.norm(C[A][:, None] - C[B][None], axis=-1) - R[A][:, None] - R[B][None]
        assert gap.min() > scene.margin, (a, b, gap.min())


def _surface(shape, rng, n: int = 20_000) -> np.ndarray:
    """Points on a shape's surface in its frame: a mesh's vertices; a cylinder, box or capsule sampled
    at random by its closed form (side, caps, faces)."""
    kind = type(shape).__name__
    if kind == "Cylinder" or kind == "Capsule":
        r, L = float(shape.radius), float(shape.halfLength)
        a = rng.uniform(0, 2 * np.pi, n)
        z = rng.uniform(-L, L, n)
        side = np.c_[r * np.cos(a), r * np.sin(a), z]
        u = rng.normal(size=(n, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        if kind == "Capsule":  # two hemispheres
            return np.r_[side, r * u + np.c_[0 * z, 0 * z, np.sign(u[:, 2]) * L]]
        rho = r * np.sqrt(rng.uniform(0, 1, n))
        caps = np.c_[rho * np.cos(a), rho * np.sin(a), np.where(z > 0, L, -L)]
        return np.r_[side, caps, [[r, 0, L], [-r, 0, -L], [0, r, L]]]
    if kind == "Box":
        h = np.asarray(shape.halfSide, dtype=float)
        P = rng.uniform(-1, 1, size=(n, 3)) * h
        axis = rng.integers(0, 3, n)
        P[np.arange(n), axis] = np.sign(rng.uniform(-1, 1, n)) * h[axis]
        return np.r_[P, np.array(np.meshgrid(*[[-1, 1]] * 3)).reshape(3, -1).T * h]
    V, _ = sp.mesh_arrays(shape)
    return V


def test_the_refined_fit_still_holds_the_surface(puma):
    """Conservative still: every vertex of every Puma mesh, and 40,000 random points on each primitive
    (its corners and rims too), in its joint's frame, lie inside the union of its spheres (the tighter
    fit is the same fit)."""
    scene, model = puma
    for k, o in enumerate(sp.robot_geometry(scene)):
        mine = model.owner == k
        kind = type(o.geometry).__name__
        if kind == "Sphere":
            assert mine.sum() == 1 and model.radius[mine][0] == pytest.approx(o.geometry.radius)
            continue
        V = _surface(o.geometry, np.random.default_rng(k))
        P = V @ o.placement.rotation.T + o.placement.translation
        d = np.linalg.norm(P[:, None] - model.centre[mine][None], axis=-1) - model.radius[mine][None]
        assert (d.min(axis=1) <= 1e-9).all(), (o.name, d.min(axis=1).max())


def test_the_key_holds_the_checked_pairs_and_the_context(puma):
    scene, model = puma
    objs = sp.robot_geometry(scene)
    pairs = [(objs[a].name, objs[b].name) for a, b, _ in sp.self_pairs(scene, len(objs))]
    context = sp.pair_context(scene)
    k = sp.model_key(objs, None, sp.DEFAULT_TOLERANCE, pairs, context)
    assert k == model.key
    assert k != sp.model_key(objs, None, sp.DEFAULT_TOLERANCE, pairs[1:], context)
    assert k != sp.model_key(objs, None, sp.DEFAULT_TOLERANCE, pairs, context + b"x")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        wider = Scene(Robot.load("puma560"), margin=0.01)
    assert sp.model_key(objs, None, sp.DEFAULT_TOLERANCE, pairs, sp.pair_context(wider)) != k


def test_a_budget_is_kept_and_its_unseparated_pairs_are_named(puma):
    """Under a per_link budget no pair is refitted (the budget holds); the pairs the spheres cannot
    separate are named (at one sphere per geometry, the pedestal's with several others), each a
    checked self pair."""
    scene, _ = puma
    model = sphere_model(scene, per_link=1, cache=False)
    assert len(model) == len(model.geometry)
    objs = sp.robot_geometry(scene)
    checked = {(objs[a].name, objs[b].name) for a, b, _ in sp.self_pairs(scene, len(objs))}
    assert model.unseparated and set(model.unseparated) <= checked
    assert any("link0_0" in pair for pair in model.unseparated)


def test_the_edge_inflation_leaves_room_for_the_pumas_close_pairs():
    """The Puma's pedestal and shoulder sit ~10.7 mm apart on the meshes at every configuration: an edge
    inflation of 1 cm (the default) would certify none of its edges; the checker picks less there, and
    keeps the default for the Panda, whose checked pairs are not that close."""
    from manip.collision.fast import DEFAULT_DELTA, MIN_DELTA, edge_delta
    from manip.collision.spheres import pair_gaps

    puma = Scene(Robot.load("puma560"))
    model = sphere_model(puma, cache=False)
    delta = edge_delta(puma, model)
    gaps = np.median(pair_gaps(puma, model), axis=0)
    assert MIN_DELTA <= delta < DEFAULT_DELTA and 2 * delta < gaps[gaps > 0].min()
    checker = puma.sphere_checker()
    rng = np.random.default_rng(3)
    Q = puma.robot.random_q(rng, 400)
    free = Q[checker.free_batch(Q)]
    certified = sum(checker.motion_free(a, a + rng.uniform(-0.05, 0.05, a.size)) for a in free[:40])
    assert certified >= 30  # short edges from free configurations: certified, not refused for the inflation
