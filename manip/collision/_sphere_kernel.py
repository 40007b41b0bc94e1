"""The sphere checker's compiled kernel (private; :class:`manip.collision.fast.SphereChecker` builds
its input): forward kinematics of a fixed-base joint tree fused with sphere-vs-obstacle and
sphere-vs-sphere tests, in machine code (numba).

**The world.** Everything the kernel reads is one :class:`World` (a NamedTuple of arrays and
constants, built once per scene by :func:`manip.collision.fast.build_world`):

* the chain, in Pinocchio's joint order (joint 0 the universe): ``parents``, ``kinds`` (FIXED,
  REVOLUTE, PRISMATIC, CONTINUOUS), ``iqs`` (first q index), ``axes`` (unit axis in the joint's
  frame), ``aligned`` (0, 1, 2 for +-x, +-y, +-z, else -1), ``RM``, ``pM`` (the joint's placement
  in its parent). A revolute joint turns by q about its axis, a continuous one by atan2(q1, q0) (its
  (cos, sin) pair, normalised), a prismatic one slides by q along it: oMi = oMparent M exp(joint).
* the robot's spheres: ``sjoint``, ``scentre`` [S x 3] (in that joint's frame), ``sradius`` (the
  sphere model's margin included), ``lever`` [S x J] (see the bound below); grouped by geometry:
  ``gstart`` [G + 1] (spheres gstart[g]:gstart[g + 1] cover geometry g), ``gjoint``, ``gcentre``,
  ``gradius`` (a bounding sphere of each geometry's spheres, tested first).
* the checked pairs: ``self_pairs`` [P x 2] (geometry, geometry), ``obs_pairs`` [Q x 2] (geometry,
  obstacle).
* the obstacles: ``okind`` (BOX, SPHERE, CYLINDER, CAPSULE, PLANE, SPHERES), ``oR``, ``op`` (the pose
  in the world), ``osize`` [O x 3] (box half sizes; radius; radius and half length; for SPHERES the
  index of its set), ``obox`` [O x 6] (a box in the world's axes that holds it: lo, hi).
* sets of spheres (meshes, point clouds) on uniform grids: ``set_origin``, ``set_cell``,
  ``set_dims``, ``set_coff`` (set k's cells are ``cstart[set_coff[k] + c : ... + c + 2]``, indices
  into ``items_c`` [M x 3] and ``items_r``), ``set_rmax``, ``set_lo``/``set_hi`` (the box of its
  centres).
* ``threshold`` [m]: the scene's margin plus :data:`~manip.collision.fast.SLACK`; two bodies closer
  than that collide. ``delta`` [m]: the largest inflation of a sphere on an edge (below).

**Tests.** The signed distance of a sphere (c, r) to a box, sphere, cylinder, capsule or half-space
is the closed form of the point c to the solid, minus r; to a set of spheres, |c - c_i| - r - r_i
over the set's spheres near c (the grid holds every sphere whose centre is within the searched
cells). A configuration is free when every checked pair's spheres are more than ``threshold``
apart; each geometry's bounding sphere is tested first and its spheres only where it is not clear.
NaN anywhere reads as a collision.

**Edges (the bound).** Along the straight joint-space segment q(t) = qa + t (qb - qa), t in [0, 1],
the centre of robot sphere s moves, between any t and t', by at most

    |c_s(t) - c_s(t')| <= |t - t'| V_s,   V_s = sum_j lever[s, j] u_j                      (1)

u_j the change of joint j over the segment (|dq_j| for a revolute or prismatic joint; for a
continuous one chord / rho, the chord between its two (cos, sin) points over its least distance
rho from the origin: along p(t) = p_a + t d the angle turns at |p x d| / |p|^2 <= |d| / rho per unit t,
with no cap (pi bounds the angle swept, not its rate: an edge of 175 degrees turns fastest near the
chord's closest point, and a cap at pi let a 0.01 m obstacle between two samples pass) and
lever[s, j] a bound on the distance from joint j's axis to the sphere's centre over every
configuration (the centre's distance from its own joint, plus the length of each joint placement
and the travel of each prismatic joint up the chain to j;
1 m/m for a prismatic joint j). Every distance the check measures (a sphere's to an obstacle, two
spheres') changes at most as fast as the spheres move, so between any t and t' no checked pair's
distance shrinks by more than

    R |t - t'|,   R = max(max_s V_s over the spheres of the robot-obstacle pairs,
                          max over the self pairs (a, b) of W_ab + W_ba)                      (2)

W_ab = sum_j max_{s in a} lever[s, j] u_j over the joints j that move geometry a but not b (a's
joint and its ancestors up to the deepest joint the two share): the joints they share carry both
rigidly and change no distance between them, and lever[s, j] bounds the distance from joint j's
axis to the centre in any frame those joints carry.

:func:`motion_free` takes the grid t = i / n, n = ceil(max_s V_s / (2 delta)), and checks samples
on it with every sphere s inflated by V_s / (2 n) <= delta (a sphere anywhere within 1 / (2 n) of
the sample lies inside its inflated copy there), each sample's distance d (over the inflated
spheres) measured up to a cap. By (1) and (2), a sample at i free by d > threshold certifies every
configuration within 1 / (2 n) + (d - threshold) / R of it (within 1 / (2 n), each sphere is inside its
inflated copy, by (1); a pair's inflated distance, at least d, shrinks by less than d - threshold
over the rest, by (2)): the cells i' (the t within 1 / (2 n) of i' / n) with

    |i' - i| < (d - threshold) n / R                                                        (3)

(conservative advancement on the inflated grid). An end whose clearance c is known (a lower bound of
every checked pair's distance there on the spheres themselves, in the same world but for delta: the
distance a free check of that configuration returned, since an inflation or a cap only lowers it)
needs no sample: by (2) every t
within (c - threshold) / R of it is free, so it certifies the cells i (counted from that end) with

    i + 1/2 < (c - threshold) n / R                                                         (4)

(cell i reaches (i + 1/2) / n from the end). The samples come in rounds, each checked together (the
lanes of :func:`rows`): first the end and the start (those not certified by (4)) and
:data:`FIRST_TEETH` cells spread between; then, breadth first, each range of cells not yet certified
gets k samples at the middles of k equal parts of it, k = ceil(cells / (2 e + 1)) for e the mean reach
of the samples beside it (the cells one such sample would cover if the clearance stayed), at most
:data:`MAX_TEETH` (a rake whose teeth skip the stretches the samples' clearances cover; a round of
many cells costs less per sample than many rounds of few). The segment is free once every cell 0..n
is certified, so free at every configuration between. A cell is sampled at most once (at most the
n + 1 checks of the uniform grid), and far from obstacles a sample covers many cells. The check
returns the clearances it found at both ends (a sample's distance, or the other end's clearance less
R, by (2)): a path's or a tree's next segment from that end starts from it.

**Compiled once.** The check itself is compiled in one function, :func:`rows` (a loop over
configurations with the world's arrays unpacked once); a batch and an edge's samples (in chunks of
:data:`CHUNK`, up to the first collision) call it, so no caller holds a copy of it (an inlined copy per
caller cost most of the cold compile). One configuration alone (:func:`check`, and a block of fewer
than 4 rows in :func:`rows`) goes to :func:`check`, compiled once too, written so that a call of it
pays no reference counting (:func:`_check`). Forward kinematics takes a joint's cos and sin from :func:`sincos` (within
1e-15 of libm's, so the spheres move by far less than ``threshold``'s slack).

**Reference counts.** numba counts the references of the arrays a function binds (two atomic
operations per array, at its entry and exit, and per array argument of a call that numba inlines);
:func:`rows`, :func:`check` and the lanes' helpers allocate nothing and hold no array beyond their
call (their caller holds every one), so they are compiled without them (numba's ``_nrt=False``, as
numba's own string and sort kernels are): the ~90 arrays :func:`rows` reads cost 1 us per call in
counts, more than one configuration's check, and the counts numba's inlining added took a third of
a batch's time. The lanes' helpers are called, not inlined by numba (LLVM inlines the small ones).

numba compiles the kernel on its first call (tens of seconds) and caches the machine code on disk
(``cache=True``). Its functions take the world as an argument (no function-valued arguments), so
other compiled code (the planner) can call :func:`config_free` and :func:`motion_free` directly.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numba import njit

FIXED, REVOLUTE, PRISMATIC, CONTINUOUS = 0, 1, 2, 3  # joint kinds
BOX, SPHERE, CYLINDER, CAPSULE, PLANE, SPHERES = 0, 1, 2, 3, 4, 5  # obstacle kinds
MAX_EDGE_SAMPLES = 1 << 20  # an edge needing more samples than this is not certified
CHUNK = 32  # configurations of an edge checked per call of rows
_BIG = 1e300
#: numba's options of the functions compiled without reference counts (module doc); a dict because
#: numba's type stubs do not name its ``_nrt`` option
_UNCOUNTED: dict[str, Any] = {"cache": True, "nogil": True, "_nrt": False}


class World(NamedTuple):
    """The kernel's input (see the module doc); built by :func:`manip.collision.fast.build_world`."""

    parents: np.ndarray
    kinds: np.ndarray
    iqs: np.ndarray
    axes: np.ndarray
    aligned: np.ndarray
    RM: np.ndarray
    pM: np.ndarray
    sjoint: np.ndarray
    scentre: np.ndarray
    sradius: np.ndarray
    lever: np.ndarray
    gstart: np.ndarray
    gjoint: np.ndarray
    gcentre: np.ndarray
    gradius: np.ndarray
    self_pairs: np.ndarray
    obs_pairs: np.ndarray
    okind: np.ndarray
    oR: np.ndarray
    op: np.ndarray
    osize: np.ndarray
    obox: np.ndarray
    set_origin: np.ndarray
    set_cell: np.ndarray
    set_dims: np.ndarray
    set_coff: np.ndarray
    cstart: np.ndarray
    items_c: np.ndarray
    items_r: np.ndarray
    set_rmax: np.ndarray
    set_lo: np.ndarray
    set_hi: np.ndarray
    threshold: float
    delta: float
    nq: int


# ---------------------------------------------------------------- forward kinematics


_PIO2_1, _PIO2_1T = 1.57079632673412561417e00, 6.07710050650619224932e-11  # pi / 2 in two parts (fdlibm)
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
SINCOS_RANGE = 1e4  #: [rad] beyond it :func:`sincos` calls libm's sin and cos


