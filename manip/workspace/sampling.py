"""Reachable workspace by sampling (course notes, chapter 4: "Workspace is the volume of space that
the end-effector can reach"; for the two-link arm, the ring |l1 - l2| <= r <= l1 + l2)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal, overload

import numpy as np
import pinocchio as pin

from .._util import checks as _checks
from .._util.types import ArrayLike, KinematicModel
from ..distributed import runner as _parallel

if TYPE_CHECKING:
    from ..robot.robot import Robot


@overload
def sample(
    robot: KinematicModel,
    n: int = ...,
    frame: str | None = ...,
    seed: int | None = ...,
    return_q: Literal[False] = ...,
    client: Any = ...,
) -> np.ndarray: ...
@overload
def sample(
    robot: KinematicModel,
    n: int = ...,
    frame: str | None = ...,
    seed: int | None = ...,
    *,
    return_q: Literal[True],
    client: Any = ...,
) -> tuple[np.ndarray, np.ndarray]: ...
def sample(
    robot: KinematicModel,
    n: int = 10000,
    frame: str | None = None,
    seed: int | None = 0,
    return_q: bool = False,
    client: Any = None,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """End-effector (or ``frame``) origins [n x 3, m, world] of n configurations drawn uniformly
    within the joint limits; with ``return_q`` also the configurations [n x nq]. With ``client`` (a
    ``dask.distributed.Client``, an address or ``"local"``) the configurations are drawn here and
    their FK runs on the cluster in chunks: the same points.

    Example (the notes' two-link arm, l1 = l2 = 1: every point within r <= 2):
        >>> from manip import Robot
        >>> points = sample(Robot.load("planar2"), 1000, seed=0)
        >>> points.shape, bool((np.linalg.norm(points, axis=1) <= 2 + 1e-12).all())
        ((1000, 3), True)
    """
    n = _checks.integer(n, "n", 1)
    client = _parallel.check_client(client)
    fid = robot.frame_id(frame)
    Q = robot.random_q(_checks.rng(seed), int(n))
    if client is not None:
        name = robot.model.frames[fid].name
        jobs = [(name, Q[a:b]) for a, b in _parallel.chunk_bounds(len(Q), FK_CHUNK)]
        P = np.concatenate(_parallel.run(_fk_chunk, jobs, client, desc="workspace.sample", objects=(robot,)))
    else:
        P = _points(robot.model, robot.data, fid, Q)
    return (P, Q) if return_q else P


#: configurations per chunk on a cluster (FK costs ~1 us: about 0.2 s)
FK_CHUNK = 200_000


def _points(model, data, fid: int, Q: np.ndarray) -> np.ndarray:
    P = np.empty((len(Q), 3))
    for k, q in enumerate(Q):
        pin.forwardKinematics(model, data, q)
        P[k] = pin.updateFramePlacement(model, data, fid).translation
    return P


def _fk_chunk(robot: Robot, job) -> np.ndarray:
    """The points of one chunk of configurations, on a worker (``robot`` rebuilt there from its spec)."""
    frame, Q = job
    return _points(robot.model, robot.data, robot.frame_id(frame), Q)


def bounds(
    robot: Robot, n: int = 10000, frame: str | None = None, seed: int | None = 0
) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned bounds (lower [3], upper [3]) [m] of the sampled workspace (an inner estimate)."""
    P = sample(robot, n, frame, seed)
    return P.min(axis=0), P.max(axis=0)


def radial_range(
    robot: Robot, n: int = 10000, frame: str | None = None, seed: int | None = 0, center: ArrayLike = (0.0, 0.0, 0.0)
) -> tuple[float, float]:
    """(min, max) distance [m] of sampled workspace points from ``center`` (the two-link ring's radii)."""
    P = sample(robot, n, frame, seed) - np.asarray(center, dtype=float)
    r = np.linalg.norm(P, axis=1)
    return float(r.min()), float(r.max())


__all__ = ["sample", "bounds", "radial_range"]
