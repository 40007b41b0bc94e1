"""The point-cloud kernel (numba): the octree cells a cloud's balls meet (manip.collision.pointcloud).

A cell of side r (aligned at multiples of r) is marked when the ball of radius rho about a point meets
it: the distance from the point to the cell's box is at most rho. Compiled on first use (a few
seconds), cached on disk like the other kernels.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def mark_grid(points, r, rho, k, origin, dims, grid):
    """Mark in ``grid`` [dims product, uint8] every cell (index relative to ``origin`` [3 int]) met by
    a ball of radius ``rho`` about a point of ``points`` [N x 3]; cells within k of the point's own."""
    lim = rho * rho * (1 + 1e-12) + 1e-24
    ny, nz = dims[1], dims[2]
    for n in range(points.shape[0]):
        b0 = np.floor(points[n, 0] / r)
        b1 = np.floor(points[n, 1] / r)
        b2 = np.floor(points[n, 2] / r)
        f0, f1, f2 = points[n, 0] - b0 * r, points[n, 1] - b1 * r, points[n, 2] - b2 * r
        i0, i1, i2 = int(b0) - origin[0], int(b1) - origin[1], int(b2) - origin[2]
        for a in range(-k, k + 1):
            g0 = _gap(a, r, f0)
            if g0 > lim:
                continue
            for b in range(-k, k + 1):
                g1 = g0 + _gap(b, r, f1)
                if g1 > lim:
                    continue
                row = ((i0 + a) * ny + (i1 + b)) * nz + i2
                for c in range(-k, k + 1):
                    if g1 + _gap(c, r, f2) <= lim:
                        grid[row + c] = 1


@njit(cache=True, nogil=True)
def cell_keys(points, r, rho, k, out):
    """Like :func:`mark_grid` for a cloud too wide for a dense grid: the marked cells' keys (each
    coordinate + 2^20 in 21 bits) written to ``out``, their count returned (``out`` holds N (2k+1)^3)."""
    lim = rho * rho * (1 + 1e-12) + 1e-24
    m = 0
    off = 1 << 20
    for n in range(points.shape[0]):
        b0 = np.floor(points[n, 0] / r)
        b1 = np.floor(points[n, 1] / r)
        b2 = np.floor(points[n, 2] / r)
        f0, f1, f2 = points[n, 0] - b0 * r, points[n, 1] - b1 * r, points[n, 2] - b2 * r
        for a in range(-k, k + 1):
            g0 = _gap(a, r, f0)
            if g0 > lim:
                continue
            for b in range(-k, k + 1):
                g1 = g0 + _gap(b, r, f1)
                if g1 > lim:
                    continue
                for c in range(-k, k + 1):
                    if g1 + _gap(c, r, f2) <= lim:
                        x, y, z = int(b0) + a + off, int(b1) + b + off, int(b2) + c + off
                        out[m] = (x << 42) | (y << 21) | z
                        m += 1
    return m


@njit(cache=True, nogil=True)
def _gap(o, r, f):
    """The squared distance along one axis from a point at f in [0, r) of its cell to the cell o away."""
    lo = o * r - f
    if lo > 0:
        return lo * lo
    hi = -(lo + r)
    return hi * hi if hi > 0 else 0.0
