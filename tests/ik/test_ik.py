"""manip.ik: closed forms on the course robots, numerical IK that never claims a false success."""

import numpy as np
import pytest

from manip import Robot, ik
from manip.dh import DHJoint, DHTable
from manip.errors import ManipError, NotARotation, ShapeError, Unreachable


def same_q(table, a, b, tol=1e-7):
    d = np.asarray(a) - b
    rev = np.array([j.revolute for j in table.joints])
    d[rev] = np.remainder(d[rev] + np.pi, 2 * np.pi) - np.pi
    return np.abs(d).max() < tol


@pytest.mark.parametrize("name, n_max, count", [("puma560", 8, 1000), ("stanford", 8, 200), ("spherical", 4, 200),
                                                ("scara", 2, 200)])  # fmt: skip
def test_analytic_contains_the_configuration_and_every_solution_reproduces_the_pose(name, n_max, count):
    robot = Robot.load(name)
    table = robot.table
    rng = np.random.default_rng(7)
    for q in robot.random_q(rng, count):
        T = table.fk(q)
        sols = ik.analytic(table, T)
        assert 1 <= len(sols) <= n_max
        assert any(same_q(table, s.q, q) for s in sols)
        for s in sols:
            F = table.fk(s.q)
            if table.n == 6:
                np.testing.assert_allclose(F, T, atol=1e-10)
            else:
                np.testing.assert_allclose(F[:3, 3], T[:3, 3], atol=1e-10)
            inside = all(j.limits[0] - 1e-12 <= v <= j.limits[1] + 1e-12 for j, v in zip(table.joints, s.q))
            assert s.within_limits == inside


def test_analytic_flags_limits_and_wraps_into_them():
    puma = Robot.load("puma560").table
    q = np.radians([10, 200, -200, 20, 30, 250])  # inside the Puma's wide limits, beyond +-180
    sols = ik.analytic(puma, puma.fk(q))
    match = [s for s in sols if same_q(puma, s.q, q)]
    assert match and match[0].within_limits
    assert match[0].q[1] == pytest.approx(q[1]) and match[0].q[2] == pytest.approx(q[2])  # +-200 deg kept
    assert any(not s.within_limits for s in sols)


def test_analytic_rejects_what_it_cannot_solve():
    with pytest.raises(ManipError, match="no closed form"):
        ik.analytic(Robot.load("elbow").table.__class__((DHJoint("revolute", a=1.0, alpha=0.3),) * 3),
                    np.eye(4))  # fmt: skip
    with pytest.raises(ManipError, match="6 with a spherical wrist|no closed form"):
        ik.analytic(DHTable((DHJoint("revolute", a=1.0),) * 2), np.eye(4))
    puma = Robot.load("puma560").table
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.5]
    with pytest.raises(Unreachable, match="wrist centre"):
        ik.analytic(puma, far)


@pytest.mark.parametrize("name", ["puma560", "ur5", "panda", "stanford"])
def test_numerical_ik_success_is_verified(name):
    robot = Robot.load(name)
    rng = np.random.default_rng(11)
    for q in robot.random_q(rng, 25):
        T = robot.fk(q)
        res = ik.solve(robot, T)
        assert res.success, res.reason
        pos, rot, inside = ik.verify(robot, res.q, T)
        assert pos <= 1e-9 and rot <= 1e-9 and inside
        assert res.position_error == pytest.approx(pos) and res.reason == "converged"


def test_numerical_ik_never_claims_an_unreachable_target():
    robot = Robot.load("puma560")
    T = robot.fk(np.zeros(6))
    T[:3, 3] = [2.5, 0.0, 0.6]  # beyond the arm's reach
    res = ik.solve(robot, T, restarts=3)
    assert not res.success and res.position_error > 0.1
    assert "no solution within tolerance" in res.reason
    assert (res.q >= robot.lower).all() and (res.q <= robot.upper).all()


def test_numerical_ik_respects_joint_limits():
    robot = Robot.load("puma560")
    q = np.radians([0, 10, -30, 0, 40, 0])
    T = robot.fk(q)
    res = ik.solve(robot, T, q0=np.radians([150, 200, 30, 160, 90, 250]))
    assert res.success
    assert (res.q >= robot.lower).all() and (res.q <= robot.upper).all()


