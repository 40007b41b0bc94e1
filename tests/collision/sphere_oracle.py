"""Points on a collision geometry's surface, drawn independently of manip.collision.spherefit's
sampler (random barycentric points on each triangle, the vertices and edge midpoints; closed-form
random points on a primitive's surface, its rims and corners), and the containment check."""

from __future__ import annotations

import numpy as np


def _mesh(shape):
    if hasattr(shape, "tri_indices"):
        V = np.asarray(shape.vertices(), dtype=float)
        F = np.array([[int(t[0]), int(t[1]), int(t[2])] for t in (shape.tri_indices(i) for i in range(shape.num_tris))])
        return V, F
    from scipy.spatial import ConvexHull

    V = np.asarray(shape.points(), dtype=float)
    return V, ConvexHull(V).simplices


def surface_points(shape, rng: np.random.Generator, per: int = 60) -> np.ndarray:
    """Points [n, 3] on the surface of one coal shape, in its own frame."""
    kind = type(shape).__name__
    if kind == "Sphere":
        u = rng.normal(size=(2000, 3))
        return shape.radius * u / np.linalg.norm(u, axis=1, keepdims=True)
    if kind == "Box":
        h = np.asarray(shape.halfSide)
        P = rng.uniform(-1, 1, size=(6000, 3))
        axis = rng.integers(0, 3, 6000)
        P[np.arange(6000), axis] = rng.choice([-1.0, 1.0], 6000)
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
        return np.concatenate([P, corners]) * h
    if kind in ("Cylinder", "Capsule"):
        r, L = shape.radius, shape.halfLength
        t = rng.uniform(0, 2 * np.pi, 6000)
        z = rng.uniform(-L, L, 6000)
        side = np.column_stack([r * np.cos(t), r * np.sin(t), z])
        rim = np.column_stack([r * np.cos(t[:500]), r * np.sin(t[:500]), np.where(t[:500] < np.pi, L, -L)])
        if kind == "Cylinder":
            rho = r * np.sqrt(rng.uniform(0, 1, 3000))
            cap = np.column_stack([rho * np.cos(t[:3000]), rho * np.sin(t[:3000]), rng.choice([-L, L], 3000)])
            return np.concatenate([side, rim, cap])
        u = rng.normal(size=(3000, 3))
        u = r * u / np.linalg.norm(u, axis=1, keepdims=True)
        u[:, 2] += np.where(u[:, 2] >= 0, L, -L)
        return np.concatenate([side, u])
    V, F = _mesh(shape)
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    a, b = rng.uniform(size=(2, len(F), per))
    flip = a + b > 1
    a, b = np.where(flip, 1 - a, a), np.where(flip, 1 - b, b)
    P = A[:, None] + a[..., None] * (B - A)[:, None] + b[..., None] * (C - A)[:, None]
    mids = np.concatenate([(A + B) / 2, (B + C) / 2, (C + A) / 2])
    return np.concatenate([P.reshape(-1, 3), V, mids])


def outside(points: np.ndarray, centre: np.ndarray, radius: np.ndarray) -> int:
    """How many points lie outside every sphere (beyond a float rounding of 1e-12 m)."""
    worst = np.full(len(points), np.inf)
    for c, r in zip(centre, radius):
        worst = np.minimum(worst, np.linalg.norm(points - c, axis=1) - r)
    return int((worst > 1e-12).sum())


def uncovered(scene, model, rng: np.random.Generator) -> dict[str, int]:
    """{geometry name: surface points outside its spheres}, the points placed in the joint frame."""
    out = {}
    n = scene.geometry_model.ngeoms - len(scene.obstacles)
    for k, obj in enumerate(list(scene.geometry_model.geometryObjects)[:n]):
        P = surface_points(obj.geometry, rng)
        M = obj.placement
        P = P @ M.rotation.T + M.translation
        sel = model.owner == k
        out[obj.name] = outside(P, model.centre[sel], model.radius[sel])
    return out
