"""A scene's GeometryModel and checked pairs, assembled once per change (private to the collision package).

:class:`~manip.collision.Scene` records what is added (obstacles, attached objects, the user's allowed
and disallowed pairs) and assembles the Pinocchio GeometryModel only when a query needs it, with
:func:`assemble`: the robot's geometries first, then the attached objects, then the obstacles, and the
pairs the rules of :mod:`manip.collision.pairs` keep. Adding N obstacles one by one thus costs N
validations and one assembly, not N assemblies (2,000 obstacles took more than 10 minutes). The
yes/no queries' broadphase is built here; the GeometryData of the detailed queries (``collisions``,
``distance``) on first use.

On purpose, :func:`geometry_model` builds a model of many geometries through Pinocchio's own binary
archive: ``GeometryModel.addGeometryObject`` grows its N x N ``collisionPairMapping`` by a copy at
each call, so N calls cost ~N^3 (measured: 500 geometries 0.1 s, 1,000 1.4 s, 2,000 10.4 s). The
geometries are appended to the vector directly, the model is saved, its geometry count and the mapping
(all -1: no pair yet) are written for N, and the archive is loaded back (~0.1 s for 2,000); the
loaded model is checked (count, names, placements) and, should the archive's layout ever differ, the
plain calls are made instead.
"""

from __future__ import annotations

import os
import struct
import tempfile
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from . import pairs as _pairs

NAIVE_UP_TO = 64  # geometries: up to this many the naive broadphase, above it a dynamic AABB tree
BULK_FROM = 256  # geometries beyond the first ones: from this many, through the archive (module doc)


@dataclass(eq=False)
class Built:
    """The assembled scene: the GeometryModel and what the queries index into it with.

    Attributes:
        geom: the GeometryModel.  names: its geometry names.  bodies: each geometry's link,
        attached-object or obstacle name.  info: (i, j, rule) of every pair.  checked: (i, j) of the
        checked pairs, in ``geom.collisionPairs`` order.  bp, bp_data: the broadphase of the yes/no
        queries and its Data.  index: {name: geometry indices} of every link, geometry, obstacle and
        attached-object name.
    """

    geom: Any
    names: list[str]
    bodies: list[str]
    info: list[tuple[int, int, str]]
    checked: list[tuple[int, int]]
    bp: Any
    bp_data: Any
    bp_gdata: Any
    index: dict[str, list[int]]
    _detail: tuple[Any, Any] | None = field(default=None, repr=False)

    def detail(self, model: Any, margin: float) -> tuple[Any, Any]:
        """(Data, GeometryData) of the detailed queries, made on first use (the second GeometryData
        is half of an assembly's cost with many obstacles)."""
        if self._detail is None:
            gdata = self.geom.createData()
            _pairs.configure(gdata, margin)
            self._detail = (model.createData(), gdata)
        return self._detail


def name_index(names: list[str], bodies: list[str]) -> dict[str, list[int]]:
    """{name: geometry indices}: each body (link, attached object, obstacle) and each geometry name."""
    index: dict[str, list[int]] = {}
    for k, (n, b) in enumerate(zip(names, bodies)):
        index.setdefault(b, []).append(k)
        if n != b:
            index.setdefault(n, []).append(k)
    return index