def test_masked_targets_for_robots_with_fewer_joints():
    arm = Robot.load("planar2")
    T = np.eye(4)
    T[:3, 3] = [1.2, 0.7, 0.0]
    res = ik.solve(arm, T, mask="planar")
    assert res.success
    np.testing.assert_allclose(arm.fk(res.q)[:2, 3], [1.2, 0.7], atol=1e-9)
    sph = Robot.load("spherical")
    T[:3, 3] = [0.3, -0.2, 0.9]
    res = ik.solve(sph, T, mask="position")
    assert res.success and res.position_error <= 1e-9
    res = ik.solve(sph, T)  # the full pose is not reachable by 3 joints: reported, not claimed
    assert not res.success


@pytest.mark.parametrize("name", ["puma560", "panda"])
def test_batch_matches_verification(name):
    robot = Robot.load(name)
    rng = np.random.default_rng(5)
    Ts = np.array([robot.fk(q) for q in robot.random_q(rng, 300)])
    out = ik.solve_batch(robot, Ts, progress=False)
    assert out.q.shape == (300, robot.nq) and out.success.shape == (300,)
    assert out.success_rate >= 0.99
    for k in range(0, 300, 37):
        pos, rot, inside = ik.verify(robot, out.q[k], Ts[k])
        assert (pos <= 1e-9 and rot <= 1e-9 and inside) == bool(out.success[k])
        assert out.position_error[k] == pytest.approx(pos, abs=1e-15)
    # an impossible target in the batch stays a failure
    Ts[0, :3, 3] = [5.0, 0.0, 0.0]
    out = ik.solve_batch(robot, Ts[:20], progress=False)
    assert not out.success[0] and out.success[1:].all()


def test_bad_targets():
    robot = Robot.load("puma560")
    with pytest.raises(ShapeError, match="T"):
        ik.solve(robot, np.eye(3))
    with pytest.raises(NotARotation):
        ik.solve(robot, np.diag([1.0, 1.0, -1.0, 1.0]))
    with pytest.raises(ShapeError, match="mask"):
        ik.solve(robot, np.eye(4), mask=[False] * 6)
    with pytest.raises(ShapeError, match="Ts"):
        ik.solve_batch(robot, np.eye(4))
    with pytest.raises(ShapeError, match="q0"):
        ik.solve(robot, np.eye(4), q0=[0.0])


@pytest.mark.parametrize("name", ["puma560", "ur5", "panda", "stanford", "scara", "cartesian", "cylindrical",
                                  "spherical", "planar3"])  # fmt: skip
def test_stacked_chain_matches_pinocchio(name):
    """solve_batch's stacked FK and world-aligned Jacobian (manip/ik/_chain.py) against Pinocchio's,
    configuration by configuration (independent: forwardKinematics + getFrameJacobian)."""
    import pinocchio as pin

    from manip.ik.numerical.chain import chain

    robot = Robot.load(name)
    fid = robot.frame_id(None)
    c = chain(robot.model, fid, robot.lower, robot.upper)
    assert c is not None
    Q = robot.random_q(np.random.default_rng(11), 1100)  # more than one chunk of 512
    R, p, J = c.pose_jacobian(Q)
    data = robot.model.createData()
    for k in range(0, len(Q), 7):
        pin.computeJointJacobians(robot.model, data, Q[k])
        M = pin.updateFramePlacement(robot.model, data, fid)
        J_pin = pin.getFrameJacobian(robot.model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(R[k], M.rotation, atol=1e-12)
        np.testing.assert_allclose(p[k], M.translation, atol=1e-12)
        np.testing.assert_allclose(J[k], J_pin, atol=1e-12)


def test_stacked_chain_declines_joints_it_does_not_model():
    """A continuous joint (cos, sin as its configuration: nq = 2) is not one angle."""
    import pinocchio as pin

    from manip.ik.numerical.chain import chain

    model = pin.Model()
    j = model.addJoint(0, pin.JointModelRUBZ(), pin.SE3.Identity(), "wheel")
    f = model.addFrame(pin.Frame("tip", j, 0, pin.SE3(np.eye(3), np.array([0.3, 0.0, 0.0])), pin.FrameType.OP_FRAME))
    assert chain(model, f, np.array([-1.0, -1.0]), np.array([1.0, 1.0])) is None


def test_batch_without_the_stacked_chain_agrees(monkeypatch):
    """The per-configuration Pinocchio path (for joints the chain does not model) solves the same targets."""
    import manip.ik.numerical.batch as batch

    robot = Robot.load("ur5")
    Ts = np.array([robot.fk(q) for q in robot.random_q(np.random.default_rng(3), 60)])
    fast = ik.solve_batch(robot, Ts, progress=False)
    monkeypatch.setattr(batch, "_stacked_chain", lambda *args: None)
    slow = ik.solve_batch(robot, Ts, progress=False)
    assert fast.success.all() and slow.success.all()
    np.testing.assert_array_equal(fast.iterations, slow.iterations)  # the same iterates, to round-off


def test_bad_targets_on_the_fast_path():
    robot = Robot.load("puma560")
    T = np.eye(4)
    T[0, 3] = np.nan
    with pytest.raises(ShapeError, match="T.*non-finite"):
        ik.solve(robot, T)
    T = np.eye(4)
    T[3, 0] = 0.5
    with pytest.raises(ShapeError, match="bottom row"):
        ik.solve(robot, T)
    T = np.eye(4)
    T[:3, :3] = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]  # a reflection
    with pytest.raises(NotARotation):
        ik.solve(robot, T)
    res = ik.solve(robot, robot.fk([0.2, -0.5, 0.3, 0.1, 0.4, 0.0]).tolist())  # a nested list is accepted
    assert res.success


