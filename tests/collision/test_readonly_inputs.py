"""Read-only inputs to the sphere checker (a frozen PlanResult's path, rows of an array marked
``setflags(write=False)``) reach its kernels as writable copies: numba compiles a read-only array as a
type of its own, so each kernel would be compiled a second time (the edge check's five functions, 6 s
of CPU on a fresh install). The answers are the same either way."""

from __future__ import annotations

import numpy as np
import pytest

from manip.collision import _sphere_kernel as K


@pytest.fixture(scope="module")
def checker(bench_panda):
    return bench_panda


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


def test_read_only_arrays_add_no_compiled_signature(checker):
    s, c = checker
    rng = np.random.default_rng(5)
    Q = s.robot.random_q(rng, 8)
    want = (c.free(Q[0]), c.motion_free(Q[0], Q[1]), c.free_batch(Q), c.first_unsafe(Q))
    kernels = (K.config_free, K.motion_free_count, K.free_batch, K.first_unsafe)
    before = [len(k.signatures) for k in kernels]
    R = _frozen(Q)
    got = (c.free(R[0]), c.motion_free(R[0], R[1]), c.free_batch(R), c.first_unsafe(R))
    assert [len(k.signatures) for k in kernels] == before
    assert got[0] == want[0] and got[1] == want[1] and got[3] == want[3]
    assert np.array_equal(got[2], want[2])
    assert not R.flags.writeable  # the caller's array is left as it was
