"""Robot dynamics: Pinocchio's algorithms against each other on the course robots and the Panda."""

import math

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.errors import ShapeError

NAMES = ["planar2", "spherical", "scara", "stanford", "puma560", "panda"]


@pytest.fixture(scope="module", params=NAMES)
def robot(request):
    return Robot.load(request.param)


def states(robot, n=8, seed=0):
    rng = np.random.default_rng(seed)
    for q in robot.random_q(rng, n):
        yield q, rng.uniform(-1.5, 1.5, robot.nv), rng.uniform(-3, 3, robot.nv)


def test_identities(robot):
    for q, v, a in states(robot):
        M = robot.mass_matrix(q)
        np.testing.assert_allclose(M, M.T, atol=1e-12)
        assert np.linalg.eigvalsh(M).min() > 0
        h = robot.nonlinear_effects(q, v)
        np.testing.assert_allclose(robot.inverse_dynamics(q, v, a, friction=False), M @ a + h, atol=1e-9)
        np.testing.assert_allclose(
            robot.gravity(q), robot.inverse_dynamics(q, 0 * v, 0 * a, friction=False), atol=1e-10
        )
        np.testing.assert_allclose(robot.coriolis(q, v) @ v + robot.gravity(q), h, atol=1e-9)
        tau = robot.inverse_dynamics(q, v, a)
        np.testing.assert_allclose(robot.forward_dynamics(q, v, tau), a, atol=1e-8)
        assert robot.kinetic_energy(q, v) == pytest.approx(0.5 * v @ M @ v, rel=1e-10, abs=1e-14)


def test_dM_dt_minus_2C_is_skew_symmetric(robot):
    h = 1e-6
    for q, v, _ in states(robot, 4):
        dM = (robot.mass_matrix(q + h * v) - robot.mass_matrix(q - h * v)) / (2 * h)
        N = dM - 2 * robot.coriolis(q, v)
        np.testing.assert_allclose(N, -N.T, atol=1e-6)


def test_gravity_is_the_gradient_of_the_potential(robot):
    q = robot.random_q(3)
    h = 1e-6
    grad = [(robot.potential_energy(q + h * e) - robot.potential_energy(q - h * e)) / (2 * h) for e in np.eye(robot.nq)]
    np.testing.assert_allclose(robot.gravity(q), grad, atol=1e-6)


def test_wrench_at_the_end_effector_is_statics():
    puma = Robot.load("puma560")
    q = puma.random_q(4)
    F = np.array([10.0, -5.0, 20.0, 1.0, 0.5, -2.0])
    zero = np.zeros(6)
    from manip.kinematics import static_torques

    np.testing.assert_allclose(
        puma.inverse_dynamics(q, zero, zero, wrench=F, friction=False) - puma.gravity(q),
        static_torques(puma, q, F),
        atol=1e-10,
    )


def test_motor_data_enter_the_model():
    puma = Robot.load("puma560")
    j1 = puma.table.joints[0].motor
    assert puma.model.armature[0] == pytest.approx(j1.gear**2 * j1.inertia)
    q, v = np.zeros(6), np.zeros(6)
    # friction: viscous G^2 B v and Coulomb |G| Tc(sign v), zero at v = 0
    np.testing.assert_allclose(puma.inverse_dynamics(q, v, v), puma.gravity(q), atol=1e-12)
    v[0] = 0.5
    extra = puma.inverse_dynamics(q, v, 0 * v) - puma.inverse_dynamics(q, v, 0 * v, friction=False)
    assert extra[0] == pytest.approx(j1.gear**2 * j1.viscous * 0.5 + abs(j1.gear) * j1.coulomb[0])
    v[0] = -0.5
    extra = puma.inverse_dynamics(q, v, 0 * v) - puma.inverse_dynamics(q, v, 0 * v, friction=False)
    assert extra[0] == pytest.approx(-(j1.gear**2) * j1.viscous * 0.5 + abs(j1.gear) * j1.coulomb[1])
    assert puma.has_friction and not Robot.load("panda").has_friction


