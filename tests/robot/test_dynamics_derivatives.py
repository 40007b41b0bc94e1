"""Dynamics derivatives (manip.robot.derivatives) against central finite differences of manip's own
inverse and forward dynamics, on the Puma 560 (motor data: rotors, viscous and Coulomb friction), the
Panda and the Stanford arm (a prismatic joint) with motor data added.

The finite-difference step: a central difference of f with step h errs by h^2 |f'''| / 6 (truncation)
plus about eps |f| / h (rounding, eps = 2.2e-16). With h = 1e-6 and |f| <= ~1e3 (torques [N m],
accelerations [rad/s^2] of these arms at the states drawn), the rounding term is ~2e-7 and the
truncation ~1e-12 |f'''|: the tolerance 1e-6 (1 + max |D|) covers both with a margin of a few, and is
still 1e-6 of the derivatives' own size (an error in one term, e.g. a missing viscous G^2 B, is
0.2 - 10 in these units). The states keep |v| >= 0.2 so that no difference crosses v = 0, where the
Coulomb friction jumps.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.dh.table import DHTable, Motor
from manip.errors import MimicWarning, ShapeError

H = 1e-6


def stanford_with_motors() -> Robot:
    """The Stanford arm (RRP + wrist) with motor data on every joint, the prismatic one included."""
    table = DHTable.load("urdf/stanford.dh.yaml")
    motors = [
        Motor(inertia=2e-4, gear=60.0, viscous=1.2e-3, coulomb=(0.2, -0.25)),
        Motor(inertia=2e-4, gear=80.0, viscous=1.0e-3, coulomb=(0.15, -0.15)),
        Motor(inertia=5e-5, gear=500.0, viscous=4.0e-5, coulomb=(0.05, -0.04)),  # a ball screw: N, N s/m
        Motor(inertia=3e-5, gear=50.0, viscous=3e-5, coulomb=(0.02, -0.02)),
        Motor(inertia=3e-5, gear=50.0, viscous=3e-5, coulomb=(0.02, -0.03)),
        Motor(inertia=3e-5, gear=40.0, viscous=3e-5, coulomb=(0.01, -0.01)),
    ]
    joints = tuple(dataclasses.replace(j, motor=m) for j, m in zip(table.joints, motors))
    return Robot.from_dh(dataclasses.replace(table, joints=joints))


@pytest.fixture(scope="module", params=["puma560", "panda", "stanford+motors", "cartesian", "planar2"])
def robot(request):
    if request.param == "stanford+motors":
        return stanford_with_motors()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MimicWarning)  # the Panda's fingers, independent joints here
        return Robot.load(request.param)


def states(robot, n=6, seed=0):
    """Random (q, v, a) within the limits, |v| in [0.2, 1.5] (away from v = 0, module doc)."""
    rng = np.random.default_rng(seed)
    for q in robot.random_q(rng, n):
        v = rng.uniform(0.2, 1.5, robot.nv) * rng.choice([-1.0, 1.0], robot.nv)
        yield q, v, rng.uniform(-3, 3, robot.nv)


def central(f, x, h=H, move=None):
    """d f / d x [len(f) x n] by central differences; ``move(x, dx)`` moves a configuration in its
    tangent space (pin.integrate, n = nv), else x + dx (n = len(x))."""
    n = move.nv if move is not None else len(x)
    step = move or (lambda x, dx: x + dx)
    return np.array([(f(step(x, h * e)) - f(step(x, -h * e))) / (2 * h) for e in np.eye(n)]).T


class _Integrate:
    """q moved in the tangent space (pin.integrate): the derivatives' convention for dq."""

    def __init__(self, robot):
        self.model, self.nv = robot.model, robot.nv

    def __call__(self, q, dq):
        return pin.integrate(self.model, q, dq)


def _close(D, ref):
    np.testing.assert_allclose(D, ref, rtol=0, atol=1e-6 * (1.0 + np.abs(ref).max()))


def test_inverse_dynamics_derivatives_are_the_finite_differences(robot):
    assert robot.has_friction == (robot.name in ("puma560", "stanford"))
    for q, v, a in states(robot):
        _check_inverse(robot, q, v, a)


def _check_inverse(robot, q, v, a):
    dq, dv, M = robot.inverse_dynamics_derivatives(q, v, a)
    _close(dq, central(lambda x: robot.inverse_dynamics(x, v, a), q, move=_Integrate(robot)))
    _close(dv, central(lambda x: robot.inverse_dynamics(q, x, a), v))
    _close(M, central(lambda x: robot.inverse_dynamics(q, v, x), a))
    np.testing.assert_allclose(M, robot.mass_matrix(q), atol=1e-12 * np.abs(M).max())
    # without friction: the same as the frictionless torques' differences
    dq0, dv0, _ = robot.inverse_dynamics_derivatives(q, v, a, friction=False)
    _close(dv0, central(lambda x: robot.inverse_dynamics(q, x, a, friction=False), v))
    np.testing.assert_allclose(dv - dv0, np.diag(robot.viscous_friction), atol=1e-12)
    np.testing.assert_array_equal(dq, dq0)


