"""Reachability and dexterity maps (course notes, chapter 4: the reachable workspace is where the
tool reaches a point "in at least one orientation", the dexterous one where it reaches it in every
orientation; inside the two-link arm's ring there are two orientations, on its boundary one; joint
limits restrict it further).

:func:`reachability_map` lays a voxel grid over the workspace and, at every voxel centre, asks for
``orientations`` tool orientations spread evenly (:mod:`manip.workspace.orientations`), each solved
by batch IK (verified, inside the limits, collision-free with a scene). Per voxel it keeps the
reachability index (the fraction of the orientations reached), the number of distinct closed-form
branches where a closed form exists, and the best manipulability. The task follows the robot:

* ``"pose"`` (6 or more joints): position and orientation, orientations over SO(3);
* ``"planar"`` (a planar arm of 3 or more joints): position in the plane and the angle about its
  normal, orientations about z, on a grid in the plane;
* ``"planar-position"`` (a planar arm of 2 joints, the notes' two-link arm): position in the plane;
* ``"position"`` (3 to 5 joints in space): the tool point only (one orientation: the rotation is
  not asked for, so the index is 0 or 1).

Cost: one IK solve per voxel and orientation, (extent / resolution)^3 x orientations in space
((extent / resolution)^2 x orientations in a plane); voxels beyond the sampled reach (plus two
voxels) are not solved. Halving the resolution costs 8x (4x in a plane); the time per solve is that
of :func:`manip.ik.solve_batch` (about 40 us for a reached target, up to restarts x 30 iterations
for one that is not). With ``client`` the voxels are solved in chunks on a Dask cluster; the
chunks and their seeds are the same in process, so the map is equal either way.
"""

from __future__ import annotations

import io
import json
import math
import zipfile
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import ik
from .._util import checks as _checks
from .._util.io import write_atomic
from .._util.types import ArrayLike, PathLike
from .._util.version import __version__
from ..distributed import runner as _parallel
from ..errors import ArgumentError, FileError, Unreachable
from ..ik.closed import into_limits
from ..ik.closed_form.tables import check_table
from ..ik.numerical.batch import CHUNK_TARGETS
from ..limits import MAX_SAMPLES, check_count
from . import orientations as _orient
from .sampling import sample

if TYPE_CHECKING:
    from ..collision import Scene
    from ..robot.robot import Robot

TASKS = ("pose", "planar", "planar-position", "position")
_MASKS = {"pose": None, "planar": [1, 1, 0, 0, 0, 1], "planar-position": [1, 1, 0, 0, 0, 0],
          "position": [1, 1, 1, 0, 0, 0]}  # fmt: skip
_ROWS = {"pose": [0, 1, 2, 3, 4, 5], "planar": [0, 1, 5], "planar-position": [0, 1], "position": [0, 1, 2]}
#: at most this many voxels (x orientations: MAX_SAMPLES targets) in one map
MAX_VOXELS = 20_000_000
#: a map file's arrays, uncompressed [bytes] (20M voxels of centres, index, branches, manipulability)
MAX_MAP_BYTES = 1 << 30


