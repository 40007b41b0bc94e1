"""The sphere checker: a scene's checked pairs tested on spheres in compiled code, many
configurations at once (issue 28: planning in about a millisecond).

:class:`SphereChecker` holds the robot's sphere model (every surface point of each collision
geometry inside the union of its spheres), the scene's obstacles as closed-form primitives (box,
sphere, cylinder, capsule, plane) or as sets of spheres on a uniform grid (meshes; point clouds),
the scene's checked pairs (self pairs and robot-obstacle pairs, the same as
``scene.geometry_model.collisionPairs``) and its margin. Its answers are conservative:

* ``free(q)`` True implies ``not scene.in_collision(q)`` (the spheres hold the meshes, and two sets
  more than ``margin + SLACK`` apart hold geometries that far apart); a sphere collision may be free
  on the meshes.
* ``clearance(q)`` is a lower bound on the meshes' smallest distance over the checked pairs.
* ``motion_free(qa, qb)`` True implies every configuration of the straight segment between is free:
  the bound (1) of :mod:`manip.collision._sphere_kernel` (a sphere's displacement is at most
  sum_j lever[s, j] |dq_j|; samples spaced so that no sphere moves more than 2 delta between two,
  each sphere inflated by half its displacement there).

The kernel handles revolute (any axis), prismatic and continuous joints of a fixed-base tree; a
robot with another joint (spherical, planar, free flyer, mimic, helical) is refused with a
RobotError, so that a caller can fall back to the meshes. The robot's spheres are
:func:`manip.collision.sphere_model`'s unless given; a mesh obstacle becomes a set of spheres on a grid
(:func:`manip.collision.fit_shape`, :func:`sphere_grids`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, TypeGuard

import numpy as np

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..errors import ArgumentError, RobotError, ShapeError
from ..urdf.joints import JointKind, joint_kind
from .pointcloud import spheres as cloud_spheres
from .spheres import fit_shape, pair_gaps, sphere_model

if TYPE_CHECKING:
    from .scene import Scene

SLACK = 1e-5  #: [m] added to the scene's margin: a sphere gap below it counts as a collision (coal's tolerances)
DEFAULT_DELTA = 0.01  #: [m] the largest inflation of a sphere on an edge (module doc of the kernel)
MIN_DELTA = 1e-3  #: [m] the smallest inflation :func:`edge_delta` chooses
_F64, _isfinite = np.dtype(np.float64), math.isfinite
_KINDS = {JointKind.REVOLUTE: 1, JointKind.PRISMATIC: 2, JointKind.CONTINUOUS: 3}
_OBSTACLE_KINDS = {"box": 0, "sphere": 1, "cylinder": 2, "capsule": 3, "plane": 4, "mesh": 5, "point_cloud": 5}


class SphereChecker:
    """A scene's collision queries on spheres, compiled (see the module doc).

    Args:
        scene: the :class:`~manip.collision.Scene` as it is now (obstacles added later need a new
            checker: :meth:`Scene.sphere_checker` keeps one up to date).
        spheres: the robot's sphere model (a ``SphereModel``: ``geometry``, ``owner``, ``joint``,
            ``centre``, ``radius``, ``margin``); default :func:`manip.collision.sphere_model`
            of the scene (fitted once, cached on disk).
        delta: [m] the largest inflation of a sphere on an edge (> 0): smaller checks more
            configurations per edge and refuses fewer near passes (default :func:`edge_delta`).

    Attributes:
        world: the kernel's input (:class:`manip.collision._sphere_kernel.World`), for compiled code.
        checks: configurations checked so far.
        geometry_model: the scene's GeometryModel it was built for.

    Raises:
        RobotError: a joint the kernel cannot express (only revolute, prismatic and continuous).
    """

    def __init__(self, scene: Scene, spheres: Any = None, delta: float | None = None):
        self.geometry_model = scene.geometry_model
        self.nq = scene.robot.nq
        spheres = spheres if spheres is not None else sphere_model(scene)
        self.delta = edge_delta(scene, spheres) if delta is None else delta
        self.world = build_world(scene, spheres, self.delta)
        self.checks = 0
        self._key = world_key(self.world)
        self._entries: dict[Any, Any] = {}  # batch kernel -> its compiled entry, or None
        # the kernels bound once (an import statement per call cost 1.5 us)
        from ._sphere_kernel import clearance_batch, config_free, free_batch

        self._free_batch, self._clearance_batch, self._config_free = free_batch, clearance_batch, config_free
        self._slide, self._travel = _travels(scene.robot.model)
        self._raised: dict[float, Any] = {}  # clear_batch's worlds, by their raise of the threshold

    def __repr__(self) -> str:
        w = self.world
        return (
            f"SphereChecker({len(w.sradius)} robot spheres, {len(w.okind)} obstacles, "
            f"{len(w.self_pairs) + len(w.obs_pairs)} pairs)"
        )

    def _q(self, q: ArrayLike, name: str = "q") -> np.ndarray:
        return _writable(np.ascontiguousarray(_checks.array(q, (self.nq,), name)))

    def _ready(self, Q: Any) -> TypeGuard[np.ndarray]:
        """Q goes to a kernel as it is: a writable C-contiguous float64 array of the right shape."""
        return (
            type(Q) is np.ndarray
            and Q.dtype == _F64
            and Q.ndim == 2
            and Q.shape[1] == self.nq
            and Q.flags.c_contiguous
            and Q.flags.writeable
        )

    def _Q(self, Q: ArrayLike, name: str = "Q") -> np.ndarray:
        if self._ready(Q) and _isfinite(Q.sum()):  # fast path: its sum finite (no NaN, no inf)
            return Q
        return _writable(np.ascontiguousarray(_checks.array(Q, (-1, self.nq), name)))

    def free(self, q: ArrayLike) -> bool:
        """True if q [nq] is free on the spheres (hence on the meshes). A writable C-contiguous float64
        q of the right shape goes to the compiled entry as it is (looked up once), its values tested
        only where the answer is a collision (NaN or inf reads as one; then the error naming it):
        the input checks and the type dispatch cost three times the check itself."""
        self.checks += 1
        fn = self._config_free
        entry = self._entries.get(fn)
        if entry is not None and type(q) is np.ndarray and q.dtype == _F64 and q.shape == (self.nq,):
            if q.flags.c_contiguous and q.flags.writeable:
                if entry(q, self.world):
                    return True
                self._q(q)  # raises, naming the non-finite entry (a finite |q| >= 1e300 passes: a collision)
                return False
        q = self._q(q)
        ok = call_compiled(fn, (q, self.world), self._key)
        if entry is None:
            self._entries[fn] = _ENTRIES.get((fn, self._key, _arg_key(q)))
        return bool(ok)

    def free_batch(self, Q: ArrayLike) -> np.ndarray:
        """[N] bool: :meth:`free` of each row of Q [N x nq]."""
        return self._batch(self._free_batch, Q, bool)

    def clearance(self, q: ArrayLike) -> float:
        """[m] a lower bound on the smallest distance of the checked pairs at q [nq] (<= margin: colliding)."""
        return float(self.clearance_batch(self._q(q)[None])[0])

    def clearance_batch(self, Q: ArrayLike) -> np.ndarray:
        """[N] :meth:`clearance` of each row of Q [N x nq] (capped at 1000 m)."""
        return self._batch(self._clearance_batch, Q, float)

    def _batch(self, fn: Any, Q: ArrayLike, dtype: type, world: Any = None) -> np.ndarray:
        """``fn(Q, world, out)`` of a batch kernel (``world``: the checker's, or a copy of it with other
        constants, :func:`world_with`: the same types, the same entry) that returns the rows holding NaN or inf (their
        answer is a collision): a C-contiguous float64 Q of the right shape goes in as it is, its values
        tested by the kernel itself (a non-finite one then raises the error naming it), and the compiled
        entry is looked up once per kernel (the Python side of a batch of 64 is most of its time
        otherwise: an import statement alone cost 1.5 us); a read-only Q goes in as a copy
        (:func:`_writable`)."""
        w = self.world if world is None else world
        if not self._ready(Q):
            Q = self._Q(Q)
        out: np.ndarray = np.empty(len(Q), dtype=dtype)
        entry = self._entries.get(fn)
        if entry is None:
            bad = call_compiled(fn, (Q, w, out), self._key)
            self._entries[fn] = _ENTRIES.get((fn, self._key, _arg_key(Q), _arg_key(out)))
        else:
            bad = entry(Q, w, out)
        if bad:
            self._Q(Q)  # raises, naming the non-finite entry (a finite |q| >= 1e300 passes: a collision)
        self.checks += len(Q)
        return out

    def clear_batch(self, Q: ArrayLike, by: float) -> np.ndarray:
        """[N] bool: each row of Q [N x nq] clear on the spheres by more than ``by`` [m] beyond the
        threshold (:meth:`clearance` - threshold > by; ``by`` >= 0), at the cost of :meth:`free_batch`:
        the check stops at that distance instead of measuring the clearance."""
        by = _checks.positive(by, "by", allow_zero=True)
        raised = self._raised.get(by)
        if raised is None:
            if len(self._raised) >= 8:
                self._raised.clear()
            raised = self._raised[by] = world_with(self.world, threshold=self.world.threshold + by)
        return self._batch(self._free_batch, Q, bool, raised)

    def pair_clearance_batch(self, Q: ArrayLike) -> np.ndarray:
        """[N x P] the sphere clearance [m] of each checked pair at each row of Q [N x nq], a lower
        bound of the meshes' distance of that pair (capped at 1000 m); column k is the pair
        ``geometry_model.collisionPairs[pair_index[k]]`` (:attr:`pair_index`)."""
        from ._clearance_kernel import pair_clearance_batch

        Q = self._Q(Q)
        w = self.world
        out = np.empty((len(Q), len(w.obs_pairs) + len(w.self_pairs)))
        call_compiled(pair_clearance_batch, (Q, w, out), self._key)
        self.checks += len(Q)
        return out

    @property
    def pair_index(self) -> np.ndarray:
        """[P] the index in ``geometry_model.collisionPairs`` of each column of :meth:`pair_clearance_batch`
        (the world's robot-obstacle pairs first, then its self pairs, each in the model's order)."""
        n = self.geometry_model.ngeoms - (self.world.okind.shape[0])
        pairs = [(p.first, p.second) for p in self.geometry_model.collisionPairs]
        obs = [k for k, (a, b) in enumerate(pairs) if max(a, b) >= n]
        return np.array(obs + [k for k, (a, b) in enumerate(pairs) if max(a, b) < n], dtype=np.int64)

    def motion_free(self, qa: ArrayLike, qb: ArrayLike) -> bool:
        """True if every configuration of the straight segment qa -> qb [nq each] is free (the
        bound of the module doc); False if not proven (a collision, or a pass within about delta)."""
        from ._sphere_kernel import motion_free_count

        qa, qb = self._q(qa, "qa"), self._q(qb, "qb")
        if not self._within_travel(np.array([qa, qb])).all():
            return False  # bound (1)'s levers hold for prismatic joints within their travel only
        ok, n = call_compiled(motion_free_count, (qa, qb, self.world), self._key)
        self.checks += int(n)
        return bool(ok)

    def _within_travel(self, Q: np.ndarray) -> np.ndarray:
        """[N] bool: every prismatic coordinate of each row within the travel that :func:`lever_arms`
        bounds (|q| <= max(|lower|, |upper|)); a segment between two such rows stays within it."""
        if not len(self._slide):  # no prismatic joint: nothing to test on motion_free's path
            return np.ones(len(Q), dtype=bool)
        return (np.abs(Q[:, self._slide]) <= self._travel).all(axis=1)

    def first_unsafe(self, path: ArrayLike) -> int | None:
        """The index k of the first segment path[k] -> path[k + 1] of the polyline ``path`` [m x nq]
        that :meth:`motion_free` does not certify (0 for a single waypoint that is not free), or None."""
        from ._sphere_kernel import first_unsafe

        P = self._Q(path, "path")
        if len(P) == 0:
            raise ShapeError("path", f"shape (N, {self.nq}) with N >= 1", "0 waypoints", P)
        inside = self._within_travel(P)
        if len(P) > 1 and not inside.all():  # the segments before the first row outside are checked
            out = int(np.flatnonzero(~inside)[0])
            head = max(out - 1, 0)  # the first segment that touches it
            k = self.first_unsafe(P[: head + 1]) if head > 0 else None
            return head if k is None else k
        k, n = call_compiled(first_unsafe, (P, self.world), self._key)
        self.checks += int(n)
        return None if k < 0 else int(k)


# ---------------------------------------------------------------- calling the kernels


_ENTRIES: dict[tuple, Any] = {}  # (dispatcher, argument types) -> its compiled entry point


def world_with(world: Any, **fields: Any) -> Any:
    """``world`` (the kernel's NamedTuple) with the given constants replaced, e.g. ``delta`` or
    ``threshold`` (the same types: the same compiled code, no recompilation)."""
    cls = type(world)
    return cls(**{f: fields[f] if f in fields else getattr(world, f) for f in cls.__annotations__})


def world_key(world: Any) -> tuple:
    """A key of the numba type of a kernel ``World`` (each array's dtype, dimensions, layout and
    writability), computed once by the caller for :func:`call_compiled`."""
    return tuple(_arg_key(a) for a in world)


def _arg_key(a: Any) -> Any:
    if isinstance(a, np.ndarray):
        return (a.dtype.str, a.ndim, a.flags.c_contiguous, a.flags.writeable)
    return type(a)


def call_compiled(fn: Any, args: tuple, key: tuple) -> Any:
    """``fn(*args)`` for a numba dispatcher, its type dispatch done once per argument types: numba types
    every argument of every call, a ``World``'s 35 arrays among them (``free_batch`` on one row: 15 us
    through the dispatcher, 8 us through the entry; CPU under load). The worlds among ``args`` are
    keyed by ``key`` (:func:`world_key`), the other arguments by dtype, dimensions, layout and
    writability, and the call then goes straight to the compiled entry numba itself would call."""
    full = (fn, key, *(_arg_key(a) for a in args if not isinstance(a, tuple)))
    entry = _ENTRIES.get(full)
    if entry is not None:
        return entry(*args)
    out = fn(*args)  # compiles, or loads from numba's cache
    cres = fn.overloads.get(tuple(fn.typeof_pyval(a) for a in args))
    if cres is not None:
        _ENTRIES[full] = cres.entry_point
    return out


# ---------------------------------------------------------------- the world


_DELTAS: dict[tuple[str, float], float] = {}  # edge_delta per (sphere model key, scene margin)


def edge_delta(scene: Scene, spheres: Any) -> float:
    """The default edge inflation of a scene [m]: :data:`DEFAULT_DELTA`, or less where two geometries
    of a checked self pair sit close on the spheres at most configurations (the PUMA 560's pedestal and
    shoulder, 10.7 mm apart on the meshes at every configuration): a third of the smallest median gap
    of those pairs (:func:`manip.collision.spheres.pair_gaps`), at least :data:`MIN_DELTA`. Both spheres
    of a pair grow by at most delta on an edge, so with 1 cm the PUMA's edges would never be certified.
    Kept per sphere model and margin (the robot's part of a scene does not change with its obstacles)."""
    key = (str(getattr(spheres, "key", id(spheres))), float(scene.margin))
    if key not in _DELTAS:
        gaps = pair_gaps(scene, spheres) - scene.margin
        median = np.median(gaps, axis=0) if gaps.size else np.array([np.inf])
        close = median[median > 0]
        typical = float(close.min()) if close.size else math.inf
        _DELTAS[key] = float(min(DEFAULT_DELTA, max(MIN_DELTA, typical / 3.0)))
    return _DELTAS[key]


def build_world(scene: Scene, spheres: Any, delta: float = DEFAULT_DELTA) -> Any:
    """The kernel's :class:`~manip.collision._sphere_kernel.World` of ``scene`` with the robot's
    sphere model ``spheres`` (module doc)."""
    from ._sphere_kernel import World

    d = _checks.scalar(delta, "delta")
    if not 1e-6 <= d <= 1.0:
        raise ArgumentError(argument="delta", value=d, expected="an inflation in [1e-6, 1] [m]")
    model = scene.robot.model
    chain = joint_chain(model, scene.robot.name)
    robot = _robot_spheres(scene, spheres)
    lever = lever_arms(model, robot["sjoint"], robot["scentre"])
    pairs = _pairs(scene)
    obstacles = _obstacles(scene)
    threshold = float(scene.margin) + SLACK
    return World(**chain, **robot, lever=lever, **pairs, **obstacles, threshold=threshold, delta=d, nq=int(model.nq))


def joint_chain(model: Any, name: str = "robot") -> dict[str, np.ndarray]:
    """The chain arrays of the kernel's world (parents, kinds, iqs, axes, aligned, RM, pM) of a
    Pinocchio model; RobotError for a joint other than revolute, prismatic or continuous."""
    J = model.njoints
    out = {
        "parents": np.array(list(model.parents), dtype=np.int64),
        "kinds": np.zeros(J, np.int64),
        "iqs": np.zeros(J, np.int64),
        "axes": np.zeros((J, 3)),
        "aligned": -np.ones(J, np.int64),
        "RM": np.tile(np.eye(3), (J, 1, 1)),
        "pM": np.zeros((J, 3)),
    }
    for k in range(1, J):
        jm = model.joints[k]
        kind = joint_kind(jm)
        if kind not in _KINDS:
            raise RobotError(
                f"{name}: joint {model.names[k]!r} is {kind.label} ({jm.shortname()}): the sphere checker "
                "handles only revolute, prismatic and continuous joints of a fixed base; check on the meshes",
                robot=name,
            )
        axis = _axis(jm)
        out["kinds"][k], out["iqs"][k], out["axes"][k] = _KINDS[kind], jm.idx_q, axis
        big = np.flatnonzero(np.abs(axis) > 1 - 1e-12)
        if len(big) == 1 and np.abs(axis).sum() <= 1 + 1e-12:
            out["aligned"][k] = big[0]
            out["axes"][k] = np.sign(axis) * (np.arange(3) == big[0])
        M = model.jointPlacements[k]
        out["RM"][k], out["pM"][k] = M.rotation, M.translation
    return out


def _axis(jm: Any) -> np.ndarray:
    """A 1-dof joint's unit axis in its own frame."""
    letter = jm.shortname()[-1]
    if letter in "XYZ" and "Unaligned" not in jm.shortname():
        return np.eye(3)["XYZ".index(letter)]
    a = np.asarray(jm.extract().axis, dtype=float)
    return a / np.linalg.norm(a)


def _travels(model: Any) -> tuple[np.ndarray, np.ndarray]:
    """(q indices, travels [m]) of the prismatic joints: the |q| <= max(|lower|, |upper|) that
    :func:`lever_arms` assumes."""
    idx, travel = [], []
    for k in range(1, model.njoints):
        jm = model.joints[k]
        if joint_kind(jm) is JointKind.PRISMATIC:
            idx.append(jm.idx_q)
            travel.append(max(abs(model.lowerPositionLimit[jm.idx_q]), abs(model.upperPositionLimit[jm.idx_q])))
    return np.array(idx, dtype=np.int64), np.array(travel, dtype=float)


def lever_arms(model: Any, sjoint: np.ndarray, scentre: np.ndarray) -> np.ndarray:
    """L [S x J]: L[s, j] bounds how far sphere s's centre moves per unit of joint j [m/rad, m/m],
    over every configuration (the kernel's bound (1)); inf where a prismatic travel is unbounded."""
    reach = np.zeros(model.njoints)
    for k in range(1, model.njoints):
        jm = model.joints[k]
        reach[k] = float(np.linalg.norm(model.jointPlacements[k].translation))
        if joint_kind(jm) is JointKind.PRISMATIC:
            lo, hi = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
            travel = max(abs(lo), abs(hi))
            reach[k] += travel * (1 + 1e-6) + 1e-9 if math.isfinite(travel) else math.inf
    L = np.zeros((len(sjoint), model.njoints))
    for s, (j, c) in enumerate(zip(sjoint.tolist(), scentre)):
        tail = float(np.linalg.norm(c)) * (1 + 1e-9) + 1e-12
        for k in reversed(list(model.supports[j])[1:]):
            L[s, k] = 1.0 if joint_kind(model.joints[k]) is JointKind.PRISMATIC else tail
            tail += reach[k]
    return L


def robot_geometries(scene: Scene) -> list:
    """The geometry objects that move with the robot: the robot's own, then the attached objects
    (those of the scene's GeometryModel before the obstacles)."""
    objs = list(scene.geometry_model.geometryObjects)
    return objs[: len(objs) - len(scene.obstacles)]


def _robot_spheres(scene: Scene, sm: Any) -> dict[str, np.ndarray]:
    """The robot part of the world from a sphere model, in the scene's geometry order."""
    objs = robot_geometries(scene)
    names = [o.name for o in objs]
    geometry = tuple(sm.geometry)
    owner = np.asarray(sm.owner, dtype=np.int64)
    centre, radius = np.asarray(sm.centre, dtype=float), np.asarray(sm.radius, dtype=float)
    if centre.shape != (len(owner), 3) or radius.shape != (len(owner),) or not np.isfinite(centre).all():
        raise ShapeError("spheres", f"{len(owner)} centres [S x 3] and radii [S]", f"{centre.shape}, {radius.shape}")
    if not (np.isfinite(radius).all() and (radius >= 0).all()):
        raise ShapeError("spheres", "finite radii >= 0", "a radius that is not", sm)
    index = {n: g for g, n in enumerate(geometry)}
    held = _attached_spheres(scene, objs)  # an attached object's spheres, fitted to its shape
    missing = [n for n in names if n not in index and n not in held]
    if missing:
        raise ArgumentError(argument="spheres", value=missing[:3], expected="a sphere model of this scene's robot")
    starts, sj, sc, sr, gj, gc, gr = [0], [], [], [], [], [], []
    for obj in objs:
        if obj.name in held:
            c, r = held[obj.name]
        else:
            mine = np.flatnonzero(owner == index[obj.name])
            if len(mine) == 0:
                raise ArgumentError(argument="spheres", value=obj.name, expected="at least one sphere per geometry")
            c, r = centre[mine], radius[mine]  # a SphereModel's radii hold its margin
        sj += [obj.parentJoint] * len(r)
        sc.append(c)
        sr.append(r)
        starts.append(starts[-1] + len(r))
        mid = (c.min(axis=0) + c.max(axis=0)) / 2
        gj.append(obj.parentJoint)
        gc.append(mid)
        gr.append(float((np.linalg.norm(c - mid, axis=1) + r).max()) * (1 + 1e-12) + 1e-12)
    return {
        "sjoint": np.array(sj, dtype=np.int64),
        "scentre": np.concatenate(sc),
        "sradius": np.concatenate(sr),
        "gstart": np.array(starts, dtype=np.int64),
        "gjoint": np.array(gj, dtype=np.int64),
        "gcentre": np.array(gc),
        "gradius": np.array(gr),
    }


def _attached_spheres(scene: Scene, objs: list) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """{attached object: (centres [k x 3] in its joint's frame, radii [k])}: its shape's spheres
    (:func:`manip.collision.fit_shape`, holding its surface) placed as its GeometryObject is."""
    return {o.name: fit_shape(o.geometry, o.placement.homogeneous) for o in objs if o.name in scene.attached}


def _pairs(scene: Scene) -> dict[str, np.ndarray]:
    """The checked pairs of the scene's GeometryModel: (geometry, geometry) and (geometry, obstacle)."""
    n = len(robot_geometries(scene))
    self_pairs: list[tuple[int, int]] = []
    obs_pairs: list[tuple[int, int]] = []
    for p in scene.geometry_model.collisionPairs:
        a, b = sorted((p.first, p.second))
        (self_pairs if b < n else obs_pairs).append((a, b - n if b >= n else b))
    return {
        "self_pairs": np.array(self_pairs, dtype=np.int64).reshape(-1, 2),
        "obs_pairs": np.array(obs_pairs, dtype=np.int64).reshape(-1, 2),
    }


def _obstacles(scene: Scene) -> dict[str, np.ndarray]:
    """The obstacle part of the world: primitives in closed form, meshes as grids of spheres."""
    obs = list(scene.obstacles.values())
    objs = list(scene.geometry_model.geometryObjects)[len(robot_geometries(scene)) :]
    O = len(obs)
    okind, oR, op, osize = np.zeros(O, np.int64), np.zeros((O, 3, 3)), np.zeros((O, 3)), np.zeros((O, 3))
    sets: list[tuple[np.ndarray, np.ndarray]] = []
    for o, (ob, obj) in enumerate(zip(obs, objs)):
        okind[o], oR[o], op[o] = _OBSTACLE_KINDS[ob.kind], ob.T[:3, :3], ob.T[:3, 3]
        if ob.kind == "box":
            osize[o] = np.asarray(ob.size) / 2
        elif ob.kind in ("sphere", "cylinder", "capsule"):
            osize[o, 0] = ob.size[0]
            osize[o, 1] = ob.size[1] / 2 if len(ob.size) > 1 else 0.0
        elif ob.kind == "mesh":
            osize[o, 0] = len(sets)
            sets.append(fit_shape(obj.geometry, ob.T))
        elif ob.kind == "point_cloud" and ob.points is not None:  # the octree cells' circumscribed spheres
            osize[o, 0] = len(sets)
            sets.append(cloud_spheres(ob.points, *ob.size))
    grids = sphere_grids(sets)
    obox = np.tile([-np.inf, -np.inf, -np.inf, np.inf, np.inf, np.inf], (O, 1))  # a plane's
    for o, ob in enumerate(obs):
        if ob.kind in ("mesh", "point_cloud"):
            k = int(osize[o, 0])
            grow = grids["set_rmax"][k]
            obox[o] = np.concatenate([grids["set_lo"][k] - grow, grids["set_hi"][k] + grow])
        elif ob.kind != "plane":
            half = np.abs(oR[o]) @ osize[o] if ob.kind == "box" else np.abs(oR[o][:, 2]) * osize[o, 1] + osize[o, 0]
            obox[o] = np.concatenate([op[o] - half, op[o] + half])
    return {"okind": okind, "oR": oR, "op": op, "osize": osize, "obox": obox, **grids}


def sphere_grids(sets: list[tuple[np.ndarray, np.ndarray]]) -> dict[str, np.ndarray]:
    """The grid arrays of the kernel's world for sets of spheres [(centres [k x 3], radii [k]), ...]:
    each set on a uniform grid of about two cells per sphere (at most 2^22 cells)."""
    K = len(sets)
    out: dict[str, Any] = {
        "set_origin": np.zeros((K, 3)),
        "set_cell": np.ones(K),
        "set_dims": np.ones((K, 3), np.int64),
        "set_coff": np.zeros(K, np.int64),
        "set_rmax": np.zeros(K),
        "set_lo": np.zeros((K, 3)),
        "set_hi": np.zeros((K, 3)),
    }
    cstarts, items_c, items_r, n_items, n_cells = [], [], [], 0, 0
    for k, (c, r) in enumerate(sets):
        lo, hi = c.min(axis=0), c.max(axis=0)
        span = np.maximum(hi - lo, 1e-6)
        h = max(float(np.prod(span) / (2 * len(c))) ** (1 / 3), float(span.max()) / 256, 1e-4)
        dims = np.floor(span / h).astype(np.int64) + 1
        cell = np.minimum(np.floor((c - lo) / h).astype(np.int64), dims - 1)
        flat = (cell[:, 0] * dims[1] + cell[:, 1]) * dims[2] + cell[:, 2]
        order = np.argsort(flat, kind="stable")
        counts = np.bincount(flat, minlength=int(dims.prod()))
        cstarts.append(n_items + np.concatenate([[0], np.cumsum(counts)]))
        items_c.append(c[order])
        items_r.append(r[order])
        out["set_origin"][k], out["set_cell"][k], out["set_dims"][k] = lo, h, dims
        out["set_coff"][k], out["set_rmax"][k], out["set_lo"][k], out["set_hi"][k] = n_cells, r.max(), lo, hi
        n_items += len(c)
        n_cells += len(cstarts[-1])
    out["cstart"] = np.concatenate(cstarts).astype(np.int64) if cstarts else np.zeros(1, np.int64)
    out["items_c"] = np.concatenate(items_c) if items_c else np.zeros((0, 3))
    out["items_r"] = np.concatenate(items_r) if items_r else np.zeros(0)
    return out


def _writable(a: np.ndarray) -> np.ndarray:
    """``a``, or a copy of it where it is read-only (a frozen result's rows, ``setflags(write=False)``):
    numba compiles a read-only array argument as a type of its own, so each kernel a read-only array
    reaches would be compiled a second time (the edge check's five functions: 6 s of CPU)."""
    return a if a.flags.writeable else a.copy()


__all__ = [
    "SphereChecker",
    "build_world",
    "call_compiled",
    "world_key",
    "world_with",
    "joint_chain",
    "lever_arms",
    "robot_geometries",
    "sphere_grids",
    "SLACK",
    "DEFAULT_DELTA",
]
