"""The certificate with per-pair sphere clearances (coal asked only about the pairs the spheres cannot
clear): each pair's sphere clearance is a lower bound of coal's distance of that pair, and a trajectory
that enters an obstacle by 1 mm is still refused (the obstacle placed from coal's own distances)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.collision import Scene
from manip.planning.certify import certify
from manip.planning.retime import sphere_checker
from manip.spatial import transform
from manip.trajectory import cubic
from tests.support.recheck import BENCH_BOXES, colliding_samples


def _panda() -> Scene:
    s = Scene(Robot.load("panda"))
    for name, size, T in BENCH_BOXES:
        s.add_box(name, size, T)
    return s


def test_pair_clearances_are_lower_bounds_of_coals_pair_distances():
    scene = _panda()
    spheres = sphere_checker(scene)
    if spheres is None:
        pytest.skip("no sphere checker in this build")
    Q = np.array(list(scene.robot.random_q(np.random.default_rng(7), 200)))
    D = spheres.pair_clearance_batch(Q)
    index = spheres.pair_index
    assert D.shape == (200, len(scene.geometry_model.collisionPairs)) and sorted(index) == list(range(D.shape[1]))
    geom, model = scene.geometry_model, scene.robot.model
    gdata, data = geom.createData(), model.createData()
    for q, d in zip(Q, D):
        pin.computeDistances(model, data, geom, gdata, q)
        coal = np.array([r.min_distance for r in gdata.distanceResults])[index]
        clear = d > 0  # a clearance claimed: coal's distance is at least it (penetrations aside)
        assert (coal[clear] >= d[clear] - 1e-9).all()
    assert np.allclose(D.min(axis=1), np.minimum(spheres.clearance_batch(Q), D.min(axis=1)))


@pytest.mark.parametrize("depth", [0.001])
def test_a_trajectory_one_mm_into_an_obstacle_is_refused(depth):
    """planar2 sweeps past a box; the box is moved towards the closest approach by coal's distance
    plus ``depth``: the sweep then enters it by about that much (checked independently), and the
    certificate with per-pair clearances refuses it as a collision."""
    arm = Robot.load("planar2")
    traj = cubic([-0.6, 0.3], [0.6, -0.3], 1.0)
    T0 = transform(p=[1.0, 1.2, 0.0])
    probe = Scene(arm)
    probe.add_box("block", [0.3, 0.3, 0.3], T0)
    Q = traj(np.linspace(0, 1, 2001))[0]
    dists = [probe.distance(q) for q in Q]
    k = int(np.argmin([d.distance for d in dists]))
    d = dists[k]
    assert d.distance > 0.01
    scene = Scene(arm)
    moved = np.array(T0, dtype=float)
    pa, pb = np.asarray(d.point_a), np.asarray(d.point_b)
    n = (pb - pa) / np.linalg.norm(pb - pa)  # from the robot towards the box
    moved[:3, 3] -= n * (d.distance + depth)
    scene.add_box("block", [0.3, 0.3, 0.3], moved)
    hits, _ = colliding_samples(
        arm.model, arm.urdf, arm.package_dirs, arm.srdf, [("box", (0.3, 0.3, 0.3), moved)], traj, 1e-3, 2.0
    )
    assert hits > 0  # an independent dense check sees the 1 mm penetration
    spheres = sphere_checker(scene)
    pairs = None if spheres is None else (spheres.pair_clearance_batch, spheres.pair_index)
    cert = certify(scene, traj, clearance=None if spheres is None else spheres.clearance_batch, pair_clearance=pairs)
    assert not cert.certified and cert.collides
    clear = Scene(arm)  # the same box 5 cm clear of the sweep: certified
    far = np.array(T0, dtype=float)
    far[:3, 3] -= n * (d.distance - 0.05)
    clear.add_box("block", [0.3, 0.3, 0.3], far)
    spheres = sphere_checker(clear)
    pairs = None if spheres is None else (spheres.pair_clearance_batch, spheres.pair_index)
    assert certify(
        clear, traj, clearance=None if spheres is None else spheres.clearance_batch, pair_clearance=pairs
    ).certified
