"""A scene's GeometryModel and checked pairs, assembled once per change (private to the collision package).

:class:`~manip.collision.Scene` records what is added (obstacles, attached objects, the user's allowed
and disallowed pairs) and assembles the Pinocchio GeometryModel only when a query needs it, with
:func:`assemble`: the robot's geometries first, then the attached objects, then the obstacles, and the
pairs the rules of :mod:`manip.collision.pairs` keep. Adding N obstacles one by one thus costs N
validations and one assembly, not N assemblies (2,000 obstacles took more than 10 minutes). The
yes/no queries' broadphase is built here; the GeometryData of the detailed queries (``collisions``,
``distance``) on first use.

The pairs are arrays (robot and attached geometries ``I``, the other geometry ``J``, a code into the
rules' names): 2,000 obstacles make ~30,000 robot-obstacle pairs, and a Python object per pair was
most of an assembly's cost. :attr:`Built.info` and :attr:`Built.checked` are made from them on first use.

On purpose, :func:`geometry_model` builds a model of many geometries through Pinocchio's own binary
archive: ``GeometryModel.addGeometryObject`` grows its N x N ``collisionPairMapping`` by a copy at
each call, so N calls cost ~N^3 (measured: 500 geometries 0.1 s, 1,000 1.4 s, 2,000 10.4 s). The
geometries are appended to the vector directly, the model is saved, its geometry count, its checked
pairs and their mapping are written for N (the layout of the pairs learnt from a model of three
geometries saved with none, one and two pairs), and the archive is loaded back (~0.05 s for 2,000);
the loaded model is checked (count, names, placements, pairs, mapping) and, should the archive's
layout ever differ, the plain calls are made instead. Its GeometryData is constructed in place
(``GeometryModel.createData`` returns a copy: 0.4 s more for 30,000 pairs). The N x N mapping is
Pinocchio's (16 MB for 2,000 obstacles): the one part of an assembly that grows faster than N.
"""

from __future__ import annotations

import functools
import os
import struct
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import coal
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
        attached-object or obstacle name.  I, J, code: every pair (I[k] < J[k], geometry indices) and
        its rule, ``rules[code[k]]``.  keep: the positions of the checked pairs, in
        ``geom.collisionPairs`` order.  bp, bp_data: the broadphase of the yes/no queries and its
        Data.  index: {name: geometry indices} of every link, geometry, obstacle and attached-object name.
    """

    geom: Any
    names: list[str]
    bodies: list[str]
    I: np.ndarray
    J: np.ndarray
    code: np.ndarray
    rules: list[str]
    keep: np.ndarray
    bp: Any
    bp_data: Any
    bp_gdata: Any
    index: dict[str, list[int]]
    _detail: tuple[Any, Any] | None = field(default=None, repr=False)

    @functools.cached_property
    def info(self) -> list[tuple[int, int, str]]:
        """(i, j, rule) of every pair: the robot's own, the attached objects', then each obstacle's."""
        r = self.rules
        return [(i, j, r[c]) for i, j, c in zip(self.I.tolist(), self.J.tolist(), self.code.tolist())]

    @functools.cached_property
    def checked(self) -> list[tuple[int, int]]:
        """(i, j) of the checked pairs, in ``geom.collisionPairs`` order."""
        return list(zip(self.I[self.keep].tolist(), self.J[self.keep].tolist()))

    def detail(self, model: Any, margin: float) -> tuple[Any, Any]:
        """(Data, GeometryData) of the detailed queries, made on first use (the second GeometryData
        is half of an assembly's cost with many obstacles)."""
        if self._detail is None:
            gdata = pin.GeometryData(self.geom)
            _pairs.configure(gdata, margin, fresh=True)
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
    [(Obstacle, its GeometryObject, {robot geometry: rule} where not "checked")] and the user's ``entries``."""
    first = [*robot_geom.geometryObjects, *(obj for _, obj in attached)]
    names = [o.name for o in first] + [ob.name for ob, _, _ in obstacles]
    bodies = robot_bodies + [at.name for at, _ in attached] + [ob.name for ob, _, _ in obstacles]
    index = name_index(names, bodies)
    I, J, code, rules, locate = pair_rules(robot_geom, robot_bodies, self_rules, attached, obstacles)
    _pairs.entry_codes(code, rules, entries, lambda name: index.get(name, ()), locate)
    keep = np.flatnonzero(np.isin(code, [k for k, r in enumerate(rules) if r in _pairs.CHECKED_RULES]))
    g = geometry_model(first, [obj for _, obj, _ in obstacles], I[keep], J[keep])
    bp_gdata = pin.GeometryData(g)  # in place: createData returns a copy (module doc)
    _pairs.configure(bp_gdata, margin, fresh=True)
    bp = broadphase(model, g, bp_gdata)
    return Built(g, names, bodies, I, J, code, rules, keep, bp, model.createData(), bp_gdata, index)


