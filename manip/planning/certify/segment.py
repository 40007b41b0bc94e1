"""The certificate of one short straight joint-space motion, pair by pair (:func:`certify_segment`):
the same proof as :func:`~manip.planning.certify.certify_path` of a two-point path (the bound (1) of
:mod:`manip.planning.certify.core`'s module doc, the sphere checker's lower bounds first, coal's
measured distances on what they leave), without a trajectory's machinery, for the escapes of the
planner (:mod:`manip.planning.escape`) that leave a start or goal the spheres refuse.

Along q(s) = qa + s (qb - qa), s in [0, 1], the two geometries of pair p approach each other by at
most L_p |s - s'| between s and s' (L_p = sum_j P[p, j] |qb_j - qa_j|, P the pair's lever arms of
(1): :func:`~manip.planning.certify.bounds.motion_rates`). So a sample s_i where the pair is more than
d apart beyond the scene's margin certifies the pair on |s - s_i| <= d / L_p. Three stages, each on
what the one before leaves:

1. the sphere clearance (every pair at once, its smallest distance; L = max_p L_p) at samples
   :data:`SPACING` of motion (1) apart, more where the certified stretches leave a gap between clear
   samples (as :func:`~manip.planning.certify.sphere_cover`);
2. on each stretch left (where the spheres are not clear, next to an end the spheres refuse), the
   sphere clearance of each pair on its own (its own L_p) at :data:`PAIR_STEP` of the fastest pair's
   motion;
3. each pair those leave, on its own stretches, by conservative advancement on coal's distance of that
   pair alone (less a tolerance, :data:`~manip.planning.certify.advance.DISTANCE_TOLERANCE`): from the
   stretch's start, each query d a step as long as the local bound (4) below allows, until the
   stretch is covered; a distance below :data:`~manip.planning.certify.CLEARANCES` [0] (0.3 mm) is
   not certified.

Every configuration of the segment is then proven free for every checked pair.

**The local bound (4).** (1)'s lever arm R[g, j] holds at every configuration; on a short motion
the lever arm at hand is smaller. At qa, no point of geometry g (inside its bounding box, the one
(1) uses) is farther from revolute joint j's axis than rho[g, j], the largest distance of the box's
eight corners from it (a distance from a line is convex: its largest value on a box is at a corner).
That distance changes only by the joints between j and g (j's own turn and the joints above it
carry the axis and g together), by (1) at most E[g, j] s, E[g, j] = sum over those joints k of
R[g, k] |dq_k|. So each point of g moves at most at sum_j |dq_j| (rho[g, j] + E[g, j] s) per unit of
s (1 m/m for a prismatic j), and the two geometries of a pair approach each other at most at

    w_p(s) = min(L_p, w0_p + w1_p s)                                                        (4)

summing over the joints that move one of them and not the other, as (1) does; a sample at s clear
by d certifies up to the s' where the integral of w_p from s reaches d (each piece in closed form).
"""

from __future__ import annotations

import math
import time
import warnings
import weakref
from typing import TYPE_CHECKING, Any

import coal
import numpy as np
import pinocchio as pin

from ...urdf.joints import JointKind, joint_kind
from .advance import CLEARANCES, DISTANCE_TOLERANCE, STEP, Certificate
from .bounds import pair_rates, scene_tables
from .core import certify_path, pair_index
from .cover import fill_counts, gaps, merged, uncovered

if TYPE_CHECKING:
    from ...collision import Scene

SPACING = 0.05  #: [m] of motion (1) between the first sphere samples of stage 1
PAIR_STEP = 0.05  #: [m] of the fastest pair's motion (1) between the per-pair samples of stage 2
MAX_PAIR_ROWS = 64  #: per-pair sphere samples of one stretch (stage 2)
MAX_STEPS = 256  #: coal distances of one pair on one stretch (stage 3): more is not certified
_ROUNDS = 8  # stage 1's rounds of samples added in the gaps