@njit(cache=True, nogil=True)
def sincos(x):
    """(cos x, sin x) together: x reduced by pi / 2 in two parts (Cody and Waite), then fdlibm's
    polynomials on [-pi / 4, pi / 4]; within 1e-15 of libm's for |x| <= :data:`SINCOS_RANGE` (tested),
    a third of the time of the two libm calls; libm itself beyond (and for NaN)."""
    if not abs(x) <= SINCOS_RANGE:
        return math.cos(x), math.sin(x)
    k = math.floor(x * (2.0 / math.pi) + 0.5)
    r = (x - k * _PIO2_1) - k * _PIO2_1T
    z = r * r
    sr = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    cr = 1.0 - 0.5 * z + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    # the quadrant by selects, not four returns: LLVM turns those into a switch whose unreachable
    # default keeps numba from pruning the reference counts of any function inlining this one
    quadrant = int(k) & 3
    c, s = (cr, sr) if quadrant & 1 == 0 else (-sr, cr)
    return (c, s) if quadrant < 2 else (-c, -s)


@njit(cache=True, nogil=True, inline="always")
def _turn(b00, b01, b02, b10, b11, b12, b20, b21, b22, a0, a1, a2, ax, c, s):
    """B exp([a] theta) (cos theta = c, sin theta = s) as 9 scalars, row by row (scalars in and out:
    no array traffic in the forward pass; inlined: a call is a path that may raise, which keeps numba
    from pruning its caller's reference counts, see :func:`_check`)."""
    if ax == 0:  # about +-x: columns 1 and 2 mix
        s = s * a0
        c1, c2 = c * b01 + s * b02, c * b02 - s * b01
        d1, d2 = c * b11 + s * b12, c * b12 - s * b11
        e1, e2 = c * b21 + s * b22, c * b22 - s * b21
        return b00, c1, c2, b10, d1, d2, b20, e1, e2
    if ax == 1:  # about +-y: columns 2 and 0
        s = s * a1
        c2, c0 = c * b02 + s * b00, c * b00 - s * b02
        d2, d0 = c * b12 + s * b10, c * b10 - s * b12
        e2, e0 = c * b22 + s * b20, c * b20 - s * b22
        return c0, b01, c2, d0, b11, d2, e0, b21, e2
    if ax == 2:  # about +-z: columns 0 and 1
        s = s * a2
        c0, c1 = c * b00 + s * b01, c * b01 - s * b00
        d0, d1 = c * b10 + s * b11, c * b11 - s * b10
        e0, e1 = c * b20 + s * b21, c * b21 - s * b20
        return c0, c1, b02, d0, d1, b12, e0, e1, b22
    c1 = 1.0 - c  # E = I + s K + (1 - c) K^2, K = [a], K^2 = a a^T - I
    e00, e11, e22 = 1.0 + c1 * (a0 * a0 - 1.0), 1.0 + c1 * (a1 * a1 - 1.0), 1.0 + c1 * (a2 * a2 - 1.0)
    e01, e10 = -s * a2 + c1 * a0 * a1, s * a2 + c1 * a0 * a1
    e02, e20 = s * a1 + c1 * a0 * a2, -s * a1 + c1 * a0 * a2
    e12, e21 = -s * a0 + c1 * a1 * a2, s * a0 + c1 * a1 * a2
    return (
        b00 * e00 + b01 * e10 + b02 * e20,
        b00 * e01 + b01 * e11 + b02 * e21,
        b00 * e02 + b01 * e12 + b02 * e22,
        b10 * e00 + b11 * e10 + b12 * e20,
        b10 * e01 + b11 * e11 + b12 * e21,
        b10 * e02 + b11 * e12 + b12 * e22,
        b20 * e00 + b21 * e10 + b22 * e20,
        b20 * e01 + b21 * e11 + b22 * e21,
        b20 * e02 + b21 * e12 + b22 * e22,
    )


@njit(cache=True, nogil=True)
def forward(q, w, oR, op):
    """Every joint's pose in the world at q, in place: oR [J x 3 x 3], op [J x 3] (Pinocchio's oMi)."""
    _forward(q, w.parents, w.kinds, w.iqs, w.axes, w.aligned, w.RM, w.pM, oR, op)


@njit(cache=True, nogil=True, inline="always")
def _forward(q, parents, kinds, iqs, axes, aligned, RM, pM, oR, op):
    """:func:`forward` on the chain's arrays passed one by one (a loop reading them from the world
    tuple pays a reference count per read: 40% of the forward pass)."""
    # Long on purpose: the parent's pose and the placement are read into scalars once per joint and
    # the product written out by hand (indexing the 3-D arrays element by element cost most of the time).
    for i in range(3):
        op[0, i] = 0.0
        for j in range(3):
            oR[0, i, j] = 1.0 if i == j else 0.0
    for k in range(1, parents.shape[0]):
        p = parents[k]
        r00, r01, r02 = oR[p, 0, 0], oR[p, 0, 1], oR[p, 0, 2]
        r10, r11, r12 = oR[p, 1, 0], oR[p, 1, 1], oR[p, 1, 2]
        r20, r21, r22 = oR[p, 2, 0], oR[p, 2, 1], oR[p, 2, 2]
        m00, m01, m02 = RM[k, 0, 0], RM[k, 0, 1], RM[k, 0, 2]
        m10, m11, m12 = RM[k, 1, 0], RM[k, 1, 1], RM[k, 1, 2]
        m20, m21, m22 = RM[k, 2, 0], RM[k, 2, 1], RM[k, 2, 2]
        t0, t1, t2 = pM[k, 0], pM[k, 1], pM[k, 2]
        o0 = op[p, 0] + r00 * t0 + r01 * t1 + r02 * t2
        o1 = op[p, 1] + r10 * t0 + r11 * t1 + r12 * t2
        o2 = op[p, 2] + r20 * t0 + r21 * t1 + r22 * t2
        b00, b01, b02 = (
            r00 * m00 + r01 * m10 + r02 * m20,
            r00 * m01 + r01 * m11 + r02 * m21,
            r00 * m02 + r01 * m12 + r02 * m22,
        )
        b10, b11, b12 = (
            r10 * m00 + r11 * m10 + r12 * m20,
            r10 * m01 + r11 * m11 + r12 * m21,
            r10 * m02 + r11 * m12 + r12 * m22,
        )
        b20, b21, b22 = (
            r20 * m00 + r21 * m10 + r22 * m20,
            r20 * m01 + r21 * m11 + r22 * m21,
            r20 * m02 + r21 * m12 + r22 * m22,
        )
        kind = kinds[k]
        a0, a1, a2 = axes[k, 0], axes[k, 1], axes[k, 2]
        x = q[iqs[k]]
        if kind == PRISMATIC:
            o0 += x * (b00 * a0 + b01 * a1 + b02 * a2)
            o1 += x * (b10 * a0 + b11 * a1 + b12 * a2)
            o2 += x * (b20 * a0 + b21 * a1 + b22 * a2)
        elif kind == REVOLUTE or kind == CONTINUOUS:
            if kind == REVOLUTE:
                c, s = sincos(x)
            else:  # (cos, sin) normalised
                y = q[iqs[k] + 1]
                n = math.sqrt(x * x + y * y)
                c, s = (x / n, y / n) if n > 0.0 else (1.0, 0.0)
            b00, b01, b02, b10, b11, b12, b20, b21, b22 = _turn(
                b00, b01, b02, b10, b11, b12, b20, b21, b22, a0, a1, a2, aligned[k], c, s
            )
        oR[k, 0, 0], oR[k, 0, 1], oR[k, 0, 2] = b00, b01, b02
        oR[k, 1, 0], oR[k, 1, 1], oR[k, 1, 2] = b10, b11, b12
        oR[k, 2, 0], oR[k, 2, 1], oR[k, 2, 2] = b20, b21, b22
        op[k, 0], op[k, 1], op[k, 2] = o0, o1, o2


# ---------------------------------------------------------------- distances


@njit(cache=True, nogil=True, inline="always")
def local_distance(kind, l0, l1, l2, s0, s1, s2, limit):
    """Signed distance [m] of the point l (in the obstacle's frame) to a box (half sizes s), sphere
    (radius s0), cylinder or capsule (radius s0, half length s1 along z) or half-space (solid below
    z = 0): > 0 outside, < 0 inside; exact below ``limit``, else ``limit`` itself (no square root for a
    pair that cannot matter). Scalars only, inlined (see :func:`_check`)."""
    if kind == BOX:
        e0, e1, e2 = abs(l0) - s0, abs(l1) - s1, abs(l2) - s2
        inside = max(e0, max(e1, e2))
        if inside <= 0.0:
            return inside
        m0, m1, m2 = max(e0, 0.0), max(e1, 0.0), max(e2, 0.0)
        d2 = m0 * m0 + m1 * m1 + m2 * m2
        return limit if limit <= 0.0 or d2 >= limit * limit else math.sqrt(d2)
    if kind == SPHERE or kind == CAPSULE:
        z = l2 if kind == SPHERE else l2 - min(max(l2, -s1), s1)
        d2, lim = l0 * l0 + l1 * l1 + z * z, limit + s0
        return limit if lim <= 0.0 or d2 >= lim * lim else math.sqrt(d2) - s0
    if kind == CYLINDER:
        e0, e1 = math.sqrt(l0 * l0 + l1 * l1) - s0, abs(l2) - s1
        m0, m1 = max(e0, 0.0), max(e1, 0.0)
        return math.sqrt(m0 * m0 + m1 * m1) + min(max(e0, e1), 0.0)
    return l2  # PLANE


@njit(cache=True, nogil=True, inline="always")
def _apart(x0, x1, x2, r, box, b):
    """True if the ball (x, r > 0) misses box b = (lo, hi) of ``box`` [O x 6]."""
    return (
        x0 + r < box[b, 0]
        or x0 - r > box[b, 3]
        or x1 + r < box[b, 1]
        or x1 - r > box[b, 4]
        or x2 + r < box[b, 2]
        or x2 - r > box[b, 5]
    )


@njit(cache=True, nogil=True, inline="always")
def _gap(lo0, lo1, lo2, hi0, hi1, hi2, x0, x1, x2):
    """Distance [m] from x to the box [lo, hi] (0 inside)."""
    g0 = max(lo0 - x0, 0.0, x0 - hi0)
    g1 = max(lo1 - x1, 0.0, x1 - hi1)
    g2 = max(lo2 - x2, 0.0, x2 - hi2)
    return math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)


@njit(cache=True, nogil=True, inline="always")
def _cells(x, reach, origin, h, n):
    """The cells [lo, hi] of one grid axis (n cells of width h from origin) that [x - reach, x + reach]
    meets (lo > hi: none)."""
    a = min(max((x - reach - origin) / h, -1.0), n + 1.0)
    b = min(max((x + reach - origin) / h, -1.0), n + 1.0)
    return max(int(math.floor(a)), 0), min(int(math.floor(b)), n - 1)


