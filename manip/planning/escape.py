"""Leaving a start or goal that the sphere checker refuses, by a short motion certified on its own
(:func:`leave`; :func:`manip.planning.planner.plan`'s search on the spheres starts and ends there).

The sphere model is conservative: a configuration free on the meshes may collide on the spheres, or
sit closer to an obstacle on them than twice the edge inflation (no edge of the search would leave
it). Such an end q is joined to a nearby configuration clear on the spheres (by more than twice the
inflation) by a straight joint-space motion proven free at every configuration between:

* when q is free on the spheres, on the spheres themselves at a finer inflation
  (:func:`~manip.planning.rrt.fine_motion_free`);
* else on the meshes, pair by pair (:func:`~manip.planning.certify.segment.certify_segment`: the
  bound (1) of :mod:`manip.planning.certify.core`, the spheres' lower bounds where they are clear,
  coal's distances where they are not).

The candidates are :data:`ESCAPE_TRIES` fixed random directions of the planned joints and, from the
pairs the spheres do not clear at q (coal's distance there, its gradient from coal's witness points
and the joints' Jacobians), each pair's gradient, the single joint that raises its distance fastest per
unit of its bound (1), and their sum weighted by 1 / distance with :data:`ESCAPE_AROUND` directions
around it. Each direction is ranked by the coal distances its certificate is expected to take
(:func:`_steps`: conservative advancement from a pair at distance d, moved apart at a rate a per unit
of its bound, takes steps growing by 1 + a each until the spheres clear the pair again, about
:data:`ESCAPE_HANDOVER`). At each length of :data:`ESCAPE_RADII` (shortest first) the
:data:`ESCAPE_RANKED` best directions whose end is clear on the spheres are certified best first,
then the others; at most :data:`ESCAPE_CERTIFIED` certificates per end. A start or goal closer to an
obstacle on the meshes than the certificate's floor (:data:`~manip.planning.certify.CLEARANCES` [0])
cannot be left by a certified motion: refused at once (one coal distance where 20 certificates were
tried).
"""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from .certify import CLEARANCES
from .certify.bounds import pair_rates, scene_tables
from .certify.core import pair_index
from .certify.segment import certify_segment, pair_distance, pair_names
from .rrt import fine_motion_free

if TYPE_CHECKING:
    from ..collision import Scene

ESCAPE_RADII = (0.05, 0.1, 0.2, 0.4, 0.8)  #: [rad or m] the lengths of the escapes tried, shortest first
ESCAPE_TRIES = 64  #: random directions per length (the same ones for every plan: deterministic)
ESCAPE_FINE_TRIES = 32  #: of those, the ones tried from a q free on the spheres (a failure leaves q as it is)
ESCAPE_CERTIFIED = 20  #: the escapes per end tried on the meshes (a certificate each) before giving up
#: the most pairs, nearest on the spheres first, that the spheres do not clear at q whose coal distances
#: and gradients rank the directions and add their own (each such pair's certificate starts with that
#: distance: measured once)
ESCAPE_NEAR = 8
#: [m] the distance at which a pair's spheres typically clear it again (the sphere model's margin and fit),
#: where coal's advancement from q stops: the ranking's estimate of its steps (:func:`_steps`)
ESCAPE_HANDOVER = 0.03
ESCAPE_AROUND, ESCAPE_SPREAD = 16, 0.7  #: directions around the near pairs' summed gradient, and how far
ESCAPE_RANKED = 32  #: the directions tried first at every length, best first (then the others)


