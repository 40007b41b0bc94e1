"""Obstacles: their value type, validation, and their coal geometry (private to the collision package).

An :class:`Obstacle` is immutable (its pose is a read-only array). Sizes are full lengths [m]: a box
``size = (x, y, z)`` is centred on its pose's origin; a cylinder or a capsule of ``length`` runs along
its pose's z axis, centred on the origin (a capsule's length is that of its cylinder part, without
the two half-spheres, as in coal); a mesh is read by coal's loader (STL, OBJ, DAE, ...) and scaled;
a plane is the half-space below the x-y plane of its pose (solid where z < 0 in the pose's axes;
coal's Halfspace), without a size; a point cloud (``point_cloud``) is its points [N x 3, world] inflated
by a radius, checked on an octree of cells of its resolution (:mod:`manip.collision.pointcloud`).
Sizes run from :data:`MIN_SIZE` to :data:`MAX_SIZE`, positions within :data:`MAX_SIZE` of the origin,
a mesh's scale in :data:`SCALE_RANGE` (and the scaled mesh within the same sizes): anything else
(1e308, 1e-300, NaN) is a SceneError naming the obstacle and the field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import coal
import numpy as np

from .._util import checks as _checks
from .._util.types import ArrayLike, PathLike, PoseLike
from ..errors import ArgumentError, SceneError, ShapeError
from ..urdf.read import capture_stderr
from . import pointcloud as _cloud

KINDS = ("box", "sphere", "cylinder", "capsule", "mesh", "plane", "point_cloud")
MAX_SIZE = 1e3  # [m]: an obstacle larger than a kilometre, or farther than that from the origin, is a unit mistake
MIN_SIZE = 1e-6  # [m]: a size (or a scaled mesh) below a micrometre is a unit mistake, and coal's tolerances are larger
SCALE_RANGE = (1e-6, 1e6)  # a mesh's scale per axis
MAX_MESH_BYTES = 256 << 20  # a mesh file read for an obstacle


@dataclass(frozen=True)
@_checks.read_only_arrays
class Obstacle:
    """One obstacle of a :class:`~manip.collision.Scene`.

    Attributes:
        name: its unique name.  kind: one of ``box, sphere, cylinder, capsule, mesh, plane, point_cloud``.
        size: box (x, y, z); sphere (radius,); cylinder and capsule (radius, length) [m]; () for a
            mesh or a plane (a plane's outward normal is T's z axis, its surface through T's origin);
            a point cloud's (radius, resolution) [m].
        T: ``T_world_obstacle`` [4x4], read-only (the identity for a point cloud).
        path: the mesh file (meshes only).  scale: the mesh's scale per axis (meshes only).
        points: a point cloud's points [N x 3, m, world], read-only (point clouds only).
    """

    name: str
    kind: str
    size: tuple[float, ...]
    T: np.ndarray
    path: str | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    points: np.ndarray | None = None

    def __repr__(self) -> str:
        if self.points is not None:
            return f"Obstacle({self.name!r}, {self.kind}, {len(self.points)} points, radius={self.size[0]:g})"
        extra = f", path={self.path!r}" if self.path else ""
        return f"Obstacle({self.name!r}, {self.kind}, size={self.size}, xyz={self.T[:3, 3].round(4).tolist()}{extra})"


def make(
    name: str,
    kind: str,
    size: ArrayLike | None,
    T: PoseLike,
    path: PathLike | None = None,
    scale: ArrayLike | float = 1.0,
    points: ArrayLike | None = None,
) -> Obstacle:
    """A validated :class:`Obstacle` (raises SceneError naming the obstacle and the field; for a point
    cloud's ``points``, ShapeError or SizeLimitError as :func:`manip.collision.pointcloud.check_points`)."""
    fast = _fast(name, kind, size, T)  # the common case (a primitive, a float 4x4): no Python per field
    if fast is not None:
        return fast
    problem = _checks.name_problem(name)  # the one rule for names: obstacle names reach the pages
    if problem is not None:
        raise SceneError(None, "name", name, problem)
    if kind not in KINDS:
        raise SceneError(name, "kind", kind, f"expected one of {', '.join(KINDS)}")
    pose = rigid(T, name)
    if float(np.abs(pose[:3, 3]).max()) > MAX_SIZE:
        raise SceneError(
            name,
            "T",
            pose[:3, 3].tolist(),
            f"its position is more than {MAX_SIZE:g} m from the origin (a unit mistake?)",
        )
    if kind == "point_cloud":
        return _point_cloud(name, size, pose, points)
    n = {"box": 3, "sphere": 1, "cylinder": 2, "capsule": 2, "mesh": 0, "plane": 0}[kind]
    values = _positive(size, n, name, kind) if n else ()
    if kind != "mesh":
        return Obstacle(name, kind, values, pose)
    s = _scale(scale, name)
    p = Path(path) if isinstance(path, (str, Path)) else None
    if p is None or not p.is_file():
        raise SceneError(name, "mesh", str(path), "no such file")
    return Obstacle(name, kind, (), pose, str(p.resolve()), (s[0], s[1], s[2]))


_PRIMITIVE = {"box": 3, "sphere": 1, "cylinder": 2, "capsule": 2}  # kind: how many sizes
_NUMBER = (float, int, np.float64)  # the types of a size the fast path reads (not bool: it goes the long way)
_BOTTOM = [0.0, 0.0, 0.0, 1.0]


def _fast(name, kind: str, size, T) -> Obstacle | None:
    """The :class:`Obstacle` :func:`make` would return, for a primitive whose sizes are a list, tuple
    or float array of plain numbers and whose ``T`` is a float64 4x4 array, each well inside the rules
    (a rotation orthonormal to 5e-7, an exact bottom row); None for anything else: :func:`make`'s
    checks then decide and name what is wrong. On purpose: what this accepts is a subset of what
    those checks accept, so both give the same obstacle, and every refusal the same error (about
    10 us instead of ~150 us: the validation was most of a scene's building time)."""
    n = _PRIMITIVE.get(kind)
    if n is None or type(T) is not np.ndarray or T.shape != (4, 4) or T.dtype != np.float64:
        return None
    if type(size) is np.ndarray:
        if size.dtype != np.float64 or size.shape != (n,):
            return None
        size = size.tolist()
    elif (type(size) is not list and type(size) is not tuple) or len(size) != n:
        return None
    for v in size:
        if type(v) not in _NUMBER or not MIN_SIZE <= v <= MAX_SIZE:  # NaN fails the comparison
            return None
    (a, b, c, x), (d, e, f, y), (g, h, i, z), bottom = T.tolist()
    if bottom != _BOTTOM or not (abs(x) <= MAX_SIZE and abs(y) <= MAX_SIZE and abs(z) <= MAX_SIZE):
        return None
    # R^T R - I, summed (a NaN or an inf stays one and fails), and det R (a rotation's is +1)
    err = abs(a * a + d * d + g * g - 1) + abs(b * b + e * e + h * h - 1) + abs(c * c + f * f + i * i - 1)
    err += abs(a * b + d * e + g * h) + abs(a * c + d * f + g * i) + abs(b * c + e * f + h * i)
    if not err <= 5e-7 or not a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g) > 0.5:
        return None
    if type(name) is not str or _checks.name_problem(name) is not None:
        return None
    pose = T.copy()
    pose.setflags(write=False)
    return Obstacle(name, kind, tuple([float(v) for v in size]), pose)


def world_box(ob: Obstacle) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
    """(lower, upper) corners [m, world] of an axis-aligned box holding a box, sphere, cylinder or
    capsule obstacle (padded by 1 um); None for other kinds. A broadphase before a coal call."""
    (a, b, c, x), (d, e, f, y), (g, h, i, z), _ = ob.T.tolist()
    s = ob.size
    if ob.kind == "sphere":
        ex = (s[0], s[0], s[0])
    elif ob.kind == "box":
        u, v, w = 0.5 * s[0], 0.5 * s[1], 0.5 * s[2]
        ex = (
            abs(a) * u + abs(b) * v + abs(c) * w,
            abs(d) * u + abs(e) * v + abs(f) * w,
            abs(g) * u + abs(h) * v + abs(i) * w,
        )
    elif ob.kind in ("cylinder", "capsule"):  # along the pose's z axis (c, f, i)
        r, half = s[0], 0.5 * s[1]
        if ob.kind == "capsule":
            ex = (abs(c) * half + r, abs(f) * half + r, abs(i) * half + r)
        else:  # the end disks: radius r about the axis, r sqrt(1 - axis_k^2) along axis k
            ex = tuple(abs(k) * half + r * math.sqrt(max(0.0, 1.0 - k * k)) for k in (c, f, i))
    else:
        return None
    pad = 1e-6
    return (x - ex[0] - pad, y - ex[1] - pad, z - ex[2] - pad), (x + ex[0] + pad, y + ex[1] + pad, z + ex[2] + pad)


def _point_cloud(name: str, size, pose: np.ndarray, points) -> Obstacle:
    """A point cloud obstacle: its points moved by ``pose`` into the world, ``size`` (radius, resolution),
    each None for its default (:func:`manip.collision.pointcloud.sizes`)."""
    P = _cloud.check_points(points)
    radius, resolution = (None, None) if size is None else tuple(size)
    rho, r = _cloud.sizes(name, radius, resolution)
    if not np.array_equal(pose, np.eye(4)):
        P = P @ pose[:3, :3].T + pose[:3, 3]
    _cloud.check_extent(name, P, rho, r)
    return Obstacle(name, "point_cloud", (rho, r), rigid(np.eye(4), name), points=P)


def rigid(T: PoseLike, name: str) -> np.ndarray:
    """A read-only 4x4 rigid transform (a pin.SE3 accepted): finite, bottom row [0 0 0 1], R a rotation."""
    try:
        a = _checks.pose(T, "T").copy()
    except ShapeError as exc:
        raise SceneError(name, "T", exc.got, f"expected {exc.expected}") from None
    R = a[:3, :3]
    err = float(np.abs(R.T @ R - np.eye(3)).max())
    if err > 1e-6 or np.linalg.det(R) < 0:
        raise SceneError(name, "T", R.round(6).tolist(), "its 3x3 part is not a rotation")
    a.setflags(write=False)
    return a


def _positive(values, n: int, name: str, field: str) -> tuple[float, ...]:
    try:
        a = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an integer beyond a float (10**400)
        raise SceneError(name, field, values, f"expected {n} positive numbers [m]") from None
    if a.size != n or not np.isfinite(a).all() or (a < MIN_SIZE).any() or (a > MAX_SIZE).any():
        raise SceneError(name, field, values, f"expected {n} numbers from {MIN_SIZE:g} to {MAX_SIZE:g} m")
    return tuple(float(x) for x in a)


def _scale(scale, name: str) -> tuple[float, float, float]:
    lo, hi = SCALE_RANGE
    try:
        a = np.asarray(scale, dtype=float).reshape(-1)
    except (TypeError, ValueError, OverflowError):
        a = np.zeros(0)
    if isinstance(scale, bool) or a.size not in (1, 3) or not np.isfinite(a).all() or (a < lo).any() or (a > hi).any():
        raise SceneError(name, "scale", scale, f"expected a number or 3 numbers from {lo:g} to {hi:g}")
    a = np.broadcast_to(a, 3)
    return (float(a[0]), float(a[1]), float(a[2]))


def geometry(ob: Obstacle) -> Any:
    """The coal collision geometry of an obstacle."""
    if ob.kind == "box":
        return coal.Box(*ob.size)
    if ob.kind == "sphere":
        return coal.Sphere(ob.size[0])
    if ob.kind == "cylinder":
        return coal.Cylinder(*ob.size)
    if ob.kind == "capsule":
        return coal.Capsule(*ob.size)
    if ob.kind == "plane":  # solid below z = 0 of the obstacle's pose
        return coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)
    if ob.kind == "point_cloud" and ob.points is not None:  # the octree holding every inflated point
        return _cloud.octree(ob.points, *ob.size)
    return load_mesh(ob.name, str(ob.path), ob.scale)  # a mesh always has its path