def test_forward_dynamics_derivatives_are_the_finite_differences(robot):
    for q, v, a in states(robot, seed=1):
        _check_forward(robot, q, v, robot.inverse_dynamics(q, v, a))


def _check_forward(robot, q, v, tau):
    dq, dv, Minv = robot.forward_dynamics_derivatives(q, v, tau)
    _close(dq, central(lambda x: robot.forward_dynamics(x, v, tau), q, move=_Integrate(robot)))
    _close(dv, central(lambda x: robot.forward_dynamics(q, x, tau), v))
    _close(Minv, central(lambda x: robot.forward_dynamics(q, v, x), tau))
    M = robot.mass_matrix(q)
    np.testing.assert_allclose(Minv @ M, np.eye(robot.nv), atol=1e-9)
    np.testing.assert_allclose(Minv, Minv.T, atol=1e-12 * np.abs(Minv).max())
    _, dv0, _ = robot.forward_dynamics_derivatives(q, v, tau, friction=False)
    _close(dv0, central(lambda x: robot.forward_dynamics(q, x, tau, friction=False), v))


def test_the_two_derivatives_agree_through_the_implicit_function_theorem(robot):
    """tau(q, v, qdd(q, v, tau)) = tau: dqdd/dq = -M^-1 dtau/dq and dqdd/dv = -M^-1 dtau/dv."""
    for q, v, a in states(robot, 3, seed=2):
        tau = robot.inverse_dynamics(q, v, a)
        dq, dv, M = robot.inverse_dynamics_derivatives(q, v, a)
        fq, fv, Minv = robot.forward_dynamics_derivatives(q, v, tau)
        _close(fq, -Minv @ dq)
        _close(fv, -Minv @ dv)


def test_at_rest_the_friction_derivative_is_the_viscous_part_alone():
    """At v = 0 the Coulomb friction jumps (Tc- to Tc+): what is returned is G^2 B, as documented;
    a difference across v = 0 sees the jump instead (|G| (Tc+ - Tc-) / 2h on the diagonal)."""
    puma = Robot.load("puma560")
    q, z = puma.home(), np.zeros(6)
    dv = puma.inverse_dynamics_derivatives(q, z, z).dtau_dv
    dv0 = puma.inverse_dynamics_derivatives(q, z, z, friction=False).dtau_dv
    b = puma.viscous_friction
    j1 = puma.table.joints[0].motor
    assert b[0] == pytest.approx(j1.gear**2 * j1.viscous)
    np.testing.assert_allclose(dv - dv0, np.diag(b), atol=1e-12)
    across = central(lambda x: puma.inverse_dynamics(q, x, z), z)
    jump = abs(j1.gear) * (j1.coulomb[0] - j1.coulomb[1])
    assert across[0, 0] - dv[0, 0] == pytest.approx(jump / (2 * H), rel=1e-6)
    fv = puma.forward_dynamics_derivatives(q, z, puma.gravity(q)).dqdd_dv
    fv0 = puma.forward_dynamics_derivatives(q, z, puma.gravity(q), friction=False).dqdd_dv
    np.testing.assert_allclose(fv - fv0, -np.linalg.inv(puma.mass_matrix(q)) * b, atol=1e-10)


def test_results_are_new_arrays_and_lists_take_the_same_path():
    puma = Robot.load("puma560")
    rng = np.random.default_rng(3)
    q, v, a = puma.random_q(rng), rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)
    first = puma.inverse_dynamics_derivatives(q, v, a)
    kept = [x.copy() for x in first]
    second = puma.inverse_dynamics_derivatives(q + 0.1, -v, a)  # Pinocchio's data is overwritten
    for x, y in zip(first, kept):
        np.testing.assert_array_equal(x, y)
    assert not any(np.shares_memory(x, y) for x in first for y in second)
    for x, y in zip(first, puma.inverse_dynamics_derivatives(q.tolist(), tuple(v), list(a))):
        np.testing.assert_array_equal(x, y)
    f1 = puma.forward_dynamics_derivatives(q, v, a)
    f2 = puma.forward_dynamics_derivatives(list(q), list(v), list(a))
    assert f1._fields == ("dqdd_dq", "dqdd_dv", "Minv") and first._fields == ("dtau_dq", "dtau_dv", "M")
    for x, y in zip(f1, f2):
        np.testing.assert_array_equal(x, y)
        assert x.flags.owndata or x.base is not None  # a fresh array (or a view of one of its own)