def leave(scene: Scene, spheres: Any, q: np.ndarray, joints: np.ndarray) -> np.ndarray | None:
    """``q`` if its sphere clearance exceeds twice the edge inflation, else a configuration near it that
    clears it, the motion q -> it certified (the module doc); q itself when q is sphere-free and no
    such motion is found (the search's motions from it are then checked finer), None when q collides
    on the spheres and none is found."""
    thr, delta = spheres.world.threshold, spheres.delta
    gap = spheres.clearance(q) - thr
    if gap > 2 * delta:
        return q
    if gap > 0:
        return _on_fine_spheres(scene, spheres, q, joints, gap)
    near = _near_pairs(scene, spheres, q)
    if near is None:  # a pair closer than the certificate's floor: no motion from q is certified
        return None
    G, P, d = _gradients(scene, near, joints)
    U = np.vstack([_gradient_directions(G, P, d), _directions(len(joints))])
    score = -_steps(G, P, d, U)
    ranked = np.argsort(-score, kind="stable")
    known = {k: d for k, d, _ in near}
    tries = ESCAPE_CERTIFIED
    for part in (ranked[:ESCAPE_RANKED], ranked[ESCAPE_RANKED:]):  # the best first, at every length
        for Q in _candidates(scene.robot, q, joints, U[part]):
            for i in _order(spheres.clear_batch(Q, 2 * delta), score[part]):  # stops at that clearance
                if tries <= 0:
                    return None
                tries -= 1
                if certify_segment(scene, q, Q[i], spheres, known).certified:
                    return Q[i]
    return None


def too_close(scene: Scene, spheres: Any, Q: np.ndarray) -> list[str | None]:
    """For each configuration of Q [N x nq], None, or in words the checked pair closer there on the
    meshes (beyond the scene's margin) than the certificate's floor
    (:data:`~manip.planning.certify.CLEARANCES` [0]) and its distance: no trajectory through that
    configuration can be certified (:mod:`manip.planning.certify` proves no distance below the floor),
    so a plan from or to it is refused before its search. Coal is asked only about the pairs whose
    sphere clearance (a lower bound) is below the floor, as the certificate asks it
    (:class:`~manip.planning.certify.segment.PairDistance`: the same lower bound)."""
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    margin = float(scene.margin)
    near = spheres.clearance_batch(Q) - margin < CLEARANCES[0]  # the smallest over the pairs: most rows end here
    out: list[str | None] = [None] * len(Q)
    if not near.any():
        return out
    D = spheres.pair_clearance_batch(Q[near]) - margin
    index = pair_index(spheres)
    for i, q, row in zip(np.flatnonzero(near), Q[near], D):
        words = None
        for c in np.argsort(row, kind="stable"):
            if row[c] >= CLEARANCES[0]:
                break
            d = pair_distance(scene, int(index[c]))(q)
            if d < CLEARANCES[0]:
                words = (
                    f"{pair_names(scene, int(index[c]))} are {1e3 * max(d, 0.0):.3g} mm apart there (beyond "
                    f"the margin), closer than the {1e3 * CLEARANCES[0]:g} mm a trajectory can be certified at"
                )
                break
        out[i] = words
    return out


def _on_fine_spheres(scene, spheres, q, joints, gap: float):
    """The escape of a q free on the spheres by ``gap`` [m] beyond the threshold (at most twice the
    inflation): the first of :data:`ESCAPE_FINE_TRIES` random candidates, by sphere clearance, whose
    motion from q the spheres certify at the finer inflation; else q itself (the search then checks
    its motions from q at that inflation)."""
    delta = spheres.delta
    for Q in _candidates(scene.robot, q, joints, _directions(len(joints))[:ESCAPE_FINE_TRIES]):
        Q = Q[spheres.clear_batch(Q, 2 * delta)]  # the check stops at that clearance: most rows are cheap
        if not len(Q):
            continue
        for i in np.argsort(-spheres.clearance_batch(Q), kind="stable"):
            if fine_motion_free(spheres.world, q, Q[i], gap):
                return Q[i]
    return q


def _candidates(robot, q: np.ndarray, joints: np.ndarray, U: np.ndarray):
    """The candidates [len(U) x nq] at each length of :data:`ESCAPE_RADII` in turn: q moved by the
    length along each unit direction of U [k x len(joints)], clipped to the joint limits."""
    lo, hi = robot.lower[joints], robot.upper[joints]
    for r in ESCAPE_RADII:
        Q = np.repeat(q[None, :], len(U), axis=0)
        Q[:, joints] = np.clip(q[joints] + r * U, lo, hi)
        yield Q


