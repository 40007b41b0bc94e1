"""How a reachability map solves its voxels: the strategy table (course notes, chapter 4).

One place, :func:`choose`, picks the method for a robot and task; :data:`SOLVERS` maps each
:class:`Method` to the function that solves one chunk of voxel centres, all three with the same
signature and result (reachability, branches, manipulability per voxel):

* :attr:`Method.TWO_LINK`: the notes' closed form of the two-link arm (:func:`manip.ik.two_link`), for
  a planar-position task on it: every solution counted, exactly;
* :attr:`Method.CLOSED_FORM`: the PUMA family's vectorised closed form (:func:`manip.ik.analytic_batch`,
  each branch verified by FK), for a pose task of the tool of a six-joint DH table that has one;
* :attr:`Method.BATCH_IK`: verified batch IK (:func:`manip.ik.solve_batch`) for any other robot.

The manipulability of every solution is :func:`manip.kinematics.manipulability_batch` of its task
rows (Yoshikawa's measure, the product of the singular values: sqrt(det J J^T)); a voxel keeps the best.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple, cast

import numpy as np

from .. import ik
from .._util import checks as _checks
from ..errors import ArgumentError, Unreachable
from ..ik.closed import into_limits
from ..ik.closed_form.tables import check_table
from ..kinematics import manipulability_batch, task_rows

if TYPE_CHECKING:
    from ..collision import Scene
    from ..robot.robot import Robot

Result = tuple[np.ndarray, np.ndarray, np.ndarray]  # reachability, branches, manipulability per voxel


class Method(enum.Enum):
    """How a map's voxels are solved (see the module doc)."""

    TWO_LINK = "two-link"
    CLOSED_FORM = "closed-form"
    BATCH_IK = "batch-ik"

    @property
    def closed_form(self) -> bool:
        """Whether the method counts branches: then a voxel not solved (beyond reach) has 0, not -1."""
        return self is not Method.BATCH_IK


class TwoLinkArm(NamedTuple):
    """The notes' two-link planar arm: link lengths l1, l2 [m], the inverse of its base transform
    [4 x 4] and the DH angle offsets (theta) of its two joints [rad]."""

    l1: float
    l2: float
    inv_base: np.ndarray
    offsets: tuple[float, float]


@dataclass(frozen=True)
@_checks.read_only_arrays
class MapJob:
    """What every chunk of one map shares: the method, the task (a name of :data:`manip.workspace.TASKS`),
    the frame, the orientations asked at each voxel [K x 3 x 3], the IK restarts, and for
    :attr:`Method.TWO_LINK` the arm."""

    method: Method
    task: str
    frame: str
    rotations: np.ndarray
    restarts: int
    arm: TwoLinkArm | None = None


def choose(robot: Robot, task: str, frame: str, rotations: np.ndarray, restarts: int) -> MapJob:
    """The map's job: the one place its method is chosen (see the module doc)."""
    arm = _two_link_arm(robot)
    if task == "planar-position" and arm is not None:
        return MapJob(Method.TWO_LINK, task, frame, rotations, restarts, arm)
    if task == "pose" and _puma_family(robot, frame):
        return MapJob(Method.CLOSED_FORM, task, frame, rotations, restarts)
    return MapJob(Method.BATCH_IK, task, frame, rotations, restarts)


def solve_chunk(robot: Robot, scene: Scene | None, chunk: tuple[MapJob, np.ndarray, int | None]) -> Result:
    """One chunk (job, voxel centres [M x 3], seed), here or on a worker (robot and scene rebuilt there)."""
    job, centers, seed = chunk
    return SOLVERS[job.method](robot if scene is None else scene.robot, scene, job, centers, seed)


def best_manipulability(
    robot: Robot, frame: str, task: str, Q: Sequence[np.ndarray] | np.ndarray, voxel: np.ndarray, n: int
) -> np.ndarray:
    """Per voxel [n], the best manipulability of the task rows at the solutions ``Q`` [M x nq], solution
    k belonging to voxel ``voxel[k]``; NaN where a voxel has none."""
    best = np.full(n, np.nan)
    if len(Q):
        rows = task_rows(task)
        J = np.array([robot.jacobian(q, frame)[rows] for q in Q])
        np.fmax.at(best, voxel, manipulability_batch(J))  # fmax: NaN (no solution yet) gives way
    return best


