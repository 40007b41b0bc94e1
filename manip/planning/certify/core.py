"""The certificate that a timed trajectory is collision-free between its samples, whatever step the
search and the dense check used (course notes, chapter 7: the trajectory a controller follows).

A check at samples proves nothing between them: at a step of 2 rad a 0.2 m wall is crossed unseen.
The certificate rests on a bound instead. Along any joint-space motion, every point x of a robot
geometry g moves by at most

    |dx| <= sum_j R[g, j] V_j                                                    (1)

V_j the variation of joint j along the motion (the integral of |qd_j|) and R[g, j] joint j's lever
arm on g (:func:`lever_arms`): 1 for a prismatic joint; for a revolute one the largest distance from
its axis to a point of g that any configuration can give, the lengths of the joint placements down
the chain to g, the travel of the prismatic joints among them and the radius of g's bounding sphere
about its joint's origin. Two geometries a and b approach each other at most by (1) summed over the
joints that move one of them and not the other (a joint moving both moves them as one rigid body).
If at q every checked pair is more than m apart beyond the scene's margin
(:meth:`~manip.collision.Scene.clearance_check`), the motion from q stays free until the pair's two
geometries have moved m in all: conservative advancement (Schwarzer, Saha and Latombe, IEEE T-RO
2005), here with yes/no checks at a few clearances (:data:`CLEARANCES`, 10 cm down to 0.3 mm), so that
the step is long far from the obstacles and short near them, or, for the few pairs the per-pair
sphere bounds leave (at most :data:`~manip.planning.certify.advance.DISTANCE_PAIRS`), with coal's
measured distance (less a tolerance): each step as long as the distance allows; separately for the
robot-obstacle pairs and the self pairs (close to each other, but slow relative to each other). V_j over an interval
of the trajectory is bounded by its exact polynomial: |qd_j(tau0 + s)| <= sum_r |a_r| h^r for s in
[0, h], a_r the Taylor coefficients of qd_j at tau0.

With a sphere checker (``clearance``: a LOWER bound of the distance of the checked pairs, e.g. the
robot's conservative sphere model, :meth:`~manip.collision.Scene.sphere_checker`) the samples come
first from it, many at once: a sample whose bound exceeds the scene's margin by m certifies the motion
within m of it by (1), before it and after it, exactly as coal's "free at clearance m" does (the
spheres hold the meshes, so their distance is at most the meshes'). Samples are added where the
certified stretches leave a gap (:func:`sphere_cover`); coal's yes/no advancement runs only on the
gaps left where the spheres are not clear (closer than :data:`CLEARANCES` [0] beyond the margin), so
the verdict and its hit are coal's wherever the spheres cannot decide.

A trajectory that passes within :data:`CLEARANCES` [0] (0.3 mm) of an obstacle or of itself is not
certified (it may be free; it is not proven free), nor one whose certificate would take more than
:data:`MAX_CERTIFY_CHECKS` checks.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ...trajectory import Trajectory
from .advance import MAX_CERTIFY_CHECKS, Certificate, advance
from .bounds import motion_rates, scene_tables
from .cover import hard_pairs, sphere_cover

if TYPE_CHECKING:
    from ...collision import Scene


def certify(
    scene: Scene,
    traj: Trajectory,
    budget: int = MAX_CERTIFY_CHECKS,
    clearance: Callable[[np.ndarray], np.ndarray] | None = None,
    pair_clearance: tuple[Callable[[np.ndarray], np.ndarray], np.ndarray] | None = None,
) -> Certificate:
    """Prove ``traj`` (q(t) [nq]) collision-free in ``scene`` between every two of its samples, the
    samples chosen by (1) of the module doc, the robot-obstacle pairs and the self pairs each on their
    own; the checks count in ``scene.checks``. ``clearance``: Q [N x nq] -> [N] lower bounds [m] of
    the distance of the checked pairs (a sphere checker's ``clearance_batch``), used first where it
    is clear (:func:`sphere_cover`); coal only on what it leaves. None: coal only. ``pair_clearance``:
    (Q [N x nq] -> [N x P] lower bounds [m] of each checked pair's distance, the index [P] of each
    column in the geometry model's collision pairs), e.g. a sphere checker's ``pair_clearance_batch``
    and ``pair_index``: on what ``clearance`` leaves, each pair is certified on its own where its
    bounds cover it (:func:`hard_pairs`), and coal checks only the pairs they do not.

    Example (the two-link arm sweeps past a wall it stays clear of, then through one):
        >>> import numpy as np
        >>> from manip import Robot
        >>> from manip.collision import Scene
        >>> from manip.trajectory import cubic
        >>> arm = Robot.load("planar2")
        >>> scene = Scene(arm)
        >>> _ = scene.add_box("wall", [0.2, 0.6, 0.3], [[1, 0, 0, 1.4], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        >>> certify(scene, cubic([1.0, 0.0], [2.0, 0.0], 1.0)).certified
        True
        >>> bad = certify(scene, cubic([-0.7, 0.0], [0.7, 0.0], 1.0))
        >>> bad.certified, bad.collides, bad.hit.pairs
        (False, True, [('link2', 'wall')])
    """
    gaps, n_spheres = [(0.0, float(traj.duration))], 0
    if clearance is not None:
        times, w = motion_rates(scene, traj)
        if np.isfinite(w).all():
            gaps, n_spheres = sphere_cover(scene, traj, clearance, (times, w))
    total = n_spheres
    spans = [(gap, None) for gap in gaps]
    if pair_clearance is not None and gaps:
        spans, n = hard_pairs(scene, traj, gaps, pair_clearance)
        n_spheres += n
        total += n
    for label, group in scene_tables(scene)["groups"]:
        for (t_a, t_b), hard in spans:
            pairs = group if hard is None else np.intersect1d(group, hard)
            if not len(pairs):
                continue
            times, w = motion_rates(scene, traj, pairs)
            if not np.isfinite(w).all():
                why = "a moving joint that is neither revolute nor prismatic: no bound on its motion"
                return Certificate(False, why, total, sphere_checks=n_spheres)
            bound = (times, np.concatenate([[0.0], np.cumsum(w * np.diff(times))]), w)
            left = budget - (total - n_spheres)
            cert = advance(scene, traj, (label, pairs), bound, left, (t_a, t_b), measured=hard is not None)
            total += cert.checks
            if not cert.certified:
                return replace(cert, checks=total, sphere_checks=n_spheres)
    return Certificate(True, "certified", total, sphere_checks=n_spheres)


def certify_path(scene: Scene, path: np.ndarray, spheres: Any = None) -> Certificate:
    """:func:`certify` of the joint-space polyline ``path`` [m x nq] (each segment straight, one unit
    of time each: ``hit.segment`` is the waypoint segment, ``hit.s`` the fraction along it);
    ``spheres``: a sphere checker of the scene asked first (:func:`sphere_bounds`; None: coal only)."""
    P = np.asarray(path, dtype=float)
    if len(P) < 2:
        P = np.vstack([P, P])
    coeffs = np.stack([P[:-1], P[1:] - P[:-1]], axis=1)  # [m - 1 x 2 x nq]: q = P_k + s (P_k+1 - P_k)
    return certify(scene, Trajectory(np.arange(len(P), dtype=float), coeffs, name="polyline"), **sphere_bounds(spheres))


def sphere_bounds(spheres: Any) -> dict[str, Any]:
    """:func:`certify`'s ``clearance`` and ``pair_clearance`` from a sphere checker
    (:class:`~manip.collision.fast.SphereChecker`: its ``clearance_batch``, and its
    ``pair_clearance_batch`` and ``pair_index`` where it has them); {} for None (coal only)."""
    if spheres is None:
        return {}
    out: dict[str, Any] = {"clearance": spheres.clearance_batch}
    if hasattr(spheres, "pair_clearance_batch"):
        out["pair_clearance"] = (spheres.pair_clearance_batch, _pair_index(spheres))
    return out


_PAIR_INDEX: weakref.WeakKeyDictionary[Any, tuple[Any, int, np.ndarray]] = weakref.WeakKeyDictionary()


def _pair_index(spheres: Any) -> np.ndarray:
    """``spheres.pair_index`` (read from the geometry model's pairs: about 0.1 ms on the Panda), kept
    per checker while its geometry model and its number of pairs stay the same."""
    geom = getattr(spheres, "geometry_model", None)
    if geom is None or not hasattr(type(spheres), "__weakref__"):
        return spheres.pair_index
    n = len(geom.collisionPairs)
    kept = _PAIR_INDEX.get(spheres)
    if kept is not None and kept[0] is geom and kept[1] == n:
        return kept[2]
    index = np.array(spheres.pair_index, dtype=int)
    index.setflags(write=False)
    _PAIR_INDEX[spheres] = (geom, n, index)
    return index


def pair_index(spheres: Any) -> np.ndarray:
    """The index in the geometry model's collision pairs of each column of the sphere checker's
    ``pair_clearance_batch`` (read-only, kept per checker: :func:`_pair_index`)."""
    return _pair_index(spheres)


__all__ = ["certify", "certify_path", "sphere_bounds", "pair_index"]
