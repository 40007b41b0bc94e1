"""Spheres fitted to one shape (the fitting behind :mod:`manip.collision.spheres`).

A shape's surface is sampled with a stated covering bound ``delta``: every point of the surface lies
within ``delta`` of a sample (:func:`surface`). A triangle is sampled on the regular grid of ``n``
subdivisions, whose small triangles are congruent to the triangle scaled by ``1 / n``: every point of
it lies within ``rho / n`` of a grid point, ``rho`` the triangle's covering radius by its vertices
(:func:`covering_radius`: the circumradius of a triangle without an obtuse angle; for an obtuse one,
the farthest point lies on the longest edge). A box's faces are triangles; a cylinder's side and caps
are sampled on grids whose spacing bounds the distance in closed form (:func:`cylinder_surface`).

Spheres are chosen greedily (:func:`cover`) among candidate centres inside the shape (a grid, the
mesh's inside by the parity of a ray's crossings): a candidate's radius is its distance to the nearest sample plus
the tolerance ``tau``, so that no sphere reaches more than about ``tau + delta`` beyond the surface;
the candidate covering most uncovered samples is taken until every sample is covered (a sample no
candidate covers gets a sphere of radius ``tau`` of its own). Then every sample is given to the
sphere that holds it deepest, each radius becomes the largest distance to its samples, and every
radius grows by ``delta``: each surface point lies within ``delta`` of a sample, that sample inside a
sphere, so the point lies inside that sphere grown by ``delta`` (the triangle inequality). A sphere
is exact; a capsule is a chain of spheres on its axis, closed form (:func:`capsule`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

MAX_SAMPLES = 400_000  #: surface samples of one shape (the spacing grows past it, and delta with it)
GREEDY_SAMPLES = 1500  #: samples the greedy cover looks at (all of them fix the radii afterwards)
GRID = 15  #: candidate centres along the longest axis of the shape's bounding box (odd)


@dataclass(frozen=True)
class Surface:
    """A shape's surface samples ``points`` [n, 3] (shape frame), every surface point within ``delta``
    [m] of one, their outward ``normals`` [n, 3]; ``inside(X)`` [m, 3] -> bool [m] (solid); the
    bounding box ``lo``, ``hi``."""

    points: np.ndarray
    normals: np.ndarray
    delta: float
    inside: Callable[[np.ndarray], np.ndarray]
    lo: np.ndarray
    hi: np.ndarray


# ---------------------------------------------------------------- surfaces


def covering_radius(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """[m] The largest distance from a point of each triangle (A, B, C [m, 3]) to its nearest vertex."""
    a = np.linalg.norm(B - C, axis=1)
    b = np.linalg.norm(C - A, axis=1)
    c = np.linalg.norm(A - B, axis=1)
    longest = np.maximum(np.maximum(a, b), c)
    area2 = np.linalg.norm(np.cross(B - A, C - A), axis=1)  # twice the area
    with np.errstate(divide="ignore", invalid="ignore"):
        R = a * b * c / (2 * area2)  # circumradius
        # sorted edges: l0 <= l1 <= l2 (the longest); the angles at the ends of the longest edge
        e = np.sort(np.stack([a, b, c], axis=1), axis=1)
        l0, l1, l2 = e[:, 0], e[:, 1], e[:, 2]
        obtuse = l0**2 + l1**2 < l2**2
        cos0 = (l1**2 + l2**2 - l0**2) / (2 * l1 * l2)  # the angle opposite l0, between l1 and l2
        cos1 = (l0**2 + l2**2 - l1**2) / (2 * l0 * l2)
        # the perpendicular bisectors of the two shorter edges meet the longest one l / (2 cos) from its ends
        far = np.maximum(l1 / (2 * cos0), l0 / (2 * cos1))
        rho = np.where(obtuse, far, R)
    rho = np.where(np.isfinite(rho), rho, longest)
    return np.minimum(rho, 2.0 * longest / 3.0)  # the plain bound (1 - 1/3) x the longest edge, always true


def triangle_points(V: np.ndarray, F: np.ndarray, delta: float) -> tuple[np.ndarray, np.ndarray]:
    """Samples of the triangles F [m, 3] of V [n, 3], each on the grid of n = ceil(rho / delta)
    subdivisions (every point of a triangle within delta of one), and their triangles' unit normals
    (outward for a closed mesh: turned so that the enclosed volume is positive)."""
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    cross = np.cross(B - A, C - A)
    sign = 1.0 if float(np.einsum("ij,ij->", A, np.cross(B, C))) >= 0 else -1.0
    normal = sign * cross / np.maximum(np.linalg.norm(cross, axis=1), 1e-300)[:, None]
    n = np.maximum(1, np.ceil(covering_radius(A, B, C) / delta - 1e-12)).astype(np.int64)
    points, normals = [], []
    for k in np.unique(n).tolist():
        sel = n == k
        i, j = np.meshgrid(np.arange(k + 1), np.arange(k + 1), indexing="ij")
        keep = i + j <= k
        u, v = i[keep] / k, j[keep] / k  # [p]
        a, ab, ac = A[sel], B[sel] - A[sel], C[sel] - A[sel]
        points.append(
            (a[:, None, :] + u[None, :, None] * ab[:, None, :] + v[None, :, None] * ac[:, None, :]).reshape(-1, 3)
        )
        normals.append(np.repeat(normal[sel], len(u), axis=0))
    return np.concatenate(points), np.concatenate(normals)  # a point shared by triangles repeats: harmless


def triangle_count(V: np.ndarray, F: np.ndarray, delta: float) -> int:
    """How many grid samples :func:`triangle_points` makes at ``delta`` (before repeats are merged)."""
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    n = np.maximum(1, np.ceil(covering_radius(A, B, C) / delta - 1e-12))
    return int(((n + 1) * (n + 2) / 2).sum())


def ray_inside(V: np.ndarray, F: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """The inside test of a closed triangle mesh by the parity of crossings of a ray up the z axis,
    one ray per (x, y) column of the points asked (a grid's columns: few rays). Only the choice of
    candidate centres uses it: a wrong answer costs tightness, never coverage."""
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    # a column's ray passes a hair off the grid (no ray through a vertex or an edge of a symmetric mesh)
    tilt = np.array([1.234567e-7, 7.654321e-8]) * max(float(np.ptp(V, axis=0).max()), 1e-9)

    def inside(X: np.ndarray) -> np.ndarray:
        out = np.zeros(len(X), dtype=bool)
        cols, which = np.unique(np.round(X[:, :2], 12), axis=0, return_inverse=True)
        which = which.reshape(-1)
        for k, (x, y) in enumerate(cols + tilt):
            z = _crossings(A, B, C, x, y)
            sel = which == k
            out[sel] = (z[None, :] > X[sel, 2:3]).sum(axis=1) % 2 == 1
        return out

    return inside


def _crossings(A: np.ndarray, B: np.ndarray, C: np.ndarray, x: float, y: float) -> np.ndarray:
    """The heights z where the vertical line through (x, y) crosses the triangles (A, B, C)."""
    e1, e2 = B[:, :2] - A[:, :2], C[:, :2] - A[:, :2]
    px, py = x - A[:, 0], y - A[:, 1]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (px * e2[:, 1] - py * e2[:, 0]) / det
        v = (e1[:, 0] * py - e1[:, 1] * px) / det
    hit = (det != 0) & (u >= 0) & (v >= 0) & (u + v <= 1)
    return A[hit, 2] + u[hit] * (B[hit, 2] - A[hit, 2]) + v[hit] * (C[hit, 2] - A[hit, 2])


def mesh_surface(V: np.ndarray, F: np.ndarray, delta: float) -> Surface:
    """The surface of a triangle mesh, sampled within ``delta`` (grown while above :data:`MAX_SAMPLES`)."""
    while triangle_count(V, F, delta) > MAX_SAMPLES:
        delta *= 1.25
    P, N = triangle_points(V, F, delta)
    return Surface(P, N, delta, ray_inside(V, F), V.min(axis=0), V.max(axis=0))


def box_surface(half: np.ndarray, delta: float) -> Surface:
    """A box of half sides ``half`` [3]: its 12 face triangles, sampled exactly as a mesh's."""
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
    V = signs * half
    F = []
    for axis in range(3):
        for side in (-1, 1):
            idx = [k for k in range(8) if signs[k, axis] == side]  # 4 corners of that face
            o = [a for a in range(3) if a != axis]
            idx.sort(key=lambda k: (signs[k, o[0]], signs[k, o[1]]))
            p, q, r, s = idx  # (-,-), (-,+), (+,-), (+,+)
            F += [[p, q, s], [p, s, r]]
    F_ = np.array(F)
    while triangle_count(V, F_, delta) > MAX_SAMPLES:
        delta *= 1.25

    def inside(X: np.ndarray) -> np.ndarray:
        return np.all(np.abs(X) <= half, axis=1)

    P, N = triangle_points(V, F_, delta)
    return Surface(P, N, delta, inside, -half, half)


def cylinder_surface(r: float, L: float, delta: float) -> Surface:
    """A cylinder of radius r and half length L on z: the side on a (theta, z) grid and each cap on
    rings, spaced so that every surface point lies within delta of a sample: dz, drho <= delta, and
    the angular step's chord term <= 3 delta^2 / 4 (the distance^2 = axial^2 + chord^2)."""
    while _cylinder_count(r, L, delta) > MAX_SAMPLES:
        delta *= 1.25
    nz = max(1, math.ceil(2 * L / delta))
    nt = _ring_count(r, r, delta)
    z = np.linspace(-L, L, nz + 1)
    t = np.arange(nt) * (2 * np.pi / nt)
    side = np.stack(np.broadcast_arrays(r * np.cos(t)[:, None], r * np.sin(t)[:, None], z[None, :]), axis=-1)
    K = max(1, math.ceil(r / delta))
    rings = [np.zeros((1, 2))]
    for k in range(1, K + 1):
        rho = k * r / K
        m = _ring_count(rho, rho + 0.5 * r / K, delta)
        a = np.arange(m) * (2 * np.pi / m)
        rings.append(np.stack([rho * np.cos(a), rho * np.sin(a)], axis=1))
    disk = np.concatenate(rings)
    caps = [np.column_stack([disk, np.full(len(disk), zc)]) for zc in (-L, L)]
    P = np.concatenate([side.reshape(-1, 3), *caps])
    ring = np.stack(np.broadcast_arrays(np.cos(t)[:, None], np.sin(t)[:, None], 0.0 * z[None, :]), axis=-1)
    N = np.concatenate([ring.reshape(-1, 3), *(np.tile([0.0, 0.0, zs], (len(disk), 1)) for zs in (-1.0, 1.0))])

    def inside(X: np.ndarray) -> np.ndarray:
        return (np.hypot(X[:, 0], X[:, 1]) <= r) & (np.abs(X[:, 2]) <= L)

    half = np.array([r, r, L])
    return Surface(P, N, delta, inside, -half, half)


def _ring_count(rho: float, outer: float, delta: float) -> int:
    """Points on a ring of radius rho so that 4 rho outer sin^2(pi / 2m) <= 3 delta^2 / 4."""
    if rho <= 0:
        return 1
    s = math.sqrt(3.0) * delta / (4.0 * math.sqrt(rho * outer))
    if s >= 1.0:
        return 2
    return max(2, math.ceil(math.pi / (2.0 * math.asin(s))))


def _cylinder_count(r: float, L: float, delta: float) -> int:
    side = (math.ceil(2 * L / delta) + 1) * _ring_count(r, r, delta)
    K = math.ceil(r / delta)
    return side + 2 * (1 + K * _ring_count(r, r, delta))


# ---------------------------------------------------------------- closed forms


def capsule(r: float, L: float, tau: float, budget: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A capsule (radius r, half length L on z) as k spheres on its axis, from -L to L, each of
    radius sqrt(r^2 + (d/2)^2) (d their spacing): they hold the whole capsule (between two centres a
    point of the cylinder part lies within d/2 along the axis and r across of one centre; the caps lie
    within r of the end centres). k is the fewest with radius - r <= tau, at most ``budget`` (one
    sphere: radius r + L about the centre)."""
    half = math.sqrt((r + tau) ** 2 - r * r)  # the largest d / 2
    k = 1 if L <= 0 else max(2, math.ceil(L / half) + 1)
    if budget is not None:
        k = min(k, budget)
    if k == 1:
        return np.zeros((1, 3)), np.array([r + L])
    z = np.linspace(-L, L, k)
    R = math.sqrt(r * r + (L / (k - 1)) ** 2)
    return np.column_stack([np.zeros(k), np.zeros(k), z]), np.full(k, R)


# ---------------------------------------------------------------- the cover


def candidates(surface: Surface) -> np.ndarray:
    """Candidate centres: the cell centres of a grid over the bounding box that lie inside the shape,
    an odd number of cells per axis (the box's mid-planes among them: a primitive's axis), at most
    :data:`GRID` along the longest."""
    lo, hi = surface.lo, surface.hi
    ext = np.maximum(hi - lo, 1e-12)
    step = ext.max() / GRID
    n = np.clip(np.ceil(ext / step - 1e-9), 1, GRID).astype(int)
    n += 1 - n % 2
    axes = [lo[a] + (np.arange(n[a]) + 0.5) * ext[a] / n[a] for a in range(3)]
    X = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return X[surface.inside(X)]


def distances(X: np.ndarray, S: np.ndarray) -> np.ndarray:
    """[len(X), len(S)] float32 distances (by the expanded square about S's mean, clipped at 0); only
    for choosing spheres: the radii are fixed in float64 afterwards (:func:`fit_radii`)."""
    o = S.mean(axis=0) if len(S) else np.zeros(3)
    x, s = (X - o).astype(np.float32), (S - o).astype(np.float32)
    d2 = (x * x).sum(axis=1)[:, None] + (s * s).sum(axis=1)[None, :] - 2.0 * (x @ s.T)
    return np.sqrt(np.maximum(d2, 0.0, out=d2), out=d2)


def thin(P: np.ndarray, n: int) -> np.ndarray:
    """Indices of at most about n of the points P, one per cell of a grid coarse enough (spread over them)."""
    if len(P) <= n:
        return np.arange(len(P))
    lo = P.min(axis=0)
    cell = float(np.ptp(P, axis=0).max()) / math.sqrt(n)
    while True:
        ijk = np.floor((P - lo) / cell).astype(np.int64)
        m = ijk.max(axis=0) + 1
        _, first = np.unique((ijk[:, 0] * m[1] + ijk[:, 1]) * m[2] + ijk[:, 2], return_index=True)
        if len(first) <= n:
            return np.sort(first)
        cell *= 1.2


def medial(S: np.ndarray, N: np.ndarray, limit: float) -> np.ndarray:
    """Centres of the shrinking balls of the samples S (outward normals N): for each sample p, the
    largest ball touching p from inside whose interior holds no other sample (radius
    min |q - p|^2 / (2 (p - q).n) over the samples q behind p), at most ``limit``: points near the
    medial axis, the deepest centres for a given reach."""
    out = np.empty_like(S)
    for s in range(0, len(S), 500):
        p, n = S[s : s + 500], N[s : s + 500]
        along = (n * p).sum(axis=1)[:, None] - n @ S.T  # n . (p - q)
        d2 = distances(p, S).astype(float) ** 2
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(along > 1e-9, d2 / (2 * along), np.inf)
        radius = np.minimum(r.min(axis=1), limit)
        out[s : s + 500] = p - radius[:, None] * n
    return out


def cover(surface: Surface, tau: float, budget: int | None) -> tuple[np.ndarray, np.ndarray]:
    """Spheres (centres [k, 3], radii [k]) holding every sample of ``surface``, grown by its delta.

    With ``budget``: the smallest tolerance at or above ``tau`` whose cover has at most ``budget``
    spheres (bisection on the tolerance; one sphere about the box's centre holds everything)."""
    pick = thin(surface.points, GREEDY_SAMPLES)
    S = surface.points[pick]
    X = candidates(surface)
    inner = medial(S, surface.normals[pick], 0.5 * float(np.linalg.norm(surface.hi - surface.lo)))
    X = np.concatenate([X, inner])  # inside by construction (a wrong normal costs tightness only)
    D = distances(X, S)
    depth = D.min(axis=1) if len(X) else np.zeros(0, dtype=np.float32)
    centre, R = _greedy(X, D, depth, S, tau)
    if budget is not None and len(R) > budget:
        lo, hi = tau, float(np.linalg.norm(surface.hi - surface.lo))
        mid = 0.5 * (surface.lo + surface.hi)
        best = (mid[None, :], np.array([float(np.linalg.norm(S - mid, axis=1).max())]))
        for _ in range(12):
            t = 0.5 * (lo + hi)
            trial = _greedy(X, D, depth, S, t)
            if len(trial[1]) <= budget:
                hi, best = t, trial
            else:
                lo = t
        centre, R = best
    return centre, fit_radii(surface.points, centre, R) + surface.delta


def _greedy(X: np.ndarray, D: np.ndarray, depth: np.ndarray, S: np.ndarray, tau: float):
    """(centres, radii) taken greedily: the candidate of X (radius depth + tau) covering most uncovered
    samples S first; samples none covers get spheres of radius tau centred on samples, likewise."""
    R = depth + np.float32(tau)
    left = np.ones(len(S), dtype=np.float32)
    picks = _pick((D <= R[:, None]).astype(np.float32), R, left)
    centre, radius = [X[picks]], [R[picks].astype(float)]
    if left.any():  # thin parts: no inner candidate reaches these samples
        rest = S[left > 0]
        r = np.full(len(rest), np.float32(tau))
        more = _pick((distances(rest, S) <= r[:, None]).astype(np.float32), r, left)
        centre.append(rest[more])
        radius.append(r[more].astype(float))
    return np.concatenate(centre), np.concatenate(radius)


def _pick(C: np.ndarray, R: np.ndarray, left: np.ndarray) -> np.ndarray:
    """Rows of the coverage matrix C taken greedily while they cover some of ``left`` (updated)."""
    taken: list[int] = []
    scale = 1e-3 / max(float(R.max()), 1e-12) if len(R) else 0.0
    while len(C) and left.any():
        gain = C @ left
        k = int(np.argmax(gain - scale * R))  # ties: the smaller sphere
        if gain[k] <= 0:
            break
        taken.append(k)
        left *= 1.0 - C[k]
    return np.array(taken, dtype=np.int64)


def fit_radii(P: np.ndarray, centre: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Radii [k] holding every sample P: each sample goes to the sphere (centre, R) it lies deepest
    in (or nearest outside: ``|p - c| - R`` least), each radius the farthest of its samples."""
    r = np.zeros(len(centre))
    for s in range(0, len(P), 20000):
        d = np.linalg.norm(P[s : s + 20000, None, :] - centre[None, :, :], axis=2)
        owner = (d - R[None, :]).argmin(axis=1)
        np.maximum.at(r, owner, d[np.arange(len(d)), owner])
    return r


__all__ = [
    "Surface",
    "covering_radius",
    "triangle_points",
    "mesh_surface",
    "box_surface",
    "cylinder_surface",
    "capsule",
    "cover",
    "fit_radii",
]
