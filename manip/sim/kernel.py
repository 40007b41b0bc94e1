"""The contact's compiled arithmetic (private to :mod:`manip.sim`): one call per frame and stage.

From a frame's world placement H [4x4] and its world-aligned Jacobian J [6 x nv] (Pinocchio's), the
spheres on that frame against every obstacle: the signed distances of :mod:`manip.sim.geometry`
(the same closed forms), the contact law of :mod:`manip.sim.contact` and the generalized force
J_c^T F, accumulated into one torque. In plain Python these are some sixty float operations and
three small numpy products per sphere, ~25 us per stage on a slow machine; here they are one call.

Encodings (built by :func:`manip.sim.geometry.encode` and :class:`manip.sim.contact.ContactModel`):

* an obstacle: a row of ``SHAPE_COLS`` floats [kind, R (9, row-major, world <- obstacle), p (3),
  size (3)], kind 0 plane (normal R[:, 2] through p), 1 sphere (radius), 2 box (half extents),
  3 capsule and 4 cylinder (radius, half length along the obstacle's z);
* a sphere: a row [radius, offset (3, frame axes), index of the sphere in the contact];
* the law: [k_e, c, mu, v_s, 1.0 for Hunt-Crossley else 0.0];
* a hit (a touching sphere-obstacle pair): a row of ``HIT_COLS`` floats [sphere, depth, point (3),
  normal (3), force on the robot (3), slip velocity (3), f_n].

numba compiles on the first call (a few seconds) and caches the machine code on disk (``cache=True``).
"""

from __future__ import annotations

import math

from numba import njit

SHAPE_COLS = 16
HIT_COLS = 15
RECORD_COLS = 24


@njit(cache=True, nogil=True)
def _local(kind, s0, s1, s2, x, y, z):
    """(d, nx, ny, nz) of a box / capsule / cylinder in its own axes (geometry._box, _capsule, _cylinder)."""
    # long on purpose: the three local shapes in one compiled branch table (numba inlines nothing across calls here)
    if kind == 2:
        qx, qy, qz = abs(x) - s0, abs(y) - s1, abs(z) - s2
        if qx > 0.0 or qy > 0.0 or qz > 0.0:
            ex, ey, ez = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
            d = math.sqrt(ex * ex + ey * ey + ez * ez)
            return d, math.copysign(ex, x) / d, math.copysign(ey, y) / d, math.copysign(ez, z) / d
        if qx >= qy and qx >= qz:
            return qx, math.copysign(1.0, x), 0.0, 0.0
        if qy >= qz:
            return qy, 0.0, math.copysign(1.0, y), 0.0
        return qz, 0.0, 0.0, math.copysign(1.0, z)
    if kind == 3:
        dz = z - min(max(z, -s1), s1)
        r = math.sqrt(x * x + y * y + dz * dz)
        if r < 1e-12:
            return -s0, 1.0, 0.0, 0.0
        return r - s0, x / r, y / r, dz / r
    rho = math.sqrt(x * x + y * y)
    ux, uy = 1.0, 0.0
    if rho > 1e-12:
        ux, uy = x / rho, y / rho
    dr, dz, sz = rho - s0, abs(z) - s1, math.copysign(1.0, z)
    if dr > 0.0 and dz > 0.0:
        d = math.hypot(dr, dz)
        return d, ux * dr / d, uy * dr / d, sz * dz / d
    if dr >= dz:
        return dr, ux, uy, 0.0
    return dz, 0.0, 0.0, sz


@njit(cache=True, nogil=True)
def signed_distance(ob, x, y, z):
    """(d, nx, ny, nz): the signed distance of the world point (x, y, z) to the encoded obstacle ``ob``
    and the outward normal at its nearest surface point (the closed forms of manip.sim.geometry)."""
    kind = int(ob[0])
    px, py, pz = ob[10], ob[11], ob[12]
    if kind == 0:
        nx, ny, nz = ob[3], ob[6], ob[9]
        return nx * (x - px) + ny * (y - py) + nz * (z - pz), nx, ny, nz
    dx, dy, dz = x - px, y - py, z - pz
    if kind == 1:
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        if r < 1e-12:
            return -ob[13], 0.0, 0.0, 1.0
        return r - ob[13], dx / r, dy / r, dz / r
    lx = ob[1] * dx + ob[4] * dy + ob[7] * dz  # R^T (x - p)
    ly = ob[2] * dx + ob[5] * dy + ob[8] * dz
    lz = ob[3] * dx + ob[6] * dy + ob[9] * dz
    d, ax, ay, az = _local(kind, ob[13], ob[14], ob[15], lx, ly, lz)
    return (
        d,
        ob[1] * ax + ob[2] * ay + ob[3] * az,
        ob[4] * ax + ob[5] * ay + ob[6] * az,
        ob[7] * ax + ob[8] * ay + ob[9] * az,
    )