@njit(cache=True, nogil=True)
def set_distance(w, k, x0, x1, x2, r, cap, stop):
    """A lower bound [m] on the distance of the sphere (x, r) to the spheres of set k: the exact
    distance where it is below ``cap`` (every sphere that could be nearer than cap is searched), a
    value >= cap otherwise; the first distance <= ``stop`` found is returned as it is (the search
    ends there)."""
    return _set_near(
        k, x0, x1, x2, r, cap, stop, w.set_origin, w.set_cell, w.set_dims, w.set_coff, w.cstart, w.items_c,
        w.items_r, w.set_rmax, w.set_lo, w.set_hi,
    )  # fmt: skip


@njit(cache=True, nogil=True, inline="always")
def _set_near(k, x0, x1, x2, r, cap, stop, origin, cell, dims, coff, cstart, items_c, items_r, rmax, lo, hi):
    """:func:`set_distance` on the sets' arrays (the world's ``set_*``, ``cstart``, ``items_*``)."""
    # Straight-line on purpose (see _check): every array is read on every path and each loop has one
    # exit (no break, no return inside), so that numba prunes the reference counts of the arrays.
    gap = _gap(lo[k, 0], lo[k, 1], lo[k, 2], hi[k, 0], hi[k, 1], hi[k, 2], x0, x1, x2) - r - rmax[k]
    reach, h = r + rmax[k] + cap, cell[k]
    lo0, hi0 = _cells(x0, reach, origin[k, 0], h, dims[k, 0])
    lo1, hi1 = _cells(x1, reach, origin[k, 1], h, dims[k, 1])
    lo2, hi2 = _cells(x2, reach, origin[k, 2], h, dims[k, 2])
    ny, nz, off = dims[k, 1], dims[k, 2], coff[k]
    best, found = cap, False
    i = lo0 if gap < cap and lo1 <= hi1 and lo2 <= hi2 else hi0 + 1  # gap >= cap: none nearer than cap
    while i <= hi0:
        j = lo1
        while j <= hi1:
            c = off + (i * ny + j) * nz
            m, m_end = cstart[c + lo2], cstart[c + hi2 + 1]
            while m < m_end:
                e0, e1, e2 = items_c[m, 0] - x0, items_c[m, 1] - x1, items_c[m, 2] - x2
                d = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2) - r - items_r[m]
                m += 1
                if d < best:
                    best = d
                    if best <= stop:
                        m, j, i, found = m_end, hi1, hi0, True  # out of the three loops
            j += 1
        i += 1
    return best if found else max(best, gap)


@njit(cache=True, nogil=True)
def obstacle_distance(w, o, x0, x1, x2, r, cap, stop):
    """Signed distance [m] of the sphere (x, r) to obstacle o (a lower bound for a set of spheres:
    :func:`set_distance` with ``cap`` and ``stop``)."""
    if w.okind[o] == SPHERES:
        return set_distance(w, int(w.osize[o, 0]), x0, x1, x2, r, cap, stop)
    R, p = w.oR, w.op
    d0, d1, d2 = x0 - p[o, 0], x1 - p[o, 1], x2 - p[o, 2]
    l0 = R[o, 0, 0] * d0 + R[o, 1, 0] * d1 + R[o, 2, 0] * d2  # R^T (x - p)
    l1 = R[o, 0, 1] * d0 + R[o, 1, 1] * d1 + R[o, 2, 1] * d2
    l2 = R[o, 0, 2] * d0 + R[o, 1, 2] * d1 + R[o, 2, 2] * d2
    return local_distance(w.okind[o], l0, l1, l2, w.osize[o, 0], w.osize[o, 1], w.osize[o, 2], cap + r) - r


# ---------------------------------------------------------------- configurations, side by side


LANES = CHUNK  #: configurations :func:`rows` checks side by side (the last axis of its work arrays)
_VECTOR_MIN = 4  # a pair near in this many lanes has its spheres filtered across the lanes first
_LANES_MIN = 4  # fewer rows than this (in a block) are checked one by one
# The lanes' row offsets, unsigned: numba adds a wrap-around for a negative index to every signed one,
# and the compiler then refuses to vectorise a loop that reads and writes one array.
_R1, _R2, _R3, _R4, _R5, _R6, _R7, _R8, _R9, _R10, _R11 = (np.uint64(i * LANES) for i in range(1, 12))


@njit(cache=True, nogil=True)
def new_scratch(w):
    """The work arrays of :func:`check` and :func:`rows`: (0-4) oR, op, sphere centres, geometry
    centres, placed flags per geometry; (5, 6) the inflations per sphere and per geometry, zero but on
    an edge; (7, 8) configurations [CHUNK x nq] and their distances [CHUNK]; then the lanes' arrays,
    flat, each of its rows :data:`LANES` long (a constant stride: the compiler then vectorises the
    loops over lanes without run-time alias checks per row): (9) joint poses [J x 12] (rotation row by
    row, then position), (10) geometry centres [G x 3], (11) sphere centres [S x 3], (12) the
    configurations [nq], (13) cos and sin, (14) the best distance so far, (15-18) alive, flagged, near
    and near one sphere (integers), (19) a parent's pose [12]. Views into three allocations (floats,
    integers, flags; twenty allocations cost more than a small batch's checks), each view starting
    on a 64-byte boundary of its buffer."""
    J, S, G, nq = w.parents.shape[0], w.sradius.shape[0], w.gradius.shape[0], w.nq
    n = (J * 9, J * 3, S * 3, G * 3, S, G, CHUNK * nq, CHUNK, J * 12 * LANES, G * 3 * LANES, S * 3 * LANES)
    m = ((nq + 1) * LANES, 3 * LANES, LANES, 12 * LANES)
    size = 0
    for k in n + m:
        size += (k + 7) // 8 * 8
    f = np.empty(size)
    o = np.zeros(16, np.int64)  # each view's start in f
    for i, k in enumerate(n + m):
        o[i + 1] = o[i] + (k + 7) // 8 * 8
    f[o[4] : o[6]] = 0.0  # the inflations (o[5] - o[4] >= S, o[6] - o[5] >= G)
    ints = np.zeros(4 * LANES, np.int64)
    return (
        f[o[0] : o[0] + J * 9].reshape((J, 3, 3)),
        f[o[1] : o[1] + J * 3].reshape((J, 3)),
        f[o[2] : o[2] + S * 3].reshape((S, 3)),
        f[o[3] : o[3] + G * 3].reshape((G, 3)),
        np.zeros(G, np.bool_),
        f[o[4] : o[4] + S],
        f[o[5] : o[5] + G],
        f[o[6] : o[6] + CHUNK * nq].reshape((CHUNK, nq)),
        f[o[7] : o[7] + CHUNK],
        f[o[8] : o[8] + J * 12 * LANES],
        f[o[9] : o[9] + G * 3 * LANES],
        f[o[10] : o[10] + S * 3 * LANES],
        f[o[11] : o[11] + (nq + 1) * LANES],
        f[o[12] : o[12] + 3 * LANES],
        f[o[13] : o[13] + LANES],
        ints[0:LANES],
        ints[LANES : 2 * LANES],
        ints[2 * LANES : 3 * LANES],
        ints[3 * LANES : 4 * LANES],
        f[o[14] : o[14] + 12 * LANES],
    )


@njit(**_UNCOUNTED, error_model="numpy")
def check(q, w, scratch, cap, stop):
    """The smallest signed distance [m] over the checked pairs at q, a lower bound of the meshes':
    pairs whose bound is at least the best so far (starting at ``cap``) are skipped, and it returns
    as soon as a distance <= ``stop`` is found (NaN or inf in q: -1e300). The spheres are inflated by
    scratch's inflations (per sphere and per geometry; zero for a configuration alone). Compiled
    once (:func:`_check` inlined here, :func:`rows` calls it for fewer than :data:`_LANES_MIN` rows)."""
    return _check(q, w, scratch, cap, stop)


@njit(cache=True, nogil=True, inline="always")
def _arrays(w):
    """The world's arrays :func:`rows` reads, as a tuple (unpacked once, before its loops: reading an
    array from the world tuple pays a reference count)."""
    return (
        w.parents, w.kinds, w.iqs, w.axes, w.aligned, w.RM, w.pM, w.gjoint, w.gstart, w.gcentre, w.gradius,
        w.scentre, w.sradius, w.obs_pairs, w.self_pairs, w.okind, w.oR, w.op, w.osize, w.obox, w.set_lo, w.set_hi,
        w.set_rmax,
    )  # fmt: skip


@njit(**_UNCOUNTED)
def _load(Q, start, L, QT, alive):
    """QT[j * LANES + l] <- Q[start + l, j]; alive[l] <- 0 where the row holds NaN or inf (else 1)."""
    for l in range(np.uint64(L)):
        alive[l] = 1
    for j in range(Q.shape[1]):
        for l in range(np.uint64(L)):
            x = Q[start + l, j]
            QT[np.uint64(j * LANES) + l] = x
            alive[l] = alive[l] if abs(x) < _BIG else 0


