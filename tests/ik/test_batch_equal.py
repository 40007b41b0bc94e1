"""Batch IK gives the same answer wherever its chunks run (issue 26, "Cluster results that differ").

solve_batch cuts its targets into chunks by one rule (manip.distributed.seeded_chunks), here and on
a cluster alike, and every chunk takes the path the whole batch's size chooses: the results here,
on a local Dask cluster and chunk by chunk by hand are equal bit for bit, on sizes that are not a
multiple of the chunk (so the last chunk is short) and on both paths (compiled kernel, numpy).
"""

from __future__ import annotations

import numpy as np
import pytest

from manip import Robot, ik
from manip.distributed import runner as _parallel
from manip.ik.numerical import batch as _batch

FIELDS = ("q", "success", "position_error", "rotation_error", "iterations")


def _equal(a, b) -> bool:
    return all(np.array_equal(getattr(a, f), getattr(b, f)) for f in FIELDS)


def _targets(robot: Robot, n: int, seed: int) -> np.ndarray:
    """n targets: FK of random configurations, every fifth moved out of reach (so that the random
    restarts, and hence each chunk's seed, decide the answer)."""
    Ts = np.array([robot.fk(q) for q in robot.random_q(seed, n)])
    Ts[::5, 0, 3] += 2.0  # beyond the reach of the Panda and the PUMA
    return Ts


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    http = {"dashboard": False, "dashboard_address": "127.0.0.1:0"}  # in-process transport; HTTP on loopback only
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=False,
            dashboard_address=None,
            silence_logs=40,
            scheduler_kwargs=http,
            worker_dashboard_address="127.0.0.1:0",
        ) as cluster,
        distributed.Client(cluster) as c,
    ):
        yield c


def test_seeded_chunks_is_the_one_rule():
    """Chunk boundaries cover range(n) in order, the last one short, and chunk k has chunk_seed(seed, k)."""
    plan = _parallel.seeded_chunks(2500, 1000, 7)
    assert [(a, b) for a, b, _ in plan] == [(0, 1000), (1000, 2000), (2000, 2500)]
    assert [s for _, _, s in plan] == [_parallel.chunk_seed(7, k) for k in range(3)]
    assert _parallel.seeded_chunks(0, 10, 1) == [] and _parallel.seeded_chunks(3, 10, None) == [(0, 3, None)]


def test_panda_batch_on_a_cluster_equals_the_batch_here(client, monkeypatch):
    """2,500 Panda targets in chunks of 1,000 (the last 500): the compiled kernel for every chunk,
    short or not; here, on the cluster and by hand (each chunk alone with its seed), equal bit for bit."""
    panda = Robot.load("panda")
    Ts = _targets(panda, 2500, 3)
    assert len(Ts) >= _batch.KERNEL_TARGETS and len(Ts) % 1000
    paths = []
    compiled, stacked = _batch._solve_compiled, _batch.solve_stacked
    monkeypatch.setattr(_batch, "_solve_compiled", lambda *a: paths.append(("kernel", len(a[1]))) or compiled(*a))
    monkeypatch.setattr(_batch, "solve_stacked", lambda *a: paths.append(("numpy", len(a[4]))) or stacked(*a))
    options = dict(restarts=3, seed=11, progress=False, chunk_targets=1000)
    here = ik.solve_batch(panda, Ts, **options)
    assert paths == [("kernel", 1000), ("kernel", 1000), ("kernel", 500)]
    there = ik.solve_batch(panda, Ts, client=client, **options)
    assert _equal(here, there)
    assert sorted(paths[3:]) == sorted(paths[:3])  # the workers took the same paths
    monkeypatch.setattr(_batch, "KERNEL_TARGETS", 1)  # by hand: each chunk alone, on the kernel
    parts = [
        ik.solve_batch(panda, Ts[a:b], restarts=3, seed=s, progress=False)
        for a, b, s in _parallel.seeded_chunks(2500, 1000, 11)
    ]
    assert all(
        _equal(part, _slice(here, a, b)) for part, (a, b, _) in zip(parts, _parallel.seeded_chunks(2500, 1000, 11))
    )
    assert 0.5 < here.success_rate < 0.95  # the reachable targets solved, the moved ones not
    assert not here.success[::5].any()


def _slice(result, a: int, b: int):
    return type(result)(*(getattr(result, f)[a:b] for f in FIELDS))


def test_numpy_path_on_a_cluster_equals_the_batch_here(client):
    """A small batch (the numpy path for every chunk), 201 PUMA targets in chunks of 64: here and on
    the cluster (two worker threads: each builds its own robot), equal bit for bit; a q0 per target
    and a common q0 are cut with the targets."""
    puma = Robot.load("puma560")
    Ts = _targets(puma, 201, 5)
    q0 = puma.random_q(9, 201)
    for start in (None, q0, q0[0]):
        options = dict(q0=start, restarts=1, seed=4, progress=False, chunk_targets=64)
        here = ik.solve_batch(puma, Ts, **options)
        there = ik.solve_batch(puma, Ts, client=client, **options)
        assert _equal(here, there)
    empty = ik.solve_batch(puma, Ts[:0], client=client, progress=False)
    assert empty.q.shape == (0, 6) and empty.success.shape == (0,)


def test_chunk_targets_is_checked():
    puma = Robot.load("puma560")
    from manip.errors import ArgumentError, ShapeError

    with pytest.raises(ArgumentError, match="chunk_targets"):
        ik.solve_batch(puma, puma.fk(puma.neutral())[None], chunk_targets=0)
    with pytest.raises(ShapeError, match="chunk_targets"):
        ik.solve_batch(puma, puma.fk(puma.neutral())[None], chunk_targets=1.5)


def test_each_thread_builds_its_own_robot():
    """Two threads never share a rebuilt Robot (its one pin.Data): the spec cache is per thread."""
    import threading

    spec = Robot.load("puma560").spec()
    mine, theirs = spec.build(), []
    thread = threading.Thread(target=lambda: theirs.append(spec.build()))
    thread.start()
    thread.join()
    assert mine is spec.build() and theirs[0] is not mine and theirs[0].data is not mine.data
