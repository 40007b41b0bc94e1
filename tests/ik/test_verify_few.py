"""Batch IK's verification of a few configurations (manip/ik/numerical/batch.py, _verify_few: the
retries' rounds, Pinocchio per configuration) against the stacked chain's FK that verifies the large
batches (another implementation, checked against Pinocchio when built): the same position and
rotation errors for every task's rows, the target's gap added, the limits' verdict the same."""

from __future__ import annotations

import warnings
from types import SimpleNamespace

import numpy as np
import pytest

from manip import Robot
from manip.ik.numerical import batch as _batch
from manip.ik.numerical.limits import finite_bounds


@pytest.fixture(scope="module")
def panda():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the Panda's mimic fingers
        return Robot.load("panda")


@pytest.mark.parametrize("rows", [[0, 1, 2, 3, 4, 5], [0, 1, 2], [3, 4, 5], [0, 1, 5]])
def test_a_few_are_verified_as_the_stacked_chain_verifies_many(panda, rows, monkeypatch):
    rng = np.random.default_rng(len(rows))
    n = 3 * _batch._FEW
    Q = panda.random_q(rng, n)
    Q[0, 0] = panda.upper[0] + 0.1  # outside the limits
    Ts = np.array([panda.fk(q) for q in panda.random_q(rng, n)])
    Ts[1] = panda.fk(Q[1])  # on target
    fid = panda.frame_id(None)
    problem = SimpleNamespace(R_t=Ts[:, :3, :3], p_t=Ts[:, :3, 3], gap=rng.uniform(0.0, 1e-12, n))
    lo, hi = finite_bounds(panda)
    chain = _batch._stacked_chain(panda, fid, lo, hi)
    rows = np.array(rows)
    ref = _batch._verify_all(panda, Q, fid, problem, rows, chain)  # n > _FEW: the chain's stacked FK
    k = _batch._FEW
    few = SimpleNamespace(R_t=problem.R_t[:k], p_t=problem.p_t[:k], gap=problem.gap[:k])
    calls, few_path = [], _batch._verify_few
    monkeypatch.setattr(_batch, "_verify_few", lambda *a: calls.append(len(a[1])) or few_path(*a))
    got = _batch._verify_all(panda, Q[:k], fid, few, rows, chain)
    assert calls == [k]  # Pinocchio per configuration, not the chain
    np.testing.assert_allclose(got[0], ref[0][:k], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(got[1], ref[1][:k], rtol=1e-12, atol=1e-14)
    assert np.array_equal(got[2], ref[2][:k]) and not got[2][0]
    assert got[0][1] <= 1e-12 and got[1][1] <= 1e-12 + problem.gap[1]
    assert (got[0][2:] > 1e-3).all() if rows.min() < 3 else not got[0].any()
