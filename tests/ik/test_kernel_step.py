"""The compiled kernel's damped step (manip/ik/numerical/damped.py): the six-row version written out
on scalars and the general loop both solve step = Jr^T (Jr Jr^T + lam I)^-1 e, checked against
numpy's dense solve (an independent LAPACK factorisation), on well- and ill-conditioned Jacobians."""

from __future__ import annotations

import numpy as np
import pytest

from manip.ik.numerical import damped


def _reference(Jr, e, lam):
    return Jr.T @ np.linalg.solve(Jr @ Jr.T + lam * np.eye(len(Jr)), e)


@pytest.mark.parametrize("nv", [6, 7, 9])
@pytest.mark.parametrize("lam", [1e-12, 1e-3, 0.5])
def test_six_rows_written_out_solve_the_damped_normal_equations(nv, lam):
    rng = np.random.default_rng(nv)
    for _ in range(20):
        Jr, e = rng.standard_normal((6, nv)), rng.standard_normal(6)
        step = np.empty(nv)
        damped.damped_step6(Jr, e, lam, step)
        np.testing.assert_allclose(step, _reference(Jr, e, lam), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("m", [2, 3, 5, 6])
def test_general_step_solves_the_damped_normal_equations(m):
    rng = np.random.default_rng(m)
    for _ in range(20):
        Jr, e, lam = rng.standard_normal((m, 7)), rng.standard_normal(m), 1e-3
        A, L, y, step = np.zeros((m, m)), np.zeros((m, m)), np.empty(m), np.empty(7)
        damped.damped_step(Jr, e, lam, A, L, y, step)
        np.testing.assert_allclose(step, _reference(Jr, e, lam), rtol=1e-9, atol=1e-12)


def test_both_versions_at_a_singularity():
    """A rank-4 Jacobian (two equal columns, two zero ones: a wrist singularity) with light damping:
    both versions stay finite and solve the damped equations (condition number about 1e6)."""
    rng = np.random.default_rng(3)
    Jr, e, lam = rng.standard_normal((6, 7)), rng.standard_normal(6), 1e-6
    Jr[:, 4] = Jr[:, 3]
    Jr[:, 5:] = 0.0
    a, b = np.empty(7), np.empty(7)
    damped.damped_step6(Jr, e, lam, a)
    damped.damped_step(Jr, e, lam, np.zeros((6, 6)), np.zeros((6, 6)), np.empty(6), b)
    ref = _reference(Jr, e, lam)
    for got in (a, b):
        assert np.isfinite(got).all()
        np.testing.assert_allclose(got, ref, rtol=1e-6, atol=1e-6 * np.abs(ref).max())


def test_the_kernels_cache_follows_the_step_it_links_in():
    """numba caches kernel.py's machine code keyed by kernel.py alone; the digest of damped.py beside
    that cache (manip._util.kernelcache.drop_stale) makes an edit of the step recompile the kernel."""
    from pathlib import Path

    from manip._util import kernelcache
    from manip.ik.numerical import kernel

    folder = getattr(kernel.solve_all._cache, "_cache_path", None)
    if folder is None:
        pytest.skip("numba caching is off")
    marker = Path(folder) / "kernel.depends"
    assert marker.read_text() == kernelcache._digest([Path(damped.__file__)])
