"""manip.control's compiled step against the numpy path it replaces (TaskTerms: M^-1 from Pinocchio,
a LAPACK solve) and its pieces against Pinocchio (log3) and the pose line's closed form."""

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot, control
from manip.control import kernel

Q_PANDA = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785, 0.02, 0.02])


def test_log3_is_pinocchios_including_near_pi():
    rng = np.random.default_rng(4)
    out = np.empty(6)
    for theta in (0.0, 1e-10, 1e-5, 0.3, 2.0, np.pi - 1e-2, np.pi - 1e-7, np.pi):
        for _ in range(5):
            n = rng.normal(size=3)
            w = theta * n / np.linalg.norm(n)
            R = pin.exp3(w)
            kernel.log3(R, out, 3)
            ref = pin.log3(R)
            if theta > np.pi - 1e-3:  # at pi, w and -w are the same rotation
                assert np.allclose(out[3:], ref, atol=1e-6) or np.allclose(out[3:], -ref, atol=1e-6)
            else:
                np.testing.assert_allclose(out[3:], ref, atol=1e-12)


def test_pose_line_is_its_closed_form():
    T0 = pin.SE3(pin.exp3(np.array([0.1, 0.2, 0.3])), np.array([0.4, 0.0, 0.3])).homogeneous
    T1 = T0.copy()
    T1[:3, 3] += (0.0, 0.3, -0.1)
    T1[:3, :3] = T1[:3, :3] @ pin.exp3(np.array([0.0, 0.0, 0.5]))
    line = control.pose_line(T0, T1, 4.0, v_max=0.1)
    for t in (-1.0, 0.2, 2.0, 3.7, 5.0):
        s, sd, sdd = line.timing(t)
        w = pin.log3(T0[:3, :3].T @ T1[:3, :3])
        T, xd, xdd = line(t)
        np.testing.assert_allclose(T[:3, :3], T0[:3, :3] @ pin.exp3(s * w), atol=1e-14)
        np.testing.assert_allclose(T[:3, 3], T0[:3, 3] + s * (T1[:3, 3] - T0[:3, 3]), atol=1e-14)
        np.testing.assert_allclose(xd, np.r_[sd * (T1[:3, 3] - T0[:3, 3]), sd * T0[:3, :3] @ w], atol=1e-14)
        np.testing.assert_allclose(xdd, np.r_[sdd * (T1[:3, 3] - T0[:3, 3]), sdd * T0[:3, :3] @ w], atol=1e-14)
    late = control.pose_line(T0, T1, 4.0, v_max=0.1, start=0.6)  # the same line, leaving T0 at 0.6 s
    for t in (-1.0, 0.3, 0.6, 2.0, 4.3, 5.0):
        for a, b in zip(late(t + 0.6), line(t)):
            np.testing.assert_allclose(a, b, atol=1e-14)
        assert late.timing(t + 0.6) == pytest.approx(line.timing(t), abs=1e-14)


@pytest.mark.parametrize("name", ["panda", "puma560"])
@pytest.mark.parametrize("compliance", ["world", "tool", "rotated"])
@pytest.mark.parametrize("task", ["pose", "position"])
def test_compiled_step_is_the_numpy_path(name, compliance, task):
    """HybridForcePosition (and OperationalSpace) torques and force integrals over three steps, the
    sensor at another frame (the Panda's finger: the wrench moved to the tool point), a time-varying
    desired wrench, posture task and (Puma) friction feed-forward: the compiled step equals the numpy
    path to 1e-11 relative."""
    robot = Robot.load(name)
    rng = np.random.default_rng(2)
    q = Q_PANDA if name == "panda" else robot.random_q(rng)
    v = rng.uniform(-0.5, 0.5, robot.nv)
    T0 = robot.fk(q)
    T1 = T0.copy()
    T1[1, 3] += 0.3
    line = control.pose_line(T0, T1, 4.0, v_max=0.1)
    R = pin.exp3(np.array([0.3, 0.1, 0.7]))
    m = 6 if task == "pose" else 3
    kw = dict(
        kp=400.0, force_kp=1.2, force_ki=5.0, force_kd=200.0, posture=q if robot.nv > 6 else None,
        compliance=R if compliance == "rotated" else compliance, task=task,
        sensor_frame="panda_finger_joint2" if name == "panda" else None,
    )  # fmt: skip
    S = [0, 0, 1, 0, 1, 0][:m]
    a, b = (control.HybridForcePosition(robot, line, S, lambda t: np.arange(m) + t, **kw) for _ in range(2))
    wrench = rng.normal(size=6) * 5
    for k, t in enumerate((1.0, 1.001, 1.003)):
        qk = q + 0.01 * k
        fast, ref = a(t, qk, v, wrench), b.reference_torque(t, qk, v, wrench)
        np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-11 * np.abs(ref).max())
    assert np.abs(a.integral).max() > 0
    np.testing.assert_allclose(a.integral, b.integral, atol=1e-15)
    os_ = control.OperationalSpace(robot, lambda t: line(t), kp=300.0, posture=kw["posture"])
    ref = os_.reference_torque(1.2, q, v)
    np.testing.assert_allclose(os_(1.2, q, v), ref, rtol=0, atol=1e-11 * np.abs(ref).max())


def test_singular_task_falls_back_to_least_squares():
    """At the Puma's wrist singularity (q5 = 0) J M^-1 J^T is singular: the step takes the numpy path
    (a least-squares solve), whose torque is finite and equals reference_torque."""
    puma = Robot.load("puma560")
    q = np.array([0.0, 0.6, -0.3, 0.0, 0.0, 0.0])
    c = control.OperationalSpace(puma, puma.fk(q), kp=100.0)
    tau = c(0.0, q, np.zeros(6))
    assert np.isfinite(tau).all()
    np.testing.assert_allclose(tau, c.reference_torque(0.0, q, np.zeros(6)), atol=1e-9)
