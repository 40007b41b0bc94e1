"""manip.ik: closed forms on the course robots, numerical IK that never claims a false success."""

import numpy as np
import pytest

from manip import Robot, ik, urdf
from manip.dh import DHJoint, DHTable
from manip.errors import ManipError, NotARotation, ShapeError, Unreachable


def same_q(table, a, b, tol=1e-7):
    d = np.asarray(a) - b
    rev = np.array([j.revolute for j in table.joints])
    d[rev] = np.remainder(d[rev] + np.pi, 2 * np.pi) - np.pi
    return np.abs(d).max() < tol


@pytest.mark.parametrize(
    "name, n_max, count", [("puma560", 8, 1000), ("stanford", 8, 200), ("spherical", 4, 200), ("scara", 2, 200)]
)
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
        ik.analytic(Robot.load("elbow").table.__class__((DHJoint("revolute", a=1.0, alpha=0.3),) * 3), np.eye(4))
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
    res = ik.solve(arm, T, task="planar-position")
    assert res.success
    np.testing.assert_allclose(arm.fk(res.q)[:2, 3], [1.2, 0.7], atol=1e-9)
    sph = Robot.load("spherical")
    T[:3, 3] = [0.3, -0.2, 0.9]
    res = ik.solve(sph, T, task="position")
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
    with pytest.raises(ShapeError, match="task"):
        ik.solve(robot, np.eye(4), task=[False] * 6)
    with pytest.raises(ShapeError, match="Ts"):
        ik.solve_batch(robot, np.eye(4))
    with pytest.raises(ShapeError, match="q0"):
        ik.solve(robot, np.eye(4), q0=[0.0])


@pytest.mark.parametrize(
    "name", ["puma560", "ur5", "panda", "stanford", "scara", "cartesian", "cylindrical", "spherical", "planar3"]
)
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
        np.testing.assert_allclose(
            J[k], pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED), atol=1e-12
        )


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
    for i, joint in enumerate(
        [
            pin.JointModelRevoluteUnaligned(*rng.normal(size=3)),
            pin.JointModelPrismaticUnaligned(*rng.normal(size=3)),
            pin.JointModelRevoluteUnaligned(*rng.normal(size=3)),
            pin.JointModelRY(),
            pin.JointModelPX(),
            pin.JointModelRX(),
        ]
    ):
        placement = pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3))
        parent = model.addJoint(parent, joint, placement, f"j{i}")
    fid = model.addFrame(
        pin.Frame("tip", parent, 0, pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3)), pin.FrameType.OP_FRAME)
    )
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
    kinds, aligned, iqs, cols, RM, pM, axes, RF, pF = c.arrays
    R, p, J, z, o = np.empty((3, 3)), np.empty(3), np.empty((6, nj)), np.empty((nj, 3)), np.empty((nj, 3))
    for q in rng.uniform(lo, hi, size=(40, model.nq)):
        _kernel._fk(q, kinds, aligned, iqs, RM, pM, axes, RF, pF, R, p, z, o)
        _kernel._jacobian(kinds, p, z, o, J)  # column k: the chain's joint k (v index cols[k])
        pin.computeJointJacobians(model, data, q)
        M = pin.updateFramePlacement(model, data, fid)
        np.testing.assert_allclose(R, M.rotation, atol=1e-12)
        np.testing.assert_allclose(p, M.translation, atol=1e-12)
        ref = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(J, ref[:, cols], atol=1e-12)
        assert not np.delete(ref, cols, axis=1).any()  # the joints off the chain do not move the frame


