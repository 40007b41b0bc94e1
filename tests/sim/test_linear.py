"""sim.linearize: the state-space model against finite differences of the forward dynamics (continuous)
and of the simulator's own step (zero-order hold, discrete).

Step h = 1e-6: the central difference errs by ~h^2 |f'''| + eps |f| / h ~ 1e-7 for |f| <= ~1e2
(accelerations of the Puma at the states drawn); tolerance 1e-6 (1 + max |A|)."""

from __future__ import annotations

import numpy as np
import pytest

from manip import Robot, sim
from manip.errors import ArgumentError, ShapeError

H = 1e-6


@pytest.fixture(scope="module")
def puma():
    return Robot.load("puma560")


def xdot(robot, x, u, friction=True):
    n = robot.nv
    return np.concatenate([x[n:], robot.forward_dynamics(x[:n], x[n:], u, friction=friction)])


def central(f, x):
    return np.array([(f(x + H * e) - f(x - H * e)) / (2 * H) for e in np.eye(len(x))]).T


def test_the_continuous_model_is_the_finite_difference_of_the_dynamics(puma):
    rng = np.random.default_rng(0)
    for q in puma.random_q(rng, 4):
        v = rng.uniform(0.2, 1.0, 6) * rng.choice([-1.0, 1.0], 6)  # away from v = 0 (Coulomb's jump)
        tau = rng.uniform(-20, 20, 6)
        _check(puma, q, v, tau)


def _check(puma, q, v, tau):
    A, B = sim.linearize(puma, q, v, tau)
    x0 = np.concatenate([q, v])
    A_fd = central(lambda x: xdot(puma, x, tau), x0)
    B_fd = central(lambda u: xdot(puma, x0, u), tau)
    np.testing.assert_allclose(A, A_fd, atol=1e-6 * (1 + np.abs(A).max()))
    np.testing.assert_allclose(B, B_fd, atol=1e-6 * (1 + np.abs(B).max()))
    np.testing.assert_array_equal(A[:6, :6], 0.0)
    np.testing.assert_array_equal(A[:6, 6:], np.eye(6))


def test_the_default_torque_is_the_equilibrium_at_rest(puma):
    q = puma.home()
    A, B = sim.linearize(puma, q)
    A2, B2 = sim.linearize(puma, q, np.zeros(6), puma.gravity(q))
    np.testing.assert_array_equal(A, A2)
    np.testing.assert_array_equal(B, B2)
    np.testing.assert_allclose(puma.forward_dynamics(q, np.zeros(6), puma.gravity(q)), 0.0, atol=1e-12)


def test_the_discrete_model_is_the_simulators_step_linearised(puma):
    """About an equilibrium the zero-order-hold discretisation expm([[A, B], [0, 0]] dt) is the
    derivative of the exact one-step map under a held torque: compared with central differences of
    sim.simulate over one dt (rk4 at dt / 20, its error ~(dt/20)^4 far below the tolerance)."""
    q0 = np.array(puma.table.configurations["qn"])
    tau0 = puma.gravity(q0)
    dt = 5e-3
    Ad, Bd = sim.linearize(puma, q0, dt=dt, friction=False)

    def step(x, u):
        res = sim.simulate(puma, lambda t, q, v: u, dt, dt / 20, x[:6], x[6:], friction=False, progress=False)
        return np.concatenate([res.q[-1], res.v[-1]])

    x0 = np.concatenate([q0, np.zeros(6)])
    h = 1e-5
    Ad_fd = np.array([(step(x0 + h * e, tau0) - step(x0 - h * e, tau0)) / (2 * h) for e in np.eye(12)]).T
    Bd_fd = np.array([(step(x0, tau0 + h * e) - step(x0, tau0 - h * e)) / (2 * h) for e in np.eye(6)]).T
    np.testing.assert_allclose(Ad, Ad_fd, atol=1e-7)
    np.testing.assert_allclose(Bd, Bd_fd, atol=1e-9)
    A, B = sim.linearize(puma, q0, friction=False)
    np.testing.assert_allclose(Ad, np.eye(12) + A * dt, atol=np.abs(A @ A).max() * dt**2)


def test_bad_inputs_are_named(puma):
    q = np.array(puma.table.configurations["qn"])
    for kwargs, cls, name in [
        ({"q": np.zeros(5)}, ShapeError, "q"),
        ({"q": [np.nan] * 6}, ShapeError, "q"),
        ({"q": q, "v": np.zeros(7)}, ShapeError, "v"),
        ({"q": q, "tau": [np.inf] * 6}, ShapeError, "tau"),
        ({"q": q, "dt": -1e-3}, ArgumentError, "dt"),
        ({"q": q, "dt": 0.0}, ArgumentError, "dt"),
        ({"q": q, "dt": np.nan}, ShapeError, "dt"),
        ({"q": q, "dt": "1 ms"}, ShapeError, "dt"),
        ({"q": q, "dt": 1e6}, ShapeError, "dt"),  # exp(A dt) overflows: the arm at qn falls away at ~1.5/s
    ]:
        with pytest.raises(cls) as info:
            sim.linearize(puma, **kwargs)
        assert info.value.argument == name, kwargs
