"""mass_matrix's fast test where a joint translates (manip.robot.dynamics.mass_matrix_q_limit): the
translations' coordinates below 1e100 keep M finite, so M's diagonal need not be summed. Checked on
every arm with prismatic joints here against Pinocchio's own CRBA on a Data of its own (the bound's
claim), beyond the limit against the validating path, and on models where no bound is claimed."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.errors import MimicWarning, ShapeError
from manip.robot.dynamics import Q_LIMIT, mass_matrix_q_limit

PRISMATIC = ["cartesian", "stanford", "cylindrical", "scara", "panda", "baxter"]


def _load(name: str) -> Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MimicWarning)
        return Robot.load(name)


@pytest.mark.filterwarnings("ignore:overflow encountered", "ignore:invalid value encountered")
@pytest.mark.parametrize("name", PRISMATIC)
def test_translations_below_the_limit_keep_the_mass_matrix_finite(name):
    robot = _load(name)
    limit, idx = mass_matrix_q_limit(robot.model)
    assert limit == Q_LIMIT and idx, name
    assert sorted(idx) == [j.idx_q for j in robot.model.joints[1:] if j.shortname().startswith("JointModelP")]
    m, d = robot.model, robot.model.createData()
    rng = np.random.default_rng(3)
    for trial in range(200):
        q = robot.random_q(rng)
        # each translation anywhere up to just below the limit, either sign, all at once or one
        for i in idx if trial % 2 else [idx[trial // 2 % len(idx)]]:
            q[i] = rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(0, 100) * (1 - 1e-15)
        ref = pin.crba(m, d, q)
        assert np.isfinite(ref).all(), (name, q)  # the bound's claim, on Pinocchio alone
        np.testing.assert_array_equal(robot.mass_matrix(q), ref)
    for big in (Q_LIMIT, 1e150, 1e200, 1e308, np.inf, np.nan):  # the validating path: finite or named
        for sign in (1.0, -1.0):
            q = robot.random_q(rng)
            q[idx[0]] = sign * big
            try:
                M = robot.mass_matrix(q)
            except ShapeError as e:
                assert e.argument == "q"
                continue
            assert np.isfinite(big) and np.isfinite(M).all()
            np.testing.assert_array_equal(M, pin.crba(m, d, q))


@pytest.mark.parametrize("name", ["puma560", "solo12", "tiago"])
def test_no_limit_where_a_joint_is_neither(name):
    """Only rotations (no translation to bound: the limit holds trivially, and the fast test does not
    use it), a free flyer (quaternion) and continuous joints (cos, sin): no bound claimed."""
    robot = _load(name)
    got = mass_matrix_q_limit(robot.model)
    if name == "puma560":
        assert got == (Q_LIMIT, ())
    else:
        assert got is None
        with pytest.raises(ShapeError):  # the diagonal test is still there
            robot.mass_matrix(np.full(robot.nq, np.nan))


def test_no_limit_where_the_masses_would_overflow_it():
    """A model whose masses make M overflow below the limit claims none (the bound of M's entries is
    taken with the bodies moved that far)."""
    model = _load("cartesian").model.copy()
    for i in range(1, model.njoints):
        Y = model.inertias[i]
        model.inertias[i] = pin.Inertia(Y.mass * 1e150, Y.lever, Y.inertia * 1e150)
    assert mass_matrix_q_limit(model) is None
    assert mass_matrix_q_limit(model, limit=1.0) is not None