@pytest.mark.parametrize("name", ["puma560", "panda"])
def test_compiled_kernel_and_numpy_path_solve_alike(name, monkeypatch):
    """The same 400 targets through the compiled kernel and through the stacked numpy loop (forced
    by KERNEL_TARGETS): both verified by Pinocchio's FK, the same success, the kernel deterministic
    for a seed; and from the same starts (q0 per target: the kernel's path has a seed library of its
    own, manip.ik.numerical.seeds.grid_library) the first attempts take the same iterations (the
    same LM, to round-off)."""
    import manip.ik.numerical.batch as batch

    robot = Robot.load(name)
    Q = robot.random_q(np.random.default_rng(17), 400)
    Ts = np.array([robot.fk(q) for q in Q])
    Ts[0, :3, 3] = [5.0, 0.0, 0.0]  # out of reach: a failure on both paths
    q0 = np.clip(Q + np.random.default_rng(18).normal(0.0, 0.3, Q.shape), robot.lower, robot.upper)
    monkeypatch.setattr(batch, "KERNEL_TARGETS", 1)
    fast = ik.solve_batch(robot, Ts, progress=False, restarts=20)
    again = ik.solve_batch(robot, Ts, progress=False, restarts=20)
    fast_q0 = ik.solve_batch(robot, Ts, q0, progress=False, restarts=20)
    monkeypatch.setattr(batch, "KERNEL_TARGETS", 10**9)
    slow = ik.solve_batch(robot, Ts, progress=False, restarts=20)
    slow_q0 = ik.solve_batch(robot, Ts, q0, progress=False, restarts=20)
    np.testing.assert_array_equal(fast.q, again.q)
    assert not fast.success[0] and not slow.success[0]
    assert fast.success[1:].mean() >= 0.99 and slow.success[1:].mean() >= 0.99
    for k in range(0, 400, 23):
        pos, rot, inside = ik.verify(robot, fast.q[k], Ts[k])
        assert (pos <= 1e-9 and rot <= 1e-9 and inside) == bool(fast.success[k])
    quick = (fast_q0.iterations <= 12) & (slow_q0.iterations <= 12)  # (a stall ends an attempt after 4 to 8)
    assert quick.mean() > 0.5 and (fast_q0.iterations[quick] == slow_q0.iterations[quick]).mean() >= 0.98


