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
about its joint's origin. If at q every checked pair is more than m apart beyond the scene's margin
(:meth:`~manip.collision.Scene.clearance_check`), the motion from q stays free until the pair's two
geometries have moved m in all: conservative advancement (Schwarzer, Saha and Latombe, IEEE T-RO
2005), here with yes/no checks at a few clearances (:data:`CLEARANCES`, 10 cm down to 0.3 mm), so that
the step is long far from the obstacles and short near them. V_j over a piece of the trajectory is
bounded by its exact polynomial: |qd_j(tau)| <= sum_p |c_p| h^p on [0, h].

A trajectory that passes within :data:`CLEARANCES` [0] (0.3 mm) of an obstacle or of itself is not
certified (it may be free; it is not proven free), nor one whose certificate would take more than
:data:`MAX_CERTIFY_CHECKS` checks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..collision.scene import PathHit
from ..urdf.joints import JointKind, joint_kind

if TYPE_CHECKING:
    from ..collision import Scene
    from ..trajectory import Trajectory

#: [m] the clearances of the yes/no checks, smallest first: a sample free at clearance m certifies
#: the motion after it until its pairs have moved m (1); below the first nothing is certified
CLEARANCES = (3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1)
MAX_CERTIFY_CHECKS = 200_000  #: checks of one certificate (the Panda's cost 25-150 us each: 5-30 s)
_ROTATIONS = (JointKind.REVOLUTE, JointKind.CONTINUOUS, JointKind.SPHERICAL, JointKind.SPHERICAL_ZYX)
LOOKAHEAD = 0.01  #: [m] of motion (1) searched for a collision after a sample too close to certify
_PARTS = 256  #: a trajectory's duration over this is the longest interval of one speed bound
_STEP = 1.0 - 1e-9  # of a clearance: an advance never beyond it in rounding


@dataclass(frozen=True)
class Certificate:
    """The verdict of :func:`certify` on a trajectory.

    Attributes:
        certified: True if the whole trajectory is proven collision-free by (1).
        reason: ``"certified"``, or why not (a collision, a pass closer than :data:`CLEARANCES` [0],
            a motion that (1) cannot bound, more than :data:`MAX_CERTIFY_CHECKS` checks).
        checks: the yes/no checks made.
        hit: where it failed (segment: the trajectory's piece, s: the fraction along it), or None.
        collides: the configuration at ``hit`` collides (else it is only too close to certify).
    """

    certified: bool
    reason: str
    checks: int
    hit: PathHit | None = None
    collides: bool = False


def lever_arms(scene: Scene) -> np.ndarray:
    """R [ngeoms x nq]: R[g, j] bounds how far a point of geometry g moves per unit of joint j's
    motion [m/rad, or m/m for a prismatic joint], at every configuration: (1) of the module doc. Zero
    for the joints that do not move g and for obstacles; inf where no bound is known (a joint other
    than revolute or prismatic moving g, or one whose travel down the chain is unbounded)."""
    model, geom = scene.robot.model, scene.geometry_model
    reach = [0.0] + [_reach(model, jid) for jid in range(1, model.njoints)]
    R = np.zeros((geom.ngeoms, model.nq))
    for g, obj in enumerate(geom.geometryObjects):
        shape = obj.geometry
        shape.computeLocalAABB()  # idempotent: coal's own bounding box of the shape, in its frame
        tail = float(np.linalg.norm(obj.placement.act(np.asarray(shape.aabb_center)))) + float(shape.aabb_radius)
        for jid in reversed(list(model.supports[obj.parentJoint])[1:]):  # from the geometry's joint up
            jm = model.joints[jid]
            kind = joint_kind(jm)
            if kind is JointKind.REVOLUTE:
                R[g, jm.idx_q] = tail
            elif kind is JointKind.PRISMATIC:
                R[g, jm.idx_q] = 1.0
            else:
                R[g, jm.idx_q : jm.idx_q + jm.nq] = math.inf
            tail += reach[jid]
    return R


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


