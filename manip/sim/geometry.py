"""Signed distances from a point to the Scene's obstacles, in closed form and plain floats (private to sim).

Each obstacle becomes a function ``f(x, y, z) -> (d, nx, ny, nz)``: the signed distance d [m] from
the world point (x, y, z) to the obstacle's surface (> 0 outside, < 0 inside) and the unit outward
normal n of the surface at the point nearest to it (so that x - d n is that surface point). A
sphere of radius r centred at the point penetrates the obstacle by r - d when that is > 0.

Shapes: plane (half-space), box, sphere, capsule, cylinder. A mesh is refused by name (its signed
distance has no closed form; use a box or a plane for the part that is touched).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from ..errors import ArgumentError

SignedDistance = Callable[[float, float, float], tuple[float, float, float, float]]
SHAPES = ("plane", "box", "sphere", "capsule", "cylinder")
_KIND = {"plane": 0, "sphere": 1, "box": 2, "capsule": 3, "cylinder": 4}  # the kernel's codes


def signed_distance(ob) -> SignedDistance:
    """The closed-form signed distance of a :class:`~manip.collision.Obstacle` (see the module doc)."""
    if ob.kind not in SHAPES:
        raise ArgumentError(
            f"contact: obstacle {ob.name!r} is a {ob.kind}; contact is computed against "
            f"{', '.join(SHAPES)} (model the touched part of a mesh as a box or a plane)",
            argument="obstacles",
            value=ob.name,
        )
    T = ob.T.tolist()
    R = [row[:3] for row in T[:3]]  # R[i][j]: world axis i, obstacle axis j
    p = [T[0][3], T[1][3], T[2][3]]
    if ob.kind == "plane":
        return _plane(R, p)
    if ob.kind == "sphere":
        return _sphere(p, ob.size[0])
    local = _local_shape(ob.kind, ob.size)
    return _in_frame(R, p, local)


def encode(ob) -> list[float]:
    """The obstacle as the compiled kernel's row (:mod:`manip.sim.kernel`): [kind, R (9), p (3), size (3)],
    kind 0 plane, 1 sphere (radius), 2 box (half extents), 3 capsule / 4 cylinder (radius, half length)."""
    signed_distance(ob)  # a mesh is refused by name
    T = ob.T.tolist()
    R = [x for row in T[:3] for x in row[:3]]
    p = [T[0][3], T[1][3], T[2][3]]
    kind = _KIND[ob.kind]
    if kind == 0:
        size = [0.0, 0.0, 0.0]
    elif kind == 1:
        size = [ob.size[0], 0.0, 0.0]
    elif kind == 2:
        size = [0.5 * s for s in ob.size]
    else:
        size = [ob.size[0], 0.5 * ob.size[1], 0.0]
    return [float(kind), *R, *p, *(float(x) for x in size)]


def _plane(R, p) -> SignedDistance:
    nx, ny, nz = R[0][2], R[1][2], R[2][2]
    off = nx * p[0] + ny * p[1] + nz * p[2]

    def plane(x: float, y: float, z: float):
        return nx * x + ny * y + nz * z - off, nx, ny, nz

    return plane


def _sphere(p, radius: float) -> SignedDistance:
    cx, cy, cz = p

    def sphere(x: float, y: float, z: float):
        dx, dy, dz = x - cx, y - cy, z - cz
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        if r < 1e-12:  # at the centre: any direction is nearest; +z
            return -radius, 0.0, 0.0, 1.0
        return r - radius, dx / r, dy / r, dz / r

    return sphere


def _in_frame(R, p, local) -> SignedDistance:
    """A shape given in its own axes (``local(x, y, z) -> (d, n)`` there), moved to the world by (R, p)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
    px, py, pz = p

    def moved(x: float, y: float, z: float):
        dx, dy, dz = x - px, y - py, z - pz
        d, ax, ay, az = local(
            r00 * dx + r10 * dy + r20 * dz, r01 * dx + r11 * dy + r21 * dz, r02 * dx + r12 * dy + r22 * dz
        )
        return d, r00 * ax + r01 * ay + r02 * az, r10 * ax + r11 * ay + r12 * az, r20 * ax + r21 * ay + r22 * az

    return moved


def _local_shape(kind: str, size: tuple[float, ...]) -> SignedDistance:
    if kind == "box":
        return _box(*(0.5 * s for s in size))
    radius, length = size
    return (_capsule if kind == "capsule" else _cylinder)(radius, 0.5 * length)


def _box(hx: float, hy: float, hz: float) -> SignedDistance:
    def box(x: float, y: float, z: float):
        qx, qy, qz = abs(x) - hx, abs(y) - hy, abs(z) - hz
        if qx > 0.0 or qy > 0.0 or qz > 0.0:  # outside: from the nearest point of the box (clamped)
            ex, ey, ez = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
            d = math.sqrt(ex * ex + ey * ey + ez * ez)
            return d, math.copysign(ex, x) / d, math.copysign(ey, y) / d, math.copysign(ez, z) / d
        if qx >= qy and qx >= qz:  # inside: out through the nearest face
            return qx, math.copysign(1.0, x), 0.0, 0.0
        if qy >= qz:
            return qy, 0.0, math.copysign(1.0, y), 0.0
        return qz, 0.0, 0.0, math.copysign(1.0, z)

    return box


def _capsule(radius: float, half: float) -> SignedDistance:
    def capsule(x: float, y: float, z: float):
        dz = z - min(max(z, -half), half)  # from the nearest point of the axis segment
        r = math.sqrt(x * x + y * y + dz * dz)
        if r < 1e-12:
            return -radius, 1.0, 0.0, 0.0
        return r - radius, x / r, y / r, dz / r

    return capsule


def _cylinder(radius: float, half: float) -> SignedDistance:
    def cylinder(x: float, y: float, z: float):
        rho = math.sqrt(x * x + y * y)
        ux, uy = (x / rho, y / rho) if rho > 1e-12 else (1.0, 0.0)
        dr, dz, sz = rho - radius, abs(z) - half, math.copysign(1.0, z)
        if dr > 0.0 and dz > 0.0:  # beyond the rim: from the circle's edge
            d = math.hypot(dr, dz)
            return d, ux * dr / d, uy * dr / d, sz * dz / d
        if dr >= dz:  # the side is nearest (outside or in)
            return dr, ux, uy, 0.0
        return dz, 0.0, 0.0, sz  # a cap is nearest

    return cylinder


__all__ = ["signed_distance", "encode", "SignedDistance", "SHAPES"]
