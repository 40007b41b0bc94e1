"""Reachability and dexterity maps (course notes, chapter 4: the reachable workspace is where the
tool reaches a point "in at least one orientation", the dexterous one where it reaches it in every
orientation; inside the two-link arm's ring there are two orientations, on its boundary one; joint
limits restrict it further).

:func:`reachability_map` lays a voxel grid over the workspace and, at every voxel centre, asks for
``orientations`` tool orientations spread evenly (:mod:`manip.workspace.orientations`), each solved
by the method :mod:`manip.workspace.strategies` chooses for the robot (the two-link arm's closed
form, the PUMA family's, or batch IK; verified, inside the limits, collision-free with a scene). Per
voxel it keeps the reachability index (the fraction of the orientations reached), the number of
distinct closed-form branches where a closed form exists, and the best manipulability. The task
follows the robot:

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
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import kinematics
from .._util import checks as _checks
from .._util.io import write_atomic
from .._util.types import ArrayLike, PathLike
from .._util.version import __version__
from ..distributed import runner as _parallel
from ..errors import ArgumentError
from ..ik.numerical.batch import CHUNK_TARGETS
from ..limits import MAX_SAMPLES, check_count
from . import mapfile as _mapfile
from . import orientations as _orient
from . import strategies as _strategies
from .sampling import sample

if TYPE_CHECKING:
    from ..collision import Scene
    from ..robot.robot import Robot

#: the tasks a map has (:data:`manip.kinematics.TASKS` but "orientation": a map is of positions)
TASKS = tuple(t for t in kinematics.TASKS if t != "orientation")
#: at most this many voxels (x orientations: MAX_SAMPLES targets) in one map
MAX_VOXELS = 20_000_000
#: [m] the coarsest voxel edge: a 10 m voxel already holds any arm's workspace
MAX_VOXEL_EDGE = 10.0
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
        manipulability [N]: the best Yoshikawa measure (:func:`manip.kinematics.manipulability`,
            sqrt(det J J^T)) of the task rows among the solutions found (NaN where nothing is reached).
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
        return (
            f"{self.robot} ({self.frame}), {self.task} task, {self.orientations} orientation(s) per voxel, "
            f"{self.resolution:g} m voxels: {reached} of {len(self.reachability)} reached; reachable "
            f"{self.reachable_volume:.4g} {unit}, dexterous {self.dexterous_volume:.4g} {unit}"
        )

    def save(self, path: PathLike, force: bool = False) -> None:
        """Write the map as one ``.npz`` (arrays and a JSON header), atomically."""
        meta = {
            k: getattr(self, k)
            for k in ("shape", "robot", "frame", "resolution", "orientations", "task", "seed", "version")
        }
        buf = io.BytesIO()
        np.savez_compressed(
            buf,
            centers=self.centers,
            reachability=self.reachability,
            branches=self.branches,
            manipulability=self.manipulability,
            origin=self.origin,
            meta=np.array(json.dumps(meta)),
        )
        write_atomic(path, buf.getvalue(), force=force)

    @classmethod
    def load(cls, path: PathLike) -> ReachabilityMap:
        """A map written by :meth:`save`, read strictly (:mod:`manip.workspace.mapfile`): a regular file
        of at most :data:`MAX_MAP_BYTES` (its arrays too, uncompressed), every metadata field and every
        array header checked before any array is allocated, no pickles.

        Raises:
            FileError: not a regular file, too large, not a map, or a field or array that is not valid,
                named (``meta.resolution = -1.0: expected a voxel edge in (0, 1000] m``).
        """
        return cls(**_mapfile.read(path, MAX_MAP_BYTES, TASKS, MAX_VOXELS))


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

    Three steps: the voxel grid (:func:`_grid`), the method of solving its voxels, chosen in one place
    (:func:`manip.workspace.strategies.choose`), and the execution in chunks (:func:`_execute`).

    Args:
        resolution: the voxel edge [m].
        orientations: per voxel (``pose`` and ``planar`` tasks; the position tasks ask one).
        bounds: [[x, y, z] lower, [x, y, z] upper] of the grid [m]; None: the sampled workspace's
            bounds, one voxel wider.
        scene: a :class:`~manip.collision.Scene`: only collision-free solutions count.
        seed: of the IK restarts and the sampling (the same seed gives the same map, with or without a client).
        client: a ``dask.distributed.Client``, a scheduler address or ``"local"``; None: in process, on
            ``robot`` and ``scene`` themselves (with a client they travel as their specs, so a Robot
            built from a bare ``pin.Model`` maps in process only).
        restarts: IK restarts per target beyond the library seeds (a target not reached after them
            counts as unreachable: the index is a lower bound, as for any sampling-based map).
        chunk_targets: IK targets per chunk (about a second of work by default); chunk k is seeded
            from (seed, k), in process and on a cluster alike, so the chunking, not the executor,
            fixes the result.

    Raises:
        ArgumentError: a resolution, orientations or chunk_targets that is not positive, or bounds
            whose upper corner is below the lower one. SizeLimitError: a grid above :data:`MAX_VOXELS`
            voxels (or its IK targets above 20 :data:`~manip.limits.MAX_SAMPLES`).

    Example (the notes' two-link arm, l1 = l2 = 1: the disc r <= 2, one orientation per point):
        >>> from manip import Robot
        >>> m = reachability_map(Robot.load("planar2"), resolution=0.1, progress=False)
        >>> m.task, bool(abs(m.reachable_volume - np.pi * 2**2) < 0.2), int(m.branches.max())
        ('planar-position', True, 2)
    """
    res = _checks.scalar(resolution, "resolution")
    if not 0 < res <= MAX_VOXEL_EDGE:  # 1e308 made centres of inf, then NaN targets deep in the solvers
        raise ArgumentError(argument="resolution", value=res, expected=f"a voxel edge in (0, {MAX_VOXEL_EDGE:g}] m")
    scene, client = _checks.scene(scene, robot=robot), _parallel.check_client(client)
    seed = _checks.seed(seed, generator=False)  # cut into chunk seeds, kept in the map
    task = task_of(robot, frame)
    frame_name = robot.model.frames[robot.frame_id(frame)].name
    n_or = _orient.orientation_count(orientations) if task in ("pose", "planar") else 1
    grid = _grid(robot, frame_name, task, res, bounds, seed, (orientations, n_or))
    chunk_targets = _checks.integer(chunk_targets, "chunk_targets", 1)
    job = _strategies.choose(robot, task, frame_name, _rotations(robot, frame_name, task, n_or), restarts)
    per_chunk = max(1, int(chunk_targets) // n_or)
    values = _execute(robot, scene, job, grid, per_chunk, seed, client, progress)
    return ReachabilityMap(
        grid.centers, *values, grid.shape, grid.origin, robot.name, frame_name, res, n_or, task, seed
    )


@dataclass(frozen=True)
class _Grid:
    """A map's voxel grid: the centres [N x 3] (C order over ``shape``), the centre of voxel (0, 0, 0)
    [m] and the indices of the voxels within reach, the ones solved."""

    centers: np.ndarray
    shape: tuple[int, int, int]
    origin: np.ndarray
    todo: np.ndarray


def _grid(
    robot: Robot,
    frame: str,
    task: str,
    res: float,
    bounds: ArrayLike | None,
    seed: int | None,
    orientations: tuple[Any, int],
) -> _Grid:
    """The grid of multiples of ``res`` over ``bounds`` (None: the sampled workspace, one voxel wider);
    a planar task's grid is one layer at the plane's height. Its size is checked before any array is
    made (``orientations``: as given, and the count per voxel). Voxels beyond the sampled reach from
    the chain's first joint, plus two voxels, are not solved."""
    P = sample(robot, 20000, frame, seed=0 if seed is None else seed)
    if bounds is None:
        lo, hi = P.min(axis=0) - res, P.max(axis=0) + res
    else:
        B = _checks.array(bounds, (2, 3), "bounds")
        lo, hi = B[0], B[1]
        if (hi < lo).any():
            raise ArgumentError(
                f"reachability_map: bounds = {B.tolist()}: expected the upper corner (second row) "
                "at or above the lower one",
                argument="bounds",
                value=B.tolist(),
            )
    k_lo, k_hi = np.floor(lo / res).astype(np.int64), np.ceil(hi / res).astype(np.int64)
    planar = task.startswith("planar")
    if planar:
        k_lo[2] = k_hi[2] = 0
    nx, ny, nz = (int(x) for x in (k_hi - k_lo + 1))
    shape = (nx, ny, nz)
    check_count("resolution", res, math.prod(shape), MAX_VOXELS, "voxels")
    check_count("orientations", orientations[0], math.prod(shape) * orientations[1], MAX_SAMPLES * 20, "IK targets")
    origin = k_lo * res
    if planar:
        origin[2] = float(np.median(P[:, 2]))
    K = np.stack(np.meshgrid(*(np.arange(s) for s in shape), indexing="ij"), axis=-1).reshape(-1, 3)
    centers = origin + K * res
    robot.fk(robot.neutral())
    base = robot.data.oMi[robot.chain_joint_ids(frame)[0]].translation.copy()
    r_max = np.linalg.norm(P - base, axis=1).max() + 2 * res
    todo = np.flatnonzero(np.linalg.norm(centers - base, axis=1) <= r_max)
    return _Grid(centers, shape, origin, todo)


def _rotations(robot: Robot, frame: str, task: str, n: int) -> np.ndarray:
    """The orientations [n x 3 x 3] asked at every voxel: spread over SO(3) for a pose, about z from
    the frame's neutral orientation for a planar task, one (any: not asked) for a position task."""
    if task == "pose":
        return _orient.so3(n)
    if task == "planar":
        return _orient.about_z(n) @ robot.fk(robot.neutral(), frame)[:3, :3]
    return np.eye(3)[None]


def _execute(
    robot: Robot,
    scene: Scene | None,
    job: _strategies.MapJob,
    grid: _Grid,
    per_chunk: int,
    seed: int | None,
    client: Any,
    progress: bool | None,
) -> _strategies.Result:
    """Solve the grid's voxels within reach in chunks of ``per_chunk`` (chunk k seeded from (seed, k)),
    here or on the cluster, and lay the results over the whole grid: the voxels not solved are not
    reached and, for a closed form, have 0 branches (-1 when none is counted)."""
    pieces = _parallel.seeded_chunks(len(grid.todo), per_chunk, seed)
    chunks = [(job, grid.centers[grid.todo[a:b]], seed_k) for a, b, seed_k in pieces]
    parts = _parallel.run(
        _strategies.solve_chunk, chunks, client, desc="reachability map", progress=progress, objects=(robot, scene)
    )
    n = len(grid.centers)
    reach = np.zeros(n)
    branches = np.full(n, 0 if job.method.closed_form else -1, dtype=np.int64)
    manip = np.full(n, np.nan)
    if parts:
        r, b, w = (np.concatenate(x) for x in zip(*parts))
        reach[grid.todo], branches[grid.todo], manip[grid.todo] = r, b, w
    return reach, branches, manip


__all__ = ["reachability_map", "ReachabilityMap", "task_of", "TASKS", "MAX_VOXELS", "MAX_MAP_BYTES"]
