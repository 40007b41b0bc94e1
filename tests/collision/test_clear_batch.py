"""SphereChecker.clear_batch: each row clear of every checked pair by more than ``by`` beyond the
threshold, against the independent numpy reference of the sphere distances
(tests/collision/test_sphere_batch_simd.py's ``reference``: Pinocchio's forward kinematics and closed
forms), at several levels; its input refused by name."""

from __future__ import annotations

import numpy as np
import pytest

from manip.errors import ManipError
from tests.collision.test_sphere_batch_simd import reference


@pytest.mark.parametrize("by", [0.0, 0.005, 0.02, 0.06])
def test_clear_batch_is_the_reference_at_each_level(bench_panda, by):
    s, checker = bench_panda
    Q = s.robot.random_q(np.random.default_rng(7), 1500)
    ref = reference(s, checker.world, Q) - checker.world.threshold
    got = checker.clear_batch(Q, by)
    decided = np.abs(ref - by) > 1e-9  # rounding at the level itself aside
    assert 20 < int((ref > by).sum()) < 1480  # both answers are tested
    assert np.array_equal(got[decided], ref[decided] > by)
    # the world it raises is kept apart: the checker's own answers are unchanged afterwards
    assert np.array_equal(checker.free_batch(Q), checker.clearance_batch(Q) > checker.world.threshold)


@pytest.mark.parametrize("by", [-0.01, float("nan"), "far"])
def test_clear_batch_refuses_a_bad_level(bench_panda, by):
    _, checker = bench_panda
    with pytest.raises(ManipError, match="by"):
        checker.clear_batch(np.zeros((2, checker.nq)), by)
