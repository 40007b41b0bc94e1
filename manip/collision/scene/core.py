"""Scene: a robot's collision geometry and the obstacles around it, and the queries a planner needs.

The robot's geometry comes from its URDF ``<collision>`` elements through Pinocchio's GeometryModel
(coal underneath; a robot built from a DH table gets the cylinders of :func:`manip.urdf.from_dh`).
Obstacles are fixed in the world frame (the robot's base frame unless the model says otherwise).
Which pairs are checked is decided once, by the rules of :mod:`manip.collision.pairs`; ``pairs``
lists every pair with the rule that kept or removed it.

Joint-space segments are checked at ``resolution`` [rad or m]: consecutive checked configurations
differ by at most that much in every joint (course notes, chapter 7: via points "could be obstacles
and that requires obstacle avoidance planning").
"""

from __future__ import annotations

import hashlib
import math
import warnings
import weakref
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..._util import checks as _checks
from ..._util.deprecation import renamed_keywords
from ..._util.types import ArrayLike, PathLike, PoseLike
from ...distributed import built
from ...errors import ArgumentError, CollisionCoverageWarning, RobotError, SceneError, SizeLimitError
from ...limits import MAX_OBSTACLES
from ...robot.robot import RobotSpec
from ...urdf.geometry import build_geometry
from .. import attached as _attached
from .. import obstacles as shapes
from .. import pairs as _pairs
from ..assemble import Built, assemble, broadphase, obstacle_object
from ..attached import Attached
from ..obstacles import Obstacle
from ..pairs import PairInfo
from ..pointcloud import digest, read_points
from .geometry import FIXED_OVERLAP, body_name, check_robot_geometry, fixed_boxes, obstacle_rule, self_pair_rules
from .queries import DEFAULT_RESOLUTION, Distance, PathHit, bisection_order, check_resolution, segment_steps

if TYPE_CHECKING:
    from ...robot.robot import Robot
    from ..fast import SphereChecker

_F64, _isfinite, _fsum, _collide = np.dtype(np.float64), math.isfinite, math.fsum, pin.computeCollisions
# pin.computeCollisions(model, data, broadphase_manager, q, stop_at_first) is the call beneath the yes/no queries


