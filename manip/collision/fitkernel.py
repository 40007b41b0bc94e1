"""The compiled loops of the sphere fit (:mod:`manip.collision.spherefit`): the distance from points to
a triangle mesh, the inside test of a closed mesh, the shrinking balls of surface samples. numba
compiles them on the first fit (or loads them from its cache); they take plain float64 arrays."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def mesh_inside(X, A, B, C, tx, ty):  # pragma: no cover - compiled
    """[m] bool: an odd number of the triangles crossed by the ray from X + (tx, ty, 0) up z."""
    out = np.zeros(X.shape[0], dtype=np.bool_)
    for i in range(X.shape[0]):
        x, y, z = X[i, 0] + tx, X[i, 1] + ty, X[i, 2]
        n = 0
        for t in range(A.shape[0]):
            e1x, e1y = B[t, 0] - A[t, 0], B[t, 1] - A[t, 1]
            e2x, e2y = C[t, 0] - A[t, 0], C[t, 1] - A[t, 1]
            det = e1x * e2y - e1y * e2x
            if det == 0.0:
                continue
            px, py = x - A[t, 0], y - A[t, 1]
            u = (px * e2y - py * e2x) / det
            v = (e1x * py - e1y * px) / det
            if u < 0.0 or v < 0.0 or u + v > 1.0:
                continue
            if A[t, 2] + u * (B[t, 2] - A[t, 2]) + v * (C[t, 2] - A[t, 2]) > z:
                n += 1
        out[i] = n % 2 == 1
    return out


@njit(cache=True, nogil=True)
def mesh_distance(X, A, B, C):  # pragma: no cover - compiled
    """[m] The distance from each point X [m, 3] to the nearest triangle (A, B, C [t, 3]): the closest
    point of each triangle by its Voronoi regions (vertices, edges, face; Ericson, Real-Time
    Collision Detection, 5.1.5)."""
    out = np.empty(X.shape[0])
    for i in range(X.shape[0]):
        best = np.inf
        for t in range(A.shape[0]):
            d2 = _point_triangle2(
                X[i, 0] - A[t, 0], X[i, 1] - A[t, 1], X[i, 2] - A[t, 2],
                B[t, 0] - A[t, 0], B[t, 1] - A[t, 1], B[t, 2] - A[t, 2],
                C[t, 0] - A[t, 0], C[t, 1] - A[t, 1], C[t, 2] - A[t, 2],
            )  # fmt: skip
            if d2 < best:
                best = d2
        out[i] = math.sqrt(best)
    return out


@njit(cache=True, nogil=True, inline="always")
def _point_triangle2(px, py, pz, bx, by, bz, cx, cy, cz):  # pragma: no cover - compiled
    """The squared distance from p to the triangle (0, b, c), all relative to its first vertex."""
    d1, d2 = bx * px + by * py + bz * pz, cx * px + cy * py + cz * pz
    if d1 <= 0.0 and d2 <= 0.0:
        return px * px + py * py + pz * pz
    qx, qy, qz = px - bx, py - by, pz - bz  # p - b
    d3, d4 = bx * qx + by * qy + bz * qz, cx * qx + cy * qy + cz * qz
    if d3 >= 0.0 and d4 <= d3:
        return qx * qx + qy * qy + qz * qz
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return (px - v * bx) ** 2 + (py - v * by) ** 2 + (pz - v * bz) ** 2
    rx, ry, rz = px - cx, py - cy, pz - cz  # p - c
    d5, d6 = bx * rx + by * ry + bz * rz, cx * rx + cy * ry + cz * rz
    if d6 >= 0.0 and d5 <= d6:
        return rx * rx + ry * ry + rz * rz
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return (px - w * cx) ** 2 + (py - w * cy) ** 2 + (pz - w * cz) ** 2
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return (qx - w * (cx - bx)) ** 2 + (qy - w * (cy - by)) ** 2 + (qz - w * (cz - bz)) ** 2
    den = 1.0 / (va + vb + vc)
    v, w = vb * den, vc * den
    return (px - v * bx - w * cx) ** 2 + (py - v * by - w * cy) ** 2 + (pz - v * bz - w * cz) ** 2


@njit(cache=True, nogil=True)
def shrinking_balls(S, N, limit):  # pragma: no cover - compiled
    """[n] The shrinking ball's radius of each sample (see :func:`medial`)."""
    out = np.empty(S.shape[0])
    for i in range(S.shape[0]):
        best = limit
        for j in range(S.shape[0]):
            dx, dy, dz = S[i, 0] - S[j, 0], S[i, 1] - S[j, 1], S[i, 2] - S[j, 2]
            along = dx * N[i, 0] + dy * N[i, 1] + dz * N[i, 2]
            if along > 1e-9:
                r = (dx * dx + dy * dy + dz * dz) / (2.0 * along)
                if r < best:
                    best = r
        out[i] = best
    return out


