"""Clearance at the joints of a generated DH robot's collision geometry (course notes, chapter 3).

:func:`manip.urdf.from_dh` draws a housing (a cylinder of :data:`HOUSING_RADIUS` x :data:`HOUSING_LENGTH`
link radii) on every revolute joint's axis and a rod between consecutive frame origins. Where a link
has no length (a = 0 and the next d = 0: the Puma's shoulder, every spherical wrist) several joints
meet at one point, and the geometry of links that are not neighbours in the chain meets there too:
the pedestal and the upper arm, the forearm and the last wrist link touch in every configuration, so
a collision checker would have to drop those pairs ("always in collision") and the arm could fold
into itself unseen.

So the collision geometry (not the visuals) keeps the links apart at such a point. A *cluster* is a
run of revolute joints k..m whose points P_k .. P_m (the origins of the moving URDF links) lie within
:data:`CLUSTER` link radii of each other along the chain:

* link m (the cluster's last moving link: the Puma's hand, its upper arm) carries one ball about P_m
  that holds every housing of the cluster: radius the housing's half diagonal plus the chain length
  of the cluster;
* links k..m-1 carry no housing, and every rod of theirs and of link k-1 (the link that leads into
  the cluster: the Puma's forearm, its pedestal) is cut back to outside that ball, :data:`GAP` link
  radii beyond it (plus a rod's radius where the rod does not point at the ball's centre).

So the links that meet at the point are kept :data:`GAP` radii apart where the arm is stretched, and
touch only where it really folds; the ball covers what was cut away but that gap. A joint alone at
its point is unchanged: its collision geometry is its visuals.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..dh.table import DHTable, dh_matrix

HOUSING_RADIUS = 1.6  #: a revolute joint's housing: radius, in link radii
HOUSING_LENGTH = 4.0  #: and length along the joint axis, in link radii
GAP = 0.25  #: clearance [link radii] between the geometry of non-neighbour links at a cluster
CLUSTER = 1.0  #: joint points closer than this [link radii] along the chain are one cluster
MIN_ROD = 1e-6  #: [m] a rod cut shorter than this is dropped
HOUSING_MATERIAL = "manip_joint"  #: the material of the housings (and stroke rods) that from_dh draws


@dataclass(frozen=True)
class Zone:
    """A clearance rule of one moving link at one cluster: ``owner`` (link m: its housing becomes the
    ball of ``radius`` [m] about its joint point) or not (link k-1 .. m-1: its rods are cut back to
    outside the ball of ``radius`` about the centre given with the rule; links k..m-1 lose their
    housings); ``rows`` are the cluster's joints (1-based)."""

    owner: bool
    radius: float
    rows: tuple[int, ...]
    keeps_housing: bool = False  #: link k-1 keeps its own housing (it is not at the cluster's point)


def _step(table: DHTable, i: int) -> float:
    """|P_i P_{i+1}| [m]: the distance between joint i's and joint i+1's points (fixed in link i)."""
    nxt = table.joints[i]  # row i+1 (0-based i)
    if table.convention == "standard":
        here = table.joints[i - 1]
        return math.hypot(here.a, nxt.d)
    return math.hypot(nxt.a, nxt.d)


def zones(table: DHTable, r: float) -> list[tuple[int, int, Zone]]:
    """(link j, centre joint c, Zone) for every cluster of two or more joints: the rule of link j
    (0 = the base), whose centre is joint c's point."""
    out: list[tuple[int, int, Zone]] = []
    k = 1
    while k <= table.n:
        m, chain = k, [0.0]  # chain[j]: the chain length from P_k to P_{k + j}
        while (
            table.joints[m - 1].revolute and m < table.n and table.joints[m].revolute and _step(table, m) <= CLUSTER * r
        ):
            chain.append(chain[-1] + _step(table, m))
            m += 1
        if m > k:
            ball = math.hypot(HOUSING_RADIUS, HOUSING_LENGTH / 2) * r + chain[-1]
            rows = tuple(range(k, m + 1))
            out.append((m, m, Zone(True, ball, rows)))
            out.append((k - 1, k, Zone(False, ball + chain[-1] + GAP * r, rows, keeps_housing=True)))
            out += [(j, j, Zone(False, ball + chain[-1] - chain[j - k] + GAP * r, rows)) for j in range(k, m)]
        k = m + 1
    return out


def covered_links(table: DHTable, r: float) -> dict[str, str]:
    """{link{j}: link{m}} for the links k..m-1 of every cluster: they carry no collision geometry of
    their own, because their housings lie inside the ball on link m (``r``: the link radius [m])."""
    return {
        f"link{j}": f"link{zone.rows[-1]}"
        for j, _, zone in zones(table, r)
        if not zone.keeps_housing and not zone.owner
    }