@dataclass(frozen=True)
@_checks.read_only_arrays
class ReachabilityMap:
    """A reachability map: arrays over the N voxels of a grid (C order over ``shape``).

    Attributes:
        centers [N x 3, m, world]: the voxel centres (multiples of ``resolution``).
        reachability [N]: the fraction of the orientations reached, in [0, 1] (> 0: the notes'
            reachable workspace; 1: the dexterous workspace).
        branches [N]: the most distinct closed-form solutions of one orientation (the two-link arm:
            2 inside its ring, 1 on its boundary, 0 outside); -1 where no closed form is used, or where
            the solutions are not isolated (the base point of a two-link arm with l1 = l2).
        manipulability [N]: the best Yoshikawa measure sqrt(det J J^T) of the task rows among the
            solutions found (NaN where nothing is reached).
        shape: the grid's (nx, ny, nz); ``origin``: the centre of voxel (0, 0, 0) [m].
        robot, frame, resolution [m], orientations (per voxel), task (see the module doc), seed,
        version (manip's).
    """

    centers: np.ndarray
    reachability: np.ndarray
    branches: np.ndarray
    manipulability: np.ndarray
    shape: tuple[int, int, int]
    origin: np.ndarray
    robot: str
    frame: str
    resolution: float
    orientations: int
    task: str
    seed: int | None
    version: str = __version__

    @property
    def planar(self) -> bool:
        return self.task.startswith("planar")

    @property
    def cell(self) -> float:
        """The measure of one voxel: m^3 in space, m^2 (a cell of the plane) for a planar task."""
        return self.resolution ** (2 if self.planar else 3)

    @property
    def reachable_volume(self) -> float:
        """The reachable workspace's volume [m^3] (its area [m^2] for a planar task)."""
        return float((self.reachability > 0).sum()) * self.cell

    @property
    def dexterous_volume(self) -> float:
        """The dexterous workspace's volume [m^3] (area [m^2] in a plane): every orientation reached."""
        return float((self.reachability >= 1.0).sum()) * self.cell

    def lookup(self, points: ArrayLike) -> np.ndarray:
        """The voxel indices [M] of positions ``points`` [M x 3] (or one [3]); -1 outside the grid."""
        P = (
            _checks.array(points, (-1, 3), "points")
            if np.ndim(points) == 2
            else _checks.array(points, (3,), "points")[None]
        )
        k = np.rint((P - self.origin) / self.resolution).astype(np.int64)
        inside = ((k >= 0) & (k < np.array(self.shape))).all(axis=1)
        if self.planar:
            inside &= np.abs(P[:, 2] - self.origin[2]) <= 0.5 * self.resolution
            k[:, 2] = 0
        out = np.full(len(P), -1, dtype=np.int64)
        out[inside] = np.ravel_multi_index(tuple(k[inside].T), self.shape)
        return out

    def summary(self) -> str:
        unit = "m^2" if self.planar else "m^3"
        reached = int((self.reachability > 0).sum())
        return (f"{self.robot} ({self.frame}), {self.task} task, {self.orientations} orientation(s) per voxel, "
                f"{self.resolution:g} m voxels: {reached} of {len(self.reachability)} reached; reachable "
                f"{self.reachable_volume:.4g} {unit}, dexterous {self.dexterous_volume:.4g} {unit}")  # fmt: skip

    def save(self, path: PathLike, force: bool = False) -> None:
        """Write the map as one ``.npz`` (arrays and a JSON header), atomically."""
        meta = {k: getattr(self, k) for k in ("shape", "robot", "frame", "resolution", "orientations", "task",
                                              "seed", "version")}  # fmt: skip
        buf = io.BytesIO()
        np.savez_compressed(buf, centers=self.centers, reachability=self.reachability, branches=self.branches,
                            manipulability=self.manipulability, origin=self.origin,
                            meta=np.array(json.dumps(meta)))  # fmt: skip
        write_atomic(path, buf.getvalue(), force=force)

    @classmethod
    def load(cls, path: PathLike) -> ReachabilityMap:
        """A map written by :meth:`save` (no pickles are read; at most :data:`MAX_MAP_BYTES` once
        uncompressed, checked from the archive's directory before any array is read)."""
        try:
            with np.load(path, allow_pickle=False) as z:
                size = sum(info.file_size for info in z.zip.infolist())
                if size > MAX_MAP_BYTES:
                    raise FileError(f"{path}: {size >> 20} MiB uncompressed, above the limit of "
                                    f"{MAX_MAP_BYTES >> 20} MiB for a reachability map", path=path)  # fmt: skip
                arrays = {
                    k: np.array(z[k]) for k in ("centers", "reachability", "branches", "manipulability", "origin")
                }
                meta = json.loads(str(z["meta"]))
        except FileError:
            raise
        except OSError as exc:
            raise FileError(f"cannot read {path}: {exc}", path=path) from None
        except (KeyError, ValueError, zipfile.BadZipFile) as exc:
            raise FileError(f"{path}: not a reachability map ({exc})", path=path) from None
        n = len(arrays["reachability"])
        nx, ny, nz = (int(x) for x in meta["shape"])
        if nx * ny * nz != n or arrays["centers"].shape != (n, 3) or meta.get("task") not in TASKS:
            raise FileError(f"{path}: its arrays do not match its grid {meta['shape']}", path=path)
        return cls(arrays["centers"], arrays["reachability"], arrays["branches"], arrays["manipulability"],
                   (nx, ny, nz), arrays["origin"], str(meta["robot"]), str(meta["frame"]), float(meta["resolution"]),
                   int(meta["orientations"]), str(meta["task"]), meta["seed"], str(meta["version"]))  # fmt: skip