@njit(**_UNCOUNTED)
def _poses(QT, L, parents, kinds, iqs, axes, aligned, RM, pM, T, F, PAR):
    """:func:`_forward` in every lane, the same operations in the same order (so a lane's poses are
    bit for bit those of :func:`_forward`): row i of joint k (T[(12 k + i) LANES + l]) for i < 9 its
    rotation (row by row), then its position. The loops over lanes are branch-free (vectorised): the
    parent's pose is copied to PAR first (no run-time alias check), and a revolute joint's cos and sin
    are :func:`sincos`'s polynomials with its quadrants as selects."""
    # Long on purpose: one loop over the lanes per step and per joint kind (a loop with a branch on the
    # kind inside is not vectorised), the rows of a pose spelled out (the offsets must be constants).
    for i in range(12):
        v = 1.0 if i == 0 or i == 4 or i == 8 else 0.0
        for l in range(np.uint64(L)):
            T[np.uint64(i * LANES) + l] = v
    for k in range(1, parents.shape[0]):
        p, kind, iq = parents[k], kinds[k], np.uint64(iqs[k] * LANES)
        pb, kb = np.uint64(12 * LANES * p), np.uint64(12 * LANES * k)
        for i in range(np.uint64(12 * LANES)):
            PAR[i] = T[pb + i]
        m00, m01, m02 = RM[k, 0, 0], RM[k, 0, 1], RM[k, 0, 2]
        m10, m11, m12 = RM[k, 1, 0], RM[k, 1, 1], RM[k, 1, 2]
        m20, m21, m22 = RM[k, 2, 0], RM[k, 2, 1], RM[k, 2, 2]
        t0, t1, t2 = pM[k, 0], pM[k, 1], pM[k, 2]
        for l in range(np.uint64(L)):  # B = oR_parent RM, o = op_parent + oR_parent pM
            r00, r01, r02 = PAR[l], PAR[_R1 + l], PAR[_R2 + l]
            r10, r11, r12 = PAR[_R3 + l], PAR[_R4 + l], PAR[_R5 + l]
            r20, r21, r22 = PAR[_R6 + l], PAR[_R7 + l], PAR[_R8 + l]
            T[kb + _R9 + l] = PAR[_R9 + l] + r00 * t0 + r01 * t1 + r02 * t2
            T[kb + _R10 + l] = PAR[_R10 + l] + r10 * t0 + r11 * t1 + r12 * t2
            T[kb + _R11 + l] = PAR[_R11 + l] + r20 * t0 + r21 * t1 + r22 * t2
            T[kb + l] = r00 * m00 + r01 * m10 + r02 * m20
            T[kb + _R1 + l] = r00 * m01 + r01 * m11 + r02 * m21
            T[kb + _R2 + l] = r00 * m02 + r01 * m12 + r02 * m22
            T[kb + _R3 + l] = r10 * m00 + r11 * m10 + r12 * m20
            T[kb + _R4 + l] = r10 * m01 + r11 * m11 + r12 * m21
            T[kb + _R5 + l] = r10 * m02 + r11 * m12 + r12 * m22
            T[kb + _R6 + l] = r20 * m00 + r21 * m10 + r22 * m20
            T[kb + _R7 + l] = r20 * m01 + r21 * m11 + r22 * m21
            T[kb + _R8 + l] = r20 * m02 + r21 * m12 + r22 * m22
        a0, a1, a2 = axes[k, 0], axes[k, 1], axes[k, 2]
        if kind == PRISMATIC:
            for l in range(np.uint64(L)):
                x, r = QT[iq + l], kb + l
                b00, b01, b02 = T[r], T[r + _R1], T[r + _R2]
                b10, b11, b12 = T[r + _R3], T[r + _R4], T[r + _R5]
                b20, b21, b22 = T[r + _R6], T[r + _R7], T[r + _R8]
                T[r + _R9] += x * (b00 * a0 + b01 * a1 + b02 * a2)
                T[r + _R10] += x * (b10 * a0 + b11 * a1 + b12 * a2)
                T[r + _R11] += x * (b20 * a0 + b21 * a1 + b22 * a2)
            continue
        if kind != REVOLUTE and kind != CONTINUOUS:
            continue
        if kind == REVOLUTE:
            for l in range(np.uint64(L)):
                x = QT[iq + l]
                n = np.floor(x * (2.0 / math.pi) + 0.5)
                r = (x - n * _PIO2_1) - n * _PIO2_1T
                z = r * r
                sr = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
                cr = 1.0 - 0.5 * z + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
                quadrant = n - 4.0 * np.floor(n * 0.25)  # 0, 1, 2 or 3
                half = np.floor(quadrant * 0.5)
                odd = quadrant - 2.0 * half == 1.0
                sign = 1.0 - 2.0 * half
                F[l] = (-sr if odd else cr) * sign
                F[_R1 + l] = (cr if odd else sr) * sign
            for l in range(np.uint64(L)):
                if not abs(QT[iq + l]) <= SINCOS_RANGE:
                    F[l], F[_R1 + l] = sincos(QT[iq + l])
        else:
            for l in range(np.uint64(L)):
                x, y = QT[iq + l], QT[iq + _R1 + l]
                n = math.sqrt(x * x + y * y)
                F[l], F[_R1 + l] = (x / n, y / n) if n > 0.0 else (1.0, 0.0)
        ax = aligned[k]
        if ax == 0:  # _turn's columns 1 and 2
            _turn_lanes(T, kb + _R1, kb + _R2, F, a0, L)
        elif ax == 1:  # columns 2 and 0
            _turn_lanes(T, kb + _R2, kb, F, a1, L)
        elif ax == 2:  # columns 0 and 1
            _turn_lanes(T, kb, kb + _R1, F, a2, L)
        else:
            for l in range(np.uint64(L)):
                c, s, r = F[l], F[_R1 + l], kb + l
                b00, b01, b02 = T[r], T[r + _R1], T[r + _R2]
                b10, b11, b12 = T[r + _R3], T[r + _R4], T[r + _R5]
                b20, b21, b22 = T[r + _R6], T[r + _R7], T[r + _R8]
                e = _turn(b00, b01, b02, b10, b11, b12, b20, b21, b22, a0, a1, a2, ax, c, s)  # ax < 0: general
                T[r], T[r + _R1], T[r + _R2] = e[0], e[1], e[2]
                T[r + _R3], T[r + _R4], T[r + _R5] = e[3], e[4], e[5]
                T[r + _R6], T[r + _R7], T[r + _R8] = e[6], e[7], e[8]


@njit(**_UNCOUNTED)
def _turn_lanes(T, u, v, F, sa, L):
    """:func:`_turn` about an axis of the frame in every lane: the columns starting at T[u] and T[v]
    (the rows 3 LANES apart) become c x + s y and c y - s x (s = sin times the axis' sign)."""
    for l in range(np.uint64(L)):
        c, s = F[l], F[_R1 + l] * sa
        x0, y0 = T[u + l], T[v + l]
        x1, y1 = T[u + _R3 + l], T[v + _R3 + l]
        x2, y2 = T[u + _R6 + l], T[v + _R6 + l]
        T[u + l], T[v + l] = c * x0 + s * y0, c * y0 - s * x0
        T[u + _R3 + l], T[v + _R3 + l] = c * x1 + s * y1, c * y1 - s * x1
        T[u + _R6 + l], T[v + _R6 + l] = c * x2 + s * y2, c * y2 - s * x2


@njit(**_UNCOUNTED)
def _place(T, j, c0, c1, c2, X, i, L):
    """Point i of X (X[(3 i + axis) LANES + l]) <- the point c of joint j's frame, in every lane."""
    tb, xb = np.uint64(12 * LANES * j), np.uint64(3 * LANES * i)
    for l in range(np.uint64(L)):
        r00, r01, r02 = T[tb + l], T[tb + _R1 + l], T[tb + _R2 + l]
        r10, r11, r12 = T[tb + _R3 + l], T[tb + _R4 + l], T[tb + _R5 + l]
        r20, r21, r22 = T[tb + _R6 + l], T[tb + _R7 + l], T[tb + _R8 + l]
        X[xb + l] = T[tb + _R9 + l] + r00 * c0 + r01 * c1 + r02 * c2
        X[xb + _R1 + l] = T[tb + _R10 + l] + r10 * c0 + r11 * c1 + r12 * c2
        X[xb + _R2 + l] = T[tb + _R11 + l] + r20 * c0 + r21 * c1 + r22 * c2


@njit(**_UNCOUNTED)
def _zero(x, L):
    """x[:L] <- 0."""
    for l in range(np.uint64(L)):
        x[l] = 0


@njit(**_UNCOUNTED)
def _near_points(X, a, Y, b, rr, best, near, mask, acc, L):
    """near[l] <- 1 where the balls at point a of X and point b of Y (radii summing to rr) may be
    nearer than best[l] (NaN: near), else 0 (acc: or-ed into near[l]); returns the lanes so flagged
    where mask[l] is 1. The scalar test's own skip condition, lane by lane."""
    ab, bb = np.uint64(3 * LANES * a), np.uint64(3 * LANES * b)
    c = 0
    for l in range(np.uint64(L)):
        e0 = X[ab + l] - Y[bb + l]
        e1 = X[ab + _R1 + l] - Y[bb + _R1 + l]
        e2 = X[ab + _R2 + l] - Y[bb + _R2 + l]
        lim = best[l] + rr
        d2 = e0 * e0 + e1 * e1 + e2 * e2
        far = (lim <= 0.0) | (d2 >= lim * lim)
        f = 0 if far else 1
        c += f & mask[l]
        near[l] = (near[l] | f) if acc else f
    return c


@njit(**_UNCOUNTED)
def _near_box(X, a, r, box, o, best, near, mask, L):
    """near[l] <- 0 where the ball (point a of X, r) grown by best[l] > 0 misses obstacle o's box in
    the world's axes (``box`` [O x 6]: lo, hi; :func:`_apart`), else 1; returns the lanes so flagged
    where mask[l] is 1."""
    xb = np.uint64(3 * LANES * a)
    lo0, lo1, lo2, hi0, hi1, hi2 = box[o, 0], box[o, 1], box[o, 2], box[o, 3], box[o, 4], box[o, 5]
    c = 0
    for l in range(np.uint64(L)):
        x0, x1, x2, g = X[xb + l], X[xb + _R1 + l], X[xb + _R2 + l], r + best[l]
        apart = (x0 + g < lo0) | (x0 - g > hi0) | (x1 + g < lo1) | (x1 - g > hi1) | (x2 + g < lo2) | (x2 - g > hi2)
        f = 0 if (best[l] > 0.0) & apart else 1
        c += f & mask[l]
        near[l] = f
    return c


@njit(**_UNCOUNTED)
def _and_count(flagged, near, alive, L):
    """flagged[l] <- flagged[l] & near[l]; returns the lanes flagged and alive."""
    c = 0
    for l in range(np.uint64(L)):
        f = flagged[l] & near[l]
        flagged[l] = f
        c += f & alive[l]
    return c


@njit(**_UNCOUNTED)
def _near_set(X, i, r, lo, hi, rmax, k, best, near, L):
    """near[l] |= 1 where the ball (point i of X, r) may be nearer than best[l] to set of spheres k:
    the gap to the box of its centres (the scalar check's bound), lane by lane."""
    xb = np.uint64(3 * LANES * i)
    lo0, lo1, lo2, hi0, hi1, hi2, grow = lo[k, 0], lo[k, 1], lo[k, 2], hi[k, 0], hi[k, 1], hi[k, 2], r + rmax[k]
    for l in range(np.uint64(L)):
        g = _gap(lo0, lo1, lo2, hi0, hi1, hi2, X[xb + l], X[xb + _R1 + l], X[xb + _R2 + l])
        near[l] = near[l] | (0 if g - grow >= best[l] else 1)