def broadphase(model: Any, geom: Any, gdata: Any) -> Any:
    """The broadphase of the yes/no queries on ``geom`` and its ``gdata`` (axis-aligned boxes first; the
    same answers, faster by what benchmarks/bench_planning.py measures): the naive one for a few
    geometries, a dynamic AABB tree for many; either is used through ``pin.computeCollisions(model,
    data, manager, q, ...)``, which updates it first.

    On purpose, the tree is made with every geometry disabled, enabled again at once: made enabled,
    coal's tree inserts each object at its local origin (their true places come with the first
    update), and with all the boxes at one place its ties make a list: ~N^2 / 2 steps, 0.2 s for
    4,000 obstacles. Pinocchio's first update inserts the objects it finds enabled at their world boxes.
    """
    if geom.ngeoms <= NAIVE_UP_TO:
        return pin.BroadPhaseManager_NaiveCollisionManager(model, geom, gdata)
    objs = geom.geometryObjects
    flip = [k for k in range(geom.ngeoms) if not objs[k].disableCollision]
    for k in flip:
        objs[k].disableCollision = True
    try:
        return pin.BroadPhaseManager_DynamicAABBTreeCollisionManager(model, geom, gdata)
    finally:
        for k in flip:
            objs[k].disableCollision = False


def pair_rules(
    robot_geom: Any,
    robot_bodies: list[str],
    self_rules: list[tuple[int, int, str]],
    attached: list[tuple[Any, Any]],
    obstacles: list[tuple[Any, Any, dict[int, str]]],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str], Callable[[int, int], int | None]]:
    """(I, J, code, rules, locate) of every pair before the user's entries: the robot geometries' own
    (``self_rules``), each attached object's (:func:`manip.collision.pairs.attached_pairs`), then each
    obstacle's with the m robot and attached geometries (m pairs an obstacle, in geometry order);
    ``locate(i, j)`` (i < j) the position of a pair, or None."""
    n, A, N = robot_geom.ngeoms, len(attached), len(obstacles)
    m = n + A
    small = list(self_rules)
    joints = [o.parentJoint for o in robot_geom.geometryObjects]
    for k, (at, obj) in enumerate(attached):
        held = [(n + h, attached[h][1].parentJoint) for h in range(k)]
        small += _pairs.attached_pairs(n + k, obj.parentJoint, frozenset(at.touching), robot_bodies, joints, held)
    rules = list(dict.fromkeys([_pairs.CHECKED, *(r for _, _, r in small)]))
    for _, _, fixed in obstacles:
        rules += [r for r in fixed.values() if r not in rules]
    of = {r: c for c, r in enumerate(rules)}
    S = len(small)
    I = np.concatenate([np.array([i for i, _, _ in small], dtype=np.int64), np.tile(np.arange(m), N)])
    J = np.concatenate([np.array([j for _, j, _ in small], dtype=np.int64), np.repeat(np.arange(m, m + N), m)])
    code = np.zeros(S + m * N, dtype=np.int32)  # rules[0] is "checked"
    code[:S] = [of[r] for _, _, r in small]
    for k, (_, _, fixed) in enumerate(obstacles):
        for i, r in fixed.items():
            code[S + k * m + i] = of[r]
    where = {(i, j): k for k, (i, j, _) in enumerate(small)}

    def locate(i: int, j: int) -> int | None:
        if j < m:
            return where.get((i, j))
        return S + (j - m) * m + i if i < m and j < m + N else None

    return I, J, code, rules, locate


_TEMPLATE = pin.GeometryObject("obstacle", 0, 0, pin.SE3.Identity(), coal.Sphere(1.0))


def obstacle_object(name: str, T: np.ndarray, shape: Any) -> Any:
    """The GeometryObject of an obstacle: ``name``, fixed to the world (joint and frame 0) at ``T``
    [4x4, world], its coal ``shape``. On purpose a copy of a template with three fields set: the
    constructor's overload resolution among its twenty signatures costs three times as much."""
    obj = _TEMPLATE.copy()
    obj.name, obj.placement, obj.geometry = name, pin.SE3(T), shape
    return obj


def geometry_model(first: list[Any], rest: list[Any], I: np.ndarray, J: np.ndarray) -> Any:
    """A GeometryModel of the GeometryObjects ``first`` then ``rest`` and the collision pairs (I[k],
    J[k]) in that order; with many of ``rest``, through the archive of the module doc."""
    if len(rest) >= BULK_FROM and first:
        try:
            bulk = _through_archive(_plain(first), rest, I, J)
        except (RuntimeError, ValueError, OSError, struct.error):  # pragma: no cover - another archive layout
            bulk = None
        if bulk is not None:
            return bulk
    g = _plain([*first, *rest])
    for i, j in zip(I.tolist(), J.tolist()):
        g.addCollisionPair(pin.CollisionPair(i, j))
    return g


def _plain(objs: list[Any]) -> Any:
    g = pin.GeometryModel()
    for obj in objs:
        g.addGeometryObject(obj)
    return g


