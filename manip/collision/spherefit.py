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
    [m] of one, their outward ``normals`` [n, 3]; ``inside(X)`` [m, 3] -> bool [m] (solid);
    ``distance(X)`` [m, 3] -> [m]: the distance to the surface; the bounding box ``lo``, ``hi``."""

    points: np.ndarray
    normals: np.ndarray
    delta: float
    inside: Callable[[np.ndarray], np.ndarray]
    distance: Callable[[np.ndarray], np.ndarray]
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
    """The inside test of a closed triangle mesh: the parity of the crossings of a ray up the z axis
    (:func:`manip.collision.fitkernel.mesh_inside`), the ray a hair off the point (no ray through a vertex or an edge
    of a symmetric mesh). Only the choice of candidate centres uses it: a wrong answer costs
    tightness, never coverage."""
    A, B, C = (np.ascontiguousarray(V[F[:, k]], dtype=np.float64) for k in range(3))
    tilt = np.array([1.234567e-7, 7.654321e-8]) * max(float(np.ptp(V, axis=0).max()), 1e-9)

    def inside(X: np.ndarray) -> np.ndarray:
        from . import fitkernel  # numba: compiled (or loaded from its cache) on the first fit

        return fitkernel.mesh_inside(np.ascontiguousarray(X, dtype=np.float64), A, B, C, tilt[0], tilt[1])

    return inside


def triangle_distance(V: np.ndarray, F: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """The distance from points to a triangle mesh (:func:`manip.collision.fitkernel.mesh_distance`)."""
    A, B, C = (np.ascontiguousarray(V[F[:, k]], dtype=np.float64) for k in range(3))

    def distance(X: np.ndarray) -> np.ndarray:
        from . import fitkernel

        return fitkernel.mesh_distance(np.ascontiguousarray(X, dtype=np.float64), A, B, C)

    return distance


def mesh_surface(V: np.ndarray, F: np.ndarray, delta: float) -> Surface:
    """The surface of a triangle mesh, sampled within ``delta`` (grown while above :data:`MAX_SAMPLES`)."""
    while triangle_count(V, F, delta) > MAX_SAMPLES:
        delta *= 1.25
    P, N = triangle_points(V, F, delta)
    return Surface(P, N, delta, ray_inside(V, F), triangle_distance(V, F), V.min(axis=0), V.max(axis=0))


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
    cross = np.cross(V[F_[:, 1]] - V[F_[:, 0]], V[F_[:, 2]] - V[F_[:, 0]])
    inward = (cross * V[F_].mean(axis=1)).sum(axis=1) < 0  # the box is convex about its centre
    F_[inward] = F_[inward][:, ::-1]
    while triangle_count(V, F_, delta) > MAX_SAMPLES:
        delta *= 1.25

    def inside(X: np.ndarray) -> np.ndarray:
        return np.all(np.abs(X) <= half, axis=1)

    P, N = triangle_points(V, F_, delta)

    def distance(X: np.ndarray) -> np.ndarray:  # inside: to the nearest face; outside: to the box
        gap = np.abs(X) - half
        return np.where((gap <= 0).all(axis=1), -gap.max(axis=1), np.linalg.norm(np.maximum(gap, 0.0), axis=1))

    return Surface(P, N, delta, inside, distance, -half, half)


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

    def distance(X: np.ndarray) -> np.ndarray:
        radial, axial = np.hypot(X[:, 0], X[:, 1]) - r, np.abs(X[:, 2]) - L
        out = np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0))
        return np.where((radial <= 0) & (axial <= 0), -np.maximum(radial, axial), out)

    half = np.array([r, r, L])
    return Surface(P, N, delta, inside, distance, -half, half)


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


def covered(X: np.ndarray, S: np.ndarray, R: np.ndarray) -> np.ndarray:
    """[len(X), len(S)] float32: 1 where sample S[j] lies within R[i] of X[i] (compiled)."""
    from . import fitkernel

    f = np.ascontiguousarray
    return fitkernel.coverage(f(X, dtype=np.float64), f(S, dtype=np.float64), f(R, dtype=np.float64))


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


def medial(S: np.ndarray, N: np.ndarray, limit: float) -> tuple[np.ndarray, np.ndarray]:
    """Centres of the shrinking balls of the samples S (outward normals N): for each sample p, the
    largest ball touching p from inside whose interior holds no other sample (radius
    min |q - p|^2 / (2 (p - q).n) over the samples q behind p), at most ``limit``: points near the
    medial axis, the deepest centres for a given reach; and the balls' radii."""
    S, N = np.ascontiguousarray(S, dtype=np.float64), np.ascontiguousarray(N, dtype=np.float64)
    from . import fitkernel

    ball = fitkernel.shrinking_balls(S, N, float(limit))
    return S - ball[:, None] * N, ball


