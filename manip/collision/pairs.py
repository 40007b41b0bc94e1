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

An attached object (:mod:`manip.collision.attached`) is checked against every obstacle and every robot
geometry but those of its touch links (``touch link``: the link holding it and its ``touch_links``) and
those on the same joint (``same body``); two attached objects on one joint are ``same body`` too.

Last, the user's entries (:meth:`manip.collision.Scene.allow` / ``disallow``) decide every pair they
name, whatever the rules above said: ``allowed by the user`` (not checked) or ``disallowed by the user``
(checked); a disallow entry wins over an allow entry that names the same pair.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from .._util.deprecation import warn_renamed
from ..robot.srdf import srdf_root

ALWAYS = 0.95  # fraction of random configurations in which a pair collides for "always in collision"
CHECKED = "checked"
TOUCH = "touch link"  # an attached object and the link holding it, or one of its touch links
ALLOWED = "allowed by the user"  # Scene.allow
DISALLOWED = "disallowed by the user"  # Scene.disallow: checked whatever the other rules say
CHECKED_RULES = frozenset((CHECKED, DISALLOWED))  # the rules under which a pair is checked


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


class PairList(list):
    """The list of :attr:`Scene.pairs <manip.collision.Scene.pairs>` (a property): calling it,
    ``scene.pairs`` as before, returns the same list with a DeprecationWarning."""

    def __call__(self) -> PairList:
        warn_renamed("Scene.pairs()", "Scene.pairs (a property, as Scene.n_checked_pairs)")
        return self


def read_srdf(path: str) -> dict[frozenset, str]:
    """{frozenset({link1, link2}): reason} of an SRDF's ``disable_collisions`` entries, read strictly."""
    root = srdf_root(path)  # the one strict reader (bounded, no DOCTYPE/entities; FileError otherwise)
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


def attached_pairs(
    k: int, joint: int, touching: frozenset, bodies: list[str], joints: list[int], held: list[tuple[int, int]]
) -> list[tuple[int, int, str]]:
    """(i, k, rule) of the attached object at geometry index ``k`` (on ``joint``, allowed to touch the
    links ``touching``) with each robot geometry i (``bodies[i]`` its link, ``joints[i]`` its joint) and
    with the attached objects before it (``held``: (index, joint)); see the module doc."""
    out = []
    for i, (body, j) in enumerate(zip(bodies, joints)):
        out.append((i, k, TOUCH if body in touching else "same body" if j == joint else CHECKED))
    for i, j in held:
        out.append((i, k, "same body" if j == joint else CHECKED))
    return out


def user_rules(
    info: list[tuple[int, int, str]], entries: dict[tuple[str, str], bool], resolve: Any
) -> list[tuple[int, int, str]]:
    """``info`` with the pairs named by the user's entries {(a, b): allowed} decided by them (a
    disallow wins); ``resolve(name)`` gives the geometry indices a name stands for."""
    if not entries:
        return info
    where = {(i, j): k for k, (i, j, _) in enumerate(info)}
    out = list(info)
    for allowed in (True, False):  # the disallow entries last: they win
        for (a, b), flag in entries.items():
            if flag is not allowed:
                continue
            for i in resolve(a):
                for j in resolve(b):
                    k = where.get((min(i, j), max(i, j)))
                    if k is not None:
                        out[k] = (out[k][0], out[k][1], ALLOWED if allowed else DISALLOWED)
    return out


def entry_codes(
    code: np.ndarray, rules: list[str], entries: dict[tuple[str, str], bool], resolve: Any, locate: Any
) -> None:
    """:func:`user_rules` on the rule codes of :mod:`manip.collision.assemble` (``code[k]`` indexes
    ``rules``; both updated in place): ``locate(i, j)`` (i < j) gives the pair's position or None."""
    for allowed in (True, False):  # the disallow entries last: they win
        rule = ALLOWED if allowed else DISALLOWED
        for (a, b), flag in entries.items():
            if flag is not allowed:
                continue
            if rule not in rules:
                rules.append(rule)
            c = rules.index(rule)
            for i in resolve(a):
                for j in resolve(b):
                    k = locate(min(i, j), max(i, j))
                    if k is not None:
                        code[k] = c


def configure(gdata: Any, margin: float, fresh: bool = False) -> None:
    """Every collision request of ``gdata`` as the scene's yes/no queries need it: coal's penetration
    (contact) computation on, one contact, and the security ``margin`` [m]. ``fresh``: ``gdata`` was
    just made from its model, its requests all alike (Pinocchio's: one contact, no margin): only what
    differs is set (a third of the Python calls on the 30,000 pairs of 2,000 obstacles).

    On purpose: Pinocchio's default request (``enable_contact=False``) lets coal's GJK stop early and
    answer "no collision" for shallow overlaps (a 1.4 mm cylinder-cylinder overlap whose signed distance
    is -1.4 mm); with contact on, a yes/no answer is never looser than the signed distance. Its cost is
    paid only on a hit (EPA after GJK found the overlap).
    """
    reqs = gdata.collisionRequests
    if fresh and len(reqs) and reqs[0].num_max_contacts == 1 and reqs[0].security_margin == margin:
        for req in reqs:
            req.enable_contact = True
        return
    for req in reqs:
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


__all__ = [
    "PairInfo",
    "PairList",
    "ALWAYS",
    "CHECKED",
    "TOUCH",
    "ALLOWED",
    "DISALLOWED",
    "CHECKED_RULES",
    "attached_pairs",
    "user_rules",
    "entry_codes",
    "read_srdf",
    "self_pairs",
    "configure",
    "always_colliding",
]
