"""The derivatives' fast paths, and inverse and forward dynamics', refuse every input of another size
or shape by name, with friction and without (forward_dynamics and forward_dynamics_derivatives take
tau - tau_f(v) on floats, where zip's strict is what refuses a longer or shorter tau or v: manip.robot.
dynamics._less_friction), and with friction return ABA's
derivatives at tau - tau_f(v) (reference: Pinocchio on a Data of its own, the friction from the
model's numbers)."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.errors import MimicWarning, ShapeError


def _load(name: str) -> Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MimicWarning)
        return Robot.load(name)


@pytest.mark.parametrize("name", ["puma560", "panda", "stanford"])
def test_every_other_size_or_shape_is_named(name):
    robot = _load(name)
    rng = np.random.default_rng(1)
    q, v, a = robot.random_q(rng), rng.uniform(-1, 1, robot.nv), rng.uniform(-1, 1, robot.nv)
    for fn, names in (
        (robot.inverse_dynamics_derivatives, ("q", "v", "a")),
        (robot.forward_dynamics_derivatives, ("q", "v", "tau")),
        (lambda q, v, a, friction: robot.inverse_dynamics(q, v, a, friction=friction), ("q", "v", "a")),
        (robot.forward_dynamics, ("q", "v", "tau")),
    ):
        for friction in (True, False):
            for k, argname in enumerate(names):
                x = (q, v, a)[k]
                for wrong in (
                    x[:-1],
                    np.append(x, 0.1),
                    np.append(x, x),
                    x[:, None],
                    x[None, :],
                    np.float64(0.3),
                    x.tolist() + [0.1],
                    x.tolist()[:-1],
                ):
                    args = [q, v, a]
                    args[k] = wrong
                    with pytest.raises(ShapeError) as info:
                        fn(*args, friction)
                    assert info.value.argument == argname, (name, friction, argname, np.shape(wrong))


@pytest.mark.parametrize("moving", [False, True])
def test_with_friction_the_torque_is_less_the_friction(moving):
    """Across v = 0 (each joint at rest, forwards and backwards): ABA's derivatives at tau - tau_f(v)."""
    robot = _load("puma560")
    m, d = robot.model, robot.model.createData()
    b = robot.viscous_friction
    one = np.ones(robot.nv)
    cp, cn = robot.friction(one) - b, robot.friction(-one) + b  # |G| Tc+ and |G| Tc-
    rng = np.random.default_rng(2)
    for _ in range(20):
        q, tau = robot.random_q(rng), rng.uniform(-20, 20, robot.nv)
        v = rng.choice([-1.0, 0.0, 1.0], robot.nv) * (rng.uniform(0.1, 2, robot.nv) if moving else 1.0)
        tf = b * v + np.where(v > 0, cp, np.where(v < 0, cn, 0.0))
        dq, dv, minv = (x.copy() for x in pin.computeABADerivatives(m, d, q, v, tau - tf))
        got = robot.forward_dynamics_derivatives(q, v, tau)
        for g, want in zip(got, (dq, dv - minv * b, minv)):
            np.testing.assert_allclose(g, want, rtol=1e-13, atol=1e-13)
        for g, want in zip(
            robot.forward_dynamics_derivatives(q, v, tau, False), pin.computeABADerivatives(m, d, q, v, tau)
        ):
            np.testing.assert_array_equal(g, want)