def motion_rates(scene: Scene, traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(times [K + 1], w [K]): on each of K intervals (the trajectory's pieces, the long ones cut into
    parts of at most 1/:data:`_PARTS` of its duration), a bound w [m/s] on how fast the two geometries
    of any checked pair can approach each other: sum_j (R[a, j] + R[b, j]) max |qd_j| (1), with max
    |qd_j| <= sum_r |a_r| h^r from the velocity's Taylor coefficients a_r at the interval's start."""
    c, breaks = np.asarray(traj.coeffs, dtype=float), np.asarray(traj.breaks, dtype=float)
    K, d1, n = c.shape
    if n != scene.robot.nq:
        raise ValueError(f"certify: a trajectory of {n} joints for a robot of nq = {scene.robot.nq}")
    h = np.diff(breaks)
    parts = np.clip(np.ceil(h / (breaks[-1] / _PARTS)), 1, _PARTS).astype(int)
    piece = np.repeat(np.arange(K), parts)
    i = np.concatenate([np.arange(m) for m in parts])
    width = h[piece] / parts[piece]
    tau0 = i * width  # each interval's start, in its piece's local time
    times = np.concatenate([breaks[piece] + tau0, breaks[-1:]])
    speed = np.zeros((len(piece), n))
    for r in range(d1 - 1):  # a_r = sum_p binom(p - 1, r) p c_p tau0^(p - 1 - r): qd's Taylor coefficients
        a = sum(math.comb(p - 1, r) * p * c[piece, p, :] * (tau0 ** (p - 1 - r))[:, None] for p in range(r + 1, d1))
        speed += np.abs(a) * (width**r)[:, None]
    R = lever_arms(scene)
    moving = speed[:, None, :] > 0
    G = np.where(moving, speed[:, None, :] * np.where(moving, R[None, :, :], 0.0), 0.0).sum(axis=2)
    a_, b_ = _pairs(scene)
    return times, (G[:, a_] + G[:, b_]).max(axis=1) if len(a_) else np.zeros(len(piece))


def _pairs(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    pairs = scene.geometry_model.collisionPairs
    return np.array([p.first for p in pairs], dtype=int), np.array([p.second for p in pairs], dtype=int)


def certify(scene: Scene, traj: Trajectory, budget: int = MAX_CERTIFY_CHECKS) -> Certificate:
    """Prove ``traj`` (q(t) [nq]) collision-free in ``scene`` between every two of its samples, the
    samples chosen by (1) of the module doc; the checks count in ``scene.checks``.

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
    if len(_pairs(scene)[0]) == 0:
        return Certificate(True, "certified (no pair to check)", 0)
    times, w = motion_rates(scene, traj)
    if not np.isfinite(w).all():
        return Certificate(False, "a moving joint that is neither revolute nor prismatic (no bound on its motion)", 0)
    C = np.concatenate([[0.0], np.cumsum(w * np.diff(times))])  # the bound (1) from t = 0, at each time
    checks: dict[int, object] = {}
    t, c, level, n, top = 0.0, 0.0, len(CLEARANCES) - 1, 0, len(CLEARANCES) - 1
    while True:
        q = traj(t)[0]
        level = min(level + 1, top)  # try a larger clearance first: a longer step
        while level >= 0:
            f = checks.get(level) or checks.setdefault(level, scene.clearance_check(CLEARANCES[level]))
            n += 1
            if not f(q):  # type: ignore[operator]
                break
            level -= 1
        if level < 0:
            return _refused(scene, traj, (times, C, w), t, c, n)
        c += CLEARANCES[level] * _STEP
        if c >= C[-1]:
            return Certificate(True, "certified", n)
        if n >= budget:
            return Certificate(False, f"its certificate needs more than {budget:,} checks", n)
        t = _time_at((times, C, w), c, t)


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


__all__ = ["Certificate", "certify", "lever_arms", "motion_rates", "CLEARANCES", "MAX_CERTIFY_CHECKS"]
