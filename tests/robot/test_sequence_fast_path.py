"""q, v, a given as tuples or lists take the fast path of every q-taking Robot call (issue 27): the
same answer as arrays (against raw Pinocchio on arrays, the independent reference), and a bad sequence
still raises the ShapeError naming the argument. The speed itself is benchmarks/bench_sequences.py's."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip._util import checks
from manip.errors import ShapeError


@pytest.fixture(scope="module", params=["puma560", "panda"])
def robot(request):
    return Robot.load(request.param)


def _raw(robot, q, v, a):
    """Raw Pinocchio on fresh data: the reference for every call."""
    m, d = robot.model, robot.model.createData()
    fid = robot.frame_id(None)
    pin.forwardKinematics(m, d, q)
    T = pin.updateFramePlacement(m, d, fid).homogeneous.copy()
    J = pin.computeFrameJacobian(m, d, q, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).copy()
    return {
        "fk": T,
        "jacobian": J,
        "mass_matrix": pin.crba(m, d, q).copy(),
        "gravity": pin.computeGeneralizedGravity(m, d, q).copy(),
        "nonlinear_effects": pin.nonLinearEffects(m, d, q, v).copy(),
        "inverse_dynamics": pin.rnea(m, d, q, v, a).copy(),
        "forward_dynamics": pin.aba(m, d, q, v, a).copy(),
        "coriolis": pin.computeCoriolisMatrix(m, d, q, v).copy(),
        "potential_energy": pin.computePotentialEnergy(m, d, q),
        "kinetic_energy": pin.computeKineticEnergy(m, d, q, v),
    }


def _ours(robot, q, v, a):
    return {
        "fk": robot.fk(q),
        "jacobian": robot.jacobian(q),
        "mass_matrix": robot.mass_matrix(q),
        "gravity": robot.gravity(q),
        "nonlinear_effects": robot.nonlinear_effects(q, v),
        "inverse_dynamics": robot.inverse_dynamics(q, v, a, friction=False),
        "forward_dynamics": robot.forward_dynamics(q, v, a, friction=False),
        "coriolis": robot.coriolis(q, v),
        "potential_energy": robot.potential_energy(q),
        "kinetic_energy": robot.kinetic_energy(q, v),
    }


def test_tuples_and_lists_give_the_array_answer(robot):
    rng = np.random.default_rng(27)
    for _ in range(20):
        q, v, a = robot.random_q(rng), rng.uniform(-1, 1, robot.nv), rng.uniform(-1, 1, robot.nv)
        ref = _raw(robot, q, v, a)
        for kind in (tuple, list):
            got = _ours(robot, *(kind(x.tolist()) for x in (q, v, a)))
            for name, value in ref.items():
                np.testing.assert_allclose(got[name], value, rtol=0, atol=1e-12, err_msg=f"{name} {kind.__name__}")
        # mixed element types: Python ints, numpy scalars and floats in one tuple
        mixed = tuple(0 if i == 0 else (np.float32(x) if i == 1 else float(x)) for i, x in enumerate(q))
        np.testing.assert_allclose(robot.fk(mixed), robot.fk(np.array(mixed, dtype=float)), atol=1e-12)
        # poses goes through check_q: the same answer too
        assert np.array_equal(robot.poses(tuple(q.tolist()))[robot.ee], robot.fk(q))


def test_the_table_pose_tuple_is_the_array_answer():
    robot = Robot.load("puma560")
    qn = robot.table.configurations["qn"]
    assert isinstance(qn, tuple)
    np.testing.assert_allclose(robot.fk(qn), robot.table.fk(np.asarray(qn)), atol=1e-12)


BAD = {
    "short": lambda n: (0.0,) * (n - 1),
    "long": lambda n: [0.0] * (n + 1),
    "nan": lambda n: (float("nan"),) + (0.0,) * (n - 1),
    "inf": lambda n: [0.0] * (n - 1) + [float("inf")],
    "inf - inf": lambda n: (float("inf"), float("-inf")) + (0.0,) * (n - 2),
    "string": lambda n: ("0",) * n,
    "complex": lambda n: (1j,) + (0.0,) * (n - 1),
    "None": lambda n: (None,) * n,
    "nested": lambda n: [[0.0]] * n,
    "huge int": lambda n: (10**400,) + (0,) * (n - 1),
    "empty": lambda n: (),
}


@pytest.mark.parametrize("bad", sorted(BAD))
def test_bad_sequences_still_raise_the_named_error(robot, bad):
    x = BAD[bad](robot.nq)
    z = np.zeros(robot.nv)
    calls = {
        "q": [
            lambda: robot.fk(x),
            lambda: robot.jacobian(x),
            lambda: robot.poses(x),
            lambda: robot.mass_matrix(x),
            lambda: robot.gravity(x),
            lambda: robot.nonlinear_effects(x, z),
            lambda: robot.coriolis(x, z),
            lambda: robot.inverse_dynamics(x, z, z),
            lambda: robot.forward_dynamics(x, z, z),
            lambda: robot.potential_energy(x),
            lambda: robot.check_q(x),
        ],
    }
    q = robot.neutral()
    if robot.nq == robot.nv:  # the same sequence as v, a and tau
        calls["v"] = [lambda: robot.nonlinear_effects(q, x), lambda: robot.kinetic_energy(q, x)]
        calls["a"] = [lambda: robot.inverse_dynamics(q, z, x)]
        calls["tau"] = [lambda: robot.forward_dynamics(q, z, x)]
    for name, fns in calls.items():
        for fn in fns:
            with pytest.raises(ShapeError, match=f"{name} = "):
                fn()


def test_as_float_array_converts_only_sequences_of_reals():
    assert checks.as_float_array((1, 2.0, True, np.float32(0.5))).tolist() == [1.0, 2.0, 1.0, 0.5]
    for other in ("abc", None, 1.0, (1j,), [[1.0]], ("1",), (10**400,), {1.0: 2}):
        assert checks.as_float_array(other) is other
    a = np.zeros(3)
    assert checks.as_float_array(a) is a