@njit(cache=True, nogil=True)
def evaluate(H, J, v, spheres, shapes, law, tau, hits, start):
    """Adds to ``tau`` [nv] (zeroed first when ``start`` is 0) the J_c^T F of the ``spheres`` of one
    frame (placement H, Jacobian J) touching the ``shapes``, writes their hits into ``hits`` from row
    ``start`` on, and returns the next free row (see the module doc for the encodings)."""
    # long on purpose: one compiled pass per frame (kinematics of the point, the law, J_c^T F)
    nv = J.shape[1]
    if start == 0:
        for i in range(nv):
            tau[i] = 0.0
    k, c, mu, vs, hc = law[0], law[1], law[2], law[3], law[4] > 0.0
    ox, oy, oz = H[0, 3], H[1, 3], H[2, 3]
    row = start
    for s in range(spheres.shape[0]):
        radius, fx0, fy0, fz0 = spheres[s, 0], spheres[s, 1], spheres[s, 2], spheres[s, 3]
        cx = ox + H[0, 0] * fx0 + H[0, 1] * fy0 + H[0, 2] * fz0
        cy = oy + H[1, 0] * fx0 + H[1, 1] * fy0 + H[1, 2] * fz0
        cz = oz + H[2, 0] * fx0 + H[2, 1] * fy0 + H[2, 2] * fz0
        for o in range(shapes.shape[0]):
            sd, nx, ny, nz = signed_distance(shapes[o], cx, cy, cz)
            depth = radius - sd
            if not depth > 0.0:
                continue
            px, py, pz = cx - radius * nx, cy - radius * ny, cz - radius * nz
            rx, ry, rz = px - ox, py - oy, pz - oz
            vx = vy = vz = wx = wy = wz = 0.0
            for i in range(nv):
                vi = v[i]
                vx += J[0, i] * vi
                vy += J[1, i] * vi
                vz += J[2, i] * vi
                wx += J[3, i] * vi
                wy += J[4, i] * vi
                wz += J[5, i] * vi
            vx, vy, vz = vx + wy * rz - wz * ry, vy + wz * rx - wx * rz, vz + wx * ry - wy * rx
            vn = vx * nx + vy * ny + vz * nz
            fn = k * depth * (1.0 - c * vn) if hc else k * depth - c * vn
            fn = max(fn, 0.0)
            tx, ty, tz = vx - vn * nx, vy - vn * ny, vz - vn * nz
            scale = 0.0
            if mu > 0.0:
                scale = -mu * fn / max(math.sqrt(tx * tx + ty * ty + tz * tz), vs)
            fx, fy, fz = fn * nx + scale * tx, fn * ny + scale * ty, fn * nz + scale * tz
            mx, my, mz = ry * fz - rz * fy, rz * fx - rx * fz, rx * fy - ry * fx
            for i in range(nv):
                tau[i] += J[0, i] * fx + J[1, i] * fy + J[2, i] * fz + J[3, i] * mx + J[4, i] * my + J[5, i] * mz
            h = hits[row]
            h[0], h[1], h[2], h[3], h[4] = spheres[s, 4], depth, px, py, pz
            h[5], h[6], h[7], h[8], h[9], h[10] = nx, ny, nz, fx, fy, fz
            h[11], h[12], h[13], h[14] = tx, ty, tz, fn
            row += 1
    return row


@njit(cache=True, nogil=True)
def wrench(hits, count, seen, H, out):
    """Writes into ``out`` [12] the summed force of the first ``count`` hits whose sphere is flagged in
    ``seen`` and its moment about H's origin: [f, m] in world axes, then [f, m] in H's axes."""
    ox, oy, oz = H[0, 3], H[1, 3], H[2, 3]
    fx = fy = fz = mx = my = mz = 0.0
    for r in range(count):
        h = hits[r]
        if not seen[int(h[0])]:
            continue
        ax, ay, az = h[8], h[9], h[10]
        rx, ry, rz = h[2] - ox, h[3] - oy, h[4] - oz
        fx, fy, fz = fx + ax, fy + ay, fz + az
        mx, my, mz = mx + ry * az - rz * ay, my + rz * ax - rx * az, mz + rx * ay - ry * ax
    out[0], out[1], out[2], out[3], out[4], out[5] = fx, fy, fz, mx, my, mz
    for i in range(3):
        out[6 + i] = H[0, i] * fx + H[1, i] * fy + H[2, i] * fz
        out[9 + i] = H[0, i] * mx + H[1, i] * my + H[2, i] * mz


@njit(cache=True, nogil=True)
def record(hits, count, seen, H, row):
    """One sample's contact record into ``row`` [RECORD_COLS]: the wrench of all hits about H's origin
    (world axes [0:6], H's axes [6:12]), the deepest hit's depth [12], point [13:16], normal [16:19]
    and slip [19:22], the summed f_n [22] and 1.0 [23] (in contact); nothing when ``count`` is 0."""
    if count == 0:
        return
    wrench(hits, count, seen, H, row)
    deep, fn = 0, 0.0
    for r in range(count):
        fn += hits[r, 14]
        if hits[r, 1] > hits[deep, 1]:
            deep = r
    h = hits[deep]
    row[12] = h[1]
    for i in range(3):
        row[13 + i], row[16 + i], row[19 + i] = h[2 + i], h[5 + i], h[11 + i]
    row[22], row[23] = fn, 1.0


__all__ = ["evaluate", "signed_distance", "wrench", "record", "SHAPE_COLS", "HIT_COLS", "RECORD_COLS"]