@njit(**_UNCOUNTED)
def _near_primitive(X, i, r, kind, R, p, size, o, best, near, L):
    """near[l] |= 1 where the ball (point i of X, r) may be nearer than best[l] to obstacle o, a
    primitive (NaN: near): the skip conditions of :func:`local_distance`, lane by lane, one loop per
    kind (min and max as selects)."""
    xb = np.uint64(3 * LANES * i)
    R00, R01, R02, R10, R11, R12 = R[o, 0, 0], R[o, 0, 1], R[o, 0, 2], R[o, 1, 0], R[o, 1, 1], R[o, 1, 2]
    R20, R21, R22, p0, p1, p2 = R[o, 2, 0], R[o, 2, 1], R[o, 2, 2], p[o, 0], p[o, 1], p[o, 2]
    s0, s1, s2 = size[o, 0], size[o, 1], size[o, 2]
    if kind == BOX:
        for l in range(np.uint64(L)):
            d0, d1, d2 = X[xb + l] - p0, X[xb + _R1 + l] - p1, X[xb + _R2 + l] - p2
            e0 = abs(R00 * d0 + R10 * d1 + R20 * d2) - s0
            e1 = abs(R01 * d0 + R11 * d1 + R21 * d2) - s1
            e2 = abs(R02 * d0 + R12 * d1 + R22 * d2) - s2
            inside = e0 if e0 > e1 else e1
            inside = inside if inside > e2 else e2
            m0, m1, m2 = (e0 if e0 > 0.0 else 0.0), (e1 if e1 > 0.0 else 0.0), (e2 if e2 > 0.0 else 0.0)
            dd, lim = m0 * m0 + m1 * m1 + m2 * m2, best[l] + r
            far = (inside - r >= best[l]) if inside <= 0.0 else ((lim <= 0.0) | (dd >= lim * lim))
            far = far & (e0 == e0) & (e1 == e1) & (e2 == e2)
            near[l] = near[l] | (0 if far else 1)
    elif kind == SPHERE or kind == CAPSULE:
        h = 0.0 if kind == SPHERE else s1
        for l in range(np.uint64(L)):
            d0, d1, d2 = X[xb + l] - p0, X[xb + _R1 + l] - p1, X[xb + _R2 + l] - p2
            l0 = R00 * d0 + R10 * d1 + R20 * d2
            l1 = R01 * d0 + R11 * d1 + R21 * d2
            l2 = R02 * d0 + R12 * d1 + R22 * d2
            z = l2 - h if l2 > h else (l2 + h if l2 < -h else 0.0)
            dd, lim = l0 * l0 + l1 * l1 + z * z, best[l] + r + s0
            far = (lim <= 0.0) | (dd >= lim * lim)
            near[l] = near[l] | (0 if far else 1)
    else:  # CYLINDER, PLANE: their exact distance
        for l in range(np.uint64(L)):
            d0, d1, d2 = X[xb + l] - p0, X[xb + _R1 + l] - p1, X[xb + _R2 + l] - p2
            l0 = R00 * d0 + R10 * d1 + R20 * d2
            l1 = R01 * d0 + R11 * d1 + R21 * d2
            l2 = R02 * d0 + R12 * d1 + R22 * d2
            d = local_distance(kind, l0, l1, l2, s0, s1, s2, _BIG) - r
            near[l] = near[l] | (0 if d >= best[l] else 1)


@njit(**_UNCOUNTED)
def _count(flagged, alive, L):
    """The lanes both flagged and alive."""
    c = 0
    for l in range(np.uint64(L)):
        c += flagged[l] & alive[l]
    return c


@njit(**_UNCOUNTED)
def rows(Q, n, w, scratch, cap, stop, out):
    """out[i] <- :func:`check` of Q[i] for i < |n|; for n < 0 only up to the first row whose distance
    is <= ``stop`` (the rows after it are left unchecked). Returns the rows checked (n's sign, not a
    flag: every caller passes a run-time value, so that numba compiles it for one signature). The one
    place the check is compiled: every other entry point (one configuration, a batch, an edge's
    samples) calls it.

    Rows are checked :data:`LANES` at a time, side by side (VAMP's layout: Thomason et al., "Motion
    Planning in Microseconds", ICRA 2024), each loop over the rows innermost and branch-free so that
    the compiler vectorises it: the joints' poses, the geometries' bounding spheres, then, pair by
    pair, the lanes where the bounding spheres are not clear; where several are, their spheres are
    filtered across the lanes (each sphere of one geometry against the other's bounding sphere, then
    sphere against sphere); each lane still near is then checked as :func:`_check` does. The filters
    only skip what :func:`_check`'s own tests would skip, and the poses are :func:`_forward`'s bit for
    bit, so each row's answer is the one :func:`_check` gives it alone. Fewer than
    :data:`_LANES_MIN` rows are checked one by one by :func:`_check`."""
    # Long on purpose: the block's steps read the world's arrays and the lanes' work arrays as locals,
    # unpacked once; the lanes' helpers are called (module doc: reference counts).
    (
        parents, kinds, iqs, axes, aligned, RM, pM, gjoint, gstart, gcentre, gradius, scentre, sradius,
        obs_pairs, self_pairs, okind, oRo, opo, osize, obox, set_lo, set_hi, set_rmax,
    ) = _arrays(w)  # fmt: skip
    placed, infl, ginfl = scratch[4], scratch[5], scratch[6]
    T, GX, SX, QT, F = scratch[9], scratch[10], scratch[11], scratch[12], scratch[13]
    best, alive, flagged, near, part, PAR = scratch[14], scratch[15], scratch[16], scratch[17], scratch[18], scratch[19]
    first = n < 0
    m = abs(n)
    n_obs, G = obs_pairs.shape[0], gradius.shape[0]
    for start in range(0, m, LANES):
        L = min(LANES, m - start)
        if L < _LANES_MIN:
            for i in range(start, start + L):
                d = check(Q[i], w, scratch, cap, stop)
                out[i] = d
                if first and not d > stop:
                    return i + 1
            continue
        _load(Q, start, L, QT, alive)
        end, hit = L, -1  # lanes >= end are no longer needed (n < 0: past a colliding row)
        for l in range(L):
            best[l] = cap
            if alive[l] == 0:
                out[start + l] = -_BIG
                if first and hit < 0:
                    hit, end = l, l
        _poses(QT, L, parents, kinds, iqs, axes, aligned, RM, pM, T, F, PAR)
        for g in range(G):
            _place(T, gjoint[g], gcentre[g, 0], gcentre[g, 1], gcentre[g, 2], GX, g, L)
            placed[g] = False
        left = _count(alive, alive, end)
        for t in range(n_obs + self_pairs.shape[0]):
            if left == 0:
                break
            self_pair = t >= n_obs
            if self_pair:
                a, b = self_pairs[t - n_obs, 0], self_pairs[t - n_obs, 1]
                rr = gradius[a] + gradius[b] + ginfl[a] + ginfl[b]
                count = _near_points(GX, a, GX, b, rr, best, flagged, alive, False, end)
            else:
                a, b = obs_pairs[t, 0], obs_pairs[t, 1]
                r = gradius[a] + ginfl[a]
                count = _near_box(GX, a, r, obox, b, best, flagged, alive, end)
                if count > 0:
                    _zero(near, end)
                    if okind[b] == SPHERES:
                        _near_set(GX, a, r, set_lo, set_hi, set_rmax, int(osize[b, 0]), best, near, end)
                    else:
                        _near_primitive(GX, a, r, okind[b], oRo, opo, osize, b, best, near, end)
                    count = _and_count(flagged, near, alive, end)
            if count == 0:
                continue
            if not placed[a]:  # a geometry's spheres share its joint
                _place_spheres(T, a, gjoint, gstart, scentre, SX, end)
                placed[a] = True
            if self_pair and not placed[b]:
                _place_spheres(T, b, gjoint, gstart, scentre, SX, end)
                placed[b] = True
            if count >= _VECTOR_MIN:
                if self_pair:
                    rb = gradius[b] + ginfl[b]
                    count = _filter_self(SX, GX, a, b, gstart, sradius, infl, rb, best, near, part, flagged, alive, end)
                elif okind[b] == SPHERES:
                    count = _filter_set(
                        SX, a, int(osize[b, 0]), gstart, sradius, infl, set_lo, set_hi, set_rmax, best, near, flagged,
                        alive, end,
                    )  # fmt: skip
                else:
                    count = _filter_primitive(
                        SX, a, b, gstart, sradius, infl, okind[b], oRo, opo, osize, best, near, flagged, alive, end
                    )
                if count == 0:
                    continue
            for l in range(end):
                if flagged[l] == 0 or alive[l] == 0:
                    continue
                if self_pair:
                    d, done = _self_exact(SX, l, a, b, gstart, sradius, infl, best[l], stop)
                elif okind[b] == SPHERES:
                    d, done = _set_exact(SX, l, a, int(osize[b, 0]), w, gstart, sradius, infl, best[l], stop)
                else:
                    d, done = _obstacle_exact(SX, l, a, b, gstart, sradius, infl, okind, oRo, opo, osize, best[l], stop)
                if done:
                    out[start + l] = d
                    alive[l] = 0
                    left -= 1
                    if first:
                        hit, end = l, l
                        left = _count(alive, alive, end)
                        break
                else:
                    best[l] = d
        for l in range(end):
            if alive[l] != 0:
                out[start + l] = best[l]
        if hit >= 0:
            return start + hit + 1
    return m


@njit(**_UNCOUNTED)
def _place_spheres(T, g, gjoint, gstart, scentre, SX, L):
    """Geometry g's spheres placed in SX (:func:`_place`) in every lane."""
    j = gjoint[g]
    for s in range(gstart[g], gstart[g + 1]):
        _place(T, j, scentre[s, 0], scentre[s, 1], scentre[s, 2], SX, s, L)


@njit(**_UNCOUNTED)
def _filter_self(SX, GX, a, b, gstart, sradius, infl, rb, best, near, part, flagged, alive, L):
    """The flagged lanes of self pair (a, b) where some sphere of a and some sphere of b may be nearer
    than best[l] (:func:`_self_exact`'s own skip test, lane by lane): flagged[l] &= that; returns the
    lanes left flagged and alive. A sphere of a is first tested against b's bounding sphere (radius
    with inflation rb) in the flagged lanes, and skipped if none is near; not where b has one sphere
    (its bounding sphere holds just that sphere: the same test twice)."""
    _zero(near, L)
    u0, u1 = gstart[b], gstart[b + 1]
    single = u1 - u0 == 1
    for s in range(gstart[a], gstart[a + 1]):
        rs = sradius[s] + infl[s]
        if not single and _near_points(SX, s, GX, b, rs + rb, best, part, flagged, False, L) == 0:
            continue
        for u in range(u0, u1):
            _near_points(SX, s, SX, u, rs + sradius[u] + infl[u], best, near, alive, True, L)
    return _and_count(flagged, near, alive, L)


@njit(**_UNCOUNTED)
def _filter_primitive(SX, a, b, gstart, sradius, infl, kind, R, p, size, best, near, flagged, alive, L):
    """:func:`_filter_self` for geometry a and obstacle b, a primitive of that kind: flagged[l] &= some
    sphere of a may be nearer than best[l] to b (:func:`_near_primitive`); returns the lanes left
    flagged and alive."""
    _zero(near, L)
    for s in range(gstart[a], gstart[a + 1]):
        _near_primitive(SX, s, sradius[s] + infl[s], kind, R, p, size, b, best, near, L)
    return _and_count(flagged, near, alive, L)


