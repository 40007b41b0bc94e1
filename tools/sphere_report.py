"""How many spheres the sphere model gives each robot and how loose they are (manip.collision.spheres).

For each robot: the spheres per geometry, the first fit's time and the cached load's (a fresh cache
folder), and the looseness measured apart from the fit: points spread over each sphere's surface
that lie outside the other spheres of its geometry (the union's boundary), their distance to the
geometry (0 inside it; the exact point-mesh distance, closed forms for primitives): the mean and the
largest; and the union's volume over the geometry's (Monte Carlo in the spheres' bounding box).

    python tools/sphere_report.py [panda ur5 puma560 planar2 ...] [--tolerance T] [--per-link N]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from manip import Robot  # noqa: E402
from manip.collision import Scene, sphere_model  # noqa: E402
from manip.collision import spherefit as fit  # noqa: E402
from manip.collision import spheres as sp  # noqa: E402


def _solid(shape):
    """(distance to the solid [0 inside], inside test) of one coal shape, in its frame."""
    kind = type(shape).__name__
    if kind == "Sphere":
        r = shape.radius
        return (lambda X: np.maximum(np.linalg.norm(X, axis=1) - r, 0.0)), (lambda X: np.linalg.norm(X, axis=1) <= r)
    if kind == "Capsule":
        r, L = shape.radius, shape.halfLength

        def d(X):
            z = np.clip(X[:, 2], -L, L)
            return np.maximum(np.linalg.norm(X - np.column_stack([0 * z, 0 * z, z]), axis=1) - r, 0.0)

        return d, (lambda X: d(X) <= 0)
    if kind == "Box":
        s = fit.box_surface(np.asarray(shape.halfSide), 0.01)
    elif kind == "Cylinder":
        s = fit.cylinder_surface(shape.radius, shape.halfLength, 0.01)
    else:
        V, F = sp.mesh_arrays(shape)
        s = fit.Surface(V, V, 0.0, fit.ray_inside(V, F), fit.triangle_distance(V, F), V.min(0), V.max(0))
    return (lambda X: np.where(s.inside(X), 0.0, s.distance(X))), s.inside


def looseness(scene, model, rng):
    rows = []
    for k, obj in enumerate(sp.robot_geometry(scene)):
        sel = model.owner == k
        M = obj.placement
        C = (model.centre[sel] - M.translation) @ M.rotation  # back in the shape's frame
        R = model.radius[sel]
        dist, inside = _solid(obj.geometry)
        u = rng.normal(size=(600, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        X = (C[:, None, :] + R[:, None, None] * u[None]).reshape(-1, 3)
        gap = np.linalg.norm(X[:, None, :] - C[None], axis=2) - R[None]
        boundary = X[(gap > -1e-9).all(axis=1)]  # on its own sphere, outside the others
        reach = dist(boundary)
        lo, hi = (C - R[:, None]).min(0), (C + R[:, None]).max(0)
        Y = rng.uniform(lo, hi, size=(60000, 3))
        in_union = (np.linalg.norm(Y[:, None, :] - C[None], axis=2) <= R[None]).any(axis=1)
        ratio = in_union.sum() / max(inside(Y).sum(), 1)
        rows.append((obj.name, int(sel.sum()), float(reach.mean()), float(reach.max()), float(ratio)))
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("robots", nargs="*", default=["panda", "ur5", "puma560", "planar2"])
    ap.add_argument("--tolerance", type=float)
    ap.add_argument("--per-link", type=int)
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    os.environ["MANIP_CACHE_DIR"] = tempfile.mkdtemp(prefix="sphere-report-")
    rng = np.random.default_rng(0)
    for name in args.robots:
        scene = Scene(Robot.load(name), samples=0)
        t = time.perf_counter()
        model = sphere_model(scene, tolerance=args.tolerance, per_link=args.per_link)
        first = time.perf_counter() - t
        t = time.perf_counter()
        sphere_model(scene, tolerance=args.tolerance, per_link=args.per_link)
        cached = time.perf_counter() - t
        rows = looseness(scene, model, rng)
        reach = np.array([r[3] for r in rows])
        mean = np.average([r[2] for r in rows], weights=[r[1] for r in rows])
        print(
            f"{name}: {len(model)} spheres, margin {model.margin * 1e3:.1f} mm, first fit {first:.2f} s, "
            f"cached {cached * 1e3:.0f} ms; reach beyond the geometry: mean {mean * 1e3:.1f} mm, "
            f"max {reach.max() * 1e3:.1f} mm"
        )
        for geom, n, m, x, ratio in rows:
            print(
                f"    {geom:24s} {n:4d} spheres  reach mean {m * 1e3:5.1f} max {x * 1e3:5.1f} mm  volume x{ratio:.2f}"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