def assemble(
    model: Any,
    robot_geom: Any,
    robot_bodies: list[str],
    self_rules: list[tuple[int, int, str]],
    attached: list[tuple[Any, Any]],
    obstacles: list[tuple[Any, Any, dict[int, str]]],
    entries: dict[tuple[str, str], bool],
    margin: float,
) -> Built:
    """The :class:`Built` scene of the robot's geometry ``robot_geom`` (its links ``robot_bodies``, its
    self pairs' rules ``self_rules``), ``attached`` [(Attached, its GeometryObject)], ``obstacles``
    [(Obstacle, coal shape, {robot geometry: rule} where not "checked")] and the user's ``entries``."""
    n, A = robot_geom.ngeoms, len(attached)
    first = [*robot_geom.geometryObjects, *(obj for _, obj in attached)]
    g = geometry_model(first, [pin.GeometryObject(ob.name, 0, 0, pin.SE3(np.array(ob.T)), s) for ob, s, _ in obstacles])
    joints = [o.parentJoint for o in robot_geom.geometryObjects]
    info = list(self_rules)
    for k, (at, obj) in enumerate(attached):
        held = [(n + m, attached[m][1].parentJoint) for m in range(k)]
        info += _pairs.attached_pairs(n + k, obj.parentJoint, frozenset(at.touching), robot_bodies, joints, held)
    for k, (_, _, fixed) in enumerate(obstacles):
        j = n + A + k
        info += [(i, j, fixed.get(i, _pairs.CHECKED)) for i in range(n + A)]
    names = [o.name for o in g.geometryObjects]
    bodies = robot_bodies + [at.name for at, _ in attached] + [ob.name for ob, _, _ in obstacles]
    index = name_index(names, bodies)
    info = _pairs.user_rules(info, entries, lambda name: index.get(name, ()))
    checked = [(i, j) for i, j, rule in info if rule in _pairs.CHECKED_RULES]
    for i, j in checked:
        g.addCollisionPair(pin.CollisionPair(i, j))
    # the yes/no queries go through a broadphase (axis-aligned boxes first; the same answers, faster by
    # what benchmarks/bench_planning.py measures): the naive one for a few geometries, a dynamic AABB tree for many
    manager = (
        pin.BroadPhaseManager_NaiveCollisionManager
        if g.ngeoms <= NAIVE_UP_TO
        else pin.BroadPhaseManager_DynamicAABBTreeCollisionManager
    )
    bp_gdata = g.createData()
    _pairs.configure(bp_gdata, margin)
    return Built(g, names, bodies, info, checked, manager(model, g, bp_gdata), model.createData(), bp_gdata, index)


def geometry_model(first: list[Any], rest: list[Any]) -> Any:
    """A GeometryModel of the GeometryObjects ``first`` then ``rest``, without collision pairs; many
    of ``rest`` through the archive of the module doc."""
    if len(rest) >= BULK_FROM and first:
        try:
            bulk = _through_archive(_plain(first), rest)
        except (RuntimeError, ValueError, OSError, struct.error):  # pragma: no cover - another archive layout
            bulk = None
        if bulk is not None:
            return bulk
    return _plain([*first, *rest])


def _plain(objs: list[Any]) -> Any:
    g = pin.GeometryModel()
    for obj in objs:
        g.addGeometryObject(obj)
    return g


def _through_archive(g: Any, rest: list[Any]) -> Any:
    """``g`` with ``rest`` appended, saved, its count and mapping set for N, loaded back (module doc);
    None if the archive is not laid out as expected or the loaded model differs."""
    n0 = g.ngeoms
    g.geometryObjects.extend(rest)  # the vector only: ngeoms and the mapping stay n0
    N = n0 + len(rest)
    with tempfile.TemporaryDirectory(prefix="manip-geometry-") as folder:
        path = os.path.join(folder, "geometry.bin")
        g.saveToBinary(path)
        with open(path, "rb") as f:
            raw = f.read()
        tail = 16 + 4 * n0 * n0  # the mapping: rows, cols (int64), then n0 x n0 int32
        at = raw.find(struct.pack("<Q", n0), 30)  # ngeoms: the first field after the archive's header
        if raw[-tail : -tail + 16] != struct.pack("<qq", n0, n0) or at < 0:
            return None
        head = raw[:at] + struct.pack("<Q", N) + raw[at + 8 : -tail]
        with open(path, "wb") as f:
            f.write(head + struct.pack("<qq", N, N) + np.full(N * N, -1, np.int32).tobytes())
        out = pin.GeometryModel()
        out.loadFromBinary(path)
    objs = out.geometryObjects
    same = out.ngeoms == N and len(objs) == N and out.collisionPairMapping.shape == (N, N)
    for k in (0, n0 - 1, n0, N - 1) if same else ():
        want = g.geometryObjects[k]
        same = same and objs[k].name == want.name and objs[k].placement.isApprox(want.placement, 0.0)
    return out if same else None


__all__ = ["Built", "assemble", "name_index", "geometry_model", "NAIVE_UP_TO", "BULK_FROM"]
