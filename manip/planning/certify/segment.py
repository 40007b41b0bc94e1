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
   stretch's start, each query a step d / L_p, until the stretch is covered; a distance below
   :data:`~manip.planning.certify.CLEARANCES` [0] (0.3 mm) is not certified.

Every configuration of the segment is then proven free for every checked pair.
"""

from __future__ import annotations

import math
import weakref
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from .advance import CLEARANCES, DISTANCE_TOLERANCE, STEP, Certificate
from .bounds import _pair_rates, scene_tables
from .core import _pair_index, certify_path
from .cover import _counts, _gaps, _uncovered

if TYPE_CHECKING:
    from ...collision import Scene

SPACING = 0.05  #: [m] of motion (1) between the first sphere samples of stage 1
PAIR_STEP = 0.02  #: [m] of the fastest pair's motion (1) between the per-pair samples of stage 2
MAX_PAIR_ROWS = 64  #: per-pair sphere samples of one stretch (stage 2)
MAX_STEPS = 256  #: coal distances of one pair (stage 3): more is not certified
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
    rates = _pair_rates(scene, None)
    if rates is None:  # no checked pair: nothing can collide
        return Certificate(True, "certified", 0)
    P, unbounded = rates
    if (unbounded is not None and (unbounded[:, dq > 0]).any()) or not dq.any():
        return certify_path(scene, np.stack([qa, qb]), spheres)
    L_all = P @ dq  # [pairs] each pair's motion (1) over the whole segment
    index = _pair_index(spheres)
    margin = float(scene.margin)
    n_spheres = 0

    def at(s: np.ndarray) -> np.ndarray:
        return qa + np.asarray(s, dtype=float)[:, None] * (qb - qa)

    # stage 1: every pair at once on the spheres, in units u of the fastest pair's motion (1)
    L = float(L_all[index].max())
    holes, n = _sphere_holes(lambda s: spheres.clearance_batch(at(s)), L, margin)
    n_spheres += n
    # pairs the sphere checker does not express (none where it was built for the scene): coal on all
    others = np.setdiff1d(np.arange(len(L_all)), index)
    hard: dict[int, list[tuple[float, float]]] = {int(k): [(0.0, 1.0)] for k in others}
    # stage 2: each pair on its own where stage 1 left a stretch
    for a, b in holes:
        m = int(min(max(math.ceil(L * (b - a) / PAIR_STEP) + 1, 2), MAX_PAIR_ROWS))
        T = np.linspace(a, b, m)
        D = (np.asarray(spheres.pair_clearance_batch(at(T)), dtype=float) - margin) * STEP  # [m x P]
        n_spheres += m
        C = T[:, None] * L_all[index][None, :]  # each pair's motion (1) from s = 0
        for k in _open_columns(C, D, C[0], C[-1]):
            left = _uncovered(C[:, k], D[:, k], C[0, k], C[-1, k])
            if C[-1, k] <= C[0, k] and not (D[:, k] >= CLEARANCES[0]).any():
                left = [(0, m - 1)]  # a pair that does not move on the motion, not clear: coal, once
            for i, j in left:
                hard.setdefault(int(index[k]), []).append((float(T[i]), float(T[j])))
    # stage 3: coal's distance of each pair left, on its stretches
    checks = 0
    for k, spans in hard.items():
        f = _pair_distance(scene, k)
        for a, b in _merged(spans):
            first = known.get(k) if known is not None and a <= 0.0 else None
            ok, used, s = _advance(f, at, L_all[k], a, b, MAX_STEPS, first)
            checks += used
            if not ok:
                pair = _pair_names(scene, k)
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
        gaps = _gaps(U, r, L)
        fill = [(a, b, s) for a, b, s in gaps if s >= floor]
        if not fill:
            break
        u = np.concatenate([a + (b - a) * (np.arange(k) + 0.5) / k for a, b, k in _counts(fill)])
    return [(max(a / L, 0.0), min(b / L, 1.0)) for a, b, _ in _gaps(U, r, L)], n


def _open_columns(C: np.ndarray, D: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> list[int]:
    """The columns (pairs) of C, D [m x P] whose samples (at C, clear by D) may leave a hole in
    [lo, hi]: those not every one clear by :data:`CLEARANCES` [0] with intervals that chain."""
    ok = (D >= CLEARANCES[0]).all(axis=0)
    reach = np.maximum.accumulate(C + D, axis=0)
    holes = (C[0] - D[0] > lo) | (reach[-1] < hi) | (C[1:] - D[1:] > reach[:-1]).any(axis=0)
    return np.flatnonzero(~ok | holes).tolist()


def _advance(
    f, at, rate: float, a: float, b: float, budget: int, first: float | None = None
) -> tuple[bool, int, float]:
    """(certified, distances taken, where it stopped): conservative advancement of one pair over
    s in [a, b], ``f(q)`` a lower bound [m] of its distance beyond the margin, ``rate`` its motion (1)
    over the whole segment [m]: a sample clear by d certifies the next d / rate of s. ``first``: the
    lower bound at s = a when known (not asked again)."""
    s, n = a, 0
    while n < budget:
        if first is not None:
            d, first = first, None
        else:
            d = f(at(np.array([s]))[0])
            n += 1
        if d < CLEARANCES[0]:
            return False, n, s
        if rate <= 0.0:  # the pair's geometries do not move relative to each other on this motion
            return True, n, b
        s += d * STEP / rate
        if s >= b:
            return True, n, b
    return False, n, s


def _merged(spans: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for a, b in sorted(spans):
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def _pair_names(scene: Scene, k: int) -> str:
    geom = scene.geometry_model
    p = geom.collisionPairs[k]
    return f"{geom.geometryObjects[p.first].name} and {geom.geometryObjects[p.second].name}"


class PairDistance:
    """Coal's distance of one checked pair (index ``k`` into ``geometry_model.collisionPairs``) at a
    configuration: ``f(q)`` [m], a lower bound of it beyond the scene's margin (coal's distance less
    :data:`~manip.planning.certify.advance.DISTANCE_TOLERANCE`, relative and absolute, as the
    certificate's distance queries), counted in ``scene.checks``; :meth:`witness` the last query's
    nearest points and normal (world frame). One Pinocchio data per scene, shared by its pairs."""

    def __init__(self, scene: Scene, k: int):
        tables = scene_tables(scene)
        shared = tables.setdefault("segment", {})
        if "data" not in shared:
            geom = scene.geometry_model
            shared["data"] = (scene.robot.model, scene.robot.model.createData(), geom, pin.GeometryData(geom))
        self.model, self.data, self.geom, self.gdata = shared["data"]
        self.k, self.margin, self._scene = k, float(scene.margin), weakref.ref(scene)
        self.result: Any = None

    def __call__(self, q: np.ndarray) -> float:
        s = self._scene()
        if s is not None:
            s.checks += 1
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, q)
        self.result = pin.computeDistance(self.geom, self.gdata, self.k)
        d = float(self.result.min_distance) - self.margin
        return d - DISTANCE_TOLERANCE * (1.0 + abs(d))


def _pair_distance(scene: Scene, k: int) -> PairDistance:
    """A :class:`PairDistance` of pair k, kept among the scene's tables (a new obstacle: new ones)."""
    kept = scene_tables(scene).setdefault("segment", {})
    f = kept.get(k)
    if f is None:
        f = kept[k] = PairDistance(scene, k)
    return f


__all__ = ["certify_segment", "PairDistance"]