@pytest.mark.filterwarnings("ignore:overflow encountered", "ignore:invalid value encountered")
def test_every_bad_input_is_named(robot):
    """Each non-finite entry of each input, a wrong size, a column, a string and an overflow: a
    ShapeError naming the argument, from both calls (the fast path falls back to the validating one)."""
    nq, nv = robot.nq, robot.nv
    q, v, a = next(states(robot))
    calls = {
        "inverse": (robot.inverse_dynamics_derivatives, ("q", "v", "a")),
        "forward": (robot.forward_dynamics_derivatives, ("q", "v", "tau")),
    }
    for fn, names in calls.values():
        good = [q, v, a]
        for k, name in enumerate(names):
            for i in range(len(good[k])):
                for bad in (np.nan, np.inf, -np.inf):
                    args = [x.copy() for x in good]
                    args[k][i] = bad
                    with pytest.raises(ShapeError) as info:
                        fn(*args)
                    assert info.value.argument == name, (fn.__name__, name, i, bad)
            for wrong in (good[k][:-1], good[k][:, None], "abc", None, np.zeros((2, len(good[k])))):
                args = list(good)
                args[k] = wrong
                with pytest.raises(ShapeError) as info:
                    fn(*args)
                assert info.value.argument == name
                assert info.value.func and info.value.func.endswith(fn.__name__)
    assert nq == nv  # the arms here: q's size is its tangent's
    huge = np.full(nv, 1e200)
    with pytest.raises(ShapeError) as info:
        robot.inverse_dynamics_derivatives(q, huge, a)
    assert info.value.argument == "v" and "derivatives" in str(info.value)
    try:  # an overflow is named; where the accelerations stay finite (M^-1 small) they are returned
        out = robot.forward_dynamics_derivatives(q, v, np.full(nv, 1e308))
        assert all(np.isfinite(x).all() for x in out)
    except ShapeError as e:
        assert e.argument == "tau"


@pytest.mark.filterwarnings("ignore:overflow encountered", "ignore:invalid value encountered")
def test_huge_finite_inputs_are_returned_finite_or_named(robot):
    """The fast path's one sum over d/dq stands for every entry: on random huge inputs (10^100 ..
    10^308 in one argument) each result is either finite in every entry or a ShapeError."""
    rng = np.random.default_rng(7)
    q0, v0, a0 = next(states(robot))
    named = 0
    for trial in range(300):
        args = [q0.copy(), v0.copy(), a0.copy()]
        k = trial % 3
        args[k] = args[k] * 10.0 ** rng.uniform(100, 308, len(args[k])) * (rng.random(len(args[k])) < 0.5)
        args[k] += (args[k] == 0) * [q0, v0, a0][k]
        for fn in (robot.inverse_dynamics_derivatives, robot.forward_dynamics_derivatives):
            try:
                out = fn(*args)
            except ShapeError:
                named += 1
                continue
            assert all(np.isfinite(x).all() for x in out), (fn.__name__, k)
    assert named > 0


@pytest.mark.parametrize("name", ["baxter", "solo12", "tiago", "cylindrical", "scara"])
def test_trees_free_flyers_and_continuous_joints(name):
    """Two arms on one body (baxter), a free flyer (solo12: nq = nv + 1, a quaternion), continuous
    joints with nq = 2 (tiago's wheels): every non-finite input entry, at rest and in motion, is named,
    and the derivatives match central differences taken in the tangent space (pin.integrate)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MimicWarning)
        robot = Robot.load(name)
    rng = np.random.default_rng(5)
    pin.seed(5)
    for moving in (False, True):
        q = pin.randomConfiguration(robot.model, -np.ones(robot.nq), np.ones(robot.nq)) if moving else robot.neutral()
        v, a = (rng.uniform(-1, 1, robot.nv), rng.uniform(-1, 1, robot.nv)) if moving else (np.zeros(robot.nv),) * 2
        for fn, names in (
            (robot.inverse_dynamics_derivatives, ("q", "v", "a")),
            (robot.forward_dynamics_derivatives, ("q", "v", "tau")),
        ):
            for k, argname in enumerate(names):
                for j in range(robot.nq if k == 0 else robot.nv):
                    for bad in (np.nan, np.inf, -np.inf):
                        x = [q.copy(), v.copy(), a.copy()]
                        x[k][j] = bad
                        with pytest.raises(ShapeError) as info:
                            fn(*x)
                        assert info.value.argument == argname, (fn.__name__, argname, j, bad, moving)
    dq, dv, M = robot.inverse_dynamics_derivatives(q, v, a)
    _close(dq, central(lambda x: robot.inverse_dynamics(x, v, a), q, move=_Integrate(robot)))
    _close(dv, central(lambda x: robot.inverse_dynamics(q, x, a), v))
    tau = robot.inverse_dynamics(q, v, a)
    fq, fv, Minv = robot.forward_dynamics_derivatives(q, v, tau)
    _close(fq, central(lambda x: robot.forward_dynamics(x, v, tau), q, move=_Integrate(robot)))
    np.testing.assert_allclose(Minv @ M, np.eye(robot.nv), atol=1e-8)
