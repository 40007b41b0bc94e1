"""The motion bound (1) of the certificate (:mod:`manip.planning.certify.core`'s module doc): how far a
point of a robot geometry moves along a joint-space motion, from each joint's lever arm on it
(:func:`lever_arms`) and a bound of each joint's speed on the trajectory's pieces (:func:`speed_bounds`),
and how fast the two geometries of a checked pair approach each other (:func:`motion_rates`).
"""

from __future__ import annotations

import math
import weakref
from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import RobotError
from ...trajectory import Trajectory
from ...urdf.joints import JointKind, joint_kind

if TYPE_CHECKING:
    from ...collision import Scene

_ROTATIONS = (JointKind.REVOLUTE, JointKind.CONTINUOUS, JointKind.SPHERICAL, JointKind.SPHERICAL_ZYX)
_PARTS = 256  #: a trajectory's duration over this is the longest interval of one speed bound


def lever_arms(scene: Scene) -> np.ndarray:
    """R [ngeoms x nq]: R[g, j] bounds how far a point of geometry g moves per unit of joint j's
    motion [m/rad, or m/m for a prismatic joint], at every configuration: (1) of the module doc. Zero
    for the joints that do not move g and for obstacles; inf where no bound is known (a joint other
    than revolute or prismatic moving g, or one whose travel down the chain is unbounded). Read-only,
    computed once per geometry of the scene."""
    return scene_tables(scene)["R"]


def scene_tables(scene: Scene) -> dict[str, Any]:
    """What the certificates of ``scene`` reuse, built once per geometry model (a new obstacle builds
    a new one): the lever arms R, the joints moving each geometry, the pair groups, the checks."""
    geom = scene.geometry_model
    cached = _CACHE.get(scene)
    if cached is not None and cached["geom"] is geom:
        return cached
    model = scene.robot.model
    _refuse_mimic(model, geom, scene.robot.name)
    reach = [0.0] + [_reach(model, jid) for jid in range(1, model.njoints)]
    R = np.zeros((geom.ngeoms, model.nq))
    moves = np.zeros((geom.ngeoms, model.nq), dtype=bool)
    for g, obj in enumerate(geom.geometryObjects):
        if obj.parentJoint == 0:  # fixed: no lever arm (a plane's box is infinite: inf - inf warned)
            continue
        shape = obj.geometry
        shape.computeLocalAABB()  # idempotent: coal's own bounding box of the shape, in its frame
        lo, hi = np.asarray(shape.aabb_local.min_), np.asarray(shape.aabb_local.max_)  # the box holds the shape
        tail = float(np.linalg.norm(obj.placement.act((lo + hi) / 2)) + np.linalg.norm(hi - lo) / 2)
        for jid in reversed(list(model.supports[obj.parentJoint])[1:]):  # from the geometry's joint up
            jm = model.joints[jid]
            kind, span = joint_kind(jm), slice(jm.idx_q, jm.idx_q + jm.nq)
            R[g, span] = tail if kind is JointKind.REVOLUTE else 1.0 if kind is JointKind.PRISMATIC else math.inf
            moves[g, span] = True
            tail += reach[jid]
    R.setflags(write=False)
    obstacles = set(scene.obstacles)
    names = [o.name for o in geom.geometryObjects]
    pairs = [(p.first, p.second) for p in geom.collisionPairs]
    with_obstacle = [names[a] in obstacles or names[b] in obstacles for a, b in pairs]
    groups = [
        (label, np.array([k for k, o in enumerate(with_obstacle) if o is want], dtype=int))
        for label, want in (("obstacles", True), ("self", False))
    ]
    cached = {"geom": geom, "R": R, "moves": moves, "pairs": pairs, "groups": [g for g in groups if len(g[1])]}
    cached["checks"], cached["rates"] = {}, {}
    _CACHE[scene] = cached
    return cached


_CACHE: weakref.WeakKeyDictionary[Any, dict[str, Any]] = weakref.WeakKeyDictionary()  # scene_tables, per scene


def _refuse_mimic(model, geom, robot: str) -> None:
    """RobotError when a Pinocchio mimic joint (a model built with ``mimic=True``) moves a geometry:
    it has no coordinate of its own (nq = 0), so bound (1) would see the links it drives as fixed to
    their parent. manip's own URDF loader models mimic joints as independent joints instead."""
    mimic = {int(j) for j in getattr(model, "mimicking_joints", ())}
    for obj in geom.geometryObjects:
        for jid in model.supports[obj.parentJoint]:
            if int(jid) in mimic:
                raise RobotError(
                    f"certify: joint '{model.names[jid]}' is a Pinocchio mimic joint (no coordinate of its "
                    "own): the certificate's motion bound does not model the coupling; load the URDF "
                    "with manip (Robot.from_urdf: mimic joints as independent joints)",
                    robot=robot,
                )


def _reach(model, jid: int) -> float:
    """The largest distance [m] from joint jid's parent's origin to its own: its placement's length
    plus its own travel (0 for a rotation; a prismatic joint's largest |q| within its limits)."""
    jm = model.joints[jid]
    kind = joint_kind(jm)
    length = float(np.linalg.norm(model.jointPlacements[jid].translation))
    if kind in _ROTATIONS or kind is JointKind.UNIVERSAL:
        return length
    span = slice(jm.idx_q, jm.idx_q + jm.nq)
    if kind in (JointKind.PRISMATIC, JointKind.TRANSLATION):
        lo, hi = model.lowerPositionLimit[span], model.upperPositionLimit[span]
        travel = float(np.linalg.norm(np.maximum(np.abs(lo), np.abs(hi))))
        return length + travel * (1.0 + 1e-6) + 1e-9  # a retimed q may pass its limit by rounding
    return math.inf


