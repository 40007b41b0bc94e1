"""Batch IK's seed index (private): the compiled kernel's seed library sorted into a grid of cubes
over the poses' positions, and for each target the k library poses nearest to it by the ranking of
:mod:`.seeds`, |p - p*|^2 + w (3 - trace(R^T R*)), among those in the target's cube and its 26
neighbours (rings of cubes further out only while fewer than k were found).

Not the exact k nearest of the whole library: a pose two cubes away (about 0.1 m per cube on the
Panda) is skipped even when its rotation is closer. Measured on the Panda (16,384 poses, 2 per cube
of the bounding box), its seeds converge as often as the exact ranking's (first attempt 86.7 %
against 87.5 %, 9.0 iterations per target in all against 8.6) from about 1/10 of the poses: 3 us
per target for k = 1 under load against 16 us for the exact search and 6 us for the old brute force
over 4096. numba, ``cache=True`` like :mod:`.kernel`; imported with it, on the first large batch.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def nearest(F, starts, origin, h, dims, P_t, R_t, w, out):
    """Rows [n x k] (``out``, in place; k = out.shape[1], nearest first) of the library poses F
    [K x 12] ([p, R flat], sorted by cube; cube c holds rows starts[c]..starts[c + 1] - 1; cubes of
    side h from ``origin``, ``dims`` per axis, x-major) nearest to the targets P_t [n x 3], R_t [n x 9]
    (rotation weight w; 0: position alone), as the module doc says. Fewer than k poses in the library:
    the rest -1."""
    # One function of 50-odd lines on purpose: the rings, the cubes of each and the insertion of a
    # closer pose share the running k least (best, idx); helpers would pass them all around.
    k = out.shape[1]
    nx, ny, nz = dims[0], dims[1], dims[2]
    best = np.empty(k)
    idx = np.empty(k, dtype=np.int64)
    for t in range(P_t.shape[0]):
        best[:] = np.inf
        idx[:] = -1
        px, py, pz = P_t[t, 0], P_t[t, 1], P_t[t, 2]
        cx = min(max(int(math.floor((px - origin[0]) / h)), 0), nx - 1)
        cy = min(max(int(math.floor((py - origin[1]) / h)), 0), ny - 1)
        cz = min(max(int(math.floor((pz - origin[2]) / h)), 0), nz - 1)
        r = 0
        while True:
            for ix in range(max(cx - r, 0), min(cx + r, nx - 1) + 1):
                for iy in range(max(cy - r, 0), min(cy + r, ny - 1) + 1):
                    for iz in range(max(cz - r, 0), min(cz + r, nz - 1) + 1):
                        if max(abs(ix - cx), abs(iy - cy), abs(iz - cz)) != r:
                            continue  # an inner cube: scanned in an earlier ring
                        c = (ix * ny + iy) * nz + iz
                        for j in range(starts[c], starts[c + 1]):
                            dx, dy, dz = F[j, 0] - px, F[j, 1] - py, F[j, 2] - pz
                            tr = 0.0
                            for m in range(9):
                                tr += F[j, 3 + m] * R_t[t, m]
                            d = dx * dx + dy * dy + dz * dz + w * (3.0 - tr)
                            if d < best[k - 1]:
                                pos = k - 1
                                while pos > 0 and best[pos - 1] > d:
                                    best[pos] = best[pos - 1]
                                    idx[pos] = idx[pos - 1]
                                    pos -= 1
                                best[pos] = d
                                idx[pos] = j
            whole = cx - r <= 0 and cy - r <= 0 and cz - r <= 0
            whole = whole and cx + r >= nx - 1 and cy + r >= ny - 1 and cz + r >= nz - 1
            if whole or (r >= 1 and idx[k - 1] >= 0):
                break
            r += 1
        out[t] = idx


__all__: list[str] = []