class Scene:
    """A robot's collision geometry, obstacles, and collision / distance / path queries.

    Args:
        robot: a :class:`~manip.robot.Robot` with a URDF (``<collision>`` elements).
        srdf: ``"auto"`` (the robot's own SRDF, ``robot.srdf``), a path, or None (no SRDF rule).
        resolution: default joint-space step of the path queries [rad or m], at most
            :data:`~manip.limits.MAX_RESOLUTION` (0.1).
        margin: security margin [m]: geometries closer than this count as colliding.
        samples: random configurations for the "always in collision" rule (0: rule off).
        seed: their seed.

    Example:
        >>> from manip import Robot
        >>> scene = Scene(Robot.load("planar2"))
        >>> scene.add_box("wall", [0.2, 2.0, 0.2], [[1, 0, 0, 1.5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        Obstacle('wall', box, size=(0.2, 2.0, 0.2), xyz=[1.5, 0.0, 0.0])
        >>> scene.in_collision([0.0, 0.0]), scene.in_collision([1.5, 0.0])
        (True, False)
        >>> scene.collisions([0.0, 0.0])
        [('link2', 'wall')]
    """

    def __init__(
        self,
        robot: Robot,
        srdf: str | None = "auto",
        resolution: float = DEFAULT_RESOLUTION,
        margin: float = 0.0,
        samples: int = 1000,
        seed: int = 0,
    ):
        if robot.urdf is None:
            raise RobotError(
                f"{robot.name}: a collision scene needs the robot's URDF (Robot.load/from_urdf/from_dh)",
                robot=robot.name,
            )
        self.robot = robot
        self._model = robot.model
        self._shape = (robot.model.nq,)
        self.resolution = check_resolution(resolution)
        self.margin = _checks.scalar(margin, "margin")
        if self.margin < 0:
            raise ArgumentError(argument="margin", value=self.margin, expected="a distance >= 0 [m]")
        samples = _checks.integer(samples, "samples", 0, 100_000)
        seed = _checks.seed(seed, generator=False)  # kept in the scene's spec: a number, not a Generator
        # every <collision> element becomes an object, its meshes inside the allowed folders, or URDFError
        geom = build_geometry(
            self._model, robot.urdf, "collision", getattr(robot, "urdf_dir", None), robot.package_dirs, robot.name
        )
        if geom.ngeoms == 0:
            raise RobotError(
                f"{robot.name}: its URDF has no <collision> elements, so there is nothing to check", robot=robot.name
            )
        self._robot_geom = geom
        # a DH robot's link{i}_root and link{i} are one rigid link (link i of the table): named link{i}
        self._bodies = [
            body_name(self._model.frames[o.parentFrame].name, robot.table is not None) for o in geom.geometryObjects
        ]
        self._robot_names = frozenset(o.name for o in geom.geometryObjects)
        self._body_set = frozenset(self._bodies)
        self._frame_names = frozenset(robot.frame_names)
        self._missing, self._fixed = check_robot_geometry(robot, geom, self._bodies)
        self._boxes = fixed_boxes(self._fixed, geom)  # the broadphase of obstacle_rule
        path = robot.srdf if srdf == "auto" else srdf
        self.srdf = None if path is None else str(path)
        disabled = _pairs.read_srdf(self.srdf) if self.srdf else {}
        self._samples, self._seed = int(samples), seed
        self._self_rules = self_pair_rules(robot, geom, self._bodies, disabled, int(samples), seed)
        self._obstacles: dict[str, Obstacle] = {}
        self._shapes: dict[str, tuple[Any, dict[int, str]]] = {}  # obstacle: (GeometryObject, {fixed geometry: rule})
        self._attached: dict[str, Attached] = {}
        self._held: dict[str, Any] = {}  # attached object: its GeometryObject
        self._entries: dict[tuple[str, str], bool] = {}  # the user's (a, b): allowed
        self._b: Built | None = None  # assembled when a query needs it (manip.collision.assemble)
        self._sphere: SphereChecker | None = None  # sphere_checker()'s
        #: collision checks (configurations) this scene's queries have made: read it before and after a call
        self.checks = 0

    @property
    def links_without_geometry(self) -> tuple[str, ...]:
        """The robot's links that carry no collision geometry, in model order: the scene never checks
        them (a link with mass among them warns, :class:`~manip.errors.CollisionCoverageWarning`, when
        the scene is built). A DH robot's ``link{i}_root`` counts as ``link{i}``."""
        return self._missing

    def spec(self) -> SceneSpec:
        """A :class:`SceneSpec` that rebuilds this scene in another process (a Dask worker): the robot's
        spec, the options, the obstacles (a mesh obstacle's file must exist there too), the attached
        objects and the :meth:`allow` / :meth:`disallow` entries."""
        return SceneSpec(
            self.robot.spec(),
            self.srdf,
            self.resolution,
            self.margin,
            self._samples,
            self._seed,
            tuple(self._obstacles.values()),
            tuple(self._attached.values()),
            tuple((a, b, v) for (a, b), v in self._entries.items()),
        )

    # ---------------------------------------------------------------- obstacles

    @property
    def obstacles(self) -> Mapping[str, Obstacle]:
        """{name: Obstacle}, read-only, in the order they were added."""
        return MappingProxyType(self._obstacles)

    def add_box(self, name: str, size: ArrayLike, T: PoseLike | None = None) -> Obstacle:
        """A box of full side lengths ``size`` [3, m], centred at ``T`` [4x4 or pin.SE3, world]."""
        return self._add(shapes.make(name, "box", size, _eye(T)))

    def add_sphere(self, name: str, radius: float, T: PoseLike | None = None) -> Obstacle:
        """A sphere of ``radius`` [m] centred at ``T``'s origin."""
        return self._add(shapes.make(name, "sphere", [radius], _eye(T)))

    def add_cylinder(self, name: str, radius: float, length: float, T: PoseLike | None = None) -> Obstacle:
        """A cylinder along ``T``'s z axis, centred on its origin [m]."""
        return self._add(shapes.make(name, "cylinder", [radius, length], _eye(T)))

    def add_capsule(self, name: str, radius: float, length: float, T: PoseLike | None = None) -> Obstacle:
        """A capsule along ``T``'s z axis: a cylinder of ``length`` capped by two half-spheres [m]."""
        return self._add(shapes.make(name, "capsule", [radius, length], _eye(T)))

    def add_plane(self, name: str, normal: ArrayLike = (0.0, 0.0, 1.0), offset: float = 0.0) -> Obstacle:
        """The plane {x : n . x = offset} [m, world], n = ``normal`` normalised; the half-space below it
        (n . x < offset) is solid: a table top, a wall, the floor. Its pose's z axis is n."""
        return self._add(shapes.make(name, "plane", None, shapes.plane_pose(normal, offset, name)))

    def add_mesh(
        self, name: str, path: PathLike, T: PoseLike | None = None, scale: ArrayLike | float = 1.0
    ) -> Obstacle:
        """A mesh file (STL, OBJ, DAE, ... as coal reads them), scaled by ``scale`` (a number or 3), its own frame at
        ``T`` [4x4 or pin.SE3, world: T_world_mesh; the file's units are taken as m]."""
        return self._add(shapes.make(name, "mesh", None, _eye(T), path=path, scale=scale))

    def add_point_cloud(
        self,
        name: str,
        points: ArrayLike | PathLike,
        radius: float | None = None,
        resolution: float | None = None,
        T: PoseLike | None = None,
    ) -> Obstacle:
        """A point cloud: ``points`` [N x 3, m] (or a ``.npy`` / ``.ply`` / ``.pcd`` file), given in the
        frame ``T`` (default the world), each inflated by ``radius`` [m] (default: the resolution) and
        checked on an octree of ``resolution`` [m] cells (default: the radius, or 1 cm); the guarantees
        are :mod:`manip.collision.pointcloud`'s. 100,000 points of a scan take about 0.1-0.2 s; the yes/no
        queries on the octree take ~100 us, :meth:`distance` (coal's octree distance) up to a second."""
        P: Any = read_points(points) if isinstance(points, (str, Path)) else points
        size: Any = None if radius is None and resolution is None else (radius, resolution)
        return self._add(shapes.make(name, "point_cloud", size, _eye(T), points=P))

    def add(self, obstacle: Obstacle) -> Obstacle:
        """Add an :class:`Obstacle` (e.g. one of another scene's)."""
        if not isinstance(obstacle, Obstacle):
            raise SceneError(None, "obstacle", type(obstacle).__name__, "expected an Obstacle")
        return self._add(
            shapes.make(
                obstacle.name,
                obstacle.kind,
                obstacle.size or None,
                obstacle.T,
                path=obstacle.path,
                scale=obstacle.scale,
                points=obstacle.points,
            )
        )

    def remove(self, name: str) -> None:
        """Remove the obstacle ``name`` (and the :meth:`allow` / :meth:`disallow` entries naming it)."""
        if name not in self._obstacles:
            raise SceneError(name, "name", name, f"no such obstacle; known: {', '.join(self._obstacles) or 'none'}")
        del self._obstacles[name], self._shapes[name]
        self._forget(name)

    def _add(self, ob: Obstacle) -> Obstacle:
        """Validate and record ``ob`` (its coal geometry and GeometryObject built now: a bad mesh changes
        nothing); the GeometryModel is assembled by the next query, so that N obstacles cost N, not N^2.
        Nothing here grows with the scene: adding 2,000 obstacles takes ~50 us each."""
        if len(self._obstacles) >= MAX_OBSTACLES:
            raise SizeLimitError(
                "obstacles", len(self._obstacles) + 1, f"expected at most {MAX_OBSTACLES} obstacles in one scene"
            )
        self._check_new_name(ob.name, "obstacle")
        shape = shapes.geometry(ob)
        box = shapes.world_box(ob) if self._fixed else None
        fixed = {
            i: r
            for i in self._fixed
            if (r := obstacle_rule(i, self._fixed, self._robot_geom, ob, shape, self._boxes, box)) != _pairs.CHECKED
        }
        obj = obstacle_object(ob.name, ob.T, shape)
        self._obstacles[ob.name], self._shapes[ob.name] = ob, (obj, fixed)
        self._b = None
        hit = [self._bodies[i] for i, r in fixed.items() if r == FIXED_OVERLAP]
        # a plane is a half-space: a table's plane always holds the pedestal of an arm on the floor beside
        # it (the force demo's); pairs still names the pair and its rule
        if hit and ob.kind != "plane":
            warnings.warn(
                f"obstacle {ob.name!r} overlaps {', '.join(repr(b) for b in dict.fromkeys(hit))}, fixed to the world: "
                f"that contact is never reported (pairs rule {FIXED_OVERLAP!r})",
                CollisionCoverageWarning,
                stacklevel=3,
            )
        return ob

    def _check_new_name(self, name: str, what: str) -> None:
        """SceneError unless ``name`` is free: no obstacle, attached object, link, frame or geometry has it."""
        if name in self._obstacles:
            raise SceneError(name, "name", name, f"an obstacle of that name is already in the scene (a new {what})")
        if name in self._attached:
            raise SceneError(name, "name", name, f"an attached object of that name is in the scene (a new {what})")
        if name in self._frame_names or name in self._robot_names or name in self._body_set:
            raise SceneError(name, "name", name, "the name of one of the robot's links, frames or geometries")

    def _forget(self, name: str) -> None:
        """Drop the user's entries naming ``name`` (removed from the scene); the scene changed."""
        self._entries = {k: v for k, v in self._entries.items() if name not in k}
        self._b = None

    # ---------------------------------------------------------------- attached objects

    @property
    def attached(self) -> Mapping[str, Attached]:
        """{name: :class:`~manip.collision.attached.Attached`}, read-only, in the order they were attached."""
        return MappingProxyType(self._attached)

    def attach(
        self,
        name: str,
        link: str,
        shape_or_obstacle: Obstacle | str | Any,
        T_link_object: PoseLike | None = None,
        touch_links: Iterable[str] = (),
        q: ArrayLike | None = None,
    ) -> Attached:
        """Attach an object to the robot's frame ``link``: from then on it moves with that link in every
        query (collisions, distances, paths, the sphere checker, planning and its certification, the
        viewer), checked against every obstacle and the robot's other links (module doc of
        :mod:`manip.collision.attached`); ``link`` and the ``touch_links`` may touch it.

        Args:
            name: the object's name (unique among obstacles, attached objects and the robot's names).
            shape_or_obstacle: an :class:`Obstacle` (e.g. ``scene.obstacles["part"]``), the name of one of
                the scene's obstacles (it leaves the world: the robot holds it now), or a coal Box,
                Sphere, Cylinder or Capsule.
            T_link_object: the object's pose in the link's frame [4x4 or pin.SE3]. Default: with ``q``,
                where the obstacle is now, seen from the link at q [nq] (a grasp keeps the part in
                place); without ``q``, the link's origin.
            touch_links: links allowed to touch the object besides ``link`` (the fingers).

        Example:
            >>> import coal
            >>> from manip import Robot
            >>> scene = Scene(Robot.load("planar2"), samples=0)
            >>> T = [[1, 0, 0, 0.3], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
            >>> scene.attach("rod", "link2", coal.Capsule(0.02, 0.3), T)
            Attached('rod' on 'link2', capsule, size=(0.02, 0.3))
        """
        if not isinstance(name, str) or _checks.name_problem(name) is not None:
            raise SceneError(None, "name", name, _checks.name_problem(name) or "expected a name")
        key = shape_or_obstacle if isinstance(shape_or_obstacle, str) else None  # a world obstacle's name
        if key is not None and key not in self._obstacles:
            known = ", ".join(self._obstacles) or "none"
            raise SceneError(name, "shape_or_obstacle", key, f"no such obstacle; known: {known}")
        if key != name:
            self._check_new_name(name, "attached object")
        ob: Obstacle
        if key is not None:
            ob = self._obstacles[key]
        elif isinstance(shape_or_obstacle, Obstacle):
            ob = shape_or_obstacle
        else:
            ob = _attached.shape_obstacle(name, shape_or_obstacle, np.eye(4))
        T = self._link_object(name, link, ob, T_link_object, q)
        at = _attached.make(self.robot, name, link, ob, T, touch_links)
        obj = _attached.geometry_object(self.robot, at, shapes.geometry(at.obstacle))
        if key is not None:
            del self._obstacles[key], self._shapes[key]
        self._attached[name], self._held[name] = at, obj
        self._b = None
        return at

    def _link_object(self, name: str, link: str, ob: Obstacle, T: PoseLike | None, q) -> np.ndarray:
        """T_link_object as :meth:`attach` takes it (given; kept in place at q; the link's origin)."""
        if T is not None:
            if q is not None:
                raise SceneError(name, "q", "given", "give either T_link_object or q, not both")
            return shapes.rigid(T, name)
        if q is None:
            return np.eye(4)
        if not isinstance(link, str) or link not in self.robot.frame_names:
            return np.eye(4)  # attached.make names the bad link
        return np.linalg.inv(_attached.link_pose(self.robot, link, self._q(q))) @ np.array(ob.T)

    def detach(self, name: str, T_world: PoseLike | None = None, q: ArrayLike | None = None) -> Obstacle | None:
        """Let go of the attached object ``name``: with ``T_world`` [4x4, world] it stays in the world as
        an obstacle there, with ``q`` [nq] where the link holds it at q (``attached_pose(name, q)``);
        with neither it is removed (with the :meth:`allow` entries naming it). Returns the new obstacle or None."""
        if name not in self._attached:
            raise SceneError(
                name, "name", name, f"no such attached object; known: {', '.join(self._attached) or 'none'}"
            )
        if T_world is not None and q is not None:
            raise SceneError(name, "q", "given", "give either T_world or q, not both")
        T = self.attached_pose(name, q) if q is not None else T_world
        at = self._attached[name]
        ob = at.obstacle
        placed = None if T is None else shapes.make(name, ob.kind, ob.size or None, T, path=ob.path, scale=ob.scale)
        del self._attached[name], self._held[name]
        if placed is None:
            self._forget(name)
            return None
        self._b = None
        return self._add(placed)

    def attached_pose(self, name: str, q: ArrayLike) -> np.ndarray:
        """[4x4] T_world_object of the attached object ``name`` at q [nq]: T_world_link(q) T_link_object."""
        if name not in self._attached:
            raise SceneError(
                name, "name", name, f"no such attached object; known: {', '.join(self._attached) or 'none'}"
            )
        at = self._attached[name]
        return _attached.link_pose(self.robot, at.link, self._q(q)) @ np.array(at.T_link_object)

    # ---------------------------------------------------------------- the allowed-collision matrix

    def allow(self, a: str, b: str) -> None:
        """Never check the pairs between ``a`` and ``b``: each a link of the robot (all its geometries),
        one of its geometry names, an obstacle or an attached object (``a == b``: the pairs within it).
        Rule ``allowed by the user`` in :attr:`pairs`; overrides the automatic rules; kept by
        :meth:`spec` and the scene file (``allow:``). A :meth:`disallow` entry on the same pair wins."""
        self._entry(a, b, True)

    def disallow(self, a: str, b: str) -> None:
        """Always check the pairs between ``a`` and ``b`` (names as :meth:`allow` takes them), whatever the
        automatic rules say (adjacent links, the SRDF, a touch link, ...): rule ``disallowed by the user``.
        It replaces an :meth:`allow` entry of the same two names and wins over any other."""
        self._entry(a, b, False)

    def _entry(self, a: str, b: str, allowed: bool) -> None:
        for field, v in (("a", a), ("b", b)):
            if not isinstance(v, str) or not self._known(v):
                bare = " (a link without collision geometry)" if v in self._missing else ""
                raise SceneError(
                    None, field, v, f"not a link, geometry, obstacle or attached object of the scene{bare}"
                )
        key = (a, b) if a <= b else (b, a)
        self._entries[key] = allowed
        self._b = None

    def _known(self, name: str) -> bool:
        """Whether ``name`` is a link with geometry, a geometry, an obstacle or an attached object of the
        scene (a key of the assembled scene's index), without assembling it."""
        return name in self._obstacles or name in self._attached or name in self._robot_names or name in self._body_set

    @property
    def allowed(self) -> tuple[tuple[str, str], ...]:
        """The :meth:`allow` entries (a, b), names sorted in each."""
        return tuple(k for k, v in self._entries.items() if v)

    @property
    def disallowed(self) -> tuple[tuple[str, str], ...]:
        """The :meth:`disallow` entries (a, b), names sorted in each."""
        return tuple(k for k, v in self._entries.items() if not v)

    def _built(self) -> Built:
        """The assembled scene (:mod:`manip.collision.assemble`), assembled again after any change."""
        if self._b is None:
            self._b = assemble(
                self._model,
                self._robot_geom,
                self._bodies,
                self._self_rules,
                [(at, self._held[name]) for name, at in self._attached.items()],
                [(ob, *self._shapes[name]) for name, ob in self._obstacles.items()],
                self._entries,
                self.margin,
            )
        return self._b

    # ---------------------------------------------------------------- reading the scene

    @property
    def geometry_model(self) -> pin.GeometryModel:
        """The Pinocchio GeometryModel the queries use (the robot's geometries first, then the attached
        objects, then the obstacles)."""
        return self._built().geom

    @property
    def n_robot_geometries(self) -> int:
        """How many of :attr:`geometry_model`'s geometries are the robot's own (the first ones)."""
        return self._robot_geom.ngeoms

    @property
    def pairs(self) -> list[PairInfo]:
        """Every pair of geometries (robot-robot, attached-robot, attached-obstacle, robot-obstacle),
        checked or not, with the rule that decided (:mod:`manip.collision.pairs`). A property, as
        :attr:`n_checked_pairs` (both are views of the scene's state, like :attr:`obstacles`);
        ``scene.pairs``, its old spelling, still works for one release with a DeprecationWarning."""
        b = self._built()
        n, bo = b.names, b.bodies
        return _pairs.PairList(
            PairInfo(n[i], n[j], bo[i], bo[j], rule in _pairs.CHECKED_RULES, rule) for i, j, rule in b.info
        )

    def sphere_checker(self) -> SphereChecker:
        """The scene's :class:`~manip.collision.fast.SphereChecker` (compiled, conservative: free on
        its spheres implies free here), built on first use and again after an obstacle is added or
        removed. RobotError if the sphere checker cannot express the robot's joints."""
        from ..fast import SphereChecker  # here on purpose: fast imports spheres, which imports this module

        if self._sphere is None or self._sphere.geometry_model is not self._built().geom:
            self._sphere = SphereChecker(self)
        return self._sphere

    @property
    def n_checked_pairs(self) -> int:
        """How many pairs the queries check (those of :attr:`pairs` with ``checked``)."""
        return len(self._built().checked)

    def __repr__(self) -> str:
        held = f"{len(self._attached)} attached, " if self._attached else ""
        return (
            f"Scene({self.robot.name!r}: {self._robot_geom.ngeoms} robot geometries, {held}{len(self._obstacles)} "
            f"obstacles, {self.n_checked_pairs} pairs checked)"
        )

    # ---------------------------------------------------------------- queries

    def _q(self, q, name="q") -> np.ndarray:
        return _checks.array(q, (self._model.nq,), name)

    def in_collision(self, q: ArrayLike) -> bool:
        """True if any checked pair collides at q [nq] (stops at the first hit)."""
        self.checks += 1
        # fast path: a float ndarray of the right shape whose sum is finite (no NaN, no inf) goes straight in
        try:
            fast = type(q) is np.ndarray and q.shape == self._shape and q.dtype == _F64 and _isfinite(_fsum(q.tolist()))
        except OverflowError:  # finite values whose sum overflows (1e308 twice): validated below
            fast = False
        if not fast:
            q = self._q(q)
        b = self._b if self._b is not None else self._built()
        return _collide(self._model, b.bp_data, b.bp, q, True)

    def clearance_check(self, clearance: float, pairs: ArrayLike | None = None) -> Callable[[np.ndarray], bool]:
        """A yes/no query like :meth:`in_collision` that also counts as colliding every checked pair
        closer than ``clearance`` [m, >= 0] beyond the scene's margin: ``f(q)`` [q: float64, nq] -> bool,
        each call counted in :attr:`checks`. ``pairs``: indices into ``geometry_model.collisionPairs``
        to check (default: all the checked pairs). Built for the scene as it is now (add or remove an
        obstacle: build another); the collision requests are the scene's own, only their security
        margin grows. :mod:`manip.planning.certify` certifies a trajectory with it."""
        c = _checks.scalar(clearance, "clearance")
        if not c >= 0:
            raise ArgumentError(argument="clearance", value=c, expected="a distance >= 0 [m]")
        model, b = self._model, self._built()
        geom = b.geom
        gdata, data = pin.GeometryData(geom), model.createData()  # in place: createData copies it
        _pairs.configure(gdata, self.margin + c)  # the scene's own requests, the margin grown by c
        if pairs is not None:
            keep = set(np.asarray(pairs, dtype=int).tolist())
            for k in range(len(geom.collisionPairs)):
                if k not in keep:
                    gdata.deactivateCollisionPair(k)
        manager = broadphase(model, geom, gdata)
        me = weakref.ref(self)  # a checker kept by a cache does not keep its scene alive

        def collides(q: np.ndarray, _refs=(geom, gdata)) -> bool:  # _refs: the manager refers to both
            scene = me()
            if scene is not None:
                scene.checks += 1
            return _collide(model, data, manager, q, True)

        return collides

    def in_collision_batch(self, Q: ArrayLike) -> np.ndarray:
        """[N] bool: :meth:`in_collision` of each row of Q [N x nq]."""
        Q = _checks.array(Q, (-1, self._model.nq), "Q")
        self.checks += len(Q)
        b = self._built()
        m, d, bp = self._model, b.bp_data, b.bp
        return np.fromiter((_collide(m, d, bp, q, True) for q in Q), dtype=bool, count=len(Q))

    def collisions(self, q: ArrayLike) -> list[tuple[str, str]]:
        """Every colliding (body, body) pair at q (links by name, obstacles by name), without repeats."""
        q = self._q(q)
        b = self._built()
        data, gdata = b.detail(self._model, self.margin)
        pin.computeCollisions(self._model, data, b.geom, gdata, q, False)
        out = []
        for (i, j), r in zip(b.checked, gdata.collisionResults):
            if r.isCollision():
                pair = (b.bodies[i], b.bodies[j])
                if pair not in out:
                    out.append(pair)
        return out

    def distance(self, q: ArrayLike) -> Distance:
        """The minimum distance over the checked pairs at q, its pair and witness points (world)."""
        q = self._q(q)
        b = self._built()
        data, gdata = b.detail(self._model, self.margin)
        k = pin.computeDistances(self._model, data, b.geom, gdata, q)
        i, j = b.checked[k]
        r = gdata.distanceResults[k]
        return Distance(
            float(r.min_distance),
            b.bodies[i],
            b.bodies[j],
            b.names[i],
            b.names[j],
            np.array(r.getNearestPoint1()),
            np.array(r.getNearestPoint2()),
        )

    @renamed_keywords(q0="start", q1="goal")
    def path_free(self, start: ArrayLike, goal: ArrayLike, resolution: float | None = None) -> bool:
        """True if the straight joint-space segment start -> goal [nq each] is collision-free at
        ``resolution`` [rad or m; default the scene's]: both ends and every configuration between, at
        most ``resolution`` apart in each joint. (``q0=``, ``q1=`` are the deprecated keywords.)"""
        path = np.stack([self._q(start, "start"), self._q(goal, "goal")])
        return self._scan(path, self._resolution(resolution)) is None

    def first_collision(self, path: ArrayLike, resolution: float | None = None) -> PathHit | None:
        """The first colliding configuration along the joint-space polyline ``path`` [k x nq] (each
        segment straight in joint space, checked as :meth:`path_free` does), or None if it is free."""
        P = _checks.array(path, (-1, self._model.nq), "path")
        if len(P) == 0:
            raise _checks.ShapeError("path", f"shape (N, {self._model.nq}) with N >= 1", "0 waypoints", P)
        found = self._scan(P, self._resolution(resolution))
        if found is None:
            return None
        k, n = found
        return self._hit(0, 0.0, P[0]) if k < 0 else self._first_on_segment(k, n, P)

    def _resolution(self, resolution) -> float:
        return self.resolution if resolution is None else check_resolution(resolution)

    def _scan(self, P: np.ndarray, res: float):
        """None if the polyline P is free; else (segment, steps) of the first colliding segment, or
        (-1, 0) when P[0] collides. Each segment's far end is checked first (a blocked goal is found at
        once), then its inside, coarse to fine (a collision is found after few checks)."""
        counts = segment_steps(P, res)
        b = self._built()
        m, d, bp = self._model, b.bp_data, b.bp
        self.checks += 1
        if _collide(m, d, bp, P[0], True):
            return -1, 0
        done = 0
        try:
            for k, n in enumerate(counts.tolist()):
                a, dq = P[k], P[k + 1] - P[k]
                for s in bisection_order(n):
                    done += 1
                    if _collide(m, d, bp, a + s * dq, True):
                        return k, n
        finally:
            self.checks += done
        return None

    def _first_on_segment(self, k: int, n: int, P: np.ndarray) -> PathHit:
        """The first colliding step of segment k, in order (a hit is known to exist on it)."""
        b = self._built()
        m, d, bp = self._model, b.bp_data, b.bp
        for i in range(1, n + 1):
            q = P[k] + (i / n) * (P[k + 1] - P[k])
            if _collide(m, d, bp, q, True):
                return self._hit(k, i / n, q)
        raise AssertionError("unreachable: segment k was found colliding")  # pragma: no cover

    def _hit(self, k: int, s: float, q: np.ndarray) -> PathHit:
        return PathHit(k, float(s), q.copy(), self.collisions(q))