def test_results_are_independent_arrays():
    puma = Robot.load("puma560")
    g1 = puma.gravity(np.zeros(6))
    keep = g1.copy()
    puma.gravity(np.full(6, 0.5))
    np.testing.assert_array_equal(g1, keep)


@pytest.mark.parametrize(
    "call, argument",
    [
        (lambda r: r.mass_matrix([0.0] * 5), "q"),
        (lambda r: r.gravity(np.full(6, np.nan)), "q"),
        (lambda r: r.gravity(np.zeros((6, 1))), "q"),
        (lambda r: r.nonlinear_effects(np.zeros(6), [0, 0, 0, 0, 0, np.inf]), "v"),
        (lambda r: r.coriolis(np.zeros(6), np.zeros(4)), "v"),
        (lambda r: r.inverse_dynamics(np.zeros(6), np.zeros(6), np.zeros(7)), "a"),
        (lambda r: r.inverse_dynamics(np.zeros(6), np.zeros(6), np.zeros(6), wrench=[1, 2]), "wrench"),
        (lambda r: r.forward_dynamics(np.zeros(6), np.zeros(6), "tau"), "tau"),
        (
            lambda r: (
                r.forward_dynamics(np.zeros(6), np.zeros(6), np.zeros(6), friction=False) * 0
                + r.forward_dynamics(np.zeros(6), np.zeros(6), [np.nan] * 6, friction=False)
            ),
            "tau",
        ),
        (lambda r: r.kinetic_energy(np.zeros(6), np.zeros(5)), "v"),
    ],
)
def test_bad_input_names_the_argument(call, argument):
    with pytest.raises(ShapeError) as info:
        call(Robot.load("puma560"))
    assert info.value.argument == argument


def test_lists_are_accepted():
    puma = Robot.load("puma560")
    np.testing.assert_allclose(puma.gravity([0.1] * 6), puma.gravity(np.full(6, 0.1)))