def test_stacked_chain_on_unaligned_axes():
    """Joints about oblique axes (Rodrigues' branch of the chain), revolute and prismatic, against Pinocchio."""
    import pinocchio as pin

    from manip.ik.numerical.chain import chain

    rng = np.random.default_rng(8)
    model, fid = _oblique_chain(rng)
    lo, hi = -np.ones(model.nq), np.ones(model.nq)
    c = chain(model, fid, lo, hi)
    assert c is not None
    Q = rng.uniform(lo, hi, size=(50, model.nq))
    R, p, J = c.pose_jacobian(Q)
    data = model.createData()
    for k, q in enumerate(Q):
        pin.computeJointJacobians(model, data, q)
        M = pin.updateFramePlacement(model, data, fid)
        np.testing.assert_allclose(R[k], M.rotation, atol=1e-12)
        np.testing.assert_allclose(p[k], M.translation, atol=1e-12)
        np.testing.assert_allclose(J[k], pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED),
                                   atol=1e-12)  # fmt: skip


def test_seed_ranking_follows_the_library_it_is_given():
    """nearest_seeds ranks the library it is passed, against a float64 brute force of
    |p - p*|^2 + w (3 - trace(R^T R*)), also when the previous library was freed and the new one
    takes its memory (a cache keyed on id() once ranked the UR5's poses for the Panda)."""
    from manip.ik.numerical.seeds import nearest_seeds, seed_library

    def brute(lib, T, k):
        G = lib[1]
        d = ((G[:, :3] - T[:3, 3]) ** 2).sum(axis=1) + 0.04 * (3.0 - G[:, 3:] @ T[:3, :3].ravel())
        return set(np.argsort(d)[:k].tolist())

    T = Robot.load("puma560").fk([0.3, -0.5, 0.4, 0.2, 0.6, -0.1])
    ur5, panda = seed_library(Robot.load("ur5")), seed_library(Robot.load("panda"))
    for first, second in ((ur5, panda), (panda, ur5)):
        lib = (first[0], first[1].copy(), first[2].copy())  # held by this tuple alone
        assert set(nearest_seeds(lib, T[:3, :3], T[:3, 3], 8).tolist()) == brute(lib, T, 8)
        del lib  # its arrays are freed: the next arrays made may take their place (and id)
        lib = (second[0], second[1].copy(), second[2].copy())
        assert set(nearest_seeds(lib, T[:3, :3], T[:3, 3], 8).tolist()) == brute(lib, T, 8)


def _oblique_chain(rng):
    """A model of joints about oblique axes (revolute and prismatic) after random placements, and a tip frame."""
    import pinocchio as pin

    model, parent = pin.Model(), 0
    for i, joint in enumerate([pin.JointModelRevoluteUnaligned(*rng.normal(size=3)),
                               pin.JointModelPrismaticUnaligned(*rng.normal(size=3)),
                               pin.JointModelRevoluteUnaligned(*rng.normal(size=3)),
                               pin.JointModelRY(), pin.JointModelPX(), pin.JointModelRX()]):  # fmt: skip
        placement = pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3))
        parent = model.addJoint(parent, joint, placement, f"j{i}")
    fid = model.addFrame(pin.Frame("tip", parent, 0, pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3)),
                                   pin.FrameType.OP_FRAME))  # fmt: skip
    return model, fid