def task_of(robot: Robot, frame: str | None = None) -> str:
    """The map's task for ``robot`` (see the module doc): planar when, over 200 random
    configurations, the frame stays in one plane z = const with its rotation about z only."""
    fid = robot.frame_id(frame)
    n = len(robot.chain_joints(frame))
    F = np.array([robot.fk(q, robot.model.frames[fid].name) for q in robot.random_q(np.random.default_rng(7), 200)])
    P, R = F[:, :3, 3], F[:, :3, :3]
    planar = np.ptp(P[:, 2]) < 1e-9 and np.abs(np.abs(R[:, 2, 2]) - 1.0).max() < 1e-9
    if planar:
        return "planar" if n >= 3 else "planar-position"
    return "pose" if n >= 6 else "position"


def reachability_map(
    robot: Robot,
    resolution: float = 0.05,
    orientations: int = 50,
    frame: str | None = None,
    bounds: ArrayLike | None = None,
    scene: Scene | None = None,
    seed: int | None = 0,
    client: Any = None,
    restarts: int = 4,
    progress: bool | None = None,
    chunk_targets: int = CHUNK_TARGETS,
) -> ReachabilityMap:
    """The reachability map of ``frame`` (default: the end effector); see the module doc.

    Args:
        resolution: the voxel edge [m].
        orientations: per voxel (``pose`` and ``planar`` tasks; the position tasks ask one).
        bounds: [[x, y, z] lower, [x, y, z] upper] of the grid [m]; None: the sampled workspace's
            bounds, one voxel wider.
        scene: a :class:`~manip.collision.Scene`: only collision-free solutions count.
        seed: of the IK restarts and the sampling (the same seed gives the same map, with or without a client).
        client: a ``dask.distributed.Client``, a scheduler address or ``"local"``; None: in process.
        restarts: IK restarts per target beyond the library seeds (a target not reached after them
            counts as unreachable: the index is a lower bound, as for any sampling-based map).
        chunk_targets: IK targets per chunk (about a second of work by default); chunk k is seeded
            from (seed, k), in process and on a cluster alike, so the chunking, not the executor,
            fixes the result.

    Example (the notes' two-link arm, l1 = l2 = 1: the disc r <= 2, one orientation per point):
        >>> from manip import Robot
        >>> m = reachability_map(Robot.load("planar2"), resolution=0.1, progress=False)
        >>> m.task, bool(abs(m.reachable_volume - np.pi * 2**2) < 0.2), int(m.branches.max())
        ('planar-position', True, 2)
    """
    res = _checks.scalar(resolution, "resolution")
    if not res > 0:
        raise ArgumentError(argument="resolution", value=res, expected="a voxel edge > 0 [m]")
    task = task_of(robot, frame)
    fid = robot.frame_id(frame)
    frame_name = robot.model.frames[fid].name
    n_or = _orient.orientation_count(orientations) if task in ("pose", "planar") else 1
    P = sample(robot, 20000, frame_name, seed=0 if seed is None else seed)
    if bounds is None:
        lo, hi = P.min(axis=0) - res, P.max(axis=0) + res
    else:
        B = _checks.array(bounds, (2, 3), "bounds")
        lo, hi = B[0], B[1]
        if (hi < lo).any():
            raise ArgumentError("reachability_map: bounds' upper corner below its lower one", argument="bounds")
    k_lo, k_hi = np.floor(lo / res).astype(np.int64), np.ceil(hi / res).astype(np.int64)
    plane_z = float(np.median(P[:, 2]))
    if task.startswith("planar"):
        k_lo[2] = k_hi[2] = 0
    nx, ny, nz = (int(x) for x in (k_hi - k_lo + 1))
    shape = (nx, ny, nz)
    check_count("resolution", res, math.prod(shape), MAX_VOXELS, "voxels")
    check_count("orientations", orientations, math.prod(shape) * n_or, MAX_SAMPLES * 20, "IK targets")
    origin = k_lo * res
    if task.startswith("planar"):
        origin[2] = plane_z
    K = np.stack(np.meshgrid(*(np.arange(s) for s in shape), indexing="ij"), axis=-1).reshape(-1, 3)
    centers = origin + K * res
    # voxels beyond the sampled reach (from the chain's first joint), plus two voxels, are not solved
    root = robot.chain_joint_ids(frame_name)[0]
    robot.fk(robot.neutral())
    base = robot.data.oMi[root].translation.copy()
    r_max = np.linalg.norm(P - base, axis=1).max() + 2 * res
    todo = np.flatnonzero(np.linalg.norm(centers - base, axis=1) <= r_max)
    if task in ("pose", "planar"):
        R0 = robot.fk(robot.neutral(), frame_name)[:3, :3]
        rotations = _orient.so3(n_or) if task == "pose" else _orient.about_z(n_or) @ R0
    else:
        rotations = np.eye(3)[None]
    spec, scene_spec = robot.spec(), None if scene is None else scene.spec()
    chunk_targets = _checks.integer(chunk_targets, "chunk_targets", 1)
    per_chunk = max(1, int(chunk_targets) // n_or)
    pieces = _parallel.chunk_bounds(len(todo), per_chunk)
    jobs = [(spec, scene_spec, centers[todo[a:b]], rotations, task, frame_name, restarts, _parallel.chunk_seed(seed, k))
            for k, (a, b) in enumerate(pieces)]  # fmt: skip
    show = (len(jobs) > 1) if progress is None else progress
    parts = _parallel.run(_map_chunk, jobs, client, desc="reachability map", progress=show)
    reach = np.zeros(len(centers))
    branches = np.full(len(centers), -1, dtype=np.int64)
    manip = np.full(len(centers), np.nan)
    if parts:
        r, b, w = (np.concatenate(x) for x in zip(*parts))
        reach[todo], branches[todo], manip[todo] = r, b, w
    if _two_link(robot) is not None or (task == "pose" and _puma_family(robot, frame_name)):
        # a closed form: the voxels not solved have 0 branches
        unsolved = np.ones(len(centers), dtype=bool)
        unsolved[todo] = False
        branches[unsolved] = 0
    return ReachabilityMap(centers, reach, branches, manip, shape, origin, robot.name, frame_name, float(res), n_or,
                           task, seed)  # fmt: skip


def _map_chunk(job) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One chunk of voxels (on a worker or here): (reachability, branches, manipulability) per voxel."""
    spec, scene_spec, centers, rotations, task, frame, restarts, seed = job
    _parallel.worker_setup()
    scene = None if scene_spec is None else scene_spec.build()
    robot = spec.build() if scene is None else scene.robot
    nv, no = len(centers), len(rotations)
    rows = _ROWS[task]
    closed = _two_link(robot) if task == "planar-position" else None
    if closed is not None:
        return _two_link_chunk(robot, closed, centers, scene, frame, rows)
    Ts = np.zeros((nv, no, 4, 4))
    Ts[:, :, :3, :3] = rotations[None]
    Ts[:, :, :3, 3] = centers[:, None]
    Ts[:, :, 3, 3] = 1.0
    if task == "pose" and _puma_family(robot, frame):
        return _closed_form_chunk(robot, Ts.reshape(-1, 4, 4), nv, no, scene, frame)
    res = ik.solve_batch(robot, Ts.reshape(-1, 4, 4), frame=frame, mask=_MASKS[task], restarts=restarts, seed=seed,
                         scene=scene, progress=False)  # fmt: skip
    ok = res.success.reshape(nv, no)
    w = np.full(nv * no, np.nan)
    for i in np.flatnonzero(res.success):
        J = robot.jacobian(res.q[i], frame)[rows]
        w[i] = math.sqrt(max(0.0, float(np.linalg.det(J @ J.T))))
    W = w.reshape(nv, no)
    best = np.where(ok.any(axis=1), np.nanmax(np.where(ok, W, -np.inf), axis=1), np.nan)
    return ok.mean(axis=1), np.full(nv, -1, dtype=np.int64), best


def _puma_family(robot, frame: str) -> bool:
    """The robot's DH table has the vectorised closed form (ik.analytic_batch) and the map is of its tool."""
    if robot.table is None or frame != "tool" or robot.table.n != 6:
        return False
    try:
        check_table(robot.table, batch=True)
    except ArgumentError:
        return False
    return True


def _closed_form_chunk(robot, Ts, nv, no, scene, frame):
    """Every closed-form branch of every target (ik.analytic_batch, verified): reached where one is
    inside the limits (and collision-free); branches: the most such of one orientation."""
    sols = ik.analytic_batch(robot.table, Ts)
    ok = sols.valid & sols.within_limits
    if scene is not None:
        for i, b in np.argwhere(ok):
            ok[i, b] = not scene.in_collision(sols.q[i, b])
    w = np.full(ok.shape, np.nan)
    for i, b in np.argwhere(ok):
        J = robot.jacobian(sols.q[i, b], frame)
        w[i, b] = math.sqrt(max(0.0, float(np.linalg.det(J @ J.T))))
    reached = ok.any(axis=1).reshape(nv, no)
    count = ok.sum(axis=1).reshape(nv, no)
    W = np.where(ok, w, -np.inf).max(axis=1).reshape(nv, no)
    best = np.where(reached.any(axis=1), W.max(axis=1), np.nan)
    return reached.mean(axis=1), count.max(axis=1).astype(np.int64), best


def _two_link(robot) -> tuple[float, float, np.ndarray] | None:
    """(l1, l2, inverse base) when the robot is the notes' two-link planar arm (a DH table of two
    revolute rows with alpha = 0 and a tool without offset), else None."""
    t = robot.table
    if t is None or t.n != 2 or not all(j.revolute for j in t.joints) or t.convention != "standard":
        return None
    if any(abs(math.sin(j.alpha)) > 1e-12 or j.a == 0 for j in t.joints) or np.abs(t.tool[:3, 3]).max() > 1e-12:
        return None
    return abs(t.joints[0].a), abs(t.joints[1].a), np.linalg.inv(t.base)


def _two_link_chunk(robot, closed, centers, scene, frame, rows):
    """The notes' closed form (ik.two_link) per voxel: reached iff a solution is inside the limits
    (and collision-free); branches: how many are; manipulability |l1 l2 sin theta2| at the best."""
    l1, l2, inv_base = closed
    t = robot.table
    lo, hi = robot.lower, robot.upper
    reach, branches, manip = (
        np.zeros(len(centers)),
        np.zeros(len(centers), dtype=np.int64),
        np.full(len(centers), np.nan),
    )
    for k, c in enumerate(centers):
        x, y, _ = inv_base[:3, :3] @ c + inv_base[:3, 3]
        if abs(l1 - l2) <= 1e-12 and math.hypot(x, y) <= 1e-9 * (l1 + l2):
            sols, continuum = np.array([[0.0, math.pi]]), True  # folded back: every theta1 reaches the base point
        else:
            continuum = False
            try:
                sols = ik.two_link(l1, l2, x, y, tol=1e-9)
            except Unreachable:
                continue
        good = []
        for th in sols:
            q = np.array([into_limits(th[i] - t.joints[i].theta, lo[i], hi[i]) for i in range(2)])
            if ((q >= lo - 1e-12) & (q <= hi + 1e-12)).all() and (scene is None or not scene.in_collision(q)):
                good.append(q)
        if good:
            reach[k], branches[k] = 1.0, -1 if continuum else len(good)
            manip[k] = max(math.sqrt(max(0.0, float(np.linalg.det(J @ J.T))))
                           for J in (robot.jacobian(q, frame)[rows] for q in good))  # fmt: skip
    return reach, branches, manip


__all__ = ["reachability_map", "ReachabilityMap", "task_of", "TASKS", "MAX_VOXELS", "MAX_MAP_BYTES"]