@pytest.mark.parametrize(
    "name",
    # revolute, prismatic and mixed chains; a tree (the Panda's fingers); two arms (baxter); free
    # flyers (solo12); continuous joints with nq = 2 (tiago's wheels)
    ["puma560", "panda", "cartesian", "cylindrical", "scara", "stanford", "baxter", "solo12", "tiago"],
)
def test_every_non_finite_input_is_named(name):
    """The fast paths test one sentinel entry of their result, or the sum of the result or of the
    inputs, for finiteness: a NaN or inf in any single entry of any input, at rest or in motion, must
    still reach the test and be named."""
    robot = Robot.load(name)
    rng = np.random.default_rng(3)
    pin.seed(3)  # randomConfiguration: a valid q (unit quaternions) for the free flyers too
    calls = [
        ("qva", lambda q, v, a: robot.inverse_dynamics(q, v, a, friction=False)),
        ("qv", lambda q, v, a: robot.nonlinear_effects(q, v)),
        (("q", "v", "tau"), lambda q, v, a: robot.forward_dynamics(q, v, a, friction=False)),
        ("qva", lambda q, v, a: robot.inverse_dynamics(q, v, a)),  # with the motor friction, where there is one
        (("q", "v", "tau"), lambda q, v, a: robot.forward_dynamics(q, v, a)),
        ("q", lambda q, v, a: robot.gravity(q)),
        ("q", lambda q, v, a: robot.mass_matrix(q)),
        ("qv", lambda q, v, a: robot.coriolis(q, v)),
        ("q", lambda q, v, a: robot.fk(q)),
        ("q", lambda q, v, a: robot.jacobian(q)),
        ("q", lambda q, v, a: robot.jacobian(q, reference="local")),
    ]
    for moving in (False, True):
        for names, call in calls:
            for arg, argname in enumerate(names):
                for bad in (np.nan, np.inf, -np.inf):
                    for j in range(robot.nq if arg == 0 else robot.nv):
                        x = [robot.neutral(), np.zeros(robot.nv), np.zeros(robot.nv)]
                        if moving:
                            q = pin.randomConfiguration(robot.model, -np.ones(robot.nq), np.ones(robot.nq))
                            x = [q, rng.uniform(-1, 1, robot.nv), rng.uniform(-1, 1, robot.nv)]
                        x[arg][j] = bad
                        with pytest.raises(ShapeError) as info:
                            call(*x)
                        assert info.value.argument == argname, (argname, j, bad, moving)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_sentinel():
    """_sentinels.sentinel: the one result entry that every non-finite input entry reaches, if any."""
    from manip.robot.sentinels import sentinel

    x = [np.array([0.5, 2.0])]
    # y0 = x1, y1 = x0 * 0 + x1: y1 sees both entries (0 * NaN is NaN), y0 only x1
    assert sentinel(lambda x: np.array([x[1], x[0] * 0.0 + x[1]]), [x]) == 1
    assert sentinel(lambda x: np.array([x[0] + x[1], x[0] - x[1]]), [x]) == 0  # inf - inf too
    assert sentinel(lambda x: np.array([x[1], x[1] * 2.0]), [x]) is None  # x0 reaches nothing
    # a call that refuses a NaN (as Pinocchio refuses bad input: a ValueError) needs no sentinel for it;
    # one with a non-finite result at rest has none
    refuses = lambda x: np.array([x[0] + (1.0 if np.isfinite(x[1]) else math.sqrt(-1.0))])  # noqa: E731
    assert sentinel(refuses, [x]) == 0
    assert sentinel(lambda x: np.array([x[0] / 0.0]), [x]) is None
    # two inputs, two states: an entry must be reached from every entry of every input at each state
    f = lambda a, b: np.array([a[0] * b[0], a[0] + a[1] * b[1] + b[0]])  # noqa: E731
    assert sentinel(f, [x * 2, [x[0], -x[0]]]) == 1
    assert sentinel(f, [x * 2, [x[0], 0 * x[0]]]) == 1
    assert sentinel(lambda a, b: np.array([a[0] * b[0], a[1] * b[1]]), [x * 2]) is None


def test_fast_paths_reject_what_the_slow_path_rejects():
    """A column q is refused by every dynamics and kinematics call (Pinocchio itself would take it)."""
    puma = Robot.load("puma560")
    z, col = np.zeros(6), np.zeros((6, 1))
    for call in (
        lambda: puma.inverse_dynamics(col, z, z),
        lambda: puma.nonlinear_effects(col, z),
        lambda: puma.forward_dynamics(col, z, z, friction=False),
        lambda: puma.gravity(col),
        lambda: puma.mass_matrix(col),
        lambda: puma.coriolis(col, z),
        lambda: puma.fk(col),
        lambda: puma.jacobian(col),
    ):
        with pytest.raises(ShapeError) as info:
            call()
        assert info.value.argument == "q"


@pytest.mark.filterwarnings("ignore:overflow encountered")  # numpy's, on the way to the named error
@pytest.mark.parametrize("name", ["puma560", "panda", "stanford"])
def test_finite_inputs_that_overflow_the_result_are_named(name):
    """tau = 1e308 (or a, v near the top of the float range) overflows; the result is never returned."""
    from manip.errors import ShapeError

    robot = Robot.load(name)
    rng = np.random.default_rng(1)
    q, nv = robot.neutral(), robot.nv
    named = 0
    for _ in range(300):
        big = rng.uniform(-1, 1, nv) * 10.0 ** rng.uniform(150, 308, nv)
        zero = np.zeros(nv)
        for call, args in (
            (robot.inverse_dynamics, (q, zero, big)),
            (robot.forward_dynamics, (q, zero, big)),
            (robot.nonlinear_effects, (q, big)),
            (robot.coriolis, (q, big)),
        ):
            try:
                out = call(*args)
            except ShapeError:
                named += 1
                continue
            assert np.isfinite(out).all()
    assert named > 100


