"""manip.trajectory: the Trajectory type, time-optimal retiming, Cartesian lines."""

import numpy as np
import pytest

from manip import Robot
from manip import trajectory as tr
from manip.errors import ArgumentError, ManipError, ShapeError, Unreachable


def test_shapes_and_sampling():
    traj = tr.quintic(np.zeros(6), np.ones(6), 2.0)
    q, qd, qdd = traj(0.5)
    assert q.shape == qd.shape == qdd.shape == (6,)
    q, qd, qdd = traj(np.linspace(0, 2, 11))
    assert q.shape == (11, 6)
    t, Q, QD, QDD = traj.sample(0.3)
    assert t[-1] == pytest.approx(2.0) and Q.shape == (len(t), 6)
    np.testing.assert_allclose(traj(5.0)[0], np.ones(6))  # held after the end
    assert traj(5.0)[1].tolist() == [0.0] * 6
    with pytest.raises(ShapeError):
        traj(np.nan)


def test_one_time_evaluation_matches_the_vectorised_one():
    """Trajectory(t) for one float takes its own path (bisection, one product); it must give what
    the array path gives: inside, at every breakpoint, at the ends and outside (held, at rest)."""
    ur5 = Robot.load("ur5")
    P = np.array([ur5.neutral(), ur5.neutral() + 0.5, ur5.neutral() - 0.3, ur5.neutral() + 0.2])
    spline = tr.via_points(P, [0.0, 1.0, 2.5, 3.0], velocities="spline")
    rng = np.random.default_rng(1)
    for traj in (spline, tr.quintic(np.zeros(6), np.ones(6), 2.0), tr.time_optimal(ur5, spline, acc=np.full(6, 3.0))):
        T = traj.duration
        ts = np.concatenate([rng.uniform(-0.5, T + 0.5, 100), traj.breaks[::4], [0.0, T, -1e-12, T + 1e-12]])
        Q, QD, QDD = traj(ts)
        scale = max(1.0, np.abs(QDD).max())
        for i, t in enumerate(ts):
            for t_one in (float(t), np.float64(t)):
                q, qd, qdd = traj(t_one)
                np.testing.assert_allclose(q, Q[i], rtol=0, atol=1e-12)
                np.testing.assert_allclose(qd, QD[i], rtol=0, atol=1e-12 * scale)
                np.testing.assert_allclose(qdd, QDD[i], rtol=0, atol=1e-12 * scale)
        assert not traj(T + 1.0)[1].any() and not traj(-1.0)[2].any()
    with pytest.raises(ShapeError):
        spline(float("nan"))