def certify_segment(
    scene: Scene, qa: np.ndarray, qb: np.ndarray, spheres: Any, known: dict[int, float] | None = None
) -> Certificate:
    """Prove the straight motion qa -> qb [nq each] collision-free at every configuration between
    (the module doc's stages; ``spheres``: the scene's sphere checker, its lower bounds asked first).
    ``known``: {pair index: a lower bound [m] of its distance beyond the margin at qa}, as
    :class:`PairDistance` measured it there (the caller's own queries, not asked again).
    The checks count in ``scene.checks`` (coal) and ``spheres.checks``. A motion that (1) cannot bound
    (a joint neither revolute nor prismatic), or no motion at all, goes to
    :func:`~manip.planning.certify.certify_path`."""
    qa, qb = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
    dq = np.abs(qb - qa)
    rates = pair_rates(scene)
    if rates is None:  # no checked pair: nothing can collide
        return Certificate(True, "certified", 0)
    P, unbounded = rates
    if (unbounded is not None and (unbounded[:, dq > 0]).any()) or not dq.any():
        return certify_path(scene, np.stack([qa, qb]), spheres)
    L_all = P @ dq  # [pairs] each pair's motion (1) over the whole segment
    index = pair_index(spheres)
    margin = float(scene.margin)
    n_spheres = 0

    def at(s: np.ndarray) -> np.ndarray:
        return qa + np.asarray(s, dtype=float)[:, None] * (qb - qa)

    # stage 1: every pair at once on the spheres, in units u of the fastest pair's motion (1)
    L = float(L_all[index].max())
    if not L > 0.0:  # no pair of the spheres moves relative to its partner: the general certificate
        return certify_path(scene, np.stack([qa, qb]), spheres)
    holes, n = _sphere_holes(lambda s: spheres.clearance_batch(at(s)), L, margin)
    n_spheres += n
    # pairs the sphere checker does not express (none where it was built for the scene): coal on all
    expressed = np.zeros(len(L_all), dtype=bool)
    expressed[index] = True
    others = np.flatnonzero(~expressed)  # (np.setdiff1d: 60 us a call)
    hard: dict[int, list[tuple[float, float]]] = {int(k): [(0.0, 1.0)] for k in others}
    # stage 2: each pair on its own where stage 1 left a stretch
    for a, b in holes:
        m = int(min(max(math.ceil(L * (b - a) / PAIR_STEP) + 1, 2), MAX_PAIR_ROWS))
        T = np.linspace(a, b, m)
        D = (np.asarray(spheres.pair_clearance_batch(at(T)), dtype=float) - margin) * STEP  # [m x P]
        n_spheres += m
        C = T[:, None] * L_all[index][None, :]  # each pair's motion (1) from s = 0
        for k in _open_columns(C, D, C[0], C[-1]):
            left = uncovered(C[:, k], D[:, k], C[0, k], C[-1, k])
            if C[-1, k] <= C[0, k] and not (D[:, k] >= CLEARANCES[0]).any():
                left = [(0, m - 1)]  # a pair that does not move on the motion, not clear: coal, once
            for i, j in left:
                hard.setdefault(int(index[k]), []).append((float(T[i]), float(T[j])))
    # stage 3: coal's distance of each pair left, on its stretches, by the local bound (4)
    checks = 0
    if hard:
        keys = np.array(sorted(hard), dtype=int)
        w0, w1 = _local_rates(scene, qa, dq, keys)
        local = {int(k): (float(a), float(b), float(L_all[k])) for k, a, b in zip(keys, w0, w1)}
    for k, spans in hard.items():
        f = pair_distance(scene, k)
        for a, b in merged(spans):
            first = known.get(k) if known is not None and a <= 0.0 else None
            ok, used, s = _advance(f, at, local[k], a, b, MAX_STEPS, first)
            checks += used
            if not ok:
                pair = pair_names(scene, k)
                why = (
                    f"pair {pair} not certified at s = {s:.4g} of the motion (closer than "
                    f"{1e3 * CLEARANCES[0]:g} mm, or over {MAX_STEPS} distances)"
                )
                return Certificate(False, why, checks + n_spheres, sphere_checks=n_spheres)
    return Certificate(True, "certified", checks + n_spheres, sphere_checks=n_spheres)