def load_mesh(name: str, path: str, scale: ArrayLike | float) -> object:
    """A coal BVH of a mesh file; SceneError with one short line when the file cannot be read."""
    size = Path(path).stat().st_size
    if size > MAX_MESH_BYTES:
        raise SceneError(
            name, "mesh", Path(path).name, f"{size >> 20} MiB, more than the limit of {MAX_MESH_BYTES >> 20} MiB"
        )
    mesh, exc, detail = capture_stderr(coal.MeshLoader().load, str(path), np.asarray(scale, dtype=float))
    if exc is not None or mesh is None or mesh.num_tris == 0:
        first = (detail.strip().splitlines() or [str(exc or "no triangles")])[0][:160]
        raise SceneError(name, "mesh", Path(path).name, f"cannot be read as a mesh: {first}")
    v = np.asarray(mesh.vertices(), dtype=float)
    if not np.isfinite(v).all() or np.abs(v).max() > MAX_SIZE:
        raise SceneError(name, "mesh", Path(path).name, f"a vertex not finite or farther than {MAX_SIZE:g} m (scaled)")
    if float(np.ptp(v, axis=0).max()) < MIN_SIZE:
        raise SceneError(
            name, "mesh", Path(path).name, f"smaller than {MIN_SIZE:g} m once scaled: it would not collide"
        )
    return mesh