def test_derivatives_against_finite_differences():
    P = np.random.default_rng(0).uniform(-1, 1, (6, 3))
    traj = tr.via_points(P, np.array([0, 0.5, 1.2, 2.0, 2.4, 3.0]), "spline")
    t = np.linspace(0.05, 2.95, 40)
    h = 1e-6
    q_p, qd_p, _ = traj(t + h)
    q_m, qd_m, _ = traj(t - h)
    _, qd, qdd = traj(t)
    np.testing.assert_allclose(qd, (q_p - q_m) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(qdd, (qd_p - qd_m) / (2 * h), atol=1e-5)


def test_concatenation_checks_continuity():
    a = tr.cubic([0.0], [1.0], 1.0)
    b = tr.cubic([1.0], [0.0], 2.0)
    both = tr.Trajectory.concatenate([a, b])
    assert both.duration == 3.0
    np.testing.assert_allclose(both(2.0)[0], b(1.0)[0])
    with pytest.raises(ManipError, match="not where the first ends"):
        a.then(tr.cubic([0.5], [0.0], 1.0))


def test_limits_report():
    puma = Robot.load("puma560")
    traj = tr.quintic(np.zeros(6), np.full(6, 0.5), 1.0)
    rep = traj.limits_report(puma)
    assert rep["peak_velocity"] == pytest.approx(np.full(6, 0.5 * 15 / 8), rel=1e-3)  # quintic peak 15 h / (8 T)
    assert rep["velocity_ratio"] == pytest.approx((0.5 * 15 / 8 / puma.velocity_limit).max(), rel=1e-3)
    assert rep["torque_ratio"] > 0


@pytest.mark.parametrize("name", ["ur5", "panda"])
@pytest.mark.parametrize("torque", [False, True])
def test_time_optimal_is_feasible_and_saturates_a_limit(name, torque):
    robot = Robot.load(name)
    rng = np.random.default_rng(1)
    lo, hi = robot.lower, robot.upper
    mid, span = (lo + hi) / 2, np.minimum(hi - lo, 2.0)
    W = mid + (rng.uniform(-0.3, 0.3, (4, robot.nq)) * span)
    acc = np.full(robot.nv, 4.0)
    traj = tr.time_optimal(robot, W, acc=acc, torque=torque)
    t, Q, QD, QDD = traj.sample(traj.duration / 20000)
    vel_ratio = np.abs(QD) / robot.velocity_limit
    acc_ratio = np.abs(QDD) / acc
    assert vel_ratio.max() <= 1.001 and acc_ratio.max() <= 1.001  # within 0.1% of the limits
    ratios = [vel_ratio.max(axis=1), acc_ratio.max(axis=1)]
    if torque:
        tau = np.array(
            [robot.inverse_dynamics(q, v, a, friction=False) for q, v, a in zip(Q[::20], QD[::20], QDD[::20])]
        )
        tau_ratio = np.abs(tau) / robot.effort_limit
        assert tau_ratio.max() <= 1.001
    active = np.maximum(*ratios)
    assert active.max() >= 0.999  # time-optimal: some limit is reached
    assert (active > 0.99).mean() > 0.5  # and it rides a limit most of the way
    np.testing.assert_allclose(QD[[0, -1]], 0.0, atol=1e-9)  # rest to rest
    np.testing.assert_allclose(Q[[0, -1]], W[[0, -1]], atol=1e-9)  # the same path end points


def test_time_optimal_keeps_the_geometric_path():
    ur5 = Robot.load("ur5")
    path = tr.via_points(
        np.array([[0.0] * 6, [0.5, -0.3, 0.4, 0.2, 0.1, 0.0], [0.8, -0.5, 0.9, 0.1, 0.4, 0.3]]),
        np.array([0.0, 1.0, 2.0]),
        "spline",
    )
    fast = tr.time_optimal(ur5, path, acc=np.full(6, 3.0))
    # every sample of the retimed motion lies on the original path: q(t) = path(s) for some s
    s = np.linspace(0, 2, 4001)
    ref = path(s)[0]
    for q in fast.sample(fast.duration / 50)[1]:
        assert np.linalg.norm(ref - q, axis=1).min() < 2e-3


def test_time_optimal_errors():
    ur5 = Robot.load("ur5")
    W = np.zeros((3, 6))
    W[1, 0], W[2, 0] = 0.5, 1.0
    with pytest.raises(ManipError, match="acceleration limits"):
        tr.time_optimal(ur5, W)
    with pytest.raises(ManipError, match="acc = .*: expected finite limits > 0"):
        tr.time_optimal(ur5, W, acc=np.zeros(6))
    with pytest.raises(ShapeError):
        tr.time_optimal(ur5, np.zeros((3, 5)), acc=1.0)


def test_cartesian_line_on_the_puma_stays_on_the_segment():
    puma = Robot.load("puma560")
    q0 = np.radians([5, 45, -170, 10, 50, 5])  # near the nominal pose qn
    T0 = puma.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.1, -0.1, 0.05]
    T1[:3, :3] = T0[:3, :3] @ np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])  # and a quarter turn
    traj = tr.cartesian_line(puma, T0, T1, 2.0, n=40, q0=q0)
    p0, p1 = T0[:3, 3], T1[:3, 3]
    for t, T_knot in zip(traj.knot_times, traj.knot_poses):
        p = puma.fk(traj(t)[0])[:3, 3]
        # distance from the segment
        s = np.clip((p - p0) @ (p1 - p0) / ((p1 - p0) @ (p1 - p0)), 0, 1)
        assert np.linalg.norm(p - (p0 + s * (p1 - p0))) < 1e-8
        np.testing.assert_allclose(puma.fk(traj(t)[0]), T_knot, atol=1e-8)
    np.testing.assert_allclose(puma.fk(traj(2.0)[0]), T1, atol=1e-8)


def test_cartesian_line_names_the_first_unreachable_pose():
    puma = Robot.load("puma560")
    T0 = puma.fk(np.radians([0, 40, -150, 0, 50, 0]))
    T1 = T0.copy()
    T1[:3, 3] += [2.0, 0.0, 0.0]  # leaves the workspace
    with pytest.raises(Unreachable, match=r"pose \d+ of 20"):
        tr.cartesian_line(puma, T0, T1, 1.0, n=20)


def test_cartesian_line_stops_at_a_singularity():
    """Turning the Puma's wrist through theta5 = 0 (axes 4 and 6 align) at a fixed wrist centre."""
    puma = Robot.load("puma560")
    qa = np.radians([10, 40, -150, 20, 20, 10])
    qb = qa.copy()
    qb[4] = -qa[4]
    with pytest.raises(tr.SingularPath, match=r"pose 5 of 10 .* singular"):
        tr.cartesian_line(puma, puma.fk(qa), puma.fk(qb), 1.0, n=10, q0=qa)


@pytest.mark.parametrize("generator", [tr.linear, tr.cubic, tr.quintic, tr.lspb])
def test_the_old_keywords_q0_q1_T_still_work_and_warn(generator):
    """start, goal, duration are the names; q0=, q1=, T= are kept for one release (README, Conventions)."""
    start, goal = np.zeros(3), np.array([0.5, -1.0, 2.0])
    new = generator(start=start, goal=goal, duration=2.0)
    assert np.array_equal(generator(start, goal, 2.0).coeffs, new.coeffs)  # positions unchanged
    with pytest.warns(DeprecationWarning) as caught:
        old = generator(q0=start, q1=goal, T=2.0)
    assert [str(w.message).split(" (")[0] for w in caught] == [
        f"{generator.__name__}: {a}= is deprecated; use {b}="
        for a, b in (("q0", "start"), ("q1", "goal"), ("T", "duration"))
    ]
    assert np.array_equal(old.coeffs, new.coeffs) and np.array_equal(old.breaks, new.breaks)
    with pytest.raises(TypeError, match="both duration= and its deprecated spelling T="):
        generator(start, goal, duration=2.0, T=2.0)
    with pytest.raises(ArgumentError, match="duration"):
        generator(start, goal, 0.0)