@pytest.mark.parametrize("name", ["puma560", "ur5", "panda", "stanford", "scara", "cartesian", "oblique"])
def test_compiled_kernel_chain_matches_pinocchio(name):
    """The compiled kernel's FK and world-aligned Jacobian (manip/ik/_kernel.py: axis-aligned and
    Rodrigues branches, prismatic joints) against Pinocchio's, configuration by configuration."""
    import pinocchio as pin

    from manip.ik.numerical import kernel as _kernel
    from manip.ik.numerical.chain import chain

    rng = np.random.default_rng(21)
    if name == "oblique":
        model, fid = _oblique_chain(rng)
        lo, hi = -np.ones(model.nq), np.ones(model.nq)
    else:
        robot = Robot.load(name)
        model, fid, lo, hi = robot.model, robot.frame_id(None), robot.lower, robot.upper
    c = chain(model, fid, lo, hi)
    assert c is not None
    nj, data = len(c.arrays[0]), model.createData()
    R, p, J, z, o, Rc, pc, B = (np.empty((3, 3)), np.empty(3), np.empty((6, model.nv)), np.empty((nj, 3)),
                                np.empty((nj, 3)), np.empty((3, 3)), np.empty(3), np.empty((3, 3)))  # fmt: skip
    for q in rng.uniform(lo, hi, size=(40, model.nq)):
        _kernel._fk_jacobian(q, *c.arrays, R, p, J, z, o, Rc, pc, B)
        pin.computeJointJacobians(model, data, q)
        M = pin.updateFramePlacement(model, data, fid)
        np.testing.assert_allclose(R, M.rotation, atol=1e-12)
        np.testing.assert_allclose(p, M.translation, atol=1e-12)
        np.testing.assert_allclose(J, pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED),
                                   atol=1e-12)  # fmt: skip


@pytest.mark.parametrize("name", ["puma560", "panda"])
def test_compiled_kernel_and_numpy_path_solve_alike(name, monkeypatch):
    """The same 400 targets through the compiled kernel and through the stacked numpy loop (forced
    by KERNEL_TARGETS): both verified by Pinocchio's FK, the same success, the first attempts taking
    the same iterations (the same LM, to round-off), and the kernel deterministic for a seed."""
    import manip.ik.numerical.batch as batch

    robot = Robot.load(name)
    Ts = np.array([robot.fk(q) for q in robot.random_q(np.random.default_rng(17), 400)])
    Ts[0, :3, 3] = [5.0, 0.0, 0.0]  # out of reach: a failure on both paths
    monkeypatch.setattr(batch, "KERNEL_TARGETS", 1)
    fast = ik.solve_batch(robot, Ts, progress=False, restarts=20)
    again = ik.solve_batch(robot, Ts, progress=False, restarts=20)
    monkeypatch.setattr(batch, "KERNEL_TARGETS", 10**9)
    slow = ik.solve_batch(robot, Ts, progress=False, restarts=20)
    np.testing.assert_array_equal(fast.q, again.q)
    assert not fast.success[0] and not slow.success[0]
    assert fast.success[1:].mean() >= 0.99 and slow.success[1:].mean() >= 0.99
    for k in range(0, 400, 23):
        pos, rot, inside = ik.verify(robot, fast.q[k], Ts[k])
        assert (pos <= 1e-9 and rot <= 1e-9 and inside) == bool(fast.success[k])
    quick = (fast.iterations <= 12) & (slow.iterations <= 12)  # (a stall ends an attempt after 4 to 8)
    assert quick.mean() > 0.5 and (fast.iterations[quick] == slow.iterations[quick]).mean() >= 0.98


