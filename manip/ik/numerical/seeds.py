"""Numerical IK's seeds (private): a library of 4096 sampled configurations per robot and frame,
with their poses, and its ranking by pose distance to the targets, |p - p*|^2 + w (3 - trace(R^T R*))
with w = 0.04 m^2 (the rotation angle weighted by 0.2 m), as one float32 matrix product.

The compiled kernel's path has a library of its own (:func:`grid_library`): 16,384 configurations
drawn from the inner 80 % of each joint's range, ranked by the same distance among the poses near
the target's position (a grid over their positions, :mod:`.grid`). On the Panda among random
targets its nearest seed converges on the first attempt for 87 % of them (74 % from the 4096 drawn
over the whole ranges), in fewer iterations (9.0 per target in all against 10.5), and ranking it
costs about half as much per target."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..._util.blas import single_threaded
from .cache import cache_of
from .limits import finite_bounds

if TYPE_CHECKING:
    from ...robot.robot import Robot

N_SEEDS = 16  # nearest library poses tried before random restarts
_LIBRARY_SIZE = 4096
_ROT_WEIGHT = 0.2**2  # [m^2] per unit of (3 - trace(R^T R*)) = 2 (1 - cos angle)
_GRID_SIZE = 16384  # the kernel's library (grid_library)
_GRID_INNER = 0.8  # of each joint's range, about its middle, that the kernel's library is drawn from
_PER_CUBE = 2  # library poses per cube of the grid's bounding box, on average (see .grid)


def seed_library(robot: Robot, frame: str | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Q [K x nq], G [K x 12], n [K]): sampled configurations, their pose features [p, R flat] and
    |p|^2, cached per Robot (K = 4096, a fixed seed). See :func:`nearest_seeds`."""
    fid = robot.frame_id(frame)
    cache = cache_of(robot).seeds
    if fid not in cache:
        lo, hi = finite_bounds(robot)
        Q = np.random.default_rng(12345).uniform(lo, hi, size=(_LIBRARY_SIZE, robot.nq))
        P, Rf = np.empty((len(Q), 3)), np.empty((len(Q), 9))
        model, data = robot.model, robot.data
        for k, q in enumerate(Q):
            pin.forwardKinematics(model, data, q)
            M = pin.updateFramePlacement(model, data, fid)
            P[k], Rf[k] = M.translation, M.rotation.ravel()
        cache[fid] = (Q, np.hstack([P, Rf]), (P * P).sum(axis=1))
    return cache[fid]


def seed_matrix(library) -> np.ndarray:
    """[-2 G^T; n] [13 x K] in float32: one matmul with [p*, (w/2) R*, 1] ranks the library (cached;
    single precision is ample to rank seeds, and halves the memory traffic)."""
    G = library[1]
    hit = _AUG_CACHE.get(id(G))
    # each entry holds its G, so no other array can take that id while it is cached (an id() alone
    # is reused once its array is freed: it once ranked a freed UR5 library's poses for the Panda)
    if hit is None or hit[0] is not G:
        if len(_AUG_CACHE) >= _AUG_CACHE_SIZE:
            del _AUG_CACHE[next(iter(_AUG_CACHE))]  # the oldest
        A = np.ascontiguousarray(np.vstack([-2.0 * G.T, library[2][None, :]]), dtype=np.float32)
        _AUG_CACHE[id(G)] = hit = (G, A)
    return hit[1]


_AUG_CACHE: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # id(G) -> (G, A), several robots in turn
_AUG_CACHE_SIZE = 8  # libraries (0.6 MB each)
_CHUNK = 16  # targets per distance matrix (16 x 4096 float32: it stays in cache)


def seed_features(R_t: np.ndarray, p_t: np.ndarray, use_rotation: bool = True) -> np.ndarray:
    """[N x 13] float32 rows [p*, (w/2) R* flat, 1] of targets R_t [N x 3 x 3], p_t [N x 3]: the
    distances of :func:`nearest_seeds`, up to a constant, are their products with :func:`seed_matrix`."""
    w = _ROT_WEIGHT if use_rotation else 0.0
    p_t, R_t = np.atleast_2d(p_t), R_t.reshape(-1, 3, 3)
    u = np.empty((len(p_t), 13), dtype=np.float32)
    u[:, :3] = p_t
    u[:, 3:12] = (0.5 * w) * R_t.reshape(-1, 9)
    u[:, 12] = 1.0
    return u


