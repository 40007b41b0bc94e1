"""Every IK entry point checks its target by one rule and measures its error against the target as
given (issue 26, "ik.analytic trusts its target").

Entry points: ik.solve, ik.verify, ik.solve_batch (numpy path, compiled kernel, on a cluster),
ik.analytic (the PUMA's float path and the Stanford arm's general path), ik.analytic_batch, and the
callers that pass a pose on to IK (planning.plan's goal pose, trajectory.cartesian_line). Bad
targets: scaled, sheared, a reflection, a float32 array, R slightly off a rotation (inside and outside
the tolerance asked for), NaN, inf, a bottom row that is not [0 0 0 1], each as a 4x4 array, a
``pin.SE3`` and a nested list. The reference for every accepted target is raw Pinocchio's FK of the
answer against the matrix as given (its spectral distance, and the angle to its nearest rotation by
scipy's polar decomposition), never manip's own check.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.linalg import polar
from scipy.spatial.transform import Rotation

from manip import Robot, ik, planning, trajectory
from manip.collision import Scene
from manip.errors import NotARotation, ShapeError
from manip.ik.numerical import batch as _batch
from tests.support.guard import within
from tests.support.limited import limited

Q_REF = np.array([0.3, -0.4, 0.5, 0.2, 0.6, -0.3])  # a generic PUMA configuration (every R entry irrational)


@pytest.fixture(scope="module")
def puma():
    return Robot.load("puma560")


@pytest.fixture(scope="module")
def stanford():
    return Robot.load("stanford")


def _off(R: np.ndarray, eps: float) -> np.ndarray:
    """R (I + S): a symmetric stretch whose singular values are 1 + eps, 1 - eps, 1 (distance eps)."""
    return R @ (np.eye(3) + np.diag([eps, -eps, 0.0]))


def _bad(T: np.ndarray) -> dict[str, tuple[np.ndarray, type]]:
    """The bad targets made from the pose T, each with the error class every entry point raises."""
    R = T[:3, :3]
    shear = np.eye(3)
    shear[0, 1] = 0.1
    out = {}
    for name, M in {
        "scaled": 2.0 * R,
        "sheared": R @ shear,
        "reflection": R @ np.diag([1.0, 1.0, -1.0]),
        "off 1e-3": _off(R, 1e-3),
        "off 1e-7": _off(R, 1e-7),  # within the 1e-6 of "a rotation", not within rot_tol = 1e-9
    }.items():
        B = T.copy()
        B[:3, :3] = M
        out[name] = (B, NotARotation)
    out["float32"] = (T.astype(np.float32), NotARotation)  # its rounding (~3e-8) is more than 1e-9
    for name, (i, j, v) in {"nan": (0, 1, np.nan), "inf": (1, 3, np.inf), "bottom row": (3, 0, 0.5)}.items():
        B = T.copy()
        B[i, j] = v
        out[name] = (B, ShapeError)
    return out


def _entry_points(puma, stanford, monkeypatch):
    """name -> call(T) for one target T, every IK entry point (the batch ones given T[None])."""

    def kernel(T):
        monkeypatch.setattr(_batch, "KERNEL_TARGETS", 1)
        try:
            return ik.solve_batch(puma, np.asarray(T)[None], progress=False)
        finally:
            monkeypatch.setattr(_batch, "KERNEL_TARGETS", 2000)

    scene = Scene(puma, samples=0)
    return {
        "ik.solve": lambda T: ik.solve(puma, T),
        "ik.verify": lambda T: ik.verify(puma, Q_REF, T),
        "ik.solve_batch": lambda T: ik.solve_batch(puma, np.asarray(T)[None], progress=False),
        "ik.solve_batch kernel": kernel,
        "ik.solve_batch cluster": lambda T: ik.solve_batch(puma, np.asarray(T)[None], client="local"),
        "ik.analytic": lambda T: ik.analytic(puma.table, T),
        "ik.analytic general": lambda T: ik.analytic(stanford.table, T),
        "ik.analytic_batch": lambda T: ik.analytic_batch(puma.table, np.asarray(T)[None]),
        "planning.plan": lambda T: planning.plan(puma, scene, Q_REF, T, time_limit=0.1),
        "trajectory.cartesian_line": lambda T: trajectory.cartesian_line(puma, puma.fk(Q_REF), T, 1.0, n=2),
    }


def test_every_entry_point_refuses_every_bad_target(puma, stanford, monkeypatch):
    """Each bad target, to each entry point, raises its error class naming the target (never [] or a
    false success, and never a cluster started: the batch refuses before any chunk runs)."""
    T = puma.fk(Q_REF)
    Ts = _bad(T)
    Ts_stanford = _bad(stanford.fk(np.array([0.3, -0.4, 0.5, 0.2, 0.6, -0.3])))
    for name, call in _entry_points(puma, stanford, monkeypatch).items():
        for fault, (B, error) in (Ts_stanford if "general" in name else Ts).items():
            if name == "ik.verify" and fault in ("float32", "off 1e-7"):  # no rot_tol to honour: measured
                rot = call(B)[1]
                assert rot >= _reference(puma, Q_REF, B[:3, :3].astype(float))[0] - 1e-15 and rot > 1e-8
                continue
            with pytest.raises(error) as info:
                within(120, lambda call=call, B=B: call(B))  # a hang guard
            argument = info.value.argument
            assert argument.startswith(("T", "goal")), (name, fault, argument)
            if fault == "float32":
                assert "float32" in str(info.value), str(info.value)
            if fault == "reflection":
                assert "reflection" in str(info.value)


def test_a_pin_se3_and_a_nested_list_are_checked_alike(puma):
    T = puma.fk(Q_REF)
    B = T.copy()
    B[:3, :3] *= 2.0
    for given in (pin.SE3(B[:3, :3], B[:3, 3]), B.tolist()):
        with pytest.raises(NotARotation):
            ik.solve(puma, given)
        with pytest.raises(NotARotation):
            ik.analytic(puma.table, given)
    with pytest.raises(NotARotation, match=r"Ts\[1\]"):
        ik.solve_batch(puma, [pin.SE3(T), pin.SE3(B[:3, :3], B[:3, 3])], progress=False)
    assert ik.solve_batch(puma, [pin.SE3(T), T], progress=False).success.all()


def _reference(robot: Robot, q: np.ndarray, M: np.ndarray) -> tuple[float, float]:
    """(||R(q) - M||_2, angle from R(q) to M's nearest rotation) by raw Pinocchio and scipy."""
    model, data = robot.model, robot.data
    pin.forwardKinematics(model, data, q)
    R = pin.updateFramePlacement(model, data, model.getFrameId(robot.ee)).rotation
    U = polar(M)[0]
    return float(np.linalg.norm(R - M, 2)), float(Rotation.from_matrix(R.T @ U).magnitude())


def _answers(puma, stanford, monkeypatch, T, rot_tol):
    """(robot, [(q, rotation_error, success)]) of every solving entry point for the target T."""
    monkeypatch.setattr(_batch, "KERNEL_TARGETS", 2000)
    one = ik.solve(puma, T, rot_tol=rot_tol)
    numpy_path = ik.solve_batch(puma, T[None], rot_tol=rot_tol, progress=False)
    monkeypatch.setattr(_batch, "KERNEL_TARGETS", 1)
    compiled = ik.solve_batch(puma, T[None], rot_tol=rot_tol, progress=False)
    monkeypatch.setattr(_batch, "KERNEL_TARGETS", 2000)
    closed = ik.analytic(puma.table, T, tol=rot_tol)
    closed_batch = ik.analytic_batch(puma.table, T[None], tol=rot_tol)
    rows = [(one.q, one.rotation_error, one.success)]
    rows += [(r.q[0], r.rotation_error[0], r.success[0]) for r in (numpy_path, compiled)]
    rows += [(s.q, s.rotation_error, True) for s in closed]
    valid = closed_batch.valid[0]
    rows += [(q, e, True) for q, e in zip(closed_batch.q[0][valid], closed_batch.rotation_error[0][valid])]
    assert len(closed) == valid.sum() == 8
    return rows


@pytest.mark.parametrize(
    "eps, rot_tol",
    [(2e-10, 1e-9), (1e-7, 1e-6), (4e-7, 1e-6), (0.0, 1e-9)],
    ids=["off 2e-10 at 1e-9", "off 1e-7 at 1e-6", "off 4e-7 at 1e-6", "exact"],
)
def test_a_target_slightly_off_within_the_tolerance_is_measured_as_given(puma, stanford, monkeypatch, eps, rot_tol):
    """R off a rotation by eps <= rot_tol: solved, and every reported rotation error is at least the
    FK's distance from the matrix as given and from its nearest rotation (raw Pinocchio, scipy), and
    at least eps; a success is within rot_tol of both."""
    T = puma.fk(Q_REF)
    T[:3, :3] = _off(T[:3, :3], eps)
    for q, reported, success in _answers(puma, stanford, monkeypatch, T, rot_tol):
        to_given, to_nearest = _reference(puma, q, T[:3, :3])
        assert reported >= to_given - 1e-15 and reported >= to_nearest - 1e-15
        assert reported >= eps * (1 - 1e-6)
        assert success and max(to_given, to_nearest) <= rot_tol
    if eps:  # the same target at a tighter tolerance than its distance: refused, naming both
        with pytest.raises(NotARotation, match="rot_tol = "):
            ik.solve(puma, T, rot_tol=eps / 2)
        with pytest.raises(NotARotation, match="tol = "):
            ik.analytic(puma.table, T, tol=eps / 2)


def test_the_issue_cases(puma):
    """The issue's cases: a 2x scaled R gave 8 'verified' solutions; an R 1e-6 off was solved to
    2.5e-7 rad while reporting success at rot_tol = 1e-9; a float32 target gave []."""
    T = puma.fk(Q_REF)
    S = T.copy()
    S[:3, :3] *= 2.0
    with pytest.raises(NotARotation, match="1 from the nearest rotation"):
        ik.analytic(puma.table, S)
    off = T.copy()
    off[:3, :3] = _off(T[:3, :3], 5e-7)
    with pytest.raises(NotARotation):
        ik.solve(puma, off, rot_tol=1e-9)
    res = ik.solve(puma, off, rot_tol=1e-6)
    to_given, to_nearest = _reference(puma, res.q, off[:3, :3])
    assert res.success and res.rotation_error >= max(to_given, to_nearest, 5e-7) - 1e-15
    f32 = T.astype(np.float32)
    with pytest.raises(NotARotation, match="float32"):
        ik.analytic(puma.table, f32)
    sols = ik.analytic(puma.table, f32, tol=1e-5)  # a float32 target at a tolerance it can honour
    assert len(sols) == 8
    for s in sols:
        assert s.rotation_error >= _reference(puma, s.q, f32[:3, :3].astype(float))[0] - 1e-15


def test_position_tasks_do_not_need_the_rotation_to_the_tolerance(puma):
    """A task without rotation rows takes an R off by 1e-7 (no rot_tol to honour), still refuses
    one that is no rotation, and ik.verify reports the error against the matrix as given."""
    T = puma.fk(Q_REF)
    T[:3, :3] = _off(T[:3, :3], 1e-7)
    assert ik.solve(puma, T, task="position").success
    assert ik.solve_batch(puma, T[None], task="position", progress=False).success.all()
    pos, rot, inside = ik.verify(puma, Q_REF, T)
    assert pos < 1e-12 and rot >= _reference(puma, Q_REF, T[:3, :3])[0] - 1e-15 and rot >= 1e-7
    T[:3, :3] *= 2.0
    with pytest.raises(NotARotation):
        ik.solve(puma, T, task="position")


def test_the_check_is_one_function():
    """Every entry point calls manip.ik.targets (no second, looser copy of the rule)."""
    import inspect

    from manip.ik.closed_form import batch, general
    from manip.ik.numerical import batch as nbatch
    from manip.ik.numerical import scalar

    for module in (general, batch, nbatch, scalar):
        source = inspect.getsource(module)
        assert "check_target" in source and "_checks.pose(" not in source and "NotARotation(" not in source


def test_a_huge_batch_with_one_bad_target_is_refused_within_bounds():
    """200,000 targets, the last scaled by 2 (and another batch in float32): refused by name, under a
    memory limit and a timeout, with a message of bounded length."""
    out = limited(
        """
        import numpy as np
        from manip import Robot, ik
        from manip.errors import NotARotation
        puma = Robot.load("puma560")
        Ts = np.tile(puma.fk(puma.neutral()), (200_000, 1, 1))
        Ts[-1, :3, :3] *= 2.0
        for call in (lambda: ik.solve_batch(puma, Ts, progress=False), lambda: ik.analytic_batch(puma.table, Ts)):
            try:
                call()
            except NotARotation as e:
                print(e.argument, len(str(e)))
        R = np.linalg.qr(np.random.default_rng(0).standard_normal((3, 3)))[0]
        Ts[:, :3, :3] = R * np.sign(np.linalg.det(R))
        try:
            ik.solve_batch(puma, Ts.astype(np.float32), progress=False)
        except NotARotation as e:
            print(e.argument, "float32" in str(e))
        """,
        timeout=300,
    )
    rows = [line.rsplit(" ", 1) for line in out.splitlines()]
    assert [r[0] for r in rows] == ["Ts[199999][:3, :3]"] * 2 + ["Ts[0][:3, :3]"]
    assert all(int(r[1]) < 400 for r in rows[:2]) and rows[2][1] == "True"