def _point(table: DHTable, link: int, joint: int) -> dict[str, np.ndarray]:
    """{URDF link of body ``link``: the point of ``joint`` (``link`` or ``link`` + 1) in its frame}."""
    if joint == link:  # the body's own joint point: the origin of its moving link
        if table.convention == "modified":
            return {f"link{link}": np.zeros(3)}
        j = table.joints[link - 1]
        fixed = dh_matrix(j.a, j.alpha, 0.0, 0.0)  # link{i}_root -> link{i}
        return {f"link{link}_root": np.zeros(3), f"link{link}": -fixed[:3, :3].T @ fixed[:3, 3]}
    j = table.joints[joint - 1]
    if table.convention == "standard":
        p = np.array([0.0, 0.0, j.d])  # joint k's origin in link{k-1}: Rz(theta) Tz(d)
    else:
        p = dh_matrix(j.a, j.alpha, j.d, j.theta, "modified")[:3, 3]
    out = {f"link{link}": p}
    if link == 0:
        out["base"] = table.base[:3, :3] @ p + table.base[:3, 3]
    elif table.convention == "standard":
        k = table.joints[link - 1]
        fixed = dh_matrix(k.a, k.alpha, 0.0, 0.0)
        out[f"link{link}_root"] = fixed[:3, :3] @ p + fixed[:3, 3]
    return out


def link_zones(table: DHTable, r: float) -> dict[str, list[tuple[np.ndarray, Zone]]]:
    """{URDF link name: [(the rule's centre [3, in that link's frame], Zone)]} for the links of clusters."""
    out: dict[str, list[tuple[np.ndarray, Zone]]] = {}
    for link, joint, zone in zones(table, r):
        for name, centre in _point(table, link, joint).items():
            out.setdefault(name, []).append((centre, zone))
    return out


def notes(table: DHTable, r: float) -> list[str]:
    """One line per cluster for the generated file's comments."""
    out = []
    for link, _, zone in zones(table, r):
        if zone.owner:
            names = ", ".join(str(table.joints[k - 1].name) for k in zone.rows)
            out.append(
                f"joints {names} meet at one point: in <collision>, one ball of radius {zone.radius:.6g} m on "
                f"link{link} holds their housings, and the links before it keep {GAP:g} link radii clear of it"
            )
    return out


def shapes(visuals: list, rules: list[tuple[np.ndarray, Zone]], r: float) -> list[tuple[np.ndarray, object]]:
    """(origin [4x4], yourdfpy Geometry) of a link's collision elements: its visuals without the
    prismatic stroke rods (boxes), with the clearance ``rules`` of the link (see the module doc)."""
    import yourdfpy as yd

    owner = [(c, z) for c, z in rules if z.owner]
    cuts = [(c, z) for c, z in rules if not z.owner]
    member = any(not z.keeps_housing for _, z in cuts)
    out = []
    for v in visuals:
        g = v.geometry
        if g.box is not None:
            continue
        if v.material is not None and v.material.name == HOUSING_MATERIAL:
            if owner:
                T = np.eye(4)
                T[:3, 3] = owner[0][0]
                out.append((T, yd.Geometry(sphere=yd.Sphere(owner[0][1].radius))))
            elif not member:
                out.append((v.origin, g))
            continue
        if g.sphere is not None:
            radius = min([g.sphere.radius] + [float(np.linalg.norm(v.origin[:3, 3] - c)) - z.radius for c, z in cuts])
            if radius > MIN_ROD:
                out.append((v.origin, yd.Geometry(sphere=yd.Sphere(radius))))
            continue
        pieces = [(v.origin, float(g.cylinder.length))]
        for c, z in cuts:
            pieces = [p for T, L in pieces for p in _cut(T, L, c, z.radius, r)]
        out += [(T, yd.Geometry(cylinder=yd.Cylinder(radius=g.cylinder.radius, length=L))) for T, L in pieces]
    return out


def _cut(T: np.ndarray, L: float, centre: np.ndarray, radius: float, r: float) -> list[tuple[np.ndarray, float]]:
    """The parts [(origin, length)] of a rod (a cylinder of length L along its origin T's z) outside the
    ball about ``centre``: ``radius``, plus ``r`` where the rod's line misses the centre."""
    z = T[:3, 2]
    a = T[:3, 3] - z * L / 2
    if np.linalg.norm(np.cross(a - centre, z)) > 1e-9:
        radius += r
    # |a + t z - centre|^2 = radius^2: t^2 + 2 b t + c = 0
    b = float(np.dot(a - centre, z))
    c = float(np.dot(a - centre, a - centre)) - radius**2
    disc = b * b - c
    if disc <= 0:
        return [(T, L)]
    lo, hi = -b - math.sqrt(disc), -b + math.sqrt(disc)
    out = []
    for t0, t1 in ((0.0, min(lo, L)), (max(hi, 0.0), L)):
        if t1 - t0 > MIN_ROD:
            S = T.copy()
            S[:3, 3] = a + z * (t0 + t1) / 2
            out.append((S, t1 - t0))
    return out