@njit(**_UNCOUNTED)
def _filter_set(SX, a, k, gstart, sradius, infl, lo, hi, rmax, best, near, flagged, alive, L):
    """:func:`_filter_primitive` for set of spheres k (:func:`_near_set`)."""
    _zero(near, L)
    for s in range(gstart[a], gstart[a + 1]):
        _near_set(SX, s, sradius[s] + infl[s], lo, hi, rmax, k, best, near, L)
    return _and_count(flagged, near, alive, L)


@njit(cache=True, nogil=True, inline="always")
def _place_geometry(g, gstart, gjoint, scentre, oR, op, sx):
    """sx[s] <- the world centre of each sphere s of geometry g (its spheres share its joint)."""
    j = gjoint[g]
    r00, r01, r02, r10, r11, r12 = oR[j, 0, 0], oR[j, 0, 1], oR[j, 0, 2], oR[j, 1, 0], oR[j, 1, 1], oR[j, 1, 2]
    r20, r21, r22, p0, p1, p2 = oR[j, 2, 0], oR[j, 2, 1], oR[j, 2, 2], op[j, 0], op[j, 1], op[j, 2]
    for s in range(gstart[g], gstart[g + 1]):
        c0, c1, c2 = scentre[s, 0], scentre[s, 1], scentre[s, 2]
        sx[s, 0] = p0 + r00 * c0 + r01 * c1 + r02 * c2
        sx[s, 1] = p1 + r10 * c0 + r11 * c1 + r12 * c2
        sx[s, 2] = p2 + r20 * c0 + r21 * c1 + r22 * c2


@njit(cache=True, nogil=True, inline="always")
def _self_pair(a, b, best, stop, gx, gradius, ginfl, gstart, sx, sradius, infl):
    """(best, hit) after the sphere pairs of geometries a and b (placed): each sphere of a is tested
    against b's bounding sphere first (b's spheres all lie inside it, grown by ginfl[b]: a sphere of a
    whose distance to it is >= best is >= best from each of b's spheres); hit if a pair's distance
    is <= stop (best is then that distance, NaN read as -1e300)."""
    g0, g1, g2, rb = gx[b, 0], gx[b, 1], gx[b, 2], gradius[b] + ginfl[b]
    hit = False
    s, s_end = gstart[a], gstart[a + 1]
    while s < s_end:
        x0, x1, x2, rs = sx[s, 0], sx[s, 1], sx[s, 2], sradius[s] + infl[s]
        f0, f1, f2 = x0 - g0, x1 - g1, x2 - g2
        lim = best + rs + rb
        if not (lim <= 0.0 or f0 * f0 + f1 * f1 + f2 * f2 >= lim * lim):  # NaN: not skipped
            u, u_end = gstart[b], gstart[b + 1]
            while u < u_end:
                e0, e1, e2 = x0 - sx[u, 0], x1 - sx[u, 1], x2 - sx[u, 2]
                ru = rs + sradius[u] + infl[u]
                lim, d2 = best + ru, e0 * e0 + e1 * e1 + e2 * e2
                u += 1
                if not (lim <= 0.0 or d2 >= lim * lim):  # else d >= best
                    d = math.sqrt(d2) - ru
                    if not d > stop:
                        best, hit, u, s = (d if d == d else -_BIG), True, u_end, s_end
                    else:
                        best = min(best, d)
        s += 1
    return best, hit


@njit(cache=True, nogil=True, inline="always")
def _check(q, w, scratch, cap, stop):
    """:func:`check` of one configuration: the geometries' bounding spheres first (a robot-obstacle
    pair skipped where a's, grown by the best distance so far, misses the obstacle's box in the
    world's axes or is no nearer than it; a self pair where the two are no nearer than it), then the
    spheres of the pairs left (of a self pair, each sphere of a against b's bounding sphere first).
    Every skip only passes over distances >= the best so far, so the result is the exact minimum over
    the pairs' spheres, capped at ``cap``; the first distance <= ``stop`` ends the check (NaN:
    -1e300)."""
    # One piece on purpose: one exit, loops without break or a return inside (a found collision ends
    # them by their own conditions), no branch around the loops (a NaN in q sets n = 0), no call left
    # (the helpers inlined, numpy's error model). So written, numba pruned every reference count of a
    # counted check (else 0.7 us a call for the 50 arrays of the world and the scratch); check is now
    # compiled without counts (_nrt=False, module doc) and the shape costs nothing.
    oR, op, sx, gx, placed = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
    infl, ginfl = scratch[5], scratch[6]
    (
        parents, kinds, iqs, axes, aligned, RM, pM, gjoint, gstart, gcentre, gradius, scentre, sradius,
        obs_pairs, self_pairs, okind, oRo, opo, osize, obox, set_lo, set_hi, set_rmax,
    ) = _arrays(w)  # fmt: skip
    set_origin, set_cell, set_dims, set_coff = w.set_origin, w.set_cell, w.set_dims, w.set_coff
    cstart, items_c, items_r = w.cstart, w.items_c, w.items_r
    finite = True
    for i in range(q.shape[0]):
        finite = finite and abs(q[i]) < _BIG
    best = cap if finite else -_BIG
    _forward(q, parents, kinds, iqs, axes, aligned, RM, pM, oR, op)
    for g in range(gradius.shape[0]):
        j = gjoint[g]
        c0, c1, c2 = gcentre[g, 0], gcentre[g, 1], gcentre[g, 2]
        gx[g, 0] = op[j, 0] + oR[j, 0, 0] * c0 + oR[j, 0, 1] * c1 + oR[j, 0, 2] * c2
        gx[g, 1] = op[j, 1] + oR[j, 1, 0] * c0 + oR[j, 1, 1] * c1 + oR[j, 1, 2] * c2
        gx[g, 2] = op[j, 2] + oR[j, 2, 0] * c0 + oR[j, 2, 1] * c1 + oR[j, 2, 2] * c2
        placed[g] = False
    n_obs = obs_pairs.shape[0]
    n = n_obs + self_pairs.shape[0] if finite else 0  # no branch around the loops (see above)
    t = 0
    while t < n:  # the robot-obstacle pairs first, then the self pairs; one exit (see above)
        obstacle = t < n_obs
        if obstacle:
            a, b = obs_pairs[t, 0], obs_pairs[t, 1]
            kind = okind[b]
            r = gradius[a] + ginfl[a]
            x0, x1, x2 = gx[a, 0], gx[a, 1], gx[a, 2]
            g = r + best
            apart = (
                (x0 + g < obox[b, 0]) | (x0 - g > obox[b, 3]) | (x1 + g < obox[b, 1])
                | (x1 - g > obox[b, 4]) | (x2 + g < obox[b, 2]) | (x2 - g > obox[b, 5])
            )  # fmt: skip
            R00, R01, R02 = oRo[b, 0, 0], oRo[b, 0, 1], oRo[b, 0, 2]
            R10, R11, R12 = oRo[b, 1, 0], oRo[b, 1, 1], oRo[b, 1, 2]
            R20, R21, R22 = oRo[b, 2, 0], oRo[b, 2, 1], oRo[b, 2, 2]
            p0, p1, p2, s0, s1, s2 = opo[b, 0], opo[b, 1], opo[b, 2], osize[b, 0], osize[b, 1], osize[b, 2]
            if best > 0.0 and apart:  # the ball grown by best misses the obstacle's box
                lb = best
            elif kind == SPHERES:
                k = int(s0)
                lb = _gap(
                    set_lo[k, 0], set_lo[k, 1], set_lo[k, 2], set_hi[k, 0], set_hi[k, 1], set_hi[k, 2], x0, x1, x2
                )
                lb -= r + set_rmax[k]
            else:
                d0, d1, d2 = x0 - p0, x1 - p1, x2 - p2
                l0 = R00 * d0 + R10 * d1 + R20 * d2  # R^T (x - p)
                l1 = R01 * d0 + R11 * d1 + R21 * d2
                l2 = R02 * d0 + R12 * d1 + R22 * d2
                lb = local_distance(kind, l0, l1, l2, s0, s1, s2, best + r) - r
        else:
            a, b = self_pairs[t - n_obs, 0], self_pairs[t - n_obs, 1]
            e0, e1, e2 = gx[a, 0] - gx[b, 0], gx[a, 1] - gx[b, 1], gx[a, 2] - gx[b, 2]
            lim = best + gradius[a] + gradius[b] + ginfl[a] + ginfl[b]
            lb = best if lim <= 0.0 or e0 * e0 + e1 * e1 + e2 * e2 >= lim * lim else -_BIG
        t += 1
        if lb < best or lb != lb:  # else a's spheres are no nearer than best (NaN: checked)
            if not placed[a]:
                _place_geometry(a, gstart, gjoint, scentre, oR, op, sx)
                placed[a] = True
            if obstacle:
                s, s_end = gstart[a], gstart[a + 1]
                while s < s_end:
                    y0, y1, y2, rs = sx[s, 0], sx[s, 1], sx[s, 2], sradius[s] + infl[s]
                    if kind == SPHERES:
                        d = _set_near(
                            int(s0), y0, y1, y2, rs, best, stop, set_origin, set_cell, set_dims, set_coff,
                            cstart, items_c, items_r, set_rmax, set_lo, set_hi,
                        )  # fmt: skip
                    else:
                        d0, d1, d2 = y0 - p0, y1 - p1, y2 - p2
                        l0 = R00 * d0 + R10 * d1 + R20 * d2
                        l1 = R01 * d0 + R11 * d1 + R21 * d2
                        l2 = R02 * d0 + R12 * d1 + R22 * d2
                        d = local_distance(kind, l0, l1, l2, s0, s1, s2, best + rs) - rs
                    s += 1
                    if not d > stop:
                        best, s, t = (d if d == d else -_BIG), s_end, n
                    else:
                        best = min(best, d)
            else:
                if not placed[b]:
                    _place_geometry(b, gstart, gjoint, scentre, oR, op, sx)
                    placed[b] = True
                best, hit = _self_pair(a, b, best, stop, gx, gradius, ginfl, gstart, sx, sradius, infl)
                if hit:
                    t = n
    return best