def _eye(T):
    return np.eye(4) if T is None else T


@dataclass(frozen=True)
class SceneSpec:
    """What rebuilds a :class:`Scene` elsewhere; :meth:`build` keeps one Scene per content in a process."""

    robot: RobotSpec
    srdf: str | None
    resolution: float
    margin: float
    samples: int
    seed: int
    obstacles: tuple[Obstacle, ...]
    attached: tuple[Attached, ...] = ()
    entries: tuple[tuple[str, str, bool], ...] = ()  # (a, b, allowed)

    @property
    def key(self) -> str:
        obs = [
            (o.name, o.kind, o.size, np.asarray(o.T).tolist(), o.path, o.scale)
            + (() if o.points is None else (digest(o.points, *o.size),))
            for o in self.obstacles
        ]
        held = [
            (a.name, a.link, a.touch_links, a.obstacle.kind, a.obstacle.size, a.obstacle.path) for a in self.attached
        ]
        poses = [np.asarray(a.T_link_object).tolist() for a in self.attached]
        options = (self.robot.key, self.srdf, self.resolution, self.margin, self.samples, self.seed)
        text = repr((*options, obs, held, poses, self.entries))
        return hashlib.sha256(text.encode()).hexdigest()

    def build(self) -> Scene:
        """The Scene of this spec, built once per thread (:func:`manip.distributed.built`, the cache
        its robot's spec uses too: the scene's robot is the one ``self.robot.build()`` returns)."""
        return built(self.key, self._construct)

    def _construct(self) -> Scene:
        scene = Scene(
            self.robot.build(),
            srdf=self.srdf,
            resolution=self.resolution,
            margin=self.margin,
            samples=self.samples,
            seed=self.seed,
        )
        for ob in self.obstacles:
            scene.add(ob)
        for at in self.attached:
            scene.attach(at.name, at.link, at.obstacle, at.T_link_object, at.touch_links)
        for a, b, allowed in self.entries:
            (scene.allow if allowed else scene.disallow)(a, b)
        return scene


__all__ = ["Scene", "SceneSpec"]