def speed_bounds(traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(times [K + 1], S [K x n]): S[k, j] >= |qd_j(t)| for t in [times[k], times[k + 1]], on the
    trajectory's pieces, the long ones cut into parts of at most 1/256 of its duration; from qd's
    Taylor coefficients a_r at each interval's start, S = sum_r |a_r| h^r (h: the interval's width)."""
    c, breaks = np.asarray(traj.coeffs, dtype=float), np.asarray(traj.breaks, dtype=float)
    K, d1, n = c.shape
    h = np.diff(breaks)
    parts = np.clip(np.ceil(h / (breaks[-1] / _PARTS)), 1, _PARTS).astype(int)
    piece = np.repeat(np.arange(K), parts)
    width = h[piece] / parts[piece]
    tau0 = (np.arange(len(piece)) - np.repeat(np.cumsum(parts) - parts, parts)) * width  # in the piece's time
    S = np.zeros((len(piece), n))
    if d1 >= 2:  # a_r: qd's Taylor coefficients at tau0 (qd's coefficients p c_p shifted by tau0, Horner)
        qd = c[:, 1:, :] * np.arange(1, d1, dtype=float)[None, :, None]  # [K x d x n]
        a = np.ascontiguousarray(qd.transpose(1, 0, 2)[:, piece])  # [d x N x n]: each coefficient contiguous
        x = tau0[:, None]
        for r in range(d1 - 1):
            for p in range(d1 - 2, r, -1):
                a[p - 1] += x * a[p]
            S += np.abs(a[r]) * (width**r)[:, None]
    return np.concatenate([breaks[piece] + tau0, breaks[-1:]]), S


_SPEEDS: weakref.WeakKeyDictionary[Trajectory, tuple[np.ndarray, np.ndarray]] = weakref.WeakKeyDictionary()


def cached_speed_bounds(traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """:func:`speed_bounds` of ``traj``, computed once per trajectory (its pieces are read-only) for the
    several groups of pairs one certificate bounds."""
    kept = _SPEEDS.get(traj)
    if kept is None:
        kept = speed_bounds(traj)
        for X in kept:
            X.setflags(write=False)
        _SPEEDS[traj] = kept
    return kept


def motion_rates(scene: Scene, traj: Trajectory, pairs: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(times [K + 1], w [K]): on each interval of :func:`speed_bounds`, a bound w [m/s] on how fast
    the two geometries of any of the checked pairs ``pairs`` (indices into the geometry model's
    collision pairs; default all) approach each other: sum_j (R[a, j] + R[b, j]) max |qd_j| over the
    joints j that move a or b but not both, (1) of the module doc."""
    if traj.n != scene.robot.nq:
        raise ValueError(f"certify: a trajectory of {traj.n} joints for a robot of nq = {scene.robot.nq}")
    times, S = cached_speed_bounds(traj)
    rates = _pair_rates(scene, pairs)
    if rates is None:
        return times, np.zeros(len(S))
    P, unbounded = rates
    w = (S @ P.T).max(axis=1)
    if unbounded is not None:
        w[((S > 0) @ unbounded.T).any(axis=1)] = math.inf
    return times, w


def _pair_rates(scene: Scene, pairs: np.ndarray | None) -> tuple[np.ndarray, np.ndarray | None] | None:
    """(P [pairs x nq]: R[a, j] + R[b, j] over the joints j that move a or b but not both, 0 elsewhere
    and where unbounded; the unbounded entries, or None when there are none) of the checked pairs
    ``pairs`` (default all), or None for no pair: kept per pair subset among the scene's tables."""
    tables = scene_tables(scene)
    key = None if pairs is None else tuple(np.asarray(pairs).tolist())
    kept = tables["rates"].get(key, False)
    if kept is not False:
        return kept
    every = tables["pairs"]
    chosen = [every[k] for k in (range(len(every)) if key is None else key)]
    if not chosen:
        out = None
    else:
        a, b = np.array(chosen).T
        R, moves = tables["R"], tables["moves"]
        P = (R[a] + R[b]) * (moves[a] ^ moves[b])  # [pairs x nq]; 0 * inf is nan: replaced below
        unbounded = ~np.isfinite(P) & (moves[a] ^ moves[b])
        out = (np.where(np.isfinite(P), P, 0.0), unbounded if unbounded.any() else None)
    if len(tables["rates"]) > 256:  # pair subsets: a bounded cache
        tables["rates"].clear()
    tables["rates"][key] = out
    return out


def pair_rates(scene: Scene, pairs: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | None] | None:
    """The lever arms of (1) per checked pair: (P [pairs x nq], its unbounded entries or None), or None
    for no pair (:func:`_pair_rates`, kept per pair subset): a straight motion dq moves the two
    geometries of pair p toward each other by at most P[p] . |dq|."""
    return _pair_rates(scene, pairs)


__all__ = ["lever_arms", "speed_bounds", "motion_rates", "pair_rates"]
