"""Which self-collision pairs a scene checks, and which rule removed each of the others.

The rules, in the order they are applied (MoveIt's setup assistant applies the same ones):

1. ``same body``: both geometries hang on the same joint (links welded by fixed joints included):
   their relative pose never changes.
2. ``adjacent``: their joints are parent and child in the kinematic tree (links that touch at a joint).
3. ``srdf``: the robot's SRDF disables the pair of links (``<disable_collisions link1 link2 reason>``).
4. ``always in collision``: the pair collides in at least :data:`ALWAYS` of N random configurations
   (N = ``samples``, a fixed seed): a contact built into the model, not an avoidable one.

Obstacles are checked against every robot geometry except those fixed to the world (joint 0, e.g.
a robot's base plate standing on a table): their contact does not depend on q (``fixed to the world``).
An obstacle that overlaps such a geometry by more than :data:`manip.collision.scene.FIXED_TOUCH` (a post
through the Puma's pedestal, not the table it stands on) is listed as ``fixed to the world
(overlapping)`` and warns when added (:class:`manip.errors.CollisionCoverageWarning`, naming both).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from lxml import etree

from .._util.io import read_input
from ..errors import FileError
from ..urdf.read import PARSER_OPTIONS

MAX_SRDF_BYTES = 8 << 20  # an SRDF file [bytes]
ALWAYS = 0.95  # fraction of random configurations in which a pair collides for "always in collision"


@dataclass(frozen=True)
class PairInfo:
    """One pair of geometries and whether the scene checks it.

    Attributes:
        a, b: geometry names.  body_a, body_b: their links (robot) or obstacle names.
        checked: True if the scene's queries test this pair.
        rule: ``"checked"``, or the rule that removed it (see the module doc).
    """

    a: str
    b: str
    body_a: str
    body_b: str
    checked: bool
    rule: str


def read_srdf(path: str) -> dict[frozenset, str]:
    """{frozenset({link1, link2}): reason} of an SRDF's ``disable_collisions`` entries, read strictly."""
    text = read_input(path, "SRDF", MAX_SRDF_BYTES)  # a regular file only, bounded (FileError otherwise)
    if b"<!DOCTYPE" in text or b"<!ENTITY" in text:
        raise FileError(f"SRDF {path}: has a DOCTYPE or an entity declaration (not accepted)", path=path)
    try:
        root = etree.fromstring(text, parser=etree.XMLParser(**PARSER_OPTIONS))
    except etree.XMLSyntaxError as exc:
        raise FileError(f"SRDF {path}: malformed XML: {exc}", path=path) from None
    out = {}
    for el in root.iter("disable_collisions"):
        a, b = el.get("link1"), el.get("link2")
        if a and b:
            out[frozenset((a, b))] = el.get("reason") or "disabled"
    return out


def self_pairs(model: Any, geom: Any, bodies: list[str], disabled: dict[frozenset, str]) -> list[tuple[int, int, str]]:
    """(i, j, rule) for every pair of robot geometries, by rules 1-3 (``"candidate"`` when none applies)."""
    out = []
    parents = model.parents
    for i in range(geom.ngeoms):
        ji = geom.geometryObjects[i].parentJoint
        for j in range(i + 1, geom.ngeoms):
            jj = geom.geometryObjects[j].parentJoint
            if ji == jj:
                rule = "same body"
            elif parents[ji] == jj or parents[jj] == ji:
                rule = "adjacent"
            elif frozenset((bodies[i], bodies[j])) in disabled:
                rule = f"srdf: {disabled[frozenset((bodies[i], bodies[j]))]}"
            else:
                rule = "candidate"
            out.append((i, j, rule))
    return out


def configure(gdata: Any, margin: float) -> None:
    """Every collision request of ``gdata`` as the scene's yes/no queries need it: coal's penetration
    (contact) computation on, and the security ``margin`` [m].

    On purpose: Pinocchio's default request (``enable_contact=False``) lets coal's GJK stop early and
    answer "no collision" for shallow overlaps (a 1.4 mm cylinder-cylinder overlap whose signed distance
    is -1.4 mm); with contact on, a yes/no answer is never looser than the signed distance. Its cost is
    paid only on a hit (EPA after GJK found the overlap).
    """
    for req in gdata.collisionRequests:
        req.enable_contact = True
        req.num_max_contacts = 1
        req.security_margin = margin


def always_colliding(
    model: Any, geom: Any, candidates: list[tuple[int, int]], Q: np.ndarray
) -> dict[tuple[int, int], int]:
    """{pair: the number of configurations Q [N x nq] in which it collides} for the candidate pairs."""
    g = pin.GeometryModel()
    for obj in geom.geometryObjects:
        g.addGeometryObject(obj)
    for i, j in candidates:
        g.addCollisionPair(pin.CollisionPair(i, j))
    data, gdata = model.createData(), g.createData()
    configure(gdata, 0.0)
    hits = np.zeros(len(candidates), dtype=int)
    for q in Q:
        pin.computeCollisions(model, data, g, gdata, q, False)
        hits += [r.isCollision() for r in gdata.collisionResults]
    return dict(zip(candidates, hits.tolist()))


__all__ = ["PairInfo", "ALWAYS", "read_srdf", "self_pairs", "configure", "always_colliding"]