@njit(cache=True, nogil=True)
def coverage(X, S, R):  # pragma: no cover - compiled
    """[m, n] float32: 1 where the sample S[j] lies within R[i] of the centre X[i], else 0."""
    out = np.zeros((X.shape[0], S.shape[0]), dtype=np.float32)
    for i in range(X.shape[0]):
        r2 = R[i] * R[i]
        for j in range(S.shape[0]):
            dx, dy, dz = X[i, 0] - S[j, 0], X[i, 1] - S[j, 1], X[i, 2] - S[j, 2]
            if dx * dx + dy * dy + dz * dz <= r2:
                out[i, j] = 1.0
    return out


@njit(cache=True, nogil=True)
def outside_all(P, C, R):  # pragma: no cover - compiled
    """[n] bool: the points P [n, 3] outside every sphere (C [k, 3], R [k]): |p - c|^2 > r^2 for each."""
    out = np.ones(P.shape[0], dtype=np.bool_)
    for i in range(P.shape[0]):
        for k in range(C.shape[0]):
            dx, dy, dz = P[i, 0] - C[k, 0], P[i, 1] - C[k, 1], P[i, 2] - C[k, 2]
            if dx * dx + dy * dy + dz * dz <= R[k] * R[k]:
                out[i] = False
                break
    return out


@njit(cache=True, nogil=True)
def owner_radii(P, C, R):  # pragma: no cover - compiled
    """[k] Each sphere's farthest sample, the samples P [n, 3] given each to the sphere (C [k, 3], R [k])
    of least |p - c| - r (the first on ties); 0 for a sphere that owns none."""
    out = np.zeros(C.shape[0])
    for i in range(P.shape[0]):
        best, arg, dist = np.inf, 0, 0.0
        for k in range(C.shape[0]):
            dx, dy, dz = P[i, 0] - C[k, 0], P[i, 1] - C[k, 1], P[i, 2] - C[k, 2]
            d = math.sqrt(dx * dx + dy * dy + dz * dz)
            if d - R[k] < best:
                best, arg, dist = d - R[k], k, d
        if dist > out[arg]:
            out[arg] = dist
    return out


@njit(cache=True, nogil=True)
def sphere_gaps(W, r, start, pa, pb, stop):  # pragma: no cover - compiled
    """[N, P] The smallest gap |c - c'| - r - r' between the spheres of geometry pa[k] and those of pb[k]
    (geometry g's spheres are W[:, start[g]:start[g + 1]] [N, ., 3], radii r) at each of the N
    configurations; a pair stops at its first gap <= ``stop`` (that gap: -inf for the smallest)."""
    N, P = W.shape[0], pa.shape[0]
    out = np.empty((N, P))
    for n in range(N):
        for k in range(P):
            best = np.inf
            for i in range(start[pa[k]], start[pa[k] + 1]):
                for j in range(start[pb[k]], start[pb[k] + 1]):
                    dx, dy, dz = W[n, i, 0] - W[n, j, 0], W[n, i, 1] - W[n, j, 1], W[n, i, 2] - W[n, j, 2]
                    g = math.sqrt(dx * dx + dy * dy + dz * dz) - r[i] - r[j]
                    if g < best:
                        best = g
                if best <= stop:
                    break
            out[n, k] = best
    return out


__all__ = ["mesh_distance", "mesh_inside", "shrinking_balls", "coverage", "outside_all", "owner_radii", "sphere_gaps"]
