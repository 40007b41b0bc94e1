"""control.lqr / dlqr and PoseHold: the Riccati solutions, the closed loop's poles, the bad inputs, and
the Puma 560 holding a pose from an offset start and after a torque disturbance, against the course's
PD (independent-joint gains) and computed torque."""

from __future__ import annotations

import numpy as np
import pytest

from manip import Robot, control, sim
from manip.errors import ArgumentError, OptionError, ShapeError

Q_PUMA = np.diag([1e5] * 6 + [1e2] * 6)  # 1 rad of error costs like 316 N m of torque, 1 rad/s like 10


@pytest.fixture(scope="module")
def puma():
    return Robot.load("puma560")


@pytest.fixture(scope="module")
def pose(puma):
    return np.array(puma.table.configurations["qn"])


def test_the_unit_mass_has_its_closed_form_gain():
    """x = (p, v), u = force on 1 kg, Q = diag(q1, q2), R = r: K = [sqrt(q1/r), sqrt(q2/r + 2 sqrt(q1/r))]."""
    A, B = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])
    for q1, q2, r in [(1.0, 1.0, 1.0), (100.0, 0.0, 0.1), (4.0, 9.0, 2.0)]:
        K, P, poles = control.lqr(A, B, np.diag([q1, q2]), [[r]])
        k1 = np.sqrt(q1 / r)
        np.testing.assert_allclose(K, [[k1, np.sqrt(q2 / r + 2 * k1)]], rtol=1e-10)
        assert (poles.real < 0).all()


def test_the_riccati_equations_hold_and_the_loop_is_stable(puma, pose):
    A, B = sim.linearize(puma, pose)
    R = np.eye(6)
    K, P, poles = control.lqr(A, B, Q_PUMA, R)
    residual = A.T @ P + P @ A - P @ B @ np.linalg.solve(R, B.T @ P) + Q_PUMA
    assert np.abs(residual).max() < 1e-8 * np.abs(Q_PUMA).max()
    np.testing.assert_allclose(P, P.T)
    assert np.linalg.eigvalsh(P).min() > 0
    np.testing.assert_allclose(np.sort_complex(poles), np.sort_complex(np.linalg.eigvals(A - B @ K)), atol=1e-9)
    assert poles.real.max() < 0 and np.linalg.eigvals(A).real.max() > 0  # the arm at qn falls; the loop does not
    dt = 1e-3
    Ad, Bd = sim.linearize(puma, pose, dt=dt)
    Kd, Pd, zd = control.dlqr(Ad, Bd, Q_PUMA * dt, R * dt)
    BtP = Bd.T @ Pd
    residual = Ad.T @ Pd @ Ad - Pd - Ad.T @ Pd @ Bd @ np.linalg.solve(R * dt + BtP @ Bd, BtP @ Ad) + Q_PUMA * dt
    assert np.abs(residual).max() < 1e-8 * np.abs(Pd).max()
    assert np.abs(zd).max() < 1
    # sampled fast, the discrete design approaches the continuous one
    np.testing.assert_allclose(Kd, K, rtol=0.05, atol=0.05 * np.abs(K).max())


def test_bad_inputs_are_named():
    A, B, Q, R = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]), np.eye(2), np.eye(1)
    cases = [
        ((np.zeros((2, 3)), B, Q, R), ShapeError, "A"),
        ((np.zeros((0, 0)), B, Q, R), ShapeError, "A"),
        ((A, np.zeros((3, 1)), Q, R), ShapeError, "B"),
        ((A, np.zeros((2, 0)), Q, R), ShapeError, "B"),
        ((A, B, np.eye(3), R), ShapeError, "Q"),
        ((A, B, Q, np.eye(2)), ShapeError, "R"),
        ((A, B, Q, [[np.nan]]), ShapeError, "R"),
        ((np.full((2, 2), np.inf), B, Q, R), ShapeError, "A"),
        ((A, B, "I", R), ShapeError, "Q"),
        ((A, B, np.diag([1.0, -1.0]), R), ArgumentError, "Q"),  # not positive semi-definite
        ((A, B, [[1.0, 0.5], [0.0, 1.0]], R), ArgumentError, "Q"),  # not symmetric
        ((A, B, Q, [[0.0]]), ArgumentError, "R"),  # not positive definite
        ((A, B, Q, [[-1.0]]), ArgumentError, "R"),
        ((np.diag([1.0, -1.0]), np.array([[0.0], [1.0]]), Q, R), ArgumentError, "A, B"),  # unstable mode unreachable
        ((np.eye(2), np.array([[1.0], [0.0]]), Q, R), ArgumentError, "A, B"),  # an unstable mode unreachable
        ((np.zeros((1, 1)), np.ones((1, 1)), np.zeros((1, 1)), R), ArgumentError, "Q"),  # the mode at 0 unweighted
    ]
    for args, cls, name in cases:
        for fn in (control.lqr, control.dlqr):
            if fn is control.dlqr and name == "Q" and cls is ArgumentError and args[0].shape == (1, 1):
                args = (np.ones((1, 1)), *args[1:])  # discrete: the mode on the unit circle, unweighted
            with pytest.raises(cls) as info:
                fn(*args)
            assert info.value.argument == name, (fn.__name__, name)
            assert str(info.value).startswith(f"control.{fn.__name__}: ")
    # stabilisable though not controllable: an uncontrollable stable mode is fine
    K, P, poles = control.lqr(np.diag([-1.0, 1.0]), np.array([[0.0], [1.0]]), np.eye(2), np.eye(1))
    assert (poles.real < 0).all()


