"""Linear algebra shared by the packages (private)."""

from __future__ import annotations

import numpy as np


def independent_columns(A: np.ndarray, tol: float) -> np.ndarray:
    """The columns of ``A`` [m x n] kept, in order, each when its norm is above ``tol`` times the largest
    and its normalised part outside the span of those kept before it exceeds ``tol`` (Gram-Schmidt,
    orthogonalised twice: enough, Kahan): a rank-revealing QR with the priority of the column order
    instead of pivoting by size, so that rounding cannot choose between columns of equal norm.
    Returns their indices [k] (int64)."""
    norms = np.linalg.norm(A, axis=0)
    top = norms.max(initial=0.0)
    basis = np.zeros((A.shape[0], min(A.shape)))
    keep: list[int] = []
    for k in range(A.shape[1]):
        if not norms[k] > tol * top:  # no effect on any row
            continue
        B = basis[:, : len(keep)]
        c = A[:, k] / norms[k]
        for _ in range(2):
            c = c - B @ (B.T @ c)
        r = float(np.linalg.norm(c))
        if r > tol and len(keep) < basis.shape[1]:
            basis[:, len(keep)] = c / r
            keep.append(k)
    return np.array(keep, dtype=np.int64)