def test_compiled_kernel_with_a_start_a_task_and_a_prismatic_joint(monkeypatch):
    """The kernel from a given q0 (no library) and with a position-only task (rows), on the Stanford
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
    out = ik.solve_batch(sph, Ts, task="position", progress=False)
    assert out.success.all() and (out.position_error <= 1e-9).all()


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
    table = dataclasses.replace(
        puma, base=transform(rotz(0.3) @ rotx(0.2), [0.1, -0.2, 0.5]), tool=transform(rotx(0.4), [0.0, 0.02, 0.1])
    )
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


def test_ik_caches_belong_to_ik_and_go_with_their_robot():
    """What numerical IK keeps per robot (bounds, full turns, seed libraries, chains, views) lives in
    ik's own weak table, not on the Robot: a robot, and the view robot of its chain, are still
    garbage-collected after solving, taking their entries with them."""
    import gc
    import weakref

    from manip.ik.numerical import cache

    gc.collect()
    before = len(cache._CACHES)
    robot = Robot.load("puma560")
    T = robot.fk([0.1, 0.7, -2.0, 0.3, 0.5, -0.2])
    assert ik.solve(robot, T).success and ik.solve_batch(robot, np.array([T] * 30), progress=False).success.all()
    entry = cache.cache_of(robot)
    assert entry.limits is not None and entry.turns is not None and entry.seeds and entry.chains
    assert not hasattr(robot, "caches") and not any("cache" in k for k in vars(robot))
    wheel = Robot(_continuous_arm_model(), ee="tip")  # solved through a view: a second robot, cached too
    assert ik.solve(wheel, wheel.fk(wheel.random_q(3)), task="position").success
    (view,) = cache.cache_of(wheel).views.values()
    alive = [weakref.ref(robot), weakref.ref(wheel), weakref.ref(view.robot)]
    assert len(cache._CACHES) == before + 3
    del robot, wheel, entry, view
    gc.collect()
    assert [r() for r in alive] == [None, None, None]
    assert len(cache._CACHES) == before


def test_a_pickled_or_rebuilt_robot_solves_alike():
    """A pickled robot carries no IK cache (the copy computes its own, on first use), and it, like
    the robot a worker rebuilds from the spec, solves to the same result."""
    import pickle

    from manip.ik.numerical import cache

    robot = Robot.load("puma560")
    Ts = np.array([robot.fk(q) for q in robot.random_q(np.random.default_rng(1), 40)])
    ref = ik.solve(robot, Ts[0])
    batch = ik.solve_batch(robot, Ts, progress=False)
    copy = pickle.loads(pickle.dumps(robot))
    rebuilt = robot.spec().build()
    for other in (copy, rebuilt):
        assert other is not robot and cache._CACHES.get(other) is None
        res = ik.solve(other, Ts[0])
        np.testing.assert_array_equal(res.q, ref.q)
        assert res.iterations == ref.iterations
        again = ik.solve_batch(other, Ts, progress=False)
        np.testing.assert_array_equal(again.q, batch.q)
        np.testing.assert_array_equal(again.iterations, batch.iterations)


def test_ik_options_are_validated_once_and_passed_as_one():
    """IKOptions: frozen, validated when made (the same errors as the keywords), the task kept as its
    rows; solve and solve_batch take it as options= with the same results as the keywords, and refuse
    both at once."""
    import dataclasses
    import pickle

    from manip.errors import ArgumentError, ArgumentTypeError

    opts = ik.IKOptions(task=[1, 1, 1, 0, 0, 0], restarts=5, tol=1e-8)
    assert opts.task == (0, 1, 2) and opts.rows.tolist() == [0, 1, 2] and not opts.rows.flags.writeable
    assert opts == ik.IKOptions(task=(0, 1, 2), restarts=5, tol=1e-8) and hash(opts) == hash(
        pickle.loads(pickle.dumps(opts))
    )
    assert ik.IKOptions(task="planar").rows.tolist() == [0, 1, 5] and ik.IKOptions().full
    with pytest.raises(dataclasses.FrozenInstanceError):
        opts.tol = 1.0  # type: ignore[misc]
    bad_options = dict(tol=-1.0, rot_tol="x", max_iter=0, restarts=1.5, task="sideways")
    for argument, bad in [*bad_options.items(), ("task", [7])]:
        with pytest.raises(ManipError) as info:
            ik.IKOptions(**{argument: bad})
        assert info.value.argument == argument
    robot = Robot.load("puma560")
    Ts = np.array([robot.fk(q) for q in robot.random_q(np.random.default_rng(2), 30)])
    a, b = ik.solve(robot, Ts[0], options=opts), ik.solve(robot, Ts[0], task=[1, 1, 1, 0, 0, 0], restarts=5, tol=1e-8)
    np.testing.assert_array_equal(a.q, b.q)
    assert a.iterations == b.iterations and a.success and a.rotation_error == 0.0
    A = ik.solve_batch(robot, Ts, options=opts, progress=False)
    B = ik.solve_batch(robot, Ts, task=[1, 1, 1, 0, 0, 0], restarts=5, tol=1e-8, progress=False)
    np.testing.assert_array_equal(A.q, B.q)
    np.testing.assert_array_equal(A.iterations, B.iterations)
    with pytest.raises(ArgumentError, match="not both"):
        ik.solve(robot, Ts[0], options=opts, restarts=3)
    with pytest.raises(ArgumentError, match="not both"):
        ik.solve_batch(robot, Ts, options=opts, task="position")
    with pytest.raises(ArgumentTypeError, match="options"):
        ik.solve(robot, Ts[0], options={"tol": 1e-9})


def test_the_deprecated_mask_still_works_and_warns():
    """mask= is the old spelling of task=, with its old words (mask="planar" meant x, y: the task
    "planar-position"): it warns, and solves as task= does; both at once are refused."""
    from manip.errors import ArgumentError

    arm = Robot.load("planar2")
    T = np.eye(4)
    T[:3, 3] = [1.2, 0.7, 0.0]
    with pytest.warns(DeprecationWarning, match="mask= is deprecated; use task="):
        old = ik.solve(arm, T, mask="planar")
    new = ik.solve(arm, T, task="planar-position")
    assert old.success and np.array_equal(old.q, new.q) and old.iterations == new.iterations
    with pytest.warns(DeprecationWarning):
        batch = ik.solve_batch(arm, np.array([T] * 3), mask=[1, 1, 0, 0, 0, 0], progress=False)
    np.testing.assert_array_equal(batch.q, ik.solve_batch(arm, np.array([T] * 3), task=[0, 1], progress=False).q)
    with pytest.warns(DeprecationWarning):
        assert ik.verify(arm, new.q, T, mask="planar") == ik.verify(arm, new.q, T, task="planar-position")
    with pytest.raises(ArgumentError, match="not both"):
        ik.solve(arm, T, task="planar-position", mask="planar")


def test_one_target_check_for_solve_and_solve_batch():
    """solve and solve_batch check their targets with one validator: the same error class for the
    same fault, naming T (solve) or Ts and the target (solve_batch)."""
    import pinocchio as pin

    robot = Robot.load("puma560")
    good = robot.fk(np.full(6, 0.3))
    assert ik.solve(robot, pin.SE3(good)).success  # a pin.SE3 is a pose
    faults = {"non-finite": (0, 3, np.nan), "bottom row": (3, 1, 0.5), "not a rotation": (0, 0, 1.5)}
    for fault, (i, j, value) in faults.items():
        T = good.copy()
        T[i, j] = value
        error = NotARotation if fault == "not a rotation" else ShapeError
        with pytest.raises(error) as one:
            ik.solve(robot, T)
        with pytest.raises(error) as many:
            ik.solve_batch(robot, np.array([good, T]), progress=False)
        assert one.value.argument.startswith("T") and not one.value.argument.startswith("Ts")
        assert many.value.argument.startswith("Ts"), fault
        assert fault != "not a rotation" or many.value.argument == "Ts[1][:3, :3]"
    reflection = good.copy()
    reflection[:3, 0] *= -1.0
    with pytest.raises(NotARotation):
        ik.solve(robot, reflection)
    with pytest.raises(NotARotation):
        ik.solve_batch(robot, reflection[None])


def _continuous_arm_model():
    """A model of four continuous joints about unaligned and aligned axes (Pinocchio's
    RevoluteUnboundedUnaligned and RUBZ), with a tip frame: nq = 8, nv = 4."""
    joint = (
        '<joint name="j{k}" type="continuous"><parent link="l{k}"/><child link="l{n}"/><origin xyz="{x} 0 0.1"/>'
        '<axis xyz="{axis}"/><limit effort="1" velocity="1"/></joint><link name="l{n}"><inertial><mass value="1"/>'
        '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
    )
    axes = ["0 0 1", "0 0.6 0.8", "1 0 0", "0 -0.8 0.6"]
    body = "".join(joint.format(k=k, n=k + 1, x=0.3 if k else 0.0, axis=a) for k, a in enumerate(axes))
    tip = (
        '<link name="tip"/><joint name="t" type="fixed"><parent link="l4"/><child link="tip"/><origin xyz="0.25 0 0"/>'
    )
    xml = f'<robot name="wheels"><link name="l0"/>{body}{tip}</joint></robot>'
    return urdf.load(xml)


def test_continuous_joints_about_any_axis_are_one_kind():
    """Continuous joints are one kind in the joint table, about a coordinate axis or not: random_q
    samples both on the circle, and numerical IK solves through both (its view makes each a revolute
    joint about the same axis, limits [-pi, pi])."""
    from manip.urdf.joints import JointKind, joint_kind

    model = _continuous_arm_model()
    kinds = [joint_kind(j) for j in model.joints[1:]]
    names = [j.shortname() for j in model.joints[1:]]
    assert set(kinds) == {JointKind.CONTINUOUS} and "JointModelRevoluteUnboundedUnaligned" in names
    robot = Robot(model, ee="tip")
    Q = robot.random_q(np.random.default_rng(0), 50)
    np.testing.assert_allclose(np.hypot(Q[:, 0::2], Q[:, 1::2]), 1.0, atol=1e-12)
    for q in Q[:10]:
        T = robot.fk(q)
        res = ik.solve(robot, T, task="position")
        assert res.success and np.abs(robot.fk(res.q)[:3, 3] - T[:3, 3]).max() < 1e-9
    assert ik.solve_batch(robot, np.array([robot.fk(q) for q in Q]), task="position", progress=False).success.all()
