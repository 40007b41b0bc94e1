"""Conservative advancement on coal: the certificate of one group of pairs over a stretch of a
trajectory, and the :class:`Certificate` it returns (:mod:`manip.planning.certify.core`'s module doc).
The few pairs the per-pair sphere bounds leave (at most :data:`DISTANCE_PAIRS`) advance by coal's
measured distance, each query a step as long as the distance allows; other groups (coal alone, many
pairs) by yes/no checks at a few clearances (:data:`CLEARANCES`), whose broadphase skips far pairs.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import coal
import numpy as np
import pinocchio as pin

from ...collision.scene import PathHit
from ...trajectory import Trajectory
from .bounds import scene_tables

if TYPE_CHECKING:
    from ...collision import Scene

#: [m] the clearances of the yes/no checks, smallest first: a sample free at clearance m certifies
#: the motion after it until its pairs have moved m (1); below the first nothing is certified
CLEARANCES = (3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1)
MAX_CERTIFY_CHECKS = 200_000  #: checks of one certificate (the Panda's cost 25-150 us each: 5-30 s)
LOOKAHEAD = 0.01  #: [m] of motion (1) searched for a collision after a sample too close to certify
STEP = 1.0 - 1e-9  # of a clearance: an advance never beyond it in rounding
_PATIENCE = 3  # steps free at one clearance before the next larger one is tried
_MAX_CHECKERS = 256  # coal clearance checkers kept per scene (pair subsets x clearances)
#: the most pairs whose advancement steps by coal's measured distance (:func:`_distance_query`): on
#: the Panda a mesh and a box cost 20-40 us a query, two meshes about 150 us, each query the whole
#: step its distance allows (the yes/no checks: a step of the next clearance below it, and the trials;
#: 3-4 times the queries on the benchmark's paths)
DISTANCE_PAIRS = 8
#: [m, and relative] subtracted from coal's distance (GJK's answer converges from above)
DISTANCE_TOLERANCE = 1e-5
_CLOSED_FORMS = (coal.Box, coal.Sphere, coal.Cylinder, coal.Capsule, coal.Halfspace)


@dataclass(frozen=True)
class Certificate:
    """The verdict of :func:`certify` on a trajectory.

    Attributes:
        certified: True if the whole trajectory is proven collision-free by (1).
        reason: ``"certified"``, or why not (a collision, a pass closer than :data:`CLEARANCES` [0],
            a motion that (1) cannot bound, more than :data:`MAX_CERTIFY_CHECKS` checks).
        checks: the checks made (coal's yes/no checks and distances, and the sphere clearances).
        hit: where it failed (segment: the trajectory's piece, s: the fraction along it), or None.
        collides: the configuration at ``hit`` collides (else it is only too close to certify).
        sphere_checks: the sphere clearances among ``checks`` (0 without a sphere checker).
    """

    certified: bool
    reason: str
    checks: int
    hit: PathHit | None = None
    collides: bool = False
    sphere_checks: int = 0


def advance(
    scene: Scene, traj: Trajectory, group, bound, budget: int, span=None, measured: bool = False
) -> Certificate:
    """Conservative advancement of one group of pairs, ``group`` = (its label, the pairs' indices):
    ``bound`` = (times, C, w), C the bound (1) of those pairs from t = 0 at each time; over the times
    ``span`` = (t_a, t_b) (default the whole trajectory). ``measured``: by coal's distance where
    :func:`_distance_query` has one for the pairs (the few pairs the sphere bounds leave), else (and
    by default: coal alone, as it always was) by the yes/no checks."""
    times, C, w = bound
    checks, top = scene_tables(scene)["checks"], len(CLEARANCES) - 1
    label, pairs = group
    key = tuple(np.asarray(pairs).tolist())
    if len(checks) > _MAX_CHECKERS:  # coal checkers of pair subsets: a bounded cache
        checks.clear()
    t_a, t_b = (0.0, float(times[-1])) if span is None else span
    c_end = float(C[-1]) if span is None else float(np.interp(t_b, times, C))
    t, c, level, streak, n = t_a, float(np.interp(t_a, times, C)), top, 0, 0
    distance = _distance_query(scene, key, pairs) if measured else None
    while True:
        q = traj(t)[0]
        if distance is not None:  # the measured distance: the step it allows, in one query
            n += 1
            d = distance(q)
            if d < CLEARANCES[0]:
                return _refused(scene, traj, bound, t, c, n)
            c += d * STEP
            if c >= c_end:
                return Certificate(True, "certified", n)
            if n >= budget:
                return Certificate(False, f"its certificate is over its budget of checks ({label} pairs: {n:,})", n)
            t = _time_at(bound, c, t)
            continue
        trial = level + 1 if streak >= _PATIENCE and level < top else level
        while trial >= 0:
            f = checks.get((key, trial))
            if f is None:
                f = checks[(key, trial)] = scene.clearance_check(CLEARANCES[trial], pairs)
            n += 1
            if not f(q):
                break
            trial -= 1
        if trial < 0:
            return _refused(scene, traj, bound, t, c, n)
        streak = streak + 1 if trial == level else 0
        level = trial
        c += CLEARANCES[level] * STEP
        if c >= c_end:
            return Certificate(True, "certified", n)
        if n >= budget:
            return Certificate(False, f"its certificate is over its budget of checks ({label} pairs: {n:,})", n)
        t = _time_at(bound, c, t)


def _distance_query(scene: Scene, key: tuple, pairs) -> Callable[[np.ndarray], float] | None:
    """For at most :data:`DISTANCE_PAIRS` pairs of closed forms (coal's box, sphere, cylinder,
    capsule, half-space) and triangle meshes: ``f(q)`` [m], a lower bound of their smallest distance
    at q beyond the scene's margin (coal's distance less :data:`DISTANCE_TOLERANCE`, relative and
    absolute), counted in ``scene.checks``; None otherwise (more pairs, where the yes/no checks'
    broadphase is cheaper; other shapes). Kept per pair subset among the scene's checks."""
    if len(key) > DISTANCE_PAIRS:
        return None
    tables = scene_tables(scene)
    kept = tables["checks"].get((key, "distance"), False)
    if kept is not False:
        return kept
    geom, model = scene.geometry_model, scene.robot.model
    ok = all(_measured(geom.geometryObjects[g].geometry) for k in key for g in _ends(geom, k))
    f = _distance(scene, model, geom, key, float(scene.margin)) if ok else None
    tables["checks"][(key, "distance")] = f
    return f


def _measured(shape) -> bool:
    """A shape whose distances :func:`_distance_query` measures: a closed form or a triangle mesh."""
    if isinstance(shape, coal.BVHModelBase):
        return shape.getModelType() == coal.BVH_MODEL_TRIANGLES
    return isinstance(shape, _CLOSED_FORMS)


def _ends(geom, k: int) -> tuple[int, int]:
    pair = geom.collisionPairs[k]
    return pair.first, pair.second


def _distance(scene: Scene, model, geom, key: tuple, margin: float) -> Callable[[np.ndarray], float]:
    """:func:`_distance_query`'s f of the pairs ``key`` (indices into ``geom.collisionPairs``)."""
    gdata, data = pin.GeometryData(geom), model.createData()
    keep = set(key)
    for k in range(len(geom.collisionPairs)):
        if k not in keep:
            gdata.deactivateCollisionPair(k)
    results = gdata.distanceResults
    me = weakref.ref(scene)  # a query kept by a cache does not keep its scene alive

    def distance(q: np.ndarray, _refs=(geom, gdata)) -> float:
        s = me()
        if s is not None:
            s.checks += 1
        k = pin.computeDistances(model, data, geom, gdata, q)
        d = float(results[k].min_distance) - margin
        return d - DISTANCE_TOLERANCE * (1.0 + abs(d))

    return distance


def _time_at(bound, c: float, after: float) -> float:
    """The time [s] at which the bound (1) from t = 0 reaches c (< C[-1]), and at least just after
    ``after``; ``bound`` = (times, C, w) of :func:`certify`."""
    times, C, w = bound
    k = min(int(np.searchsorted(C, c, side="right")) - 1, len(w) - 1)  # C[k] <= c < C[k + 1]: w[k] > 0
    return max(min(times[k] + (c - C[k]) / w[k], times[k + 1]), math.nextafter(after, math.inf))


def _refused(scene: Scene, traj: Trajectory, bound, t: float, c: float, n: int) -> Certificate:
    """The certificate of the sample at t, not free at the smallest clearance: the first collision in
    the next :data:`LOOKAHEAD` of motion (1) at steps of :data:`CLEARANCES` [0], or else too close."""
    t_near, t_hit = t, None
    for _ in range(int(LOOKAHEAD / CLEARANCES[0]) + 1):
        n += 1
        if scene.in_collision(traj(t)[0]):
            t_hit = t
            break
        c += CLEARANCES[0]
        if c >= bound[1][-1]:
            break
        t = _time_at(bound, c, t)
    at = t_near if t_hit is None else t_hit
    q = traj(at)[0]
    breaks = np.asarray(traj.breaks)
    k = min(int(np.searchsorted(breaks, at, side="right")) - 1, len(breaks) - 2)
    s = float((at - breaks[k]) / (breaks[k + 1] - breaks[k]))
    if t_hit is not None:
        pairs = scene.collisions(q)
        reason = f"collides at t = {at:.4g} s: " + ", ".join(f"{a} and {b}" for a, b in pairs)
    else:
        d = scene.distance(q)
        pairs = [(d.a, d.b)]
        reason = (
            f"passes {1e3 * d.distance:.3g} mm from {d.a} and {d.b} at t = {at:.4g} s, closer than the "
            f"{1e3 * CLEARANCES[0]:g} mm it can certify"
        )
    return Certificate(False, reason, n, PathHit(k, s, q, pairs), t_hit is not None)


__all__ = ["Certificate", "CLEARANCES", "MAX_CERTIFY_CHECKS"]