def test_pose_hold_bad_inputs_are_named(puma, pose):
    K = np.zeros((6, 12))
    with pytest.raises(ShapeError) as info:
        control.PoseHold(puma, np.zeros((6, 6)), pose)
    assert info.value.argument == "K"
    with pytest.raises(ShapeError) as info:
        control.PoseHold(puma, K, pose[:5])
    assert info.value.argument == "reference"
    with pytest.raises(OptionError) as info:
        control.PoseHold(puma, K, pose, coulomb="sometimes")
    assert info.value.argument == "coulomb"


def _hold(puma, pose, ctrl, friction=True, disturbance=None):
    res = sim.simulate(puma, ctrl, 1.5, 1e-3, pose + 0.05, friction=friction, disturbance=disturbance, progress=False)
    err = np.abs(res.q - pose).max(axis=1)
    return err, res


def test_lqr_holds_the_puma_where_pd_and_computed_torque_stick(puma, pose):
    """From a 0.05 rad offset on every joint, 1.5 s at 1 kHz (rk4), the full model (rotors, viscous
    and Coulomb friction). The notes' PD (gains for each joint's largest inertia, settling time 0.3 s)
    has no gravity term: it holds off the pose. Computed torque (kp = 100, kd = 20, friction fed forward
    at the desired velocity, zero here) cancels gravity but sticks where its feedback is below the
    Coulomb friction. LQR, with the Coulomb friction compensated in its command's direction, settles.
    Also run with a 20 N m pulse on joints 2 and 3 at t = 0.5 - 0.6 s."""
    A, B = sim.linearize(puma, pose)
    K, _, poles = control.lqr(A, B, Q_PUMA, np.eye(6))
    assert poles.real.max() < 0
    kp, kd = control.independent_joint_gains(puma, settling_time=0.3)
    ctrls = {
        "PD": lambda: control.PD(kp, kd, pose),
        "ComputedTorque": lambda: control.ComputedTorque(puma, 100.0, 20.0, pose),
        "LQR": lambda: control.PoseHold(puma, K, pose),
        "LQR, velocity": lambda: control.PoseHold(puma, K, pose, coulomb="velocity"),
        "LQR, none": lambda: control.PoseHold(puma, K, pose, coulomb="none"),
    }

    def pulse(t, q, v):
        return np.array([0.0, 20.0, 20.0, 0, 0, 0]) if 0.5 <= t < 0.6 else np.zeros(6)

    final = {}
    for name, make in ctrls.items():
        err, res = _hold(puma, pose, make())
        final[name] = err[-1]
        if name in ("ComputedTorque", "LQR"):
            final[name + " + pulse"] = _hold(puma, pose, make(), disturbance=pulse)[0][-1]
    print({k: f"{v:.2e} rad" for k, v in final.items()})
    assert final["LQR"] < 1e-4 and final["LQR + pulse"] < 1e-4
    for other in ("PD", "ComputedTorque", "ComputedTorque + pulse"):
        assert final[other] > 100 * final["LQR"], other
    assert final["LQR, velocity"] < 0.02 < final["LQR, none"]


def test_without_friction_lqr_and_computed_torque_settle_and_pd_does_not(puma, pose):
    """The rigid-body model (rotors, no friction) in the plant and in the design: the LQR loop is the
    linearised one; the sampled design (dlqr at the simulator's dt) holds it as well."""
    A, B = sim.linearize(puma, pose, friction=False)
    K, _, poles = control.lqr(A, B, Q_PUMA, np.eye(6))
    Ad, Bd = sim.linearize(puma, pose, dt=1e-3, friction=False)
    Kd, _, zd = control.dlqr(Ad, Bd, Q_PUMA * 1e-3, np.eye(6) * 1e-3)
    assert poles.real.max() < 0 and np.abs(zd).max() < 1
    kp, kd = control.independent_joint_gains(puma, settling_time=0.3)
    final = {}
    for name, ctrl in {
        "PD": control.PD(kp, kd, pose),
        "ComputedTorque": control.ComputedTorque(puma, 100.0, 20.0, pose),
        "LQR": control.PoseHold(puma, K, pose, coulomb="none"),  # no friction to compensate
        "dLQR": control.PoseHold(puma, Kd, pose, coulomb="none"),
    }.items():
        final[name] = _hold(puma, pose, ctrl, friction=False)[0][-1]
    print({k: f"{v:.2e} rad" for k, v in final.items()})
    # the slowest LQR pole, Re = -6.1 1/s: 0.05 rad decays to ~5e-6 in 1.5 s (times the modes' mixing)
    assert poles.real.max() < -6.0
    assert final["LQR"] < 1e-5 and final["dLQR"] < 1e-5 and final["ComputedTorque"] < 1e-6
    assert final["PD"] > 1e-3  # gravity, uncompensated
