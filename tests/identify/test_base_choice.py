"""The base parameters chosen by a rule that rounding cannot change (course notes, chapter 5, the
dynamic model linear in the inertial parameters): the first columns, in the standard order, that the
columns before them do not span. QR with column pivoting chose among columns of equal norm by their
rounding: an AMD and an Intel processor gave the Puma different (equivalent) sets, and permuting the
regressor's rows flipped it on every one of 20 tries."""

from __future__ import annotations

import numpy as np
import pytest

from manip.identify.base import from_regressor, random_states
from manip.identify.regress import layout, stacked
from manip.robot import Robot


@pytest.fixture(scope="module", params=["puma560", "ur5"])
def regressor(request):
    robot = Robot.load(request.param)
    lay = layout(robot, None)
    return stacked(robot, lay, *random_states(robot, 4 * lay.p // robot.nv + 20, 0)), lay


def _residual(A: np.ndarray, y: np.ndarray) -> float:
    """|y - A x| / |y| for the least-squares x (numpy's SVD-based solver)."""
    if A.shape[1] == 0:
        return 1.0
    x = np.linalg.lstsq(A, y, rcond=None)[0]
    return float(np.linalg.norm(y - A @ x) / np.linalg.norm(y))


def test_the_base_columns_are_the_first_the_earlier_ones_do_not_span(regressor):
    W, lay = regressor
    base = from_regressor(W, lay)
    chosen = set(base.index.tolist())
    zero = set(lay.names.index(n) for n in base.unidentifiable)
    for j in range(W.shape[1]):
        if j in zero:
            assert np.linalg.norm(W[:, j]) <= 1e-9 * np.linalg.norm(W, axis=0).max()
            continue
        before = [k for k in base.index if k < j]
        r = _residual(W[:, before], W[:, j])
        if j in chosen:
            assert r > 1e-3, lay.names[j]  # a base column is independent of the base columns before it
        else:
            assert r < 1e-10, lay.names[j]  # any other column lies in their span
    assert np.linalg.matrix_rank(W) == base.b


def test_the_choice_survives_row_order_and_rounding(regressor):
    W, lay = regressor
    first = from_regressor(W, lay)
    rng = np.random.default_rng(1)
    for _ in range(10):
        Wp = W[rng.permutation(len(W))] * (1.0 + 1e-12 * rng.standard_normal(W.shape))
        other = from_regressor(Wp, lay)
        assert np.array_equal(other.index, first.index)
        assert np.abs(other.K - first.K).max() < 1e-8  # the same formulas (printing may round a tie apart)