def _targets(centers: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """The poses [M K x 4 x 4] of every orientation at every centre (centre-major)."""
    Ts = np.zeros((len(centers), len(rotations), 4, 4))
    Ts[:, :, :3, :3] = rotations[None]
    Ts[:, :, :3, 3] = centers[:, None]
    Ts[:, :, 3, 3] = 1.0
    return Ts.reshape(-1, 4, 4)


def _batch_ik_chunk(robot: Robot, scene: Scene | None, job: MapJob, centers: np.ndarray, seed: int | None) -> Result:
    """Verified batch IK of every orientation at every centre; no branches counted (-1)."""
    nv, no = len(centers), len(job.rotations)
    res = ik.solve_batch(
        robot,
        _targets(centers, job.rotations),
        frame=job.frame,
        task=job.task,
        restarts=job.restarts,
        seed=seed,
        scene=scene,
        progress=False,
    )
    ok = res.success.reshape(nv, no)
    hit = np.flatnonzero(res.success)
    best = best_manipulability(robot, job.frame, job.task, res.q[hit], hit // no, nv)
    return ok.mean(axis=1), np.full(nv, -1, dtype=np.int64), best


def _puma_family(robot: Robot, frame: str) -> bool:
    """The robot's DH table has the vectorised closed form (ik.analytic_batch) and the map is of its tool."""
    if robot.table is None or frame != "tool" or robot.table.n != 6:
        return False
    try:
        check_table(robot.table, batch=True)
    except ArgumentError:
        return False
    return True


def _closed_form_chunk(robot: Robot, scene: Scene | None, job: MapJob, centers: np.ndarray, seed: int | None) -> Result:
    """Every closed-form branch of every target (ik.analytic_batch, verified): reached where one is
    inside the limits (and collision-free); branches: the most such of one orientation."""
    nv, no = len(centers), len(job.rotations)
    table, _ = check_table(robot, batch=True)  # choose() picked this method for it: the table
    sols = ik.analytic_batch(table, _targets(centers, job.rotations))
    ok = sols.valid & sols.within_limits
    if scene is not None:
        for i, b in np.argwhere(ok):
            ok[i, b] = not scene.in_collision(sols.q[i, b])
    hit = np.argwhere(ok)
    best = best_manipulability(robot, job.frame, job.task, sols.q[hit[:, 0], hit[:, 1]], hit[:, 0] // no, nv)
    reached = ok.any(axis=1).reshape(nv, no)
    count = ok.sum(axis=1).reshape(nv, no)
    return reached.mean(axis=1), count.max(axis=1).astype(np.int64), best


def _two_link_arm(robot: Robot) -> TwoLinkArm | None:
    """The arm when the robot is the notes' two-link planar arm (a DH table of two revolute rows
    with alpha = 0 and a tool without offset), else None."""
    t = robot.table
    if t is None or t.n != 2 or not all(j.revolute for j in t.joints) or t.convention != "standard":
        return None
    if any(abs(math.sin(j.alpha)) > 1e-12 or j.a == 0 for j in t.joints) or np.abs(t.tool[:3, 3]).max() > 1e-12:
        return None
    inv_base = np.linalg.inv(t.base)
    inv_base.setflags(write=False)
    return TwoLinkArm(abs(t.joints[0].a), abs(t.joints[1].a), inv_base, (t.joints[0].theta, t.joints[1].theta))


def _two_link_chunk(robot: Robot, scene: Scene | None, job: MapJob, centers: np.ndarray, seed: int | None) -> Result:
    """The notes' closed form (ik.two_link) per voxel: reached iff a solution is inside the limits
    (and collision-free); branches: how many are (-1 at the base point of equal links, where every
    theta1 reaches it); manipulability |l1 l2 sin theta2| at the best."""
    arm = cast(TwoLinkArm, job.arm)  # choose() sets it with this method
    l1, l2, inv_base = arm.l1, arm.l2, arm.inv_base
    reach, branches = np.zeros(len(centers)), np.zeros(len(centers), dtype=np.int64)
    Q: list[np.ndarray] = []
    voxel: list[int] = []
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
        good = [q for q in (_joint_angles(robot, arm, th) for th in sols) if _admissible(robot, scene, q)]
        if good:
            reach[k], branches[k] = 1.0, -1 if continuum else len(good)
            Q += good
            voxel += [k] * len(good)
    best = best_manipulability(robot, job.frame, job.task, Q, np.array(voxel, dtype=np.int64), len(centers))
    return reach, branches, best


def _joint_angles(robot: Robot, arm: TwoLinkArm, theta: np.ndarray) -> np.ndarray:
    """The joint values of DH angles ``theta`` (less the offsets), moved into the limits where a turn does."""
    lo, hi = robot.lower, robot.upper
    return np.array([into_limits(theta[i] - arm.offsets[i], lo[i], hi[i]) for i in range(2)])


def _admissible(robot: Robot, scene: Scene | None, q: np.ndarray) -> bool:
    """Inside the limits (to into_limits' 1e-12) and, with a scene, collision-free."""
    return robot.within_limits(q, 1e-12) and (scene is None or not scene.in_collision(q))


#: the strategy table: a chunk solver per method
SOLVERS: dict[Method, Callable[[Any, Any, MapJob, np.ndarray, Any], Result]] = {
    Method.TWO_LINK: _two_link_chunk,
    Method.CLOSED_FORM: _closed_form_chunk,
    Method.BATCH_IK: _batch_ik_chunk,
}

__all__ = ["Method", "MapJob", "TwoLinkArm", "choose", "solve_chunk", "best_manipulability", "SOLVERS"]
