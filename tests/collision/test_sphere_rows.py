"""The sphere kernel's one compiled check (``rows``) behind every entry point, and its sin / cos:
the batch and a single configuration agree with the check taken one configuration at a time (an
edge's chunked samples: tests/collision/test_sphere_advance.py), and ``sincos`` agrees with numpy's
sin and cos."""

from __future__ import annotations

import numpy as np
import pytest

from manip.collision import _sphere_kernel as K


@pytest.fixture(scope="module")
def panda(bench_panda):
    return bench_panda


def test_sincos_is_numpys_within_1e_15():
    xs = np.concatenate(
        [
            np.linspace(-20.0, 20.0, 200_001),
            np.random.default_rng(0).uniform(-K.SINCOS_RANGE, K.SINCOS_RANGE, 100_000),
            np.arange(-64, 65) * (np.pi / 4),  # the quadrants' edges
            [0.0, -0.0, 1e-300, K.SINCOS_RANGE, -K.SINCOS_RANGE],
        ]
    )
    got = np.array([K.sincos(x) for x in xs[::97]] + [K.sincos(x) for x in xs[-140:]])
    ref = np.concatenate([xs[::97], xs[-140:]])
    assert np.abs(got[:, 0] - np.cos(ref)).max() <= 1e-15
    assert np.abs(got[:, 1] - np.sin(ref)).max() <= 1e-15
    for x in (np.nan, np.inf, -np.inf):
        assert all(np.isnan(K.sincos(x)))
    assert np.allclose(K.sincos(1e20), (np.cos(1e20), np.sin(1e20)), atol=0)  # libm beyond the range


def test_batch_and_single_agree_with_one_check_at_a_time(panda):
    s, checker = panda
    w = checker.world
    rng = np.random.default_rng(3)
    Q = s.robot.random_q(rng, 300)
    batch = checker.free_batch(Q)
    thr = w.threshold
    scratch = K.new_scratch(w)
    one = np.array([K.check(q, w, scratch, thr + 1e-12, thr) > thr for q in Q])
    assert (batch == one).all() and (batch == [checker.free(q) for q in Q]).all()
    clear = checker.clearance_batch(Q)
    # the batch checks its rows side by side with other culling tests than one row alone: the same
    # spheres' distances, but a pair found far rounds its bound by an ulp differently (4e-17 m)
    assert np.allclose(clear, [K.check(q, w, scratch, 1e3, -1e300) for q in Q], rtol=0, atol=1e-15)