def degenerate(shape: Any) -> str | None:
    """Why a coal geometry cannot collide as it should (a size not finite or below :data:`MIN_SIZE`, a
    mesh without extent), or None. Coal's distance sees such a shape while its collision test does not."""
    sizes = {
        "Box": lambda: 2 * np.asarray(shape.halfSide),
        "Sphere": lambda: [shape.radius],
        "Cylinder": lambda: [shape.radius, 2 * shape.halfLength],
        "Capsule": lambda: [shape.radius, 2 * shape.halfLength],
        "Cone": lambda: [shape.radius, 2 * shape.halfLength],
        "Ellipsoid": lambda: 1 * np.asarray(shape.radii),
    }.get(type(shape).__name__)
    if sizes is not None:
        a = np.asarray(sizes(), dtype=float)
        if not np.isfinite(a).all() or (a < MIN_SIZE).any():
            return f"a {type(shape).__name__.lower()} of sizes {a.tolist()} m (each must be >= {MIN_SIZE:g} m)"
        return None
    if hasattr(shape, "vertices") and hasattr(shape, "num_vertices"):
        v = np.asarray(shape.vertices(), dtype=float).reshape(-1, 3)
        if len(v) == 0 or not np.isfinite(v).all() or float(np.ptp(v, axis=0).max()) < MIN_SIZE:
            return f"a mesh of {len(v)} vertices without a finite extent of at least {MIN_SIZE:g} m"
    return None