@functools.lru_cache(maxsize=1)
def _layout() -> tuple[int, bytes, bytes, bytes] | None:
    """Where a GeometryModel archive holds its geometry count, and the bytes around its collision pairs
    (after their count: ``before`` the first pair, ``first`` more before a first pair, ``after`` the
    last one, up to the mapping's size), learnt from three spheres saved with none, one and two pairs;
    None if they do not read as the module doc says."""
    raws = []
    with tempfile.TemporaryDirectory(prefix="manip-geometry-") as folder:
        path = os.path.join(folder, "layout.bin")
        for pairs in ((), ((0, 1),), ((0, 1), (1, 2))):
            g = pin.GeometryModel()
            for k in range(3):
                g.addGeometryObject(pin.GeometryObject(f"g{k}", 0, pin.SE3.Identity(), coal.Sphere(1.0)))
            for i, j in pairs:
                g.addCollisionPair(pin.CollisionPair(i, j))
            g.saveToBinary(path)
            with open(path, "rb") as f:
                raws.append(f.read()[: -(16 + 4 * 9)])  # without the 3 x 3 mapping and its size
    b0, b1, b2 = raws
    at = b0.find(struct.pack("<Q", 3), 30)  # ngeoms: the first field after the archive's header
    x = next((k for k in range(min(len(b0), len(b1))) if b0[k] != b1[k]), -1)  # the pairs' count
    two = struct.pack("<QQQQ", 0, 1, 1, 2)
    where = b2.find(two, x + 8)
    if at < 0 or x < 0 or where < 0 or b2[x : x + 8] != struct.pack("<Q", 2):
        return None
    after = b2[where + len(two) :]
    rest0 = b0[x + 8 :]
    before = rest0[: len(rest0) - len(after)]
    first = b2[x + 8 + len(before) : where]
    ok = b0 == b0[:x] + struct.pack("<Q", 0) + before + after
    ok = ok and b1 == b0[:x] + struct.pack("<Q", 1) + before + first + struct.pack("<QQ", 0, 1) + after
    return (at, before, first, after) if ok else None


def _through_archive(g: Any, rest: list[Any], I: np.ndarray, J: np.ndarray) -> Any:
    """``g`` with ``rest`` appended and the pairs (I, J), saved, its count, pairs and mapping set for N,
    loaded back (module doc); None if the archive is not laid out as expected or the loaded model differs."""
    layout = _layout()
    if layout is None:
        return None
    at, before, first, after = layout
    n0 = g.ngeoms
    g.geometryObjects.extend(rest)  # the vector only: ngeoms and the mapping stay n0
    N, P = n0 + len(rest), len(I)
    with tempfile.TemporaryDirectory(prefix="manip-geometry-") as folder:
        path = os.path.join(folder, "geometry.bin")
        g.saveToBinary(path)
        with open(path, "rb") as f:
            raw = f.read()
        tail = 16 + 4 * n0 * n0  # the mapping: rows, cols (int64), then n0 x n0 int32
        end = len(raw) - tail - len(after) - len(before) - 8  # where the pairs' count is
        empty = struct.pack("<Q", 0) + before + after + struct.pack("<qq", n0, n0)
        if raw[at : at + 8] != struct.pack("<Q", n0) or raw[end : end + len(empty)] != empty:
            return None
        pairs = np.empty((P, 2), dtype="<u8")
        pairs[:, 0], pairs[:, 1] = I, J
        mapping = np.full((N, N), -1, dtype="<i4")  # symmetric: the same bytes in either storage order
        mapping[I, J] = mapping[J, I] = np.arange(P, dtype="<i4")
        with open(path, "wb") as f:
            for part in (raw[:at], struct.pack("<Q", N), raw[at + 8 : end], struct.pack("<Q", P), before):
                f.write(part)
            if P:
                f.write(first)
                f.write(pairs.data)
            f.write(after + struct.pack("<qq", N, N))
            f.write(mapping.data)
        del mapping
        out = pin.GeometryModel()
        out.loadFromBinary(path)
    return out if _same(out, g, I, J) else None


def _same(out: Any, g: Any, I: np.ndarray, J: np.ndarray) -> bool:
    """Whether the loaded model ``out`` has ``g``'s geometries (count; names and placements of the first,
    last and the boundary ones) and the pairs (I, J) (count, the first and last, their mapping)."""
    objs, N, P = out.geometryObjects, len(g.geometryObjects), len(I)
    same = out.ngeoms == N and len(objs) == N and out.collisionPairMapping.shape == (N, N)
    same = same and len(out.collisionPairs) == P
    for k in (0, g.ngeoms - 1, g.ngeoms, N - 1) if same else ():
        want = g.geometryObjects[k]
        same = same and objs[k].name == want.name and objs[k].placement.isApprox(want.placement, 0.0)
    M = out.collisionPairMapping
    for k in (0, P - 1) if same and P else ():
        p = out.collisionPairs[k]
        i, j = int(I[k]), int(J[k])
        same = same and (p.first, p.second) == (i, j) and M[i, j] == M[j, i] == k
    return bool(same)


__all__ = [
    "Built",
    "assemble",
    "name_index",
    "geometry_model",
    "obstacle_object",
    "pair_rules",
    "broadphase",
    "NAIVE_UP_TO",
    "BULK_FROM",
]
