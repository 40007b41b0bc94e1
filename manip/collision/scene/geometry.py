"""The robot's side of a :class:`~manip.collision.Scene`: its geometries' body names, the check of its
collision geometry (geometries that cannot collide, links without any, the geometries fixed to the
world), the rules of its self pairs and of a fixed geometry against an obstacle.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING, Any

import coal
import numpy as np
import pinocchio as pin

from ...errors import CollisionCoverageWarning, RobotError
from ...urdf.clearance import covered_links
from ...urdf.write import link_radius
from .. import obstacles as shapes
from .. import pairs as _pairs
from ..obstacles import Obstacle

if TYPE_CHECKING:
    from ...robot.robot import Robot

FIXED_TOUCH = 1e-3  # [m]: an obstacle that overlaps a fixed link by less touches it (a base on its table)
FIXED_OVERLAP = "fixed to the world (overlapping)"  # the rule of a fixed link - obstacle pair deeper than that


def check_robot_geometry(robot: Robot, geom: Any, bodies: list[str]) -> tuple[tuple[str, ...], dict[int, Any]]:
    """Refuse robot geometry that cannot collide (a zero radius: coal's distance sees it, its collision
    test does not); warn about links with mass but no collision geometry; place the fixed geometries:
    (the links without geometry, {index of a geometry fixed to the world: its placement}) for the Scene."""
    model = robot.model
    for obj, body in zip(geom.geometryObjects, bodies):
        why = shapes.degenerate(obj.geometry)
        if why is not None:
            raise RobotError(
                f"{robot.name}: link {body!r}, collision geometry {obj.name!r}: {why}; it would never "
                "collide (fix or remove that <collision> element)",
                robot=robot.name,
            )
    have = set(bodies)
    dh = robot.table is not None
    bare = {o.parentJoint for o in geom.geometryObjects} ^ set(range(model.njoints))
    missing, heavy = [], []
    covered = _covered(robot.table) if dh else {}
    for f in model.frames:
        name = body_name(f.name, dh)
        if f.type != pin.FrameType.BODY or name in have or name in missing:
            continue
        missing.append(name)
        if name in covered:  # a DH joint cluster's housings, inside the ball on a later link
            continue
        # a link's mass: its own (welded by a fixed joint), or its joint's when no link of that joint has geometry
        if f.inertia.mass > 0 or (f.parentJoint in bare and model.inertias[f.parentJoint].mass > 0):
            heavy.append(name)
    if heavy:
        warnings.warn(
            f"{robot.name}: the links {', '.join(heavy)} have mass but no collision geometry: the scene "
            "never checks them (Scene.links_without_geometry)",
            CollisionCoverageWarning,
            stacklevel=4,
        )
    data, gdata = model.createData(), geom.createData()
    pin.updateGeometryPlacements(model, data, geom, gdata, pin.neutral(model))
    fixed = {
        i: coal.Transform3s(gdata.oMg[i].rotation, gdata.oMg[i].translation)
        for i, o in enumerate(geom.geometryObjects)
        if o.parentJoint == 0
    }
    return tuple(missing), fixed


def self_pair_rules(
    robot: Robot, geom: Any, bodies: list[str], disabled, samples: int, seed
) -> list[tuple[int, int, str]]:
    """Each robot-robot pair (i, j, rule) by :func:`manip.collision.pairs.self_pairs`, the candidates
    tested at ``samples`` random configurations (``seed``) for the "always in collision" rule."""
    rules = _pairs.self_pairs(robot.model, geom, bodies, disabled)
    cand = [(i, j) for i, j, r in rules if r == "candidate"]
    always = {}
    if samples and cand:
        Q = robot.random_q(np.random.default_rng(seed), samples)
        always = _pairs.always_colliding(robot.model, geom, cand, Q)
    out = []
    for i, j, r in rules:
        if r == "candidate":
            k = always.get((i, j), 0)
            r = f"always in collision ({k} of {samples})" if samples and k >= _pairs.ALWAYS * samples else "checked"
        out.append((i, j, r))
    return out


def fixed_boxes(fixed: dict[int, Any], geom: Any) -> dict[int, tuple[tuple[float, ...], tuple[float, ...]]]:
    """{i: (lower, upper) corners [m, world]} of coal's axis-aligned box about each geometry fixed to
    the world (``fixed``: their placements, :func:`check_robot_geometry`); a half-space's is unbounded."""
    out = {}
    for i, M in fixed.items():
        shape = geom.geometryObjects[i].geometry
        shape.computeLocalAABB()
        obj = coal.CollisionObject(shape, M)
        obj.computeAABB()
        box = obj.getAABB()
        out[i] = (tuple(np.asarray(box.min_, dtype=float).tolist()), tuple(np.asarray(box.max_, dtype=float).tolist()))
    return out


def obstacle_rule(i: int, fixed: dict[int, Any], geom: Any, ob: Obstacle, shape, boxes=None, box=None) -> str:
    """The rule of robot geometry ``i`` of ``geom`` against the obstacle ``ob`` (its coal ``shape``):
    ``checked``, or for a geometry fixed to the world ``fixed to the world`` (apart, or touching
    within :data:`FIXED_TOUCH`: a base on its table) or :data:`FIXED_OVERLAP` (deeper). ``fixed``: the
    placements of the geometries fixed to the world (:func:`check_robot_geometry`); ``boxes``: their
    :func:`fixed_boxes` and ``box`` the obstacle's (:func:`~manip.collision.obstacles.world_box`), if
    given, a broadphase: boxes apart, the obstacle is apart from the geometry, without coal's contact
    query (~100 us)."""
    if i not in fixed:
        return "checked"
    if boxes is not None and box is not None:
        lo, hi = boxes[i]
        (a, b, c), (d, e, f) = box
        if a > hi[0] or b > hi[1] or c > hi[2] or d < lo[0] or e < lo[1] or f < lo[2]:
            return "fixed to the world"
    req = coal.CollisionRequest()
    req.enable_contact, req.num_max_contacts = True, 256  # a mesh's contacts: one per triangle
    res = coal.CollisionResult()
    T = coal.Transform3s(np.array(ob.T[:3, :3]), np.array(ob.T[:3, 3]))
    coal.collide(geom.geometryObjects[i].geometry, fixed[i], shape, T, req, res)
    deepest = min((c.penetration_depth for c in res.getContacts()), default=0.0)  # < 0: overlapping
    return FIXED_OVERLAP if deepest < -FIXED_TOUCH else "fixed to the world"


def _covered(table) -> dict[str, str]:
    """{link: the link whose ball holds its housings} of a DH robot (manip.urdf.clearance): links that
    carry no geometry of their own on purpose, where joints meet at one point."""
    t = table.radius if table.radius is not None else link_radius(table)
    return covered_links(table, t)


def body_name(frame: str, dh: bool) -> str:
    """The body a frame belongs to: a DH robot's ``link{i}_root`` is ``link{i}`` (one rigid link of the table)."""
    return frame[: -len("_root")] if dh and frame.endswith("_root") else frame


__all__ = ["FIXED_TOUCH", "FIXED_OVERLAP"]