def bounding_radius(ob: Obstacle) -> float:
    """Radius [m] of a sphere about the obstacle's origin that holds it (for view framing)."""
    if ob.kind == "box":
        return 0.5 * math.sqrt(sum(x * x for x in ob.size))
    if ob.kind == "sphere":
        return ob.size[0]
    if ob.kind in ("cylinder", "capsule"):
        r, length = ob.size
        return math.hypot(r, length / 2) + (r if ob.kind == "capsule" else 0.0)
    if ob.kind == "point_cloud" and ob.points is not None:
        return float(np.linalg.norm(ob.points, axis=1).max()) + _cloud.bound(*ob.size)
    raise ArgumentError(f"bounding_radius: a {ob.kind} has no closed-form bound", argument="shape")


def plane_pose(normal: ArrayLike, offset: float, name: str) -> np.ndarray:
    """T_world_plane [4x4] of the plane {x : n . x = offset} in the world (n = ``normal`` [3] / |normal|,
    ``offset`` [m]): z axis n, origin offset n [m]."""
    try:
        n = np.asarray(normal, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise SceneError(name, "normal", normal, "expected 3 numbers") from None
    norm = float(np.linalg.norm(n)) if n.size == 3 and np.isfinite(n).all() else 0.0
    if norm < 1e-9:
        raise SceneError(name, "normal", normal, "expected 3 finite numbers, not all zero")
    if isinstance(offset, bool) or not isinstance(offset, (int, float, np.floating, np.integer)):
        raise SceneError(name, "offset", offset, "expected a number [m]")
    if not math.isfinite(offset) or abs(offset) > MAX_SIZE:
        raise SceneError(name, "offset", offset, f"expected a finite number of at most {MAX_SIZE:g} m")
    z = n / norm
    x = np.cross([0.0, 1.0, 0.0] if abs(z[0]) > 0.9 else [1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, float(offset) * z
    return T


__all__ = [
    "Obstacle",
    "KINDS",
    "MIN_SIZE",
    "degenerate",
    "make",
    "rigid",
    "geometry",
    "load_mesh",
    "bounding_radius",
    "plane_pose",
]