def _order(ok: np.ndarray, score: np.ndarray) -> list[int]:
    """The indices of the candidates ``ok``, highest ``score`` first (ties: the lower index first)."""
    idx = np.flatnonzero(ok)
    return idx[np.argsort(-score[idx], kind="stable")].tolist()


@functools.lru_cache(maxsize=16)
def _directions(n: int) -> np.ndarray:
    """:data:`ESCAPE_TRIES` unit directions in n joints, the same for every call (seed 0); read-only."""
    D = np.random.default_rng(0).normal(size=(ESCAPE_TRIES, n))
    D /= np.linalg.norm(D, axis=1, keepdims=True)
    D.setflags(write=False)
    return D


def _near_pairs(scene, spheres, q: np.ndarray) -> list[tuple[int, float, np.ndarray | None]] | None:
    """[(pair index, coal's distance lower bound [m] beyond the margin, its gradient [nv] or None)] at
    q of the :data:`ESCAPE_NEAR` pairs with the smallest sphere clearance there that the spheres do not
    clear (nearest on the spheres first); the gradient (:func:`_gradient`) of those nearer than
    :data:`ESCAPE_HANDOVER` (the farther ones take about one step whatever the direction); None when
    one of them is closer than the certificate's floor (no motion from q can be certified)."""
    D = spheres.pair_clearance_batch(q[None, :])[0] - float(scene.margin)
    index = pair_index(spheres)
    cols = [int(c) for c in np.argsort(D, kind="stable")[:ESCAPE_NEAR] if D[c] < CLEARANCES[0]]
    out: list[tuple[int, float, np.ndarray | None]] = []
    jacobians = False
    for c in cols:
        f = pair_distance(scene, int(index[c]))
        d = f(q)
        if d < CLEARANCES[0]:
            return None
        g = None
        if d < ESCAPE_HANDOVER:
            if not jacobians:
                pin.computeJointJacobians(scene.robot.model, _jacobian_data(scene), q)
                jacobians = True
            g = _gradient(scene, f)
        out.append((int(index[c]), d, g))
    return out


def _gradient(scene, f) -> np.ndarray:
    """[nv] the gradient of the distance of the pair of ``f`` (a :class:`~manip.planning.certify.
    segment.PairDistance` just called at q) with respect to the joint velocities: n . (v2 - v1), n the
    unit normal from its first geometry's witness point to the second's, v the witness points'
    velocities (v = v_o + w x (p - o) for the point p carried by joint frame o: n . v = n . v_o +
    w . ((p - o) x n); the Jacobians at q, computed by the caller in :func:`_jacobian_data`)."""
    model, geom = scene.robot.model, scene.geometry_model
    r = f.result
    p1, p2 = np.asarray(r.getNearestPoint1()), np.asarray(r.getNearestPoint2())
    n, e = np.asarray(r.normal), p2 - p1
    if not n @ e > 0.5 * math.sqrt(e @ e):  # coal leaves the normal unset between two meshes
        n = e / max(math.sqrt(e @ e), 1e-12)
    data = _jacobian_data(scene)
    pair = geom.collisionPairs[f.k]
    g = np.zeros(model.nv)
    for gi, p, sign in ((pair.first, p1, -1.0), (pair.second, p2, 1.0)):
        j = geom.geometryObjects[gi].parentJoint
        if j == 0:  # fixed in the world: no velocity
            continue
        J = pin.getJointJacobian(model, data, j, pin.LOCAL_WORLD_ALIGNED)  # [v of the joint's origin; w]
        x, y, z = p - data.oMi[j].translation
        moment = np.array([y * n[2] - z * n[1], z * n[0] - x * n[2], x * n[1] - y * n[0]])  # (p - o) x n
        g += sign * (n @ J[:3] + moment @ J[3:])
    return g


def _jacobian_data(scene):
    """A Pinocchio data of the robot's model for :func:`_gradient`, kept among the scene's tables."""
    kept = scene_tables(scene).setdefault("segment", {})
    if "jacobian" not in kept:
        kept["jacobian"] = scene.robot.model.createData()
    return kept["jacobian"]