@njit(**_UNCOUNTED)
def _self_exact(SX, l, a, b, gstart, sradius, infl, best, stop):
    """(d, True) for the first sphere pair of geometries a and b in lane l at a distance d <= stop
    (NaN: -1e300), else (the smallest distance, capped at best, False)."""
    for s in range(gstart[a], gstart[a + 1]):
        rs = sradius[s] + infl[s]
        sb = 3 * LANES * s + l
        x0, x1, x2 = SX[sb], SX[sb + LANES], SX[sb + 2 * LANES]
        for u in range(gstart[b], gstart[b + 1]):
            ub = 3 * LANES * u + l
            e0, e1, e2 = x0 - SX[ub], x1 - SX[ub + LANES], x2 - SX[ub + 2 * LANES]
            ru = rs + sradius[u] + infl[u]
            lim, d2 = best + ru, e0 * e0 + e1 * e1 + e2 * e2
            if lim <= 0.0 or d2 >= lim * lim:  # d >= best > stop
                continue
            d = math.sqrt(d2) - ru
            if not d > stop:
                return (d if d == d else -_BIG), True
            best = min(best, d)
    return best, False


@njit(**_UNCOUNTED)
def _obstacle_exact(SX, l, a, b, gstart, sradius, infl, okind, oRo, opo, osize, best, stop):
    """:func:`_self_exact` for geometry a and obstacle b, a primitive (box, sphere, cylinder, capsule,
    plane)."""
    kind = okind[b]
    for s in range(gstart[a], gstart[a + 1]):
        rs = sradius[s] + infl[s]
        sb = 3 * LANES * s + l
        x0, x1, x2 = SX[sb], SX[sb + LANES], SX[sb + 2 * LANES]
        d0, d1, d2 = x0 - opo[b, 0], x1 - opo[b, 1], x2 - opo[b, 2]
        l0 = oRo[b, 0, 0] * d0 + oRo[b, 1, 0] * d1 + oRo[b, 2, 0] * d2
        l1 = oRo[b, 0, 1] * d0 + oRo[b, 1, 1] * d1 + oRo[b, 2, 1] * d2
        l2 = oRo[b, 0, 2] * d0 + oRo[b, 1, 2] * d1 + oRo[b, 2, 2] * d2
        d = local_distance(kind, l0, l1, l2, osize[b, 0], osize[b, 1], osize[b, 2], best + rs) - rs
        if not d > stop:
            return (d if d == d else -_BIG), True
        best = min(best, d)
    return best, False


@njit(**_UNCOUNTED)
def _set_exact(SX, l, a, k, w, gstart, sradius, infl, best, stop):
    """:func:`_self_exact` for geometry a and set of spheres k (:func:`set_distance`)."""
    for s in range(gstart[a], gstart[a + 1]):
        rs = sradius[s] + infl[s]
        sb = 3 * LANES * s + l
        d = set_distance(w, k, SX[sb], SX[sb + LANES], SX[sb + 2 * LANES], rs, best, stop)
        if not d > stop:
            return (d if d == d else -_BIG), True
        best = min(best, d)
    return best, False


@njit(**_UNCOUNTED)
def free_with(q, w, scratch):
    """:func:`config_free` with the caller's scratch (:func:`new_scratch`): no allocation."""
    thr = w.threshold
    return check(q, w, scratch, thr + 1e-12, thr) > thr


@njit(cache=True, nogil=True)
def config_free(q, w):
    """True if no checked pair's spheres come within ``w.threshold`` at q [nq] (NaN: False)."""
    return free_with(q, w, new_scratch(w))


@njit(cache=True, nogil=True, inline="always")
def _bad_rows(Q):
    """The rows of Q holding NaN or inf (or |q| >= 1e300)."""
    bad = 0
    for i in range(Q.shape[0]):
        ok = 1
        for j in range(Q.shape[1]):
            ok = ok if abs(Q[i, j]) < _BIG else 0
        bad += 1 - ok
    return bad


@njit(cache=True, nogil=True)
def free_batch(Q, w, out):
    """out[i] <- :func:`config_free` of each row of Q [N x nq]; returns the rows holding NaN or inf
    (not free)."""
    thr = w.threshold
    d = np.empty(Q.shape[0])
    rows(Q, Q.shape[0], w, new_scratch(w), thr + 1e-12, thr, d)
    for i in range(Q.shape[0]):
        out[i] = d[i] > thr
    return _bad_rows(Q)


@njit(cache=True, nogil=True)
def clearance_batch(Q, w, out):
    """out[i] <- the smallest sphere distance [m] over the checked pairs at Q[i] (a lower bound of the
    meshes'; capped at 1e3 m where nothing is near; -1e300 for a row holding NaN or inf); returns the
    rows holding NaN or inf."""
    rows(Q, Q.shape[0], w, new_scratch(w), 1e3, -_BIG, out)
    return _bad_rows(Q)


# ---------------------------------------------------------------- edges


# The rounds' sizes: of 0-3 and 8-32, these cost the least per motion of the planning benchmark's searches.
FIRST_TEETH = 1  #: interior samples of an edge's first round, besides its end and start
MAX_TEETH = 16  #: the most samples a later round takes in one range left
_QUEUE = 4096  # ranges an edge's work holds (a longer edge allocates its own)
UNKNOWN = -_BIG  #: an end's clearance not known (that end is then sampled)


@njit(cache=True, nogil=True)
def _rates(qa, qb, w, u) -> bool:
    """u [J] <- each joint's change over the segment qa -> qb, (1) of the module doc; False when a
    continuous joint's chord passes through the origin (no bound)."""
    kinds, iqs = w.kinds, w.iqs
    u[0] = 0.0
    for k in range(1, u.shape[0]):
        kind, i = kinds[k], iqs[k]
        u[k] = 0.0
        if kind == REVOLUTE or kind == PRISMATIC:
            u[k] = abs(qb[i] - qa[i])
        elif kind == CONTINUOUS:
            c0, s0, dc, ds = qa[i], qa[i + 1], qb[i] - qa[i], qb[i + 1] - qa[i + 1]
            chord = math.sqrt(dc * dc + ds * ds)
            if chord == 0.0:
                continue
            t = min(max(-(c0 * dc + s0 * ds) / (chord * chord), 0.0), 1.0)  # nearest point to the origin
            rho = math.hypot(c0 + t * dc, s0 + t * ds)
            if not rho > 1e-9:
                return False
            u[k] = chord / rho  # a bound on the angle's rate per unit t (module doc), not capped
    return True


@njit(cache=True, nogil=True)
def _supports(k, j, parents) -> bool:
    """Joint k is joint j or one of its ancestors."""
    while j != k and j > 0:
        j = parents[j]
    return j == k


@njit(cache=True, nogil=True)
def edge_tables(w):
    """T [P x J] of bound (2), the same for every segment of a world: row p holds, for self pair
    (a, b), max_{s in a} lever[s, k] at the joints k that move a but not b and max_{s in b} lever[s, k]
    at those that move b but not a (disjoint sets), so that W_ab + W_ba = sum_k T[p, k] u_k."""
    G, J = w.gradius.shape[0], w.parents.shape[0]
    top = np.zeros((G, J))
    for g in range(G):
        for s in range(w.gstart[g], w.gstart[g + 1]):
            for k in range(1, J):
                top[g, k] = max(top[g, k], w.lever[s, k])
    P = w.self_pairs.shape[0]
    T = np.zeros((P, J))
    for p in range(P):
        for side in range(2):
            a, b = w.self_pairs[p, side], w.self_pairs[p, 1 - side]
            k, jb = w.gjoint[a], w.gjoint[b]
            while k > 0 and not _supports(k, jb, w.parents):
                T[p, k] = top[a, k]
                k = w.parents[k]
    return T


@njit(cache=True, nogil=True)
def new_edge_work(w):
    """The work arrays of :func:`motion_from`, allocated once by a caller checking many segments: the
    world's levers and :func:`edge_tables` transposed ([J x S], [J x P]: a joint's column contiguous),
    the joints' rates [J], the moving joints [J], the self pairs' rates [P], the ranges left
    [_QUEUE x 4] and a round's samples [CHUNK x 5]."""
    return _edge_work(w, edge_tables(w), _QUEUE)


@njit(cache=True, nogil=True)
def _edge_work(w, T, queue):
    J = w.parents.shape[0]
    return (
        np.ascontiguousarray(w.lever.T),
        np.ascontiguousarray(T.T),
        np.empty(J),
        np.empty(J, np.int64),
        np.empty(T.shape[0]),
        np.empty((queue, 4), np.int64),
        np.empty((CHUNK, 5), np.int64),
    )


@njit(cache=True, nogil=True)
def _inflate(qa, qb, w, scratch, T):
    """(n, R) of the segment qa -> qb: its grid (the samples i / n of the module doc), the inflations
    V_s / (2 n) in scratch[5] (per sphere) and their largest per geometry in scratch[6], and R, the
    fastest any checked pair's distance can shrink per unit t, bound (2) (T: :func:`edge_tables`);
    n = 0 if not bounded."""
    lever_t, tables_t, u, moving, pair, _, _ = _edge_work(w, T, 1)
    return _inflate_with(qa, qb, w, scratch, lever_t, tables_t, u, moving, pair)


@njit(cache=True, nogil=True)
def _inflate_with(qa, qb, w, scratch, lever_t, tables_t, u, moving, pair):
    """:func:`_inflate` on :func:`new_edge_work`'s arrays (no allocation): the sums of (1) and (2)
    joint by joint over contiguous columns, only over the joints that move (an infinite lever of a
    joint that does not move is no bound of this segment)."""
    infl, ginfl = scratch[5], scratch[6]
    if not _rates(qa, qb, w, u):
        return 0, 0.0
    gstart, obs_pairs = w.gstart, w.obs_pairs  # read from the tuple once (reference counts)
    G, S, P = gstart.shape[0] - 1, infl.shape[0], tables_t.shape[1]
    nm = 0
    for k in range(1, u.shape[0]):
        if u[k] > 0.0:
            moving[nm] = k
            nm += 1
    for s in range(S):
        infl[s] = 0.0
    for i in range(nm):
        k = moving[i]
        uk = u[k]
        for s in range(S):
            infl[s] += lever_t[k, s] * uk
    vmax = 0.0
    for g in range(G):
        e = 0.0
        for s in range(gstart[g], gstart[g + 1]):
            v = infl[s]
            if not v < _BIG:  # inf (an unbounded travel) or NaN
                return 0, 0.0
            e = max(e, v)
        ginfl[g] = e
        vmax = max(vmax, e)
    R = 0.0
    for p in range(obs_pairs.shape[0]):
        R = max(R, ginfl[obs_pairs[p, 0]])
    for p in range(P):
        pair[p] = 0.0
    for i in range(nm):
        k = moving[i]
        uk = u[k]
        for p in range(P):
            pair[p] += tables_t[k, p] * uk
    for p in range(P):
        R = max(R, pair[p])
    if not R < _BIG:
        return 0, 0.0
    steps = math.ceil(vmax / (2.0 * w.delta))
    if steps > MAX_EDGE_SAMPLES:
        return 0, 0.0
    n = max(int(steps), 1)
    scale = 1.0 / (2.0 * n)
    for s in range(S):
        infl[s] *= scale
    for g in range(G):
        ginfl[g] *= scale
    return n, R


