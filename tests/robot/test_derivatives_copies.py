"""A copied, deep-copied or unpickled Robot tests its derivatives' inputs as the original does
(manip.robot.derivatives.RobotDerivatives.__getstate__): the fast paths' cached tuples hold flat
views of the Robot's own Pinocchio Data, which a copy must not keep (they would read the original's
memory, or a stale copy of it, and a NaN would pass the whole-matrix test unnamed)."""

from __future__ import annotations

import copy
import pickle
import warnings

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.errors import MimicWarning, ShapeError

COPIES = {
    "copy": copy.copy,
    "deepcopy": copy.deepcopy,
    "pickle": lambda r: pickle.loads(pickle.dumps(r)),
}


@pytest.mark.parametrize("name", ["stanford", "panda", "puma560", "cartesian"])
def test_a_copy_names_every_non_finite_input(name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MimicWarning)
        robot = Robot.load(name)
    rng = np.random.default_rng(8)
    q, v, a = robot.random_q(rng), rng.uniform(-1, 1, robot.nv), rng.uniform(-1, 1, robot.nv)
    m, d = robot.model, robot.model.createData()
    for how, make in COPIES.items():
        # the tuples are found (and cached) here, and the data left finite: a copy of its views
        # would pass a NaN (a non-finite leftover would send every call to the validating path)
        robot.inverse_dynamics_derivatives(q, v, a)
        robot.forward_dynamics_derivatives(q, v, a)
        twin = make(robot)
        for fn, raw, names in (
            (twin.inverse_dynamics_derivatives, pin.computeRNEADerivatives, ("q", "v", "a")),
            (twin.forward_dynamics_derivatives, pin.computeABADerivatives, ("q", "v", "tau")),
        ):
            for got, want in zip(fn(q, v, a, False), raw(m, d, q, v, a)):
                np.testing.assert_array_equal(got, want)
            for k, argname in enumerate(names):
                for j in range(robot.nq if k == 0 else robot.nv):
                    for bad in (np.nan, np.inf):
                        x = [q.copy(), v.copy(), a.copy()]
                        x[k][j] = bad
                        with pytest.raises(ShapeError) as info:
                            fn(*x)
                        assert info.value.argument == argname, (name, how, argname, j, bad)
