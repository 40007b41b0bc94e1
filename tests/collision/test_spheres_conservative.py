"""The sphere checker is conservative (issue 28): a configuration the spheres call free is free on the
real collision geometry, and a segment ``motion_free`` certifies is free at every configuration
between its ends.

The reference is plain Pinocchio + coal (tests/support/meshref.py: the geometry built again from the
URDF, the obstacles from their recorded values, contact-enabled requests with the scene's margin),
over 100,000 random configurations per robot: the Panda among the planning benchmark's boxes, the
UR5 and the Puma 560 among random obstacles of every primitive kind, a plane and a mesh, and the
Stanford arm (a DH robot with a prismatic joint). Self pairs are included (the scene's checked pairs).
The false-positive rate (sphere-colliding but mesh-free) is printed per robot (pytest -s).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene
from manip.spatial import transform
from tests.support.guard import within
from tests.support.meshref import MeshReference
from tests.support.recheck import BENCH_BOXES

N_CONFIGURATIONS = 100_000
N_RATE = 20_000  # configurations whose sphere-colliding ones are checked too (the false-positive rate)
N_SEGMENTS = 150  # certified segments per robot, each checked every 1e-3 rad (or m)
BOXES = BENCH_BOXES  # benchmarks/bench_planning.py's scene (tests/support/recheck.py)


def _blob(path, seed: int = 3) -> str:
    """An OBJ file: an icosahedron, its vertices pulled in and out (a non-convex mesh about 0.2 m across)."""
    t = (1 + 5**0.5) / 2
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
                  [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], dtype=float)  # fmt: skip
    v *= np.random.default_rng(seed).uniform(0.5, 1.0, size=(12, 1)) * (0.1 / np.linalg.norm(v[0]))
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6),
         (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10),
         (8, 6, 7), (9, 8, 1)]  # fmt: skip
    lines = [f"v {a:.6f} {b:.6f} {c:.6f}" for a, b, c in v] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f]
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def _random_obstacles(scene: Scene, mesh: str, seed: int, reach: float) -> None:
    """Two obstacles of each primitive kind, a tilted plane and the mesh, placed where the robot reaches
    (centres at 0.3-0.9 of ``reach`` from the base, above the floor)."""
    rng = np.random.default_rng(seed)

    def pose():
        d = rng.normal(size=3)
        d[2] = abs(d[2])
        d *= rng.uniform(0.3, 0.9) * reach / np.linalg.norm(d)
        axis = rng.normal(size=3)
        return transform(p=d, R=_rotation(axis / np.linalg.norm(axis), rng.uniform(0, np.pi)))

    for k in range(2):
        scene.add_box(f"box{k}", rng.uniform(0.04, 0.25, size=3), pose())
        scene.add_sphere(f"sphere{k}", rng.uniform(0.03, 0.12), pose())
        scene.add_cylinder(f"cylinder{k}", rng.uniform(0.02, 0.08), rng.uniform(0.1, 0.4), pose())
        scene.add_capsule(f"capsule{k}", rng.uniform(0.02, 0.08), rng.uniform(0.1, 0.4), pose())
    scene.add_mesh("blob", mesh, pose())
    normal = np.array([-1.0, 0.3, 0.4])  # a tilted half-space off to one side (solid beyond it)
    scene.add_plane("slope", normal / np.linalg.norm(normal), -0.8 * reach)


def _rotation(axis, angle):
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def _scene(name: str, mesh: str) -> Scene:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the Panda's mimic joints; an obstacle over a fixed base plate
        if name == "panda":
            s = Scene(Robot.load("panda"))
            for box, size, T in BOXES:
                s.add_box(box, size, T)
            return s
        if name == "ur5":
            s = Scene(Robot.load("ur5"), margin=0.01)  # a margin: the spheres must honour it too
            _random_obstacles(s, mesh, 5, 0.85)
            return s
        if name == "puma560":
            s = Scene(Robot.load("puma560"))
            _random_obstacles(s, mesh, 12, 0.85)
            return s
        s = Scene(Robot.load("stanford"))  # a DH robot with a prismatic joint (3)
        _random_obstacles(s, mesh, 7, 1.2)
        return s


ROBOTS = ["panda", "ur5", "puma560", "stanford"]


@pytest.fixture(scope="module")
def mesh(tmp_path_factory) -> str:
    return _blob(tmp_path_factory.mktemp("meshes") / "blob.obj")


@pytest.fixture(scope="module")
def scenes(mesh) -> dict:
    return {name: _scene(name, mesh) for name in ROBOTS}


def test_the_reference_agrees_with_the_scene(scenes):
    """The reference is built right: on 1,000 random configurations per robot it and Scene.in_collision
    give the same answers (and both see collisions and free configurations)."""
    for name, s in scenes.items():
        Q = s.robot.random_q(np.random.default_rng(1), 1000)
        ref = MeshReference(s).colliding(Q)
        assert np.array_equal(ref, s.in_collision_batch(Q)), name
        assert 0.02 < ref.mean() < 0.98, (name, ref.mean())


@pytest.mark.parametrize("name", ROBOTS)
def test_sphere_free_is_mesh_free(scenes, name):
    """100,000 random configurations: none the spheres call free collides on the meshes (self pairs
    included). The false-positive rate (sphere-colliding but mesh-free) is estimated on the first
    N_RATE of them and printed; the test fails if the spheres call nothing free (a vacuous pass)."""
    s = scenes[name]
    Q = s.robot.random_q(np.random.default_rng(2028), N_CONFIGURATIONS)
    free = within(600, lambda: s.sphere_checker().free_batch(Q))
    ref = MeshReference(s)
    looked = free.copy()
    looked[:N_RATE] = True  # every sphere-free one, and all of the first N_RATE for the rate
    colliding = np.zeros(len(Q), dtype=bool)
    colliding[looked] = within(600, lambda: ref.colliding(Q[looked]))
    bad = np.flatnonzero(free & colliding)
    assert not bad.size, f"{name}: {bad.size} sphere-free but mesh-colliding, e.g. q = {Q[bad[0]].tolist()}"
    mesh_free = ~colliding[:N_RATE]
    rate = float((~free[:N_RATE] & mesh_free).sum() / max(1, mesh_free.sum()))
    print(f"\n{name}: {free.mean():.1%} sphere-free, {mesh_free.mean():.1%} mesh-free, false positives {rate:.1%}")
    assert free.any(), f"{name}: the spheres call none of {len(Q)} random configurations free"


def _certified_segments(s: Scene, rng) -> list:
    """Up to N_SEGMENTS (qa, qb) from sphere-free configurations qa, 0.02-0.5 rad (or m) in the joint
    that moves most, that the sphere checker's motion_free certifies."""
    robot, checker, out = s.robot, s.sphere_checker(), []
    for _ in range(40 * N_SEGMENTS):
        qa = robot.random_q(rng)
        if not checker.free(qa):
            continue
        d = rng.normal(size=robot.nq)
        qb = np.clip(qa + d * rng.uniform(0.02, 0.5) / np.abs(d).max(), robot.lower, robot.upper)
        if checker.motion_free(qa, qb):
            out.append((qa, qb))
            if len(out) == N_SEGMENTS:
                break
    return out


@pytest.mark.parametrize("name", ROBOTS)
def test_motion_free_is_free_between(scenes, name):
    """Every segment motion_free certifies (random, short, from sphere-free configurations) is free at
    every sample 1e-3 rad (or m) apart on the meshes."""
    s = scenes[name]
    segments = within(600, lambda: _certified_segments(s, np.random.default_rng(2029)))
    assert len(segments) >= N_SEGMENTS // 2, (name, len(segments))
    ref = MeshReference(s)
    hit = within(600, lambda: [k for k, (qa, qb) in enumerate(segments) if ref.motion_colliding(qa, qb)])
    assert not hit, f"{name}: motion_free certified {len(hit)} colliding segments, e.g. {segments[hit[0]]}"