def _sphere_holes(clearance, L: float, margin: float) -> tuple[list[tuple[float, float]], int]:
    """(the stretches [(s_a, s_b)] of [0, 1] that the sphere clearance (s [N] -> [N] lower bounds, m)
    leaves uncertified, the samples taken): stage 1 of the module doc, L [m] the motion (1) of the
    whole segment (> 0)."""
    floor = CLEARANCES[0]
    u = np.linspace(0.0, L, max(2, math.ceil(L / SPACING) + 1))
    U, r, n = np.empty(0), np.empty(0), 0
    for _ in range(_ROUNDS):
        d = (np.asarray(clearance(u / L), dtype=float) - margin) * STEP
        n += len(u)
        U, r = np.concatenate([U, u]), np.concatenate([r, np.where(d >= floor, d, 0.0)])
        order = np.argsort(U, kind="stable")
        U, r = U[order], r[order]
        fill = [(a, b, s) for a, b, s in gaps(U, r, L) if s >= floor]
        if not fill:
            break
        u = np.concatenate([a + (b - a) * (np.arange(k) + 0.5) / k for a, b, k in fill_counts(fill)])
    return [(max(a / L, 0.0), min(b / L, 1.0)) for a, b, _ in gaps(U, r, L)], n


def _open_columns(C: np.ndarray, D: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> list[int]:
    """The columns (pairs) of C, D [m x P] whose samples (at C, clear by D) may leave a hole in
    [lo, hi]: those not every one clear by :data:`CLEARANCES` [0] with intervals that chain."""
    ok = (D >= CLEARANCES[0]).all(axis=0)
    reach = np.maximum.accumulate(C + D, axis=0)
    holes = (C[0] - D[0] > lo) | (reach[-1] < hi) | (C[1:] - D[1:] > reach[:-1]).any(axis=0)
    return np.flatnonzero(~ok | holes).tolist()


def _advance(f, at, rates, a: float, b: float, budget: int, first: float | None = None) -> tuple[bool, int, float]:
    """(certified, distances taken, where it stopped): conservative advancement of one pair over
    s in [a, b], ``f(q)`` a lower bound [m] of its distance beyond the margin, ``rates`` = (w0, w1, L)
    its approach rate bound min(L, w0 + w1 s) [m per unit of s] (:func:`_local_rates`): a sample at s
    clear by d certifies up to the s' where the rate's integral from s reaches d (:func:`_reach`).
    ``first``: the lower bound at s = a when known (not asked again)."""
    s, n = a, 0
    while n < budget:
        if first is not None:
            d, first = first, None
        else:
            d = f(at(np.array([s]))[0])
            n += 1
        if d < CLEARANCES[0]:
            return False, n, s
        s = _reach(rates, s, d * STEP)
        if s >= b:
            return True, n, b
    return False, n, s


def _reach(rates, s: float, d: float) -> float:
    """The s' > s at which the integral from s of the rate min(L, w0 + w1 x) reaches d (inf if never):
    with F(x) = the integral from 0, F(s') = F(s) + d (each piece closed form, the quadratic's root in
    its stable form)."""
    w0, w1, L = rates
    if w1 <= 0.0 or w0 >= L:  # a constant rate
        r = min(w0, L) if w1 <= 0.0 else L
        return math.inf if r <= 0.0 else s + d / r
    x_cap = (L - w0) / w1  # the rate reaches its cap L there
    f_cap = w0 * x_cap + 0.5 * w1 * x_cap * x_cap

    def F(x: float) -> float:
        return w0 * x + 0.5 * w1 * x * x if x <= x_cap else f_cap + L * (x - x_cap)

    t = F(s) + d
    if t <= f_cap:
        return 2.0 * t / (w0 + math.sqrt(w0 * w0 + 2.0 * w1 * t))
    return x_cap + (t - f_cap) / L


def _local_rates(scene: Scene, qa: np.ndarray, dq: np.ndarray, pairs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(w0, w1) [len(pairs)]: along q(s) = qa + s (qb - qa) (dq = |qb - qa|), the two geometries of
    each pair approach each other at most at the rate w0 + w1 s [m per unit of s], the module doc's
    bound (4): each joint j moving one of them (g) and not the other at |dq_j| times its lever arm on g
    at s, at most rho[g, j] (the largest distance from j's axis at qa to a corner of g's bounding box:
    a convex function's largest value on a box is at a corner) plus s E[g, j] (E: the motion (1) of g
    relative to j's axis, by the joints between j and g: sum of R[g, k] |dq_k|); 1 for a prismatic j."""
    t = _chain_tables(scene)
    a, b = t["pairs"][pairs].T
    rho, E = _levers(scene, qa, dq, set(a.tolist()) | set(b.tolist()))
    moves = t["moves"]
    only_a, only_b = moves[a] & ~moves[b], moves[b] & ~moves[a]
    w0 = ((rho[a] * only_a + rho[b] * only_b) * dq).sum(axis=1)
    w1 = ((E[a] * only_a + E[b] * only_b) * dq).sum(axis=1)
    return w0, w1


def _levers(scene: Scene, qa: np.ndarray, dq: np.ndarray, geoms) -> tuple[np.ndarray, np.ndarray]:
    """(rho, E) [ngeoms x nq] of :func:`_local_rates` for the geometries ``geoms`` (0 elsewhere, and
    rho = 1 for every prismatic joint moving a geometry): at q(s) = qa + s (qb - qa), no point of g's
    bounding box is farther from revolute joint j's axis than rho[g, j] + s E[g, j]."""
    t = _chain_tables(scene)
    model, data = t["model"], t["data"]
    rho, E = t["rho0"].copy(), np.zeros_like(t["rho0"])
    rows = np.concatenate([t["rows_of"][gi] for gi in geoms] or [np.zeros(0, dtype=int)])
    if len(rows):
        g, j, iq = t["g"][rows], t["j"][rows], t["iq"][rows]
        pin.forwardKinematics(model, data, qa)
        M = np.array([data.oMi[k].homogeneous for k in range(model.njoints)])  # [J x 4 x 4]
        oR, op = M[:, :3, :3], M[:, :3, 3]
        pj = t["parent"][g]
        W = t["corners"][g] @ oR[pj].transpose(0, 2, 1) + op[pj][:, None, :]  # [rows x 8 x 3] corners, world
        axis = (oR[j] @ t["axis"][rows][:, :, None])[:, :, 0]
        r = W - op[j][:, None, :]
        along = (r * axis[:, None, :]).sum(axis=2)
        perp = r - along[:, :, None] * axis[:, None, :]
        rho[g, iq] = np.sqrt((perp * perp).sum(axis=2)).max(axis=1) * (1.0 + 1e-9) + 1e-12
        E[g, iq] = (t["distal"][rows] * t["R"][g]) @ dq
    return rho, E


def _chain_tables(scene: Scene) -> dict[str, Any]:
    """What :func:`_local_rates` reads, once per scene (among its tables): for each revolute joint j
    moving a geometry g (rows of ``g``, ``j``, ``iq``: its q index), g's bounding box corners in its
    joint's frame, j's axis in its own frame, the joints between j and g (``distal`` [rows x nq]); the
    lever arms R (inf replaced by 0: a joint without a bound never moves here, certify_segment sends such
    a motion elsewhere), 1 at each (g, prismatic j) in ``rho0``."""
    tables = scene_tables(scene)
    kept = tables.setdefault("segment", {})
    if "chains" in kept:
        return kept["chains"]
    model, geom = scene.robot.model, scene.geometry_model
    R = np.where(np.isfinite(tables["R"]), tables["R"], 0.0)
    rho0 = np.zeros_like(R)
    corners, parent = np.zeros((geom.ngeoms, 8, 3)), np.zeros(geom.ngeoms, dtype=int)
    rows: list[tuple[int, int, int, np.ndarray, np.ndarray]] = []
    for gi, obj in enumerate(geom.geometryObjects):
        parent[gi] = obj.parentJoint
        if obj.parentJoint == 0:
            continue
        shape = obj.geometry
        shape.computeLocalAABB()
        lo, hi = np.asarray(shape.aabb_local.min_), np.asarray(shape.aabb_local.max_)
        box = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        corners[gi] = box @ obj.placement.rotation.T + obj.placement.translation
        chain = list(model.supports[obj.parentJoint])[1:]
        for pos, jid in enumerate(chain):
            jm = model.joints[jid]
            kind = joint_kind(jm)
            if kind is JointKind.PRISMATIC:
                rho0[gi, jm.idx_q] = 1.0
            elif kind is JointKind.REVOLUTE:
                distal = np.zeros(model.nq, dtype=bool)
                for k in chain[pos + 1 :]:
                    km = model.joints[k]
                    distal[km.idx_q : km.idx_q + km.nq] = True
                rows.append((gi, jid, jm.idx_q, _axis(jm), distal))
    g_rows = np.array([r[0] for r in rows], dtype=int)
    kept["chains"] = out = {
        "rows_of": [np.flatnonzero(g_rows == gi) for gi in range(geom.ngeoms)],
        "model": model,
        "data": model.createData(),
        "R": R,
        "rho0": rho0,
        "moves": tables["moves"],
        "pairs": np.array(tables["pairs"], dtype=int).reshape(-1, 2),
        "corners": corners,
        "parent": parent,
        "g": np.array([r[0] for r in rows], dtype=int),
        "j": np.array([r[1] for r in rows], dtype=int),
        "iq": np.array([r[2] for r in rows], dtype=int),
        "axis": np.array([r[3] for r in rows]).reshape(-1, 3),
        "distal": np.array([r[4] for r in rows]).reshape(-1, model.nq),
    }
    return out


def _axis(jm) -> np.ndarray:
    """A revolute joint's unit axis in its own frame (Pinocchio's RX, RY, RZ or unaligned axis)."""
    name = jm.shortname()
    if name[-1] in "XYZ" and "Unaligned" not in name:
        return np.eye(3)["XYZ".index(name[-1])]
    a = np.asarray(jm.extract().axis, dtype=float)
    return a / np.linalg.norm(a)


def pair_names(scene: Scene, k: int) -> str:
    """The two geometries of checked pair k (an index into ``geometry_model.collisionPairs``), in words."""
    geom = scene.geometry_model
    p = geom.collisionPairs[k]
    return f"{geom.geometryObjects[p.first].name} and {geom.geometryObjects[p.second].name}"


class PairDistance:
    """Coal's distance of one checked pair (index ``k`` into ``geometry_model.collisionPairs``) at a
    configuration: ``f(q)`` [m], a lower bound of it beyond the scene's margin (coal's distance less
    :data:`~manip.planning.certify.advance.DISTANCE_TOLERANCE`, relative and absolute, as the
    certificate's distance queries), counted in ``scene.checks``; ``result`` the last query's coal
    DistanceResult (nearest points and normal, world frame).

    First the distance of the two geometries' convex hulls (a triangle mesh's, built once per scene
    from its vertices; a closed form as it is): each hull holds its geometry, so their distance is at
    most the geometries' (GJK: a few microseconds, where two meshes take 100-700 us). Only where the
    hulls are closer than the certificate's floor (they may overlap where the meshes do not) is the
    meshes' own distance asked. One Pinocchio data per scene, shared by its pairs, its requests
    without GJK's warm start (a query's answer depends on q alone: the escapes are deterministic)."""

    def __init__(self, scene: Scene, k: int):
        tables = scene_tables(scene)
        shared = tables.setdefault("segment", {})
        if "data" not in shared:
            geom = scene.geometry_model
            gdata = pin.GeometryData(geom)
            with warnings.catch_warnings():  # coal's spelling of it is deprecated; its replacement already says so
                warnings.simplefilter("ignore", DeprecationWarning)
                for req in gdata.distanceRequests:  # no warm start from the last query: the same q, the same answer
                    req.enable_cached_gjk_guess = False
            shared["data"] = (scene.robot.model, scene.robot.model.createData(), geom, gdata)
        self.model, self.data, self.geom, self.gdata = shared["data"]
        self.k, self.margin, self._scene = k, float(scene.margin), weakref.ref(scene)
        pair = self.geom.collisionPairs[k]
        self.ends = (pair.first, pair.second)
        hulls = shared.setdefault("hulls", {})
        self.hulls = tuple(hulls[g] if g in hulls else hulls.setdefault(g, _hull(self.geom, g)) for g in self.ends)
        self.request = coal.DistanceRequest()
        self.result: Any = None

    def __call__(self, q: np.ndarray) -> float:
        s = self._scene()
        if s is not None:
            s.checks += 1
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, q)
        ha, hb = self.hulls
        if ha is not None and hb is not None:
            (a, b), oMg = self.ends, self.gdata.oMg
            res = coal.DistanceResult()
            coal.distance(
                ha, coal.Transform3s(oMg[a].rotation, oMg[a].translation),
                hb, coal.Transform3s(oMg[b].rotation, oMg[b].translation),
                self.request, res,
            )  # fmt: skip
            d = _lower(float(res.min_distance) - self.margin)
            if d >= CLEARANCES[0]:
                self.result = res
                return d
        self.result = pin.computeDistance(self.geom, self.gdata, self.k)
        return _lower(float(self.result.min_distance) - self.margin)


def _lower(d: float) -> float:
    """A lower bound of a distance d [m] that coal measured (its GJK converges from above)."""
    return d - DISTANCE_TOLERANCE * (1.0 + abs(d))


def _hull(geom, g: int):
    """Geometry g's convex hull for :class:`PairDistance` (coal's, of a triangle mesh's vertices; a
    closed form itself), or None (another shape, or no hull built)."""
    shape = geom.geometryObjects[g].geometry
    if isinstance(shape, (coal.Box, coal.Sphere, coal.Cylinder, coal.Capsule)):
        return shape
    if isinstance(shape, coal.BVHModelBase) and shape.getModelType() == coal.BVH_MODEL_TRIANGLES:
        try:
            return coal.ConvexBase.convexHull(list(np.asarray(shape.vertices())), False, None)
        except (RuntimeError, ValueError):  # coal without Qhull, or a degenerate point set
            return None
    return None


def prepare(scene: Scene) -> float:
    """Build what the segment certificate of ``scene`` reuses, once per scene: every checked pair's
    :class:`PairDistance` (the meshes' convex hulls) and the chain tables of bound (4); the seconds
    it took (0.0 when built before: a first-use cost, kept out of a plan's search time)."""
    kept = scene_tables(scene).setdefault("segment", {})
    if kept.get("prepared"):
        return 0.0
    t0 = time.perf_counter()
    for k in range(len(scene.geometry_model.collisionPairs)):
        pair_distance(scene, k)
    _chain_tables(scene)
    kept["prepared"] = True
    return time.perf_counter() - t0


def pair_distance(scene: Scene, k: int) -> PairDistance:
    """A :class:`PairDistance` of pair k, kept among the scene's tables (a new obstacle: new ones)."""
    kept = scene_tables(scene).setdefault("segment", {})
    f = kept.get(k)
    if f is None:
        f = kept[k] = PairDistance(scene, k)
    return f


__all__ = ["certify_segment", "PairDistance", "pair_distance", "pair_names", "prepare"]
