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

* link k (the cluster's first moving link) carries one ball about P_k that holds every housing of
  the cluster: radius the housing's half diagonal plus the chain length of the cluster;
* links k+1..m carry no housing, and every rod and the tool ball of theirs is cut back to outside a
  ball about their own joint point, :data:`GAP` link radii (plus a rod's radius where the rod does
  not point away from the joint) beyond the first ball.

The link before the cluster (k-1) and link k are neighbours (a checker skips that pair), link k-1
and links k+1..m are kept :data:`GAP` radii apart where the arm is stretched, and touch only where
it really folds. A joint alone at its point is unchanged: its collision geometry is its visuals.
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
    """The clearance rule of one moving link of a cluster: ``owner`` (link k: its housing becomes a
    ball of ``radius`` [m] about its joint point) or not (its shapes are cut back to outside the
    ball of ``radius`` about its own joint point); ``rows`` are the cluster's joints (1-based)."""

    owner: bool
    radius: float
    rows: tuple[int, ...]


def _step(table: DHTable, i: int) -> float:
    """|P_i P_{i+1}| [m]: the distance between joint i's and joint i+1's points (fixed in link i)."""
    nxt = table.joints[i]  # row i+1 (0-based i)
    if table.convention == "standard":
        here = table.joints[i - 1]
        return math.hypot(here.a, nxt.d)
    return math.hypot(nxt.a, nxt.d)


def zones(table: DHTable, r: float) -> dict[int, Zone]:
    """{joint (1-based): Zone} for the joints of every cluster of two or more joints."""
    out: dict[int, Zone] = {}
    i = 1
    while i <= table.n:
        m, chain = i, [0.0]  # chain[j]: the chain length from P_i to P_{i + j}
        while (
            table.joints[m - 1].revolute and m < table.n and table.joints[m].revolute and _step(table, m) <= CLUSTER * r
        ):
            chain.append(chain[-1] + _step(table, m))
            m += 1
        if m > i:
            ball = math.hypot(HOUSING_RADIUS, HOUSING_LENGTH / 2) * r + chain[-1]
            rows = tuple(range(i, m + 1))
            out[i] = Zone(True, ball, rows)
            for j in range(i + 1, m + 1):
                out[j] = Zone(False, ball + chain[j - i] + GAP * r, rows)
        i = m + 1
    return out


def link_zones(table: DHTable, r: float) -> dict[str, tuple[np.ndarray, Zone]]:
    """{URDF link name: (its joint point [3, in that link's frame], Zone)} for the links of clusters."""
    out = {}
    for i, zone in zones(table, r).items():
        if table.convention == "standard":
            j = table.joints[i - 1]
            fixed = dh_matrix(j.a, j.alpha, 0.0, 0.0)  # link{i}_root -> link{i}
            out[f"link{i}_root"] = (np.zeros(3), zone)
            out[f"link{i}"] = (-fixed[:3, :3].T @ fixed[:3, 3], zone)
        else:
            out[f"link{i}"] = (np.zeros(3), zone)
    return out


def notes(table: DHTable, r: float) -> list[str]:
    """One line per cluster for the generated file's comments."""
    out = []
    for zone in zones(table, r).values():
        if zone.owner:
            names = ", ".join(str(table.joints[k - 1].name) for k in zone.rows)
            out.append(
                f"joints {names} meet at one point: in <collision>, one ball of radius {zone.radius:.6g} m on the "
                f"first of their links holds their housings, and the other links keep {GAP:g} link radii clear of it"
            )
    return out


def shapes(visuals: list, where: tuple[np.ndarray, Zone] | None, r: float) -> list[tuple[np.ndarray, object]]:
    """(origin [4x4], yourdfpy Geometry) of a link's collision elements: its visuals without the
    prismatic stroke rods (boxes), with the clearance rule of its ``where`` (see the module doc)."""
    import yourdfpy as yd

    out = []
    for v in visuals:
        g = v.geometry
        if g.box is not None:
            continue
        if where is None:
            out.append((v.origin, g))
            continue
        centre, zone = where
        if v.material is not None and v.material.name == HOUSING_MATERIAL:
            if zone.owner:
                T = np.eye(4)
                T[:3, 3] = centre
                out.append((T, yd.Geometry(sphere=yd.Sphere(zone.radius))))
            continue
        if g.sphere is not None:
            reach = float(np.linalg.norm(v.origin[:3, 3] - centre)) - zone.radius
            radius = min(g.sphere.radius, reach)
            if radius > MIN_ROD:
                out.append((v.origin, yd.Geometry(sphere=yd.Sphere(radius))))
            continue
        out += [
            (T, yd.Geometry(cylinder=yd.Cylinder(radius=g.cylinder.radius, length=L)))
            for T, L in _cut(v, centre, zone, r)
        ]
    return out


def _cut(v, centre: np.ndarray, zone: Zone, r: float) -> list[tuple[np.ndarray, float]]:
    """The parts [(origin, length)] of a rod (a cylinder along its origin's z) outside the zone's ball."""
    T, L = v.origin, float(v.geometry.cylinder.length)
    z = T[:3, 2]
    a = T[:3, 3] - z * L / 2
    off_axis = np.linalg.norm(np.cross(a - centre, z)) > 1e-9  # the rod's line misses the joint point
    radius = zone.radius if zone.owner else zone.radius + (r if off_axis else 0.0)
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
