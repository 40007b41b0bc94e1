"""Closed-form geometry for the collision tests, independent of coal: support points, signed distances
of a point, and the placement of a second shape that overlaps (or clears) a first one by a known depth.

A shape is (kind, size, R, p): ``size`` as :class:`manip.collision.Obstacle` gives it (full box sides;
(radius,); (radius, length) along the local z axis), or for a ``mesh`` its vertices and hull planes.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull


def convex_mesh(rng, n=24):
    """(vertices [n x 3], faces [m x 3], planes [m x 4] with planes @ (x, 1) <= 0 inside): a convex hull."""
    pts = rng.normal(size=(n, 3))
    pts /= np.linalg.norm(pts, axis=1, keepdims=True)
    pts *= rng.uniform(0.05, 0.15, 3)
    hull = ConvexHull(pts)
    used = np.unique(hull.simplices)
    remap = {int(v): k for k, v in enumerate(used)}
    faces = np.array([[remap[int(v)] for v in f] for f in hull.simplices])
    return pts[used], faces, hull.equations


def write_obj(path, vertices, faces):
    lines = [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")


def support(kind, size, R, p, n):
    """The point of the shape farthest along the unit direction n [world]."""
    u = R.T @ n
    if kind == "box":
        local = np.where(u >= 0, 1.0, -1.0) * np.asarray(size) / 2
    elif kind == "sphere":
        local = size[0] * u
    elif kind == "cylinder":
        r, h = size[0], size[1] / 2
        xy = np.hypot(u[0], u[1])
        radial = np.zeros(3) if xy < 1e-12 else np.array([u[0], u[1], 0.0]) / xy * r
        local = radial + [0.0, 0.0, h if u[2] >= 0 else -h]
    elif kind == "capsule":
        local = np.array([0.0, 0.0, size[1] / 2 if u[2] >= 0 else -size[1] / 2]) + size[0] * u
    elif kind == "mesh":
        vertices = size[0]
        local = vertices[np.argmax(vertices @ u)]
    else:
        raise AssertionError(kind)
    return R @ local + p


def sdf(kind, size, R, p, x):
    """Signed distance of the point x to the shape (< 0 inside; exact inside for a mesh's hull)."""
    a = R.T @ (np.asarray(x) - p)
    if kind == "box":
        d = np.abs(a) - np.asarray(size) / 2
        return float(np.linalg.norm(np.maximum(d, 0)) + min(d.max(), 0.0))
    if kind == "sphere":
        return float(np.linalg.norm(a) - size[0])
    if kind == "cylinder":
        d = np.array([np.hypot(a[0], a[1]) - size[0], abs(a[2]) - size[1] / 2])
        return float(np.linalg.norm(np.maximum(d, 0)) + min(d.max(), 0.0))
    if kind == "capsule":
        z = np.clip(a[2], -size[1] / 2, size[1] / 2)
        return float(np.linalg.norm(a - [0.0, 0.0, z]) - size[0])
    if kind == "mesh":
        planes = size[1]
        return float((planes[:, :3] @ a + planes[:, 3]).max())
    raise AssertionError(kind)


def place(a, b_kind, b_size, b_R, n, depth):
    """The position of shape b (rotation b_R) such that b's extreme point along -n lies ``depth`` [m]
    inside a's extreme point along n (depth < 0: a gap of -depth, proved by the plane normal to n).

    Returns (p_b, witness): witness is a point inside both when depth > 0 (to be checked by sdf)."""
    qa = support(*a, n)
    sb = support(b_kind, b_size, b_R, np.zeros(3), -n)
    return qa - depth * n - sb, qa - 0.5 * depth * n


def place_face_on(a, b_kind, b_size, b_R, n, depth, rng):
    """As :func:`place`, then b slid across n so that flat faces overlap in their middles (face to face
    contact, where GJK without penetration answers "free"); the witness searched along the slide."""
    p, _ = place(a, b_kind, b_size, b_R, n, depth)
    qa = support(*a, n)
    qb = support(b_kind, b_size, b_R, p, -n)

    def across(v):
        return v - (v @ n) * n

    ta, tb = across(a[3] - qa), across(p - qb)
    p = p + rng.uniform(0.2, 0.8) * ta - rng.uniform(0.2, 0.8) * tb
    base = qa - 0.5 * depth * n
    for s in np.linspace(0.0, 1.0, 21):
        w = base + s * ta
        if depth <= 0 or (sdf(*a, w) < 0 and sdf(b_kind, b_size, b_R, p, w) < 0):
            return p, w
    return p, base


def aligned(rng, R):
    """R times a random signed permutation (a proper rotation): axes parallel to R's."""
    perm = np.eye(3)[rng.permutation(3)] * rng.choice([-1.0, 1.0], 3)
    if np.linalg.det(perm) < 0:
        perm[:, 0] *= -1
    return R @ perm


def axis_direction(rng, R):
    """One of R's axes, or a direction across one of them (a face normal, or across an edge)."""
    v = np.zeros(3)
    v[rng.integers(3)] = rng.choice([-1.0, 1.0])
    if rng.random() < 0.3:
        v = rng.normal(size=3)
        v[rng.integers(3)] = 0.0
    return R @ (v / np.linalg.norm(v))


def random_rotation(rng):
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)