_FAST_PATHS = [  # (call, its arguments by name): every fast path of Robot and RobotDynamics
    ("fk", lambda r, q: r.fk(q), "q"),
    ("jacobian", lambda r, q: r.jacobian(q), "q"),
    ("jacobian local", lambda r, q: r.jacobian(q, reference="local"), "q"),
    ("mass_matrix", lambda r, q: r.mass_matrix(q), "q"),
    ("gravity", lambda r, q: r.gravity(q), "q"),
    ("coriolis", lambda r, q, v: r.coriolis(q, v), "qv"),
    ("nonlinear_effects", lambda r, q, v: r.nonlinear_effects(q, v), "qv"),
    ("inverse_dynamics", lambda r, q, v, a: r.inverse_dynamics(q, v, a), "qva"),
    ("inverse_dynamics, no friction", lambda r, q, v, a: r.inverse_dynamics(q, v, a, friction=False), "qva"),
    ("forward_dynamics", lambda r, q, v, tau: r.forward_dynamics(q, v, tau), ("q", "v", "tau")),
    (
        "forward_dynamics, no friction",
        lambda r, q, v, t: r.forward_dynamics(q, v, t, friction=False),
        ("q", "v", "tau"),
    ),
]


@pytest.mark.filterwarnings("ignore::numpy.exceptions.ComplexWarning")  # friction(v)'s, on the way to the error
@pytest.mark.parametrize("name, call, arguments", _FAST_PATHS, ids=[p[0] for p in _FAST_PATHS])
def test_each_fast_path_names_a_wrong_type_and_a_wrong_size(name, call, arguments):
    """The fast paths catch only what Pinocchio, eigenpy and the finiteness test raise on bad input
    (manip.robot.dynamics.FAST_PATH_ERRORS): a wrong type (TypeError there) and a wrong size
    (ValueError there) both reach the validating path, whose ShapeError names the argument; so does a
    scalar, which Pinocchio sees only through the friction's arithmetic (AttributeError on its
    ``ndim``). The Puma has motor friction, so the friction branches run too."""
    from manip.robot.dynamics import FAST_PATH_ERRORS

    assert FAST_PATH_ERRORS == (TypeError, ValueError, OverflowError, AttributeError)
    puma = Robot.load("puma560")
    assert puma.has_friction
    good = [np.full(6, 0.1)] * len(arguments)
    call(puma, *good)  # the fast path itself works
    call(puma, *[x.tolist() for x in good])  # and lists take the validating path
    for k, argument in enumerate(arguments):
        for bad in ("abc", None, {"q": 1}, 1.0, np.zeros(5), np.zeros(7), np.zeros((6, 2)), np.zeros(6, dtype=complex)):
            args = list(good)
            args[k] = bad
            with pytest.raises(ShapeError) as info:
                call(puma, *args)
            assert info.value.argument == argument, (name, argument, bad)


def test_a_fast_path_does_not_hide_an_unexpected_error(monkeypatch):
    """Only FAST_PATH_ERRORS send a call down the validating path: any other exception is a bug and
    reaches the caller (it used to be swallowed, and the call silently made again)."""
    import manip.robot.dynamics as dynamics

    calls = []

    def crba_failing_once(model, data, q):
        calls.append(1)
        if len(calls) == 1:
            raise RuntimeError("an unexpected failure")
        return pin.crba(model, data, q)

    monkeypatch.setattr(dynamics, "_crba", crba_failing_once)
    puma = Robot.load("puma560")
    with pytest.raises(RuntimeError, match="unexpected"):
        puma.mass_matrix(np.zeros(6))
    assert puma.mass_matrix(np.zeros(6)).shape == (6, 6)