def test_compiled_kernel_with_a_start_a_mask_and_a_prismatic_joint(monkeypatch):
    """The kernel from a given q0 (no library) and with a position-only mask (rows), on the Stanford
    arm (a prismatic joint) and on the spherical arm (3 joints, the tool point only)."""
    import manip.ik.numerical.batch as batch

    monkeypatch.setattr(batch, "KERNEL_TARGETS", 1)
    robot = Robot.load("stanford")
    Q = robot.random_q(np.random.default_rng(4), 60)
    Ts = np.array([robot.fk(q) for q in Q])
    start = np.clip(Q + 0.05, robot.lower, robot.upper)
    out = ik.solve_batch(robot, Ts, q0=start, progress=False)
    assert out.success.all()
    assert np.abs(out.q - Q).max() < 0.5  # from nearby starts, the nearby solutions
    sph = Robot.load("spherical")
    Ts = np.array([sph.fk(q) for q in sph.random_q(np.random.default_rng(4), 60)])
    out = ik.solve_batch(sph, Ts, mask="position", progress=False)
    assert out.success.all() and (out.position_error <= 1e-9).all()


def test_compiled_ranking_equals_nearest_seeds():
    """The kernel's library ranking (for restarts) gives the same 16 nearest poses as nearest_seeds."""
    from manip.ik.numerical import kernel as _kernel
    from manip.ik.numerical.seeds import nearest_seeds, seed_features, seed_library, seed_matrix

    robot = Robot.load("panda")
    lib = seed_library(robot)
    Ts = np.array([robot.fk(q) for q in robot.random_q(np.random.default_rng(9), 200)])
    R, p = Ts[:, :3, :3].copy(), Ts[:, :3, 3].copy()
    out = np.empty((200, 16), dtype=np.int64)
    _kernel.nearest(seed_matrix(lib), seed_features(R, p), out)
    ref = nearest_seeds(lib, R, p, 16)
    assert all(set(a) == set(b) for a, b in zip(out.tolist(), ref.tolist()))
    assert (out == ref).mean() > 0.99  # the same order but for float32 ties


def test_full_turn_joints_wrap_instead_of_stopping():
    """A joint whose limits span a full turn re-enters them a turn away (the pose is the same)."""
    from manip.ik.numerical.limits import full_turns, wrap_turns

    ur5, puma, panda = Robot.load("ur5"), Robot.load("puma560"), Robot.load("panda")
    assert full_turns(ur5).sum() == 6 and not full_turns(panda).any()
    assert full_turns(puma).tolist() == [False, False, False, False, False, True]  # the wrist's +-266 deg
    lo, hi = ur5.lower, ur5.upper
    q = np.array([hi[0] + 0.3, lo[1] - 0.2, 0.1, 0.0, 0.0, 0.0])
    w = q.copy()
    wrap_turns(w, full_turns(ur5), lo, hi)
    np.testing.assert_allclose(w[:2], [hi[0] + 0.3 - 2 * np.pi, lo[1] - 0.2 + 2 * np.pi])
    assert ((w >= lo) & (w <= hi)).all()
    np.testing.assert_allclose(ur5.fk(w), ur5.fk(q), atol=1e-12)


def test_analytic_float_path_equals_the_general_path(monkeypatch):
    """ik.analytic's plain-float PUMA path (with its own DH product and verification) gives the same
    branches, joint values and limit flags as the general numpy path, on a table with a base and a
    tool, over 100 random configurations."""
    import dataclasses
    import importlib

    from manip.spatial import rotx, rotz, transform

    analytic = importlib.import_module("manip.ik.closed_form.general")
    puma = Robot.load("puma560").table
    table = dataclasses.replace(puma, base=transform(rotz(0.3) @ rotx(0.2), [0.1, -0.2, 0.5]),
                                tool=transform(rotx(0.4), [0.0, 0.02, 0.1]))  # fmt: skip
    rng = np.random.default_rng(12)
    Ts = [table.fk(q) for q in rng.uniform(-2.5, 2.5, size=(100, 6))]
    fast = [ik.analytic(table, T) for T in Ts]
    monkeypatch.setattr(analytic, "rrr_floats", lambda *args: None)
    for T, quick in zip(Ts, fast):
        slow = ik.analytic(table, T)
        assert sorted(s.branch for s in quick) == sorted(s.branch for s in slow) and len(slow) >= 2
        for a, b in zip(sorted(quick, key=lambda s: s.branch), sorted(slow, key=lambda s: s.branch)):
            assert a.within_limits == b.within_limits and not a.q.flags.writeable
            np.testing.assert_allclose(a.q, b.q, atol=1e-10)
            assert a.position_error <= 1e-9 and a.rotation_error <= 1e-9
