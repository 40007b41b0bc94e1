"""The batch IK's small float32 products run with BLAS on one thread (issue 27: multithreaded
OpenBLAS made the batch 10x slower beside busy processes). Checked by what BLAS reports inside the
products, not by timing (bench_blas_threads.py measures the speed); the ranking is checked against
an independent float64 distance."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from threadpoolctl import threadpool_info, threadpool_limits

from manip import Robot, ik
from manip._util.blas import single_threaded
from manip.ik.numerical import seeds as _seeds


def _blas_threads() -> list[int]:
    return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]


@pytest.fixture
def two_threads():
    """BLAS at two threads whatever the environment set (restored after)."""
    with threadpool_limits(limits=2, user_api="blas"):
        yield


class _Probe(np.ndarray):
    """The seed matrix, recording the BLAS threads each time it enters a product (``u @ A``)."""

    seen: list[list[int]] = []

    def __rmatmul__(self, other):
        _Probe.seen.append(_blas_threads())
        return np.asarray(other) @ np.asarray(self)


def test_single_threaded_limits_and_restores(two_threads):
    before = _blas_threads()
    assert before and all(n == 2 for n in before)
    with single_threaded():
        assert all(n == 1 for n in _blas_threads())
        with single_threaded():  # nested: still one, and the outer exit restores
            assert all(n == 1 for n in _blas_threads())
        assert all(n == 1 for n in _blas_threads())
    assert _blas_threads() == before
    with pytest.raises(KeyError), single_threaded():  # an exception inside restores too
        raise KeyError("x")
    assert _blas_threads() == before


def test_concurrent_blocks_restore_the_original_limits(two_threads):
    before, inside, start = _blas_threads(), [], threading.Barrier(4)

    def work():
        start.wait()
        for _ in range(50):
            with single_threaded():
                inside.append(_blas_threads())

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert inside and all(n == 1 for seen in inside for n in seen)
    assert _blas_threads() == before


def test_the_seed_ranking_runs_single_threaded_and_ranks_by_distance(two_threads, monkeypatch):
    robot = Robot.load("puma560")
    lib = _seeds.seed_library(robot)
    A = _seeds.seed_matrix(lib)
    monkeypatch.setattr(_seeds, "seed_matrix", lambda library: A.view(_Probe))
    _Probe.seen = []
    rng = np.random.default_rng(3)
    Ts = np.array([robot.fk(q) for q in robot.random_q(rng, 40)])
    R_t, p_t = Ts[:, :3, :3], Ts[:, :3, 3]
    idx = _seeds.nearest_seeds(lib, R_t, p_t, 16)
    assert _Probe.seen and all(n == 1 for seen in _Probe.seen for n in seen)
    assert all(n == 2 for n in _blas_threads())  # restored after the ranking
    # independent: the float64 distance |p - p*|^2 + w (3 - trace(R^T R*)) of every library pose
    G = lib[1]
    P, R = G[:, :3], G[:, 3:].reshape(-1, 3, 3)
    for t in range(len(Ts)):
        d = ((P - p_t[t]) ** 2).sum(axis=1) + 0.04 * (3 - np.einsum("kij,ij->k", R, R_t[t]))
        ranked = np.sort(d)[:16]
        np.testing.assert_allclose(d[idx[t]], ranked, rtol=0, atol=1e-5)


def test_solve_batch_products_run_single_threaded(two_threads, monkeypatch):
    robot = Robot.load("puma560")
    A = _seeds.seed_matrix(_seeds.seed_library(robot))
    monkeypatch.setattr(_seeds, "seed_matrix", lambda library: A.view(_Probe))
    _Probe.seen = []
    rng = np.random.default_rng(4)
    Ts = np.array([robot.fk(q) for q in robot.random_q(rng, 64)])
    res = ik.solve_batch(robot, Ts, progress=False, seed=0)
    assert res.success.mean() > 0.9
    assert _Probe.seen and all(n == 1 for seen in _Probe.seen for n in seen)
    assert all(n == 2 for n in _blas_threads())