@njit(cache=True, nogil=True)
def _reach(d, thr, n, R) -> int:
    """The cells on each side of a sample that its distance d > thr certifies, bound (3): the largest
    integer m < (d - thr) n / R (n when R = 0), the ratio shrunk by 1e-9 against rounding."""
    if not R > 0.0:
        return n
    x = (d - thr) * (n / R) * (1.0 - 1e-9)
    return n if x >= n else max(int(math.ceil(x)) - 1, 0)


@njit(cache=True, nogil=True)
def _from_start(c, thr, n, R) -> int:
    """The last cell that a clearance c at the start certifies, bound (4): the largest integer i with
    i + 1/2 < (c - thr) n / R (n when R = 0), the ratio shrunk by 1e-9 against rounding; -1 if none."""
    if not c > thr:
        return -1
    if not R > 0.0:
        return n
    x = (c - thr) * (n / R) * (1.0 - 1e-9) - 0.5
    if x >= n:
        return n
    return int(math.ceil(x)) - 1 if x > 0.0 else -1


@njit(cache=True, nogil=True)
def _push(queue, head, queued, lo, hi, rl, rr):
    """The range [lo, hi] (the reaches of the samples beside it: rl, rr; -1 unknown) appended to the
    ring ``queue`` (if not empty); the new count."""
    if lo > hi:
        return queued
    slot = (head + queued) % queue.shape[0]
    queue[slot, 0], queue[slot, 1], queue[slot, 2], queue[slot, 3] = lo, hi, rl, rr
    return queued + 1


@njit(cache=True, nogil=True)
def _leftovers(picks, m, out, thr, n, R, queue, head, queued):
    """The ranges a round's m samples (picks: cell, the range it was taken from, the reaches beside
    that range; their distances in out) leave uncovered, appended to ``queue``, each group of samples
    taken from one range in order; the new count."""
    i = 0
    while i < m:
        lo, hi = picks[i, 1], picks[i, 2]
        prev, pr = lo - 1, picks[i, 3]  # the last cell covered, the reach of the sample there
        while i < m and picks[i, 1] == lo:
            g, r = picks[i, 0], _reach(out[i], thr, n, R)
            queued = _push(queue, head, queued, prev + 1, g - r - 1, pr, r)
            prev, pr = max(prev, g + r), r
            i += 1
        queued = _push(queue, head, queued, prev + 1, hi, pr, picks[i - 1, 4])
    return queued


@njit(cache=True, nogil=True)
def _teeth(queue, head, queued, picks, chunk, max_teeth):
    """(m, wide, head, queued): the next round's samples in picks, from the oldest ranges left: k per
    range at the middles of k equal parts, k = ceil(cells / (2 e + 1)) for e the mean reach of the
    samples beside it (at most ``max_teeth``, at most ``chunk`` in all); wide: the most cells a sample
    must cover on one side of it (itself included) to certify its part."""
    m, wide = 0, 0
    while m < chunk and queued > 0:
        lo, hi, rl, rr = queue[head, 0], queue[head, 1], queue[head, 2], queue[head, 3]
        head = (head + 1) % queue.shape[0]
        queued -= 1
        cells = hi - lo + 1
        a, b = (rl if rl >= 0 else rr), (rr if rr >= 0 else rl)
        e = max((a + b) // 2, 0)  # the reach expected of a sample here
        k = max(min((cells + 2 * e) // (2 * e + 1), max_teeth, chunk - m), 1)
        for j in range(k):
            slo, shi = lo + (j * cells) // k, lo + ((j + 1) * cells) // k - 1
            g = (slo + shi) // 2
            picks[m, 0], picks[m, 1], picks[m, 2], picks[m, 3], picks[m, 4] = g, lo, hi, rl, rr
            wide = max(wide, g - slo + 1, shi - g + 1)
            m += 1
    return m, wide, head, queued


@njit(cache=True, nogil=True)
def _advance(qa, qb, n, R, ca, cb, w, scratch, queue, picks, first_teeth, max_teeth):
    """(free, checks, a clearance of qa, one of qb) of the segment's cells 0..n (module doc, bounds (3)
    and (4)): the cells the ends' clearances ca and cb certify (none for :data:`UNKNOWN`), then
    rounds of samples checked together by :func:`rows` (in chunks of :data:`CHUNK`, up to the first
    collision, each clearance capped where it would cover its whole range): first the end and the
    start (those not certified) and ``first_teeth`` samples spread between; then, breadth first,
    each range of cells not yet certified gets samples spread evenly over it, as many as the reaches
    of the samples beside it suggest (up to ``max_teeth``; one, its middle cell, where they reach
    across it). A cell is sampled at most once: at most n + 1 checks."""
    Q, out = scratch[7], scratch[8]
    thr = w.threshold
    chunk = out.shape[0]
    s0, e0 = _from_start(ca, thr, n, R), _from_start(cb, thr, n, R)  # cells 0..s0 and n - e0..n certified
    ca, cb = max(ca, cb - R), max(cb, ca - R)  # bound (2) from the other end
    if s0 + e0 >= n - 1:
        return True, 0, ca, cb
    head, queued, count = 0, 0, 0
    m = 0
    if e0 < 0:  # the end, then the start, then the samples between, in order
        picks[m, 0] = n
        m += 1
    if s0 < 0:
        picks[m, 0] = 0
        m += 1
    last = n - e0 - 1 if e0 >= 0 else n - 1  # cells s0 + 1 .. last are between
    span = last - s0
    teeth = max(min(first_teeth, span, chunk - m), 1 if m == 0 else 0)
    for j in range(teeth):
        picks[m, 0] = s0 + 1 + ((2 * j + 1) * span) // (2 * teeth)
        m += 1
    wide = n + 1
    first = True
    while True:
        for i in range(m):
            t = picks[i, 0] / n
            for j in range(qa.shape[0]):
                Q[i, j] = qa[j] + t * (qb[j] - qa[j])
        done = rows(Q, -m, w, scratch, thr + max(R * wide / n, 1e-12), thr, out)
        count += done
        if not out[done - 1] > thr:
            return False, count, ca, cb
        if first:  # one group over [0, n]: the start's stretch, the samples between in order, the end's
            k = 0
            if e0 < 0:
                cb = max(cb, out[0])
                e0 = _reach(out[0], thr, n, R)
                k = 1
            prev = s0
            if s0 < 0:
                ca = max(ca, out[k])
                prev = _reach(out[k], thr, n, R)
            pr = prev
            for i in range(m - teeth, m):
                g, r = picks[i, 0], _reach(out[i], thr, n, R)
                queued = _push(queue, head, queued, prev + 1, g - r - 1, pr, r)
                prev, pr = max(prev, g + r), r
            queued = _push(queue, head, queued, prev + 1, n - e0 - 1, pr, e0)
            first = False
        else:
            queued = _leftovers(picks, m, out, thr, n, R, queue, head, queued)
        if queued == 0:
            return True, count, ca, cb
        m, wide, head, queued = _teeth(queue, head, queued, picks, chunk, max_teeth)


@njit(cache=True, nogil=True)
def motion_from(qa, qb, ca, cb, w, scratch, work):
    """(free, configurations checked, a clearance of qa, one of qb): :func:`motion_count` of the
    segment qa -> qb given clearances ca of qa and cb of qb [m] (each a lower bound of every checked
    pair's sphere distance there, on the same spheres and obstacles: a distance any check of it
    returned, :data:`UNKNOWN` if none) and the caller's :func:`new_edge_work`. The clearances returned
    (the given ones, or better ones the check found; :data:`UNKNOWN` where it found none) serve the
    next segments from either end (a path's segments, a tree's edges)."""
    return _motion_from(qa, qb, ca, cb, w, scratch, work, FIRST_TEETH, MAX_TEETH)


@njit(cache=True, nogil=True)
def _motion_from(qa, qb, ca, cb, w, scratch, work, first_teeth, max_teeth):
    """:func:`motion_from` with the rounds' sizes given (:data:`FIRST_TEETH`, :data:`MAX_TEETH`)."""
    lever_t, tables_t, u, moving, pair, queue, picks = work
    n, R = _inflate_with(qa, qb, w, scratch, lever_t, tables_t, u, moving, pair)
    out = (False, 0, ca, cb)
    if n > 0:
        if queue.shape[0] < n // 2 + 3:  # the ranges left: disjoint, each beside a sampled cell
            queue = np.empty((n // 2 + 3, 4), np.int64)
        out = _advance(qa, qb, n, R, ca, cb, w, scratch, queue, picks, first_teeth, max_teeth)
    scratch[5][:] = 0.0  # the inflations off again (also where _inflate gave up midway): the scratch
    scratch[6][:] = 0.0  # serves single configurations too
    return out


@njit(cache=True, nogil=True)
def motion_count(qa, qb, w, scratch):
    """(free, configurations checked) of the segment qa -> qb [nq each]: True if it is free at every
    configuration between, by (3) of the module doc."""
    return motion_with(qa, qb, w, scratch, edge_tables(w))


@njit(cache=True, nogil=True)
def motion_with(qa, qb, w, scratch, T):
    """:func:`motion_count` with the world's :func:`edge_tables` given (a caller checking many
    segments computes them once; :func:`motion_from` also takes the ends' clearances and allocates
    nothing)."""
    work = _edge_work(w, T, _QUEUE // 16)
    free, n, _, _ = motion_from(qa, qb, UNKNOWN, UNKNOWN, w, scratch, work)
    return free, n


@njit(cache=True, nogil=True)
def motion_free_count(qa, qb, w):
    """:func:`motion_count` with its own scratch (one call from Python: the scratch is no argument)."""
    return motion_count(qa, qb, w, new_scratch(w))


@njit(cache=True, nogil=True)
def motion_free(qa, qb, w):
    """True if the straight segment qa -> qb [nq each] is free at every configuration between (1)."""
    return motion_count(qa, qb, w, new_scratch(w))[0]


@njit(cache=True, nogil=True)
def first_unsafe(P, w):
    """(k, checks): the first segment P[k] -> P[k + 1] of the polyline P [m x nq] that
    :func:`motion_free` does not certify (-1 if none), and the configurations checked (each segment
    starts from the clearance found at its predecessor's end)."""
    scratch, work = new_scratch(w), new_edge_work(w)
    total = 0
    c = UNKNOWN
    for k in range(P.shape[0] - 1):
        ok, n, _, c = motion_from(P[k], P[k + 1], c, UNKNOWN, w, scratch, work)
        total += n
        if not ok:
            return k, total
    if P.shape[0] == 1:
        total += 1
        if not free_with(P[0], w, scratch):
            return 0, total
    return -1, total
