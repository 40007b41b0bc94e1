"""The dynamics derivatives' fast test (manip.robot.derivatives, module doc): chosen per model at the
first call by probing, it must let no non-finite input through at rest as in motion, and the first
call (which runs the probe on the Robot's own Pinocchio data) must return what later calls return.
References: Pinocchio's own calls on a Data of their own."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.errors import MimicWarning, ShapeError

NAMES = ["puma560", "panda", "cartesian", "scara", "baxter"]


def _load(name: str) -> Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MimicWarning)
        return Robot.load(name)


@pytest.mark.parametrize("name", NAMES)
def test_the_first_call_returns_pinocchios_derivatives(name):
    """A fresh Robot's first call probes its data (the fast test is found then): its result is still
    Pinocchio's derivatives at the given state, viscous friction added, as the second call's is."""
    robot = _load(name)
    m, d = robot.model, robot.model.createData()
    rng = np.random.default_rng(11)
    q, v, a = robot.random_q(rng), rng.uniform(-1, 1, robot.nv), rng.uniform(-1, 1, robot.nv)
    viscous = robot.viscous_friction
    want_id = [x.copy() for x in pin.computeRNEADerivatives(m, d, q, v, a)]
    want_id[1] += np.diag(viscous)
    tau = a  # any torque: forward_dynamics_derivatives takes it less the friction, as here
    fq, fv, minv = (x.copy() for x in pin.computeABADerivatives(m, d, q, v, tau - robot.friction(v)))
    want_fd = [fq, fv - minv * viscous, minv]
    for _ in range(2):
        for got, want in zip(robot.inverse_dynamics_derivatives(q, v, a), want_id):
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    robot = _load(name)  # the forward call first, on a fresh Robot too
    for _ in range(2):
        for got, want in zip(robot.forward_dynamics_derivatives(q, v, tau), want_fd):
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_every_non_finite_entry_is_named_at_rest_and_in_motion(name):
    """NaN, +inf and -inf in each entry of q, v and a (tau), at rest (v = a = 0) and in motion: a
    ShapeError naming the argument, from both calls."""
    robot = _load(name)
    rng = np.random.default_rng(4)
    q = robot.random_q(rng)
    for v, a in ((np.zeros(robot.nv),) * 2, (rng.uniform(-1, 1, robot.nv), rng.uniform(-1, 1, robot.nv))):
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
                        assert info.value.argument == argname, (name, fn.__name__, argname, j, bad)


def test_vdot_of_two_matrices_is_not_finite_when_one_entry_is_not():
    """The fact the whole-matrix test rests on, on the BLAS in use: vdot(X, Y) is non-finite whenever
    one entry of X or Y is, also where the other matrix holds 0 there, and finite otherwise."""
    rng = np.random.default_rng(2)
    for n in (1, 2, 6, 7, 9, 16, 33):
        x, y = rng.normal(size=(n, n)), rng.normal(size=(n, n))
        y[rng.random((n, n)) < 0.5] = 0.0
        assert np.isfinite(np.vdot(x, y))
        for i in range(n * n):
            for bad in (np.nan, np.inf, -np.inf):
                for first in (True, False):
                    a, b = x.copy(), y.copy()
                    (a if first else b).flat[i] = bad
                    assert not np.isfinite(np.vdot(a, b)), (n, i, bad, first)