@dataclass(frozen=True, eq=False)
class GridLibrary:
    """The compiled kernel's seed library (:func:`grid_library`), sorted by the cube of its position.

    Attributes:
        Q [K x nq]: the configurations; F [K x 12]: their poses [p, R flat]; starts [cubes + 1]: cube
        c holds rows starts[c]..starts[c + 1] - 1; origin [3], h: the grid's corner and cube side [m];
        dims [3]: cubes per axis.
    """

    Q: np.ndarray
    F: np.ndarray
    starts: np.ndarray
    origin: np.ndarray
    h: float
    dims: np.ndarray

    def nearest(self, R_t: np.ndarray, p_t: np.ndarray, k: int, use_rotation: bool = True) -> np.ndarray:
        """Rows [N x k] of Q whose poses are nearest to the targets R_t [N x 3 x 3], p_t [N x 3],
        nearest first, by the distance of :func:`nearest_seeds` (through :func:`.grid.nearest`)."""
        from .grid import nearest  # numba: on the kernel's path alone

        out = np.empty((len(p_t), min(k, len(self.Q))), dtype=np.int64)
        R = np.ascontiguousarray(R_t.reshape(-1, 9), dtype=float)
        P = np.ascontiguousarray(p_t, dtype=float)
        w = _ROT_WEIGHT if use_rotation else 0.0
        nearest(self.F, self.starts, self.origin, self.h, self.dims, P, R, w, out)
        return out


def grid_library(robot: Robot, frame: str | None, chain) -> GridLibrary:
    """The compiled kernel's library for ``frame`` (cached per Robot): :data:`_GRID_SIZE`
    configurations drawn uniformly from the inner :data:`_GRID_INNER` of each joint's range (a fixed
    seed; seeds near the limits converge less often), their poses by ``chain`` (a
    :class:`~.chain.Chain`, Pinocchio's FK to 1e-12), sorted into cubes of about
    :data:`_PER_CUBE` poses each."""
    fid = robot.frame_id(frame)
    cache = cache_of(robot).grids
    if fid not in cache:
        lo, hi = finite_bounds(robot)
        mid, half = 0.5 * (lo + hi), 0.5 * _GRID_INNER * (hi - lo)
        Q = np.random.default_rng(12345).uniform(mid - half, mid + half, size=(_GRID_SIZE, robot.nq))
        R, P = chain.poses(Q)
        origin = P.min(axis=0)
        extent = np.maximum(P.max(axis=0) - origin, 1e-3 * max(float(np.ptp(P, axis=0).max()), 1e-9))
        h = float((np.prod(extent) * _PER_CUBE / len(Q)) ** (1.0 / 3.0))
        dims = np.minimum(np.floor(extent / h).astype(np.int64) + 1, 256)
        h = max(h, float((extent / dims).max()) * (1.0 + 1e-12))  # every pose in a cube of the grid
        cell = np.minimum(((P - origin) / h).astype(np.int64), dims - 1)
        flat = (cell[:, 0] * dims[1] + cell[:, 1]) * dims[2] + cell[:, 2]
        order = np.argsort(flat, kind="stable")
        starts = np.searchsorted(flat[order], np.arange(int(np.prod(dims)) + 1)).astype(np.int64)
        F = np.ascontiguousarray(np.hstack([P, R.reshape(-1, 9)])[order])
        cache[fid] = GridLibrary(Q[order].copy(), F, starts, origin, h, dims)
    return cache[fid]


def nearest_seeds(library: tuple, R_t: np.ndarray, p_t: np.ndarray, k: int, use_rotation: bool = True) -> np.ndarray:
    """Indices [(N x) k] of the k library poses nearest to the target(s) R_t [(N x) 3 x 3], p_t [(N x) 3],
    nearest first: by |p - p*|^2 + w (3 - trace(R^T R*)), w = 0.04 m^2 (or position only)."""
    w = _ROT_WEIGHT if use_rotation else 0.0
    k = min(k, len(library[0]))
    A = seed_matrix(library)
    if p_t.ndim == 1:
        u = np.empty(13, dtype=np.float32)
        u[:3] = p_t
        u[3:12] = R_t.ravel()
        u[3:12] *= 0.5 * w
        u[12] = 1.0
        d = u.dot(A)  # the distance up to a constant
        if k == 1:
            return np.array([d.argmin()])
        idx = np.argpartition(d, k - 1)[:k]
        return idx[d[idx].argsort()]
    u = seed_features(R_t, p_t, use_rotation)
    out = np.empty((len(p_t), k), dtype=int)
    with single_threaded():  # each product is too small for a thread pool (see manip._util.blas)
        for start in range(0, len(p_t), _CHUNK):
            sl = slice(start, start + _CHUNK)
            d = u[sl] @ A
            if k == 1:
                out[sl, 0] = d.argmin(axis=1)
            else:
                idx = np.argpartition(d, k - 1, axis=1)[:, :k]
                order = np.take_along_axis(d, idx, axis=1).argsort(axis=1)
                out[sl] = np.take_along_axis(idx, order, axis=1)
    return out
