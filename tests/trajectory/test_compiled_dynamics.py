"""The retiming's compiled pieces against independent computations: the compiled RNEA
(manip/trajectory/_rnea_kernel.py) against Pinocchio's rnea on random motions of every bundled robot
it expresses; the torque constraint's a(s), b(s), c(s) against three RNEAs of Pinocchio's; a timed
trajectory's peak ratios against the samples evaluated by the Trajectory and Pinocchio; the
compiled grid terms, stage rows and composition against the numpy forms they replace (written here,
or toppra's view kept in solvers.py); the compiled spline against scipy's."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.interpolate import CubicSpline

from manip import Robot
from manip.trajectory import Trajectory, time_optimal
from manip.trajectory import _topp_kernel as kernel
from manip.trajectory.timeopt import compose, peak_ratios, spline_path
from manip.trajectory.timeopt.compiled import Problem
from manip.trajectory.timeopt.dynamics import CompiledDynamics
from manip.trajectory.timeopt.solvers import _interval_speed

ROBOTS = ["planar2", "puma560", "panda", "stanford", "scara", "cartesian", "cylindrical", "ur5"]


def _motions(robot, n, seed):
    rng = np.random.default_rng(seed)
    Q = np.array(list(robot.random_q(rng, n)))
    return Q, rng.normal(size=(n, robot.nv)) * 2.0, rng.normal(size=(n, robot.nv)) * 5.0


def _pin_rnea(model, Q, V, A, gravity=True):
    data, out = model.createData(), []
    g = model.gravity.linear.copy()
    if not gravity:
        model.gravity.linear = np.zeros(3)
    try:
        for q, v, a in zip(Q, V, A):
            out.append(pin.rnea(model, data, q, v, a).copy())
    finally:
        model.gravity.linear = g
    return np.array(out)


@pytest.mark.parametrize("name", ROBOTS)
def test_the_compiled_rnea_is_pinocchios(name):
    robot = Robot.load(name)
    cd = CompiledDynamics.of(robot.model)
    assert cd is not None, name  # every bundled robot is a chain of revolute and prismatic joints
    Q, V, A = _motions(robot, 50, 3)
    ref = _pin_rnea(robot.model, Q, V, A)
    assert np.allclose(cd(Q, V, A), ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    a, b, c = cd.path_terms(Q, V, A)  # Q, q' = V, q'' = A: a = M q', b = M q'' + C(q, q') q', c = g
    g = _pin_rnea(robot.model, Q, 0 * V, 0 * A)
    scale = np.abs(ref).max() + np.abs(g).max()
    assert np.allclose(c, g, rtol=1e-12, atol=1e-12 * scale)
    assert np.allclose(a, _pin_rnea(robot.model, Q, 0 * V, V, gravity=False), rtol=1e-11, atol=1e-12 * scale)
    assert np.allclose(b, _pin_rnea(robot.model, Q, V, A, gravity=False), rtol=1e-11, atol=1e-12 * scale)


def test_armature_unaligned_axes_and_a_branching_tree_are_pinocchios():
    """A model built here: a root with two branches, unaligned revolute and prismatic axes, armature."""
    rng = np.random.default_rng(5)
    model = pin.Model()
    parent = 0
    axes = [pin.JointModelRevoluteUnaligned(*rng.normal(size=3)), pin.JointModelPrismaticUnaligned(*rng.normal(size=3))]
    kinds = [pin.JointModelRX(), pin.JointModelPZ(), axes[0], axes[1], pin.JointModelRY(), pin.JointModelPX()]
    ids = []
    for k, jm in enumerate(kinds):
        parent = 0 if k == 3 else (ids[-1] if ids else 0)  # joint 3 starts a second branch at the root
        M = pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3))
        jid = model.addJoint(parent, jm, M, f"j{k}")
        model.appendBodyToJoint(jid, pin.Inertia.Random(), pin.SE3.Identity())
        ids.append(jid)
    model.armature = rng.uniform(0.1, 1.0, model.nv)
    cd = CompiledDynamics.of(model)
    assert cd is not None
    Q, V, A = rng.normal(size=(40, model.nq)), rng.normal(size=(40, model.nv)), rng.normal(size=(40, model.nv))
    ref = _pin_rnea(model, Q, V, A)
    assert np.allclose(cd(Q, V, A), ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_a_model_it_cannot_express_is_left_to_pinocchio():
    model = pin.Model()
    jid = model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    model.appendBodyToJoint(jid, pin.Inertia.Random(), pin.SE3.Identity())
    assert CompiledDynamics.of(model) is None
    free = pin.buildSampleModelHumanoidRandom()
    assert CompiledDynamics.of(free) is None


def _timed(robot, seed, **kw):
    rng = np.random.default_rng(seed)
    P = np.array(list(robot.random_q(rng, int(rng.integers(2, 6)))))
    return time_optimal(robot, P, gridpoints=40, **kw)


@pytest.mark.parametrize("name", ["planar2", "puma560", "panda"])
def test_the_peak_ratios_are_those_of_the_samples(name):
    robot = Robot.load(name)
    vlim, tlim, alim = robot.velocity_limit, robot.effort_limit, np.full(robot.nv, 2.0)
    limits = {
        "velocity": np.column_stack([-vlim, vlim]),
        "acceleration": np.column_stack([-alim, alim]),
        "torque": np.column_stack([-tlim, tlim]),
    }
    for seed in range(3):
        traj = _timed(robot, seed, torque=True)
        b, c = traj.breaks, traj.coeffs
        rows = []  # the samples at 9 fractions of each piece, from the piece's own polynomial
        for k in range(len(c)):
            piece = Trajectory(np.array([0.0, b[k + 1] - b[k]]), c[k : k + 1])
            rows.append(piece.derivative(np.linspace(0.0, b[k + 1] - b[k], 9), 0))
            rows[-1] = (rows[-1], *(piece.derivative(np.linspace(0.0, b[k + 1] - b[k], 9), o) for o in (1, 2)))
        Q, QD, QDD = (np.vstack([r[i] for r in rows]) for i in range(3))
        tau = _pin_rnea(robot.model, Q, QD, QDD)
        got = peak_ratios(robot, traj, limits)
        assert got["velocity"] == pytest.approx((np.abs(QD) / vlim).max(), rel=1e-12)
        assert got["acceleration"] == pytest.approx((np.abs(QDD) / alim).max(), rel=1e-12)
        assert got["torque"] == pytest.approx((np.abs(tau) / tlim).max(), rel=1e-12)
        assert got["torque"] <= 1.0  # time_optimal's own guarantee, on Pinocchio's torques


def test_grid_terms_rows_and_composition_are_the_numpy_forms():
    robot = Robot.load("puma560")
    rng = np.random.default_rng(2)
    for m in (2, 3, 5, 9):
        path = spline_path(np.array(list(robot.random_q(rng, m))), robot.nv)
        grid = np.unique(np.concatenate([np.linspace(0.0, 1.0, 33), path.breaks]))
        P, PS, PSS, PEAK = kernel.grid_terms(path.breaks, path.coeffs, grid)
        for k, X in enumerate((P, PS, PSS)):
            assert np.allclose(X, path.derivative(grid, k), rtol=1e-12, atol=1e-12)
        assert np.allclose(PEAK, _interval_speed(path, grid), rtol=1e-12, atol=1e-12)
        lim = {"velocity": np.column_stack([-robot.velocity_limit, robot.velocity_limit])}
        lim["torque"] = np.column_stack([-robot.effort_limit, 0.5 * robot.effort_limit])
        problem = Problem(path, grid, lim, CompiledDynamics.of(robot.model))
        A, B, G, XLO, XHI = problem.rows(lim)
        a, b, c = (t[0] for t in problem.terms)
        d = np.diff(grid)[:, None]
        for col, (aa, bb, gg) in enumerate(  # toppra's interpolated rows: gridpoint i, then i + 1 in (u_i, x_i)
            [
                (a[:-1], b[:-1], lim["torque"][:, 1] - c[:-1]),
                (-a[:-1], -b[:-1], c[:-1] - lim["torque"][:, 0]),
                (a[1:] + 2 * d * b[1:], b[1:], lim["torque"][:, 1] - c[1:]),
                (-(a[1:] + 2 * d * b[1:]), -b[1:], c[1:] - lim["torque"][:, 0]),
            ]
        ):
            assert np.allclose(A[:, col::4], aa, rtol=1e-13, atol=0) and np.allclose(B[:, col::4], bb, rtol=1e-13)
            assert np.allclose(G[:, col::4], gg, rtol=1e-13)
        assert np.allclose(XHI, np.minimum(np.min((robot.velocity_limit / PEAK) ** 2, axis=1), 1e16))
        x = rng.uniform(0.1, 2.0, len(grid))
        sd, us = np.sqrt(x), 0.5 * np.diff(x) / np.diff(grid)
        ts = np.concatenate([[0.0], np.cumsum(2.0 * np.diff(grid) / (sd[:-1] + sd[1:]))])
        ref = compose(path, grid, sd, ts, us)
        got = kernel.compose(path.breaks, path.coeffs, grid, sd, us)
        assert np.allclose(got, ref.coeffs, rtol=1e-11, atol=1e-11)


def test_the_compiled_spline_is_scipys():
    rng = np.random.default_rng(9)
    for m in range(2, 12):
        s = np.cumsum(np.concatenate([[0.0], 0.05 + rng.random(m - 1)]))
        P = rng.normal(size=(m, 6))
        got = kernel.spline_coefficients(s / s[-1], P)
        ref = CubicSpline(s / s[-1], P, bc_type="not-a-knot" if m > 3 else "natural")
        assert np.allclose(got, np.moveaxis(ref.c[::-1], 0, 1), rtol=1e-11, atol=1e-11), m
