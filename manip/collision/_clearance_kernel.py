"""Per-pair sphere clearances in compiled code (private; :meth:`manip.collision.fast.SphereChecker.
pair_clearance_batch` calls it): for each configuration, the sphere distance of EVERY checked pair,
not only the smallest, so that a certificate asks coal only about the pairs the spheres cannot clear
(:mod:`manip.planning.certify`).

It reads the sphere checker's world (:class:`manip.collision._sphere_kernel.World`, its layout
described there) and reuses that kernel's forward kinematics and sphere-vs-obstacle distances. Column
t of the output is the world's pair t: the robot-obstacle pairs ``obs_pairs`` first, then the self
pairs ``self_pairs``; each value is a lower bound [m] of the meshes' distance of that pair (the spheres
hold the meshes), capped at :data:`CAP`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._util.kernelcache import drop_stale
from ._sphere_kernel import forward, obstacle_distance

CAP = 1e3  #: [m] the clearance reported for a pair with nothing near
#: [m] a pair whose geometries' bounding spheres are this far apart reports that distance (a lower
#: bound too) without its spheres' own
FAR = 0.05


@njit(cache=True, nogil=True)
def _place(g, w, oR, op, sx, placed):
    """The world positions sx of geometry g's spheres, once per configuration (``placed``)."""
    if placed[g]:
        return
    j = w.gjoint[g]
    for s in range(w.gstart[g], w.gstart[g + 1]):
        c0, c1, c2 = w.scentre[s, 0], w.scentre[s, 1], w.scentre[s, 2]
        for r in range(3):
            sx[s, r] = op[j, r] + oR[j, r, 0] * c0 + oR[j, r, 1] * c1 + oR[j, r, 2] * c2
    placed[g] = True


@njit(cache=True, nogil=True)
def pair_clearance_batch(Q, w, out):
    """out[i, t] <- the smallest sphere distance [m] of pair t at Q[i] (module doc; NaN or inf in Q[i]:
    -1e300 for every pair)."""
    J, S, G = w.parents.shape[0], w.sradius.shape[0], w.gradius.shape[0]
    oR, op, sx, gx = np.empty((J, 3, 3)), np.empty((J, 3)), np.empty((S, 3)), np.empty((G, 3))
    placed = np.zeros(G, np.bool_)
    n_obs, n_self = w.obs_pairs.shape[0], w.self_pairs.shape[0]
    for i in range(Q.shape[0]):
        q = Q[i]
        bad = False
        for k in range(q.shape[0]):
            if not abs(q[k]) < 1e300:
                bad = True
        if bad:
            for t in range(n_obs + n_self):
                out[i, t] = -1e300
            continue
        forward(q, w, oR, op)
        placed[:] = False
        for g in range(w.gradius.shape[0]):
            j = w.gjoint[g]
            c0, c1, c2 = w.gcentre[g, 0], w.gcentre[g, 1], w.gcentre[g, 2]
            for r in range(3):
                gx[g, r] = op[j, r] + oR[j, r, 0] * c0 + oR[j, r, 1] * c1 + oR[j, r, 2] * c2
        for t in range(n_obs):
            a, b = w.obs_pairs[t, 0], w.obs_pairs[t, 1]
            lb = obstacle_distance(w, b, gx[a, 0], gx[a, 1], gx[a, 2], w.gradius[a], CAP, -1e300)
            if lb >= FAR:  # NaN: not skipped
                out[i, t] = lb
                continue
            _place(a, w, oR, op, sx, placed)
            best = CAP
            for s in range(w.gstart[a], w.gstart[a + 1]):
                d = obstacle_distance(w, b, sx[s, 0], sx[s, 1], sx[s, 2], w.sradius[s], best, -1e300)
                best = min(best, d) if d == d else -1e300
            out[i, t] = best
        for t in range(n_self):
            a, b = w.self_pairs[t, 0], w.self_pairs[t, 1]
            e0, e1, e2 = gx[a, 0] - gx[b, 0], gx[a, 1] - gx[b, 1], gx[a, 2] - gx[b, 2]
            lb = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2) - w.gradius[a] - w.gradius[b]
            if lb >= FAR:
                out[i, n_obs + t] = lb
                continue
            _place(a, w, oR, op, sx, placed)
            _place(b, w, oR, op, sx, placed)
            best = CAP
            for s in range(w.gstart[a], w.gstart[a + 1]):
                for u in range(w.gstart[b], w.gstart[b + 1]):
                    e0, e1, e2 = sx[s, 0] - sx[u, 0], sx[s, 1] - sx[u, 1], sx[s, 2] - sx[u, 2]
                    d = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2) - w.sradius[s] - w.sradius[u]
                    best = min(best, d) if d == d else -1e300
            out[i, n_obs + t] = best


# numba's cache of this file does not see a change of the kernels it compiles in: drop it then.
drop_stale(_place, __file__, [forward, obstacle_distance])
