"""The compiled kernel's seed library (manip.ik.numerical.seeds.grid_library) and its ranking
through a grid of cubes over the poses' positions (manip.ik.numerical.grid), against Pinocchio's FK
and a brute-force ranking written here over the cubes the search covers."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.ik.numerical import batch as _batch
from manip.ik.numerical.limits import finite_bounds
from manip.ik.numerical.seeds import grid_library

W = 0.2**2  # the ranking's rotation weight [m^2] (manip.ik.numerical.seeds)


@pytest.fixture(scope="module", params=["panda", "puma560"])
def robot_grid(request):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the Panda's mimic fingers
        robot = Robot.load(request.param)
    lo, hi = finite_bounds(robot)
    chain = _batch._stacked_chain(robot, robot.frame_id(None), lo, hi)
    return robot, grid_library(robot, None, chain)


def test_library_poses_are_pinocchios_and_sorted_into_their_cubes(robot_grid):
    """Every configuration inside the inner 80 % of the ranges, its pose Pinocchio's FK (1e-12), in
    the cube ``starts`` files it under."""
    robot, g = robot_grid
    model, data, fid = robot.model, robot.model.createData(), robot.frame_id(None)
    mid, half = (robot.lower + robot.upper) / 2, 0.4 * (robot.upper - robot.lower)
    assert np.all(np.abs(g.Q - mid) <= half + 1e-12)
    for j in range(0, len(g.Q), 97):
        pin.framesForwardKinematics(model, data, g.Q[j])
        M = data.oMf[fid]
        np.testing.assert_allclose(g.F[j, :3], M.translation, atol=1e-12)
        np.testing.assert_allclose(g.F[j, 3:].reshape(3, 3), M.rotation, atol=1e-12)
    cube = np.minimum(((g.F[:, :3] - g.origin) / g.h).astype(np.int64), g.dims - 1)
    assert np.all(cube >= 0)
    flat = (cube[:, 0] * g.dims[1] + cube[:, 1]) * g.dims[2] + cube[:, 2]
    assert g.starts[0] == 0 and g.starts[-1] == len(g.Q)
    np.testing.assert_array_equal(np.repeat(np.arange(len(g.starts) - 1), np.diff(g.starts)), flat)


@pytest.mark.parametrize("k, use_rotation", [(1, True), (16, True), (4, False)])
def test_ranking_is_the_brute_force_one_over_the_neighbouring_cubes(robot_grid, k, use_rotation):
    """The k nearest of the poses in the target's cube and its 26 neighbours (clamped to the grid),
    nearest first, by |p - p*|^2 + w (3 - trace(R^T R*)): targets inside the workspace and far out
    of it (their cube clamped to the grid's edge)."""
    robot, g = robot_grid
    Q = robot.random_q(np.random.default_rng(5), 60)
    Ts = np.array([robot.fk(q) for q in Q])
    Ts[::10, :3, 3] += [3.0, -2.0, 1.0]  # out of reach (some of their corners' cubes empty)
    R_t, p_t = Ts[:, :3, :3], Ts[:, :3, 3]
    got = g.nearest(R_t, p_t, k, use_rotation)
    P = g.F[:, :3]
    cube = np.minimum(((P - g.origin) / g.h).astype(np.int64), g.dims - 1)
    for t in range(len(Ts)):
        c = np.clip(np.floor((p_t[t] - g.origin) / g.h).astype(np.int64), 0, g.dims - 1)
        near = np.flatnonzero(np.abs(cube - c).max(axis=1) <= 1)
        if near.size < k:  # the search widens to further rings: k poses, none of them repeated
            assert len(set(got[t])) == k and got[t].min() >= 0
            continue
        d = ((P[near] - p_t[t]) ** 2).sum(axis=1)
        if use_rotation:
            d = d + W * (3.0 - g.F[near, 3:] @ R_t[t].ravel())
        want = near[np.argsort(d, kind="stable")[:k]]
        d_got = np.sort(d)[:k]
        order = np.argsort(near)
        d_of = d[order][np.searchsorted(near[order], got[t])]
        np.testing.assert_allclose(d_of, d_got, atol=1e-12)  # the same k (ties aside), nearest first
        assert set(got[t]) == set(want) or np.allclose(np.sort(d_of), d_got, atol=1e-12)


def test_the_nearest_seed_is_mostly_the_whole_librarys_nearest(robot_grid):
    """For reachable targets the grid's first seed is within 10 % of the whole library's least distance
    for most of them (a pose two cubes away can be nearer by its rotation: then skipped)."""
    robot, g = robot_grid
    Ts = np.array([robot.fk(q) for q in robot.random_q(np.random.default_rng(6), 200)])
    R_t, p_t = Ts[:, :3, :3], Ts[:, :3, 3]
    first = g.nearest(R_t, p_t, 1)[:, 0]
    D = ((p_t[:, None, :] - g.F[None, :, :3]) ** 2).sum(-1) + W * (3.0 - R_t.reshape(-1, 9) @ g.F[:, 3:].T)
    ratio = D[np.arange(len(Ts)), first] / D.min(axis=1)
    assert np.mean(ratio <= 1.1) >= 0.8