def cover(surface: Surface, tau: float, budget: int | None) -> tuple[np.ndarray, np.ndarray]:
    """Spheres (centres [k, 3], radii [k]) holding every sample of ``surface``, grown by its delta.

    A candidate's depth is its distance to the surface, so a sphere of radius depth + tau about a
    centre inside the shape reaches at most tau + delta beyond it once grown. With ``budget``: the
    smallest tolerance at or above ``tau`` whose cover has at most ``budget`` spheres (bisection; one
    sphere holds everything)."""
    P = surface.points
    pick = thin(P, GREEDY_SAMPLES)
    S = P[pick]
    X = candidates(surface)
    inner, ball = medial(S, surface.normals[pick], 0.5 * float(np.linalg.norm(surface.hi - surface.lo)))
    X = np.concatenate([X, inner])
    depth = surface.distance(X)
    keep = np.concatenate([np.ones(len(X) - len(inner), dtype=bool), depth[len(X) - len(inner) :] >= 0.5 * ball])
    X, depth = X[keep], depth[keep]  # an inner ball's centre, not one a wrong normal threw out
    if budget is None:
        centre, R = _complete(X, depth, P, S, tau)
    else:
        centre, R = _within(X, depth, S, tau, budget, surface)
    return centre, fit_radii(P, centre, R) + surface.delta  # within a budget the radii grow for missed samples


def _within(X, depth, S, tau: float, budget: int, surface: Surface) -> tuple[np.ndarray, np.ndarray]:
    """The greedy cover of S with the least tolerance >= tau (bisection) that needs at most ``budget``
    spheres; one sphere about the box's centre when none does."""
    first = _greedy(X, depth, S, tau, budget)
    if first is not None:
        return first
    mid = 0.5 * (surface.lo + surface.hi)
    best = (mid[None, :], np.array([float(np.linalg.norm(surface.points - mid, axis=1).max())]))
    lo, hi = tau, float(np.linalg.norm(surface.hi - surface.lo))
    for _ in range(12):
        t = 0.5 * (lo + hi)
        trial = _greedy(X, depth, S, t, budget)
        if trial is not None:
            hi, best = t, trial
        else:
            lo = t
    return best


def _complete(X, depth, P, S, tau: float) -> tuple[np.ndarray, np.ndarray]:
    """The greedy cover of the spread samples S, then of the samples of P it misses (a few rounds)."""
    centre, R = _greedy(X, depth, S, tau)
    for _ in range(12):
        miss = _missed(P, centre, R)
        if not miss.any():
            break
        extra = P[miss][thin(P[miss], GREEDY_SAMPLES // 2)]
        more = _greedy(X, depth, extra, tau)
        centre, R = np.concatenate([centre, more[0]]), np.concatenate([R, more[1]])
    return centre, R


def _missed(P: np.ndarray, centre: np.ndarray, R: np.ndarray) -> np.ndarray:
    """[len(P)] bool: the samples outside every sphere (centre, R)."""
    from . import fitkernel

    f = np.ascontiguousarray
    return fitkernel.outside_all(f(P, dtype=np.float64), f(centre, dtype=np.float64), f(R, dtype=np.float64))


def _greedy(X: np.ndarray, depth: np.ndarray, S: np.ndarray, tau: float, limit: int | None = None):
    """(centres, radii) taken greedily: the candidate of X (radius depth + tau) covering most uncovered
    samples S first; samples none covers get spheres of radius tau centred on samples, likewise.
    None once more than ``limit`` spheres would be needed."""
    R = depth + tau
    left = np.ones(len(S), dtype=np.float32)
    picks = _pick(covered(X, S, R), R, left, limit)
    if picks is None:
        return None
    centre, radius = [X[picks]], [R[picks].astype(float)]
    if left.any():  # thin parts: no inner candidate reaches these samples
        rest = S[left > 0]
        r = np.full(len(rest), tau)
        more = _pick(covered(rest, S, r), r, left, None)
        assert more is not None
        centre.append(rest[more])
        radius.append(r[more].astype(float))
    out = np.concatenate(centre), np.concatenate(radius)
    return None if limit is not None and len(out[1]) > limit else out


def _pick(C: np.ndarray, R: np.ndarray, left: np.ndarray, limit: int | None) -> np.ndarray | None:
    """Rows of the coverage matrix C taken greedily while they cover some of ``left`` (updated); None
    once more than ``limit`` are taken."""
    taken: list[int] = []
    scale = 1e-3 / max(float(R.max()), 1e-12) if len(R) else 0.0
    while len(C) and left.any():
        if limit is not None and len(taken) >= limit:
            return None
        gain = C @ left
        k = int(np.argmax(gain - scale * R))  # ties: the smaller sphere
        if gain[k] <= 0:
            break
        taken.append(k)
        left *= 1.0 - C[k]
    return np.array(taken, dtype=np.int64)


def fit_radii(P: np.ndarray, centre: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Radii [k] holding every sample P: each sample goes to the sphere (centre, R) it lies deepest
    in (or nearest outside: ``|p - c| - R`` least), each radius the farthest of its samples (compiled)."""
    if len(centre) == 0:
        return np.zeros(0)
    from . import fitkernel

    f = np.ascontiguousarray
    return fitkernel.owner_radii(f(P, dtype=np.float64), f(centre, dtype=np.float64), f(R, dtype=np.float64))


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