def _velocity_columns(scene, joints: np.ndarray) -> np.ndarray:
    """The velocity index of each planned coordinate (1-DoF joints: :func:`plan` plans no other)."""
    kept = scene_tables(scene).setdefault("segment", {})
    if "q_to_v" not in kept:
        model = scene.robot.model
        q_to_v = -np.ones(model.nq, dtype=int)
        for j in range(1, model.njoints):
            if model.joints[j].nq == 1:
                q_to_v[model.joints[j].idx_q] = model.joints[j].idx_v
        kept["q_to_v"] = q_to_v
    return kept["q_to_v"][joints]


def _gradients(scene, near, joints: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(G [m x len(joints)] the gradients of the near pairs that have one, restricted to the planned
    joints; their bounds' rates P [m x len(joints)] (the lever arms of (1)); their distances [m])."""
    rows = [(k, d, g) for k, d, g in near if g is not None]
    n = len(joints)
    if not rows:
        return np.zeros((0, n)), np.zeros((0, n)), np.zeros(0)
    rates = pair_rates(scene)
    if rates is None:  # no checked pair (then no near pair either)
        return np.zeros((0, n)), np.zeros((0, n)), np.zeros(0)
    cols = _velocity_columns(scene, joints)
    keys = [k for k, _, _ in rows]
    G = np.array([g[cols] for _, _, g in rows])
    P = rates[0][np.ix_(keys, joints)]
    return G, P, np.array([d for _, d, _ in rows])


def _gradient_directions(G: np.ndarray, P: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Unit directions [m x len(joints)] from the near pairs' gradients G (bounds' rates P, distances
    d; :func:`_gradients`): their sum weighted by 1 / distance and :data:`ESCAPE_AROUND` directions
    around it, each gradient itself, and for each the single joint that raises its distance fastest per
    unit of the pair's bound (1)."""
    n = G.shape[1]
    norms = np.linalg.norm(G, axis=1)
    G, P, d = G[norms > 0], P[norms > 0], d[norms > 0]
    if not len(G):
        return np.zeros((0, n))
    units = G / np.linalg.norm(G, axis=1, keepdims=True)
    total = (units / np.maximum(d, CLEARANCES[0])[:, None]).sum(axis=0)
    out = [units]
    if np.linalg.norm(total) > 0:
        total /= np.linalg.norm(total)
        out += [total[None, :], total + ESCAPE_SPREAD * _directions(n)[:ESCAPE_AROUND]]
    ratio = np.abs(G) / np.where(P > 0, P, np.inf)
    best = np.argmax(ratio, axis=1)
    single = np.zeros_like(G)
    single[np.arange(len(G)), best] = np.sign(G[np.arange(len(G)), best])
    out.append(single[ratio[np.arange(len(G)), best] > 0])
    U = np.vstack(out)
    return U / np.linalg.norm(U, axis=1, keepdims=True)


def _steps(G: np.ndarray, P: np.ndarray, d: np.ndarray, U: np.ndarray) -> np.ndarray:
    """[len(U)] for each unit direction, an estimate of the coal distances that certify the near
    pairs (gradients G, bounds' rates P, distances d: :func:`_gradients`) along it: a pair at distance
    d moved apart at a rate a per unit of its bound (1) (its distance's gradient along the direction
    over the bound, at most 1) is certified by steps that grow by 1 + a each, ln(ESCAPE_HANDOVER / d) /
    ln(1 + a) of them to reach :data:`ESCAPE_HANDOVER` (at least 1; a direction that does not move it
    apart: its steps at a = 0.01). All 0 without near pairs."""
    if not len(G):
        return np.zeros(len(U))
    bound = np.abs(U) @ P.T  # [len(U) x m]
    a = np.divide(U @ G.T, bound, out=np.zeros_like(bound), where=bound > 0)
    need = np.log(ESCAPE_HANDOVER / np.maximum(d, CLEARANCES[0]))
    return np.maximum(1.0, need / np.log1p(np.clip(a, 0.01, 1.0))).sum(axis=1)


__all__ = ["leave", "ESCAPE_RADII", "ESCAPE_TRIES", "ESCAPE_FINE_TRIES", "ESCAPE_CERTIFIED", "ESCAPE_NEAR"]
