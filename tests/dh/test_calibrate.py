"""Kinematic calibration (manip.dh.calibrate): the Puma's table perturbed by 0.5 mm / 0.2 deg per
parameter, 50 noisy measurements; the truth is the perturbed table's own product (DHTable.fk)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from manip import Robot
from manip.dh import DHJoint, DHTable
from manip.dh.calibrate import Calibration, calibrate
from manip.errors import ArgumentError, ShapeError

SIGMA = 5e-5  # position noise per axis [m]
SIGMA_R = 2e-5  # rotation noise per axis [rad]
MM, DEG = 5e-4, np.radians(0.2)


def _offset(T, xyz, rpy):
    A = np.eye(4)
    A[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()
    A[:3, 3] = xyz
    return T @ A


@pytest.fixture(scope="module")
def puma():
    """(nominal, truth): the bundled Puma with a measuring target 2, 3, 8 cm off the flange, and the
    same with every a, d (0.5 mm), alpha, theta (0.2 deg) and the base and tool (the same sizes) off."""
    t = Robot.load("puma560").table
    nominal = replace(t, tool=_offset(np.eye(4), [0.02, 0.03, 0.08], [0, 0, 0]))
    rng = np.random.default_rng(7)
    s = lambda: rng.choice([-1.0, 1.0])  # noqa: E731
    joints = tuple(
        replace(j, a=j.a + s() * MM, d=j.d + s() * MM, alpha=j.alpha + s() * DEG, theta=j.theta + s() * DEG)
        for j in nominal.joints
    )
    pose = lambda T: _offset(T, [s() * MM for _ in range(3)], [s() * DEG for _ in range(3)])  # noqa: E731
    return nominal, replace(nominal, joints=joints, base=pose(nominal.base), tool=pose(nominal.tool))


def _configurations(table, n, seed):
    lo, hi = np.array([j.limits for j in table.joints]).T
    return np.random.default_rng(seed).uniform(lo, hi, (n, table.n))


def _measure(truth, Q, seed, positions=False):
    rng = np.random.default_rng(seed)
    T = np.array([truth.fk(q) for q in Q])
    T[:, :3, 3] += rng.normal(0, SIGMA, (len(Q), 3))
    if positions:
        return T[:, :3, 3]
    T[:, :3, :3] = T[:, :3, :3] @ Rotation.from_rotvec(rng.normal(0, SIGMA_R, (len(Q), 3))).as_matrix()
    return T


def _prediction_errors(table, truth, n=200):
    Q = _configurations(truth, n, seed=99)
    return np.array([np.linalg.norm(table.fk(q)[:3, 3] - truth.fk(q)[:3, 3]) for q in Q])


@pytest.mark.parametrize("positions", [False, True], ids=["poses", "positions"])
def test_the_perturbed_puma_is_recovered_to_the_noise_level(puma, positions):
    nominal, truth = puma
    Q = _configurations(nominal, 50, seed=1)
    c = calibrate(nominal, Q, _measure(truth, Q, 2, positions), rotation_weight=SIGMA / SIGMA_R)
    assert isinstance(c, Calibration)
    assert not c.delta.flags.writeable and not c.after.flags.writeable  # a frozen result, all the way down
    noise = SIGMA * np.sqrt(3)  # RMS of the 3-D noise
    assert c.rms_before > 2e-3  # millimetres before
    assert c.rms_after < 1.2 * noise  # the noise level after (fewer dof left than rows: a little below it)
    assert c.rms_after > 0.6 * noise  # and not below it: no over-fitting
    pred = _prediction_errors(c.table, truth)
    assert np.sqrt(np.mean(pred**2)) < noise and pred.max() < 3 * noise
    assert c.hayati == ("j2",)  # the Puma's z1 || z2: Hayati's beta there
    assert "j2.d" in c.fixed and "base.z" in c.fixed and "base.rz" in c.fixed
    assert all(x == 0.0 for name, x in zip(c.names, c.delta) if name in c.fixed)  # fixed at the nominal value
    if positions:
        assert {"tool.rx", "tool.ry", "tool.rz"} <= set(c.fixed)  # a point has no orientation
        assert c.rotation_after is None
    else:
        assert np.sqrt(np.mean(c.rotation_after**2)) < 2 * SIGMA_R * np.sqrt(3)
    assert "unidentifiable, kept nominal: " in c.summary() and "j2.d" in c.summary()


def test_the_calibrated_table_round_trips_through_a_dh_file_and_a_urdf(puma, tmp_path):
    from manip.urdf import from_dh

    nominal, truth = puma
    Q = _configurations(nominal, 50, seed=3)
    table = calibrate(nominal, Q, _measure(truth, Q, seed=4), rotation_weight=SIGMA / SIGMA_R).table
    assert DHTable.load(table.save(tmp_path / "cal.dh.yaml")) == table
    again = DHTable.load(tmp_path / "cal.dh.yaml")
    robot = Robot.from_urdf(from_dh(table))
    for q in _configurations(nominal, 20, seed=5):
        assert np.allclose(again.fk(q), table.fk(q), atol=1e-12)
        assert np.allclose(robot.fk(q), table.fk(q), atol=1e-9)  # Pinocchio on the written URDF


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_the_batched_product_and_the_analytic_jacobian(puma, convention):
    """The model's product is the table's fk (both conventions, a prismatic joint) and its Jacobian is
    the central difference of its residuals."""
    from manip.dh.errormodel import ErrorModel

    nominal = replace(puma[1], convention=convention)
    joints = list(nominal.joints)
    joints[2] = DHJoint("prismatic", a=0.02, alpha=0.3, d=0.1, theta=0.2, limits=(0.0, 0.5), name="j3")
    table = replace(nominal, joints=tuple(joints), configurations={})
    Q = _configurations(table, 8, seed=6)
    model = ErrorModel(table, hayati=True)
    x = np.random.default_rng(0).normal(0, 1e-3, len(model.names))
    assert np.allclose(model.fk(np.zeros(len(x)), Q), [table.fk(q) for q in Q], atol=1e-12)
    for M in (np.array([table.fk(q) for q in Q]), np.array([table.fk(q)[:3, 3] for q in Q])):
        J = model.jacobian(x, Q, M, 0.5, range(len(x)))
        h = 1e-6
        fd = np.array(
            [
                (model.residuals(x + h * e, Q, M, 0.5) - model.residuals(x - h * e, Q, M, 0.5)) / (2 * h)
                for e in np.eye(len(x))
            ]
        ).T
        assert np.abs(J - fd).max() < 1e-6


def test_bad_measurements_are_refused_by_name(puma):
    nominal, truth = puma
    Q = _configurations(nominal, 50, seed=1)
    T = _measure(truth, Q, seed=2)
    bad = T.copy()
    bad[3, 0, 3] = np.nan
    with pytest.raises(ShapeError, match="measured"):
        calibrate(nominal, Q, bad)
    with pytest.raises(ShapeError, match="measured"):
        calibrate(nominal, Q, T[:, :2, 3])  # neither poses nor positions
    with pytest.raises(ShapeError, match="q"):
        calibrate(nominal, Q[:, :5], T)
    outside = Q.copy()
    outside[7, 1] = np.radians(300)  # j2's limits: [-45, 225] deg
    with pytest.raises(ArgumentError, match=r"q\[7\].*j2 within its limits"):
        calibrate(nominal, outside, T)
    with pytest.raises(ArgumentError, match="identifiable parameters"):
        calibrate(nominal, Q[:4], T[:4])  # 24 residuals for 29 parameters
    with pytest.raises(ArgumentError, match="identifiable parameters"):
        calibrate(nominal, Q[:8], T[:8, :3, 3])  # 24 residuals for 26


def test_a_modified_table_with_a_prismatic_joint_is_recovered(puma):
    """Craig's convention: a 5-joint arm (parallel z2 || z3, a prismatic joint 4, a target off the flange)."""
    h = np.pi / 2
    rows = [
        ("revolute", 0, 0, 0.3),
        ("revolute", h, 0.05, 0),
        ("revolute", 0, 0.4, 0),
        ("prismatic", h, 0.03, 0.2),
        ("revolute", -h, 0, 0),
    ]
    nominal = DHTable(
        [
            DHJoint(k, a=a, alpha=al, d=d, limits=(0.0, 0.3) if k == "prismatic" else (-2.5, 2.5))
            for k, al, a, d in rows
        ],
        convention="modified",
        tool=_offset(np.eye(4), [0.03, 0.02, 0.1], [0, 0, 0]),
    )
    rng = np.random.default_rng(3)
    joints = tuple(
        replace(
            j,
            a=j.a + rng.choice([-1, 1]) * MM,
            d=j.d + rng.choice([-1, 1]) * MM,
            alpha=j.alpha + rng.choice([-1, 1]) * DEG,
            theta=j.theta + rng.choice([-1, 1]) * DEG,
        )
        for j in nominal.joints
    )
    truth = replace(nominal, joints=joints)
    Q = _configurations(nominal, 40, seed=8)
    c = calibrate(nominal, Q, _measure(truth, Q, 9), rotation_weight=SIGMA / SIGMA_R)
    assert c.hayati == ("j3",) and c.rms_before > 1e-3 and c.rms_after < 1.2 * SIGMA * np.sqrt(3)
    pred = _prediction_errors(c.table, truth)
    assert np.sqrt(np.mean(pred**2)) < SIGMA * np.sqrt(3)
