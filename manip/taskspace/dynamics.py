"""Task-space (operational-space) dynamics of a frame: Lambda, mu, p, J_bar and N (Khatib 1987).

The joint-space dynamics of the notes' chapter 6, M(q) a + C(q, v) v + g(q) = tau, seen at a frame
whose task velocity is x_dot = J v (rows [vx vy vz wx wy wz], world axes, the velocity of the
frame's origin: the course's Jacobian; ``task`` keeps some rows), become

    Lambda(q) x_ddot + mu(q, v) + p(q) = F,      tau = J^T F,

with the task acceleration x_ddot = J a + dJ v and

* Lambda = (J M^-1 J^T)^-1: the operational-space inertia (kg along a direction, kg m^2 about one);
* mu = Lambda (J M^-1 C v - dJ v): the task's Coriolis and centrifugal force;
* p = Lambda J M^-1 g: the task's gravity force (J^-T g for a square J);
* J_bar = M^-1 J^T Lambda: the dynamically consistent inverse of J (J J_bar = I);
* N = I - J_bar J: the torque-level null-space projector. A torque N^T tau_0 produces no task
  acceleration: a redundant arm's posture task runs in it (the Panda's elbow).

Everything is built from Pinocchio's M^-1 (``computeMinverse``, rotor inertia included), its frame
Jacobian and Jacobian time variation (``getFrameJacobianTimeVariation``) and its nonlinear effects;
only the m x m task inverse is taken here. Friction is not part of these terms (a controller feeds it
forward separately, as the joint-space controllers do).

Near a singularity Lambda blows up (the arm cannot be accelerated along the lost direction by any
finite force). The policy: where the smallest eigenvalue of J M^-1 J^T falls below ``SINGULAR_TOL``
times its largest, the damped inverse (J M^-1 J^T + damping I)^-1 is used with ``damping`` =
``DEFAULT_DAMPING`` (or the damping passed), the result reports it, and a
:class:`~manip.errors.SingularityWarning` names the lost task directions (from
:func:`manip.kinematics.singular_directions`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..errors import ArgumentError, SingularityWarning
from ..kinematics import singular_directions, task_rows
from ..robot.robot import Robot

#: Eigenvalue ratio of J M^-1 J^T below which the task is treated as singular (about a 1e-4 ratio of
#: the Jacobian's singular values for an arm of even mass).
SINGULAR_TOL = 1e-8
#: The damping [in J M^-1 J^T's units: 1/kg, 1/(kg m^2)] added to J M^-1 J^T at a singularity.
DEFAULT_DAMPING = 1e-4

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class TaskDynamics(NamedTuple):
    """The task-space terms of one frame at one state (see the module doc for the definitions).

    Attributes:
        frame: the frame's name.  task: the rows of [vx vy vz wx wy wz] kept (m of them).
        J [m x nv]: the task Jacobian (world axes).  dJv [m]: dJ/dt v (x_ddot = J a + dJv).
        Minv [nv x nv]: M(q)^-1.  Lambda [m x m], mu [m], p [m]: the operational-space inertia, bias
        and gravity forces.  J_bar [nv x m]: the dynamically consistent inverse.  N [nv x nv]: the
        torque-level null-space projector (a null-space torque is N^T tau_0).
        damping: the damping used in Lambda's inverse (0.0 when the task is regular).
        lost [k x m]: the singular task directions (unit rows; empty (0, m) when regular).

    An immutable tuple of fresh arrays: each call of :func:`task_dynamics` allocates its own, shared
    with nothing (a controller calls it at every step: a frozen dataclass with read-only views cost
    more than the arithmetic).
    """

    frame: str
    task: list[int]
    J: np.ndarray
    dJv: np.ndarray
    Minv: np.ndarray
    Lambda: np.ndarray
    mu: np.ndarray
    p: np.ndarray
    J_bar: np.ndarray
    N: np.ndarray
    damping: float
    lost: np.ndarray

    def force(self, xdd: ArrayLike) -> np.ndarray:
        """The task force F [m] that gives the task acceleration ``xdd`` [m]: Lambda xdd + mu + p."""
        return self.Lambda @ _checks.array(xdd, (len(self.task),), "xdd") + self.mu + self.p

    def torques(self, F: ArrayLike) -> np.ndarray:
        """Joint torques J^T F [nv] of a task force ``F`` [m]."""
        return self.J.T @ _checks.array(F, (len(self.task),), "F")


def task_dynamics(
    robot: Robot,
    q: ArrayLike,
    v: ArrayLike | None = None,
    frame: str | None = None,
    task: Iterable[int] | str | None = None,
    damping: float | None = None,
) -> TaskDynamics:
    """Operational-space inertia, bias and gravity of ``frame`` (default: the end effector) at (q, v).

    Args:
        q [nq], v [nv] (default: at rest; mu = 0 and dJv = 0).
        task: the task rows (a name of :data:`manip.kinematics.TASKS` or row indices; default all six).
        damping: None (the policy of the module doc: damped with :data:`DEFAULT_DAMPING` only at a
            singularity, with a :class:`SingularityWarning`), or a damping >= 0 always added to
            J M^-1 J^T (0: never damped; a singular task then gives non-finite terms, refused).

    Example (the notes' two-link arm, chapter 5, elbow at 90 degrees; Lambda is symmetric and
    positive, and the dynamically consistent inverse is a right inverse of J):
        >>> from manip import Robot
        >>> arm = Robot.load("planar2")
        >>> td = task_dynamics(arm, [0.0, np.pi / 2], task="planar-position")
        >>> td.Lambda.shape, bool(np.allclose(td.Lambda, td.Lambda.T)), bool(np.allclose(td.J @ td.J_bar, np.eye(2)))
        ((2, 2), True, True)
    """
    rows = task_rows(task)
    fid = robot.frame_id(frame)
    q = _state(robot, q, "q", robot.nq)
    moving = v is not None
    v = _state(robot, v, "v", robot.nv) if v is not None else _zeros(robot.nv)
    if damping is not None:
        damping = _checks.positive(damping, "damping", allow_zero=True)
    model, data = robot.model, robot.data
    Mu = pin.computeMinverse(model, data, q)
    if moving:
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
    else:
        pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    J6 = pin.getFrameJacobian(model, data, fid, _LWA)
    dJ6 = pin.getFrameJacobianTimeVariation(model, data, fid, _LWA) if moving else J6
    g = pin.computeGeneralizedGravity(model, data, q)
    h = pin.nonLinearEffects(model, data, q, v) if moving else g
    name = model.frames[fid].name
    idx = _ROWS.get(tuple(rows))
    if idx is None:
        idx = _ROWS.setdefault(tuple(rows), np.array(rows, dtype=np.int64))
    args = (Mu, J6.reshape(6, -1), dJ6.reshape(6, -1), v, g, h, idx, moving)
    lam = damping or 0.0
    nv, m = robot.nv, len(rows)
    out = (
        _empty((nv, nv)),
        _empty((m, nv)),
        _zero(m),
        _empty((m, m)),
        _empty((m, m)),
        _empty(m),
        _empty(m),
        _empty((nv, m)),
        _empty((nv, nv)),
    )
    regular = _kernel().terms(*args, lam, SINGULAR_TOL, out)
    if regular and damping is None:  # regular: the fast path
        lost = _NONE.get(len(rows))
        if lost is None:
            lost = _NONE.setdefault(len(rows), np.zeros((0, len(rows))))
            lost.setflags(write=False)  # shared by every regular result
        return _result(name, rows, out, 0.0, lost)
    J = args[1][rows]
    Minv = np.triu(Mu) + np.triu(Mu, 1).T
    lam, lost = _damping(J @ Minv @ J.T, J, damping, name)
    if lam != (damping or 0.0):
        _kernel().terms(*args, lam, SINGULAR_TOL, out)
    if not (np.isfinite(out[4]).all() and np.isfinite(out[5]).all() and np.isfinite(out[6]).all()):
        raise ArgumentError(argument="q", value=q, expected=f"a configuration where the task of {name!r} is defined")
    return _result(name, rows, out, lam, lost)


def _result(name: str, rows: list[int], out: tuple, lam: float, lost: np.ndarray) -> TaskDynamics:
    Minv, J, dJv, _, Lambda, mu, p, J_bar, N = out
    return TaskDynamics(name, rows, J, dJv, Minv, Lambda, mu, p, J_bar, N, lam, lost)


def _state(robot: Robot, x: ArrayLike, name: str, n: int) -> np.ndarray:
    """``x`` as a float array [n], checked: the common case (a finite float64 vector) in one test."""
    if type(x) is np.ndarray and x.dtype == np.float64 and x.shape == (n,) and math.isfinite(math.fsum(x.tolist())):
        return x
    return robot.check_q(x, name) if name == "q" else robot.check_v(x, name)


_empty, _zero = np.empty, np.zeros
_ROWS: dict[tuple[int, ...], np.ndarray] = {}
_NONE: dict[int, np.ndarray] = {}
_ZEROS: dict[int, np.ndarray] = {}


def _zeros(n: int) -> np.ndarray:
    z = _ZEROS.get(n)
    if z is None:
        z = _ZEROS.setdefault(n, np.zeros(n))
        z.setflags(write=False)
    return z


def _kernel():
    from . import kernel  # numba: compiled (or loaded from its cache) on the first call

    return kernel


def task_inertia(
    robot: Robot, q: ArrayLike, frame: str | None = None, task: Iterable[int] | str | None = None
) -> np.ndarray:
    """Lambda(q) [m x m] of :func:`task_dynamics` (the Toolbox's ``inertia_x`` with the geometric Jacobian)."""
    return task_dynamics(robot, q, frame=frame, task=task).Lambda


def task_mass(
    robot: Robot, q: ArrayLike, direction: ArrayLike, frame: str | None = None, point: ArrayLike | None = None
) -> float:
    """The effective mass [kg] a force along the unit world ``direction`` meets at ``frame``'s origin
    (or at the world ``point`` rigidly attached to that frame's body): 1 / (n^T J M^-1 J^T n), with J
    the linear (point) Jacobian. It is inf where the arm cannot move along n at all (a singularity).

    This is the mass of the notes' "mass against a spring" that a contact of stiffness k_e sees: the
    contact rings at sqrt(k_e / m) (chapter 8's second-order terms).
    """
    n = _checks.array(direction, (3,), "direction")
    norm = math.sqrt(float(n @ n))
    if not math.isfinite(norm) or abs(norm - 1.0) > 1e-6:
        raise ArgumentError(argument="direction", value=direction, expected="a unit vector (|n| = 1)")
    fid = robot.frame_id(frame)
    q = robot.check_q(q)
    model, data = robot.model, robot.data
    Mu = pin.computeMinverse(model, data, q)
    Minv = np.triu(Mu) + np.triu(Mu, 1).T
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    J = pin.getFrameJacobian(model, data, fid, _LWA).reshape(6, robot.nv)
    Jp = J[:3]
    if point is not None:
        r = _checks.array(point, (3,), "point") - data.oMf[fid].translation
        Jp = Jp - np.cross(r, J[3:].T).T  # v_point = v_origin + w x r = v_origin - r x w
    jn = n @ Jp
    inv_mass = float(jn @ Minv @ jn)
    return 1.0 / inv_mass if inv_mass > 0.0 else math.inf


def _damping(A: np.ndarray, J: np.ndarray, damping: float | None, frame: str) -> tuple[float, np.ndarray]:
    """(the damping to add to A = J M^-1 J^T, the lost task directions [k x m]), where the kernel's
    cheap test could not prove the task regular (or a damping was given)."""
    lost = _lost(A, J)
    if damping is not None and damping > 0.0:
        return damping, lost
    if len(lost) == 0:
        return 0.0, lost
    if damping == 0.0:
        raise ArgumentError(
            argument="damping",
            value=0.0,
            expected=f"a damping > 0 (or None): the task of {frame!r} is singular along {_fmt(lost)}",
        )
    warnings.warn(
        f"task_dynamics: the task of {frame!r} is singular along {_fmt(lost)}; Lambda is damped "
        f"with damping = {DEFAULT_DAMPING:g} (the task inertia along it is bounded, not infinite)",
        SingularityWarning,
        stacklevel=3,
    )
    return DEFAULT_DAMPING, lost


def _lost(A: np.ndarray, J: np.ndarray) -> np.ndarray:
    """The lost task directions: where J M^-1 J^T's eigenvalues fall below SINGULAR_TOL times the
    largest; named by the Jacobian's own singular directions when it has them."""
    w = np.linalg.eigvalsh(A)
    if w[0] >= SINGULAR_TOL * max(w[-1], 1e-300):
        return np.zeros((0, A.shape[0]))
    lost = singular_directions(J, tol=math.sqrt(SINGULAR_TOL))
    if len(lost):
        return lost
    vals, vecs = np.linalg.eigh(A)
    return vecs[:, vals < SINGULAR_TOL * max(vals[-1], 1e-300)].T


def _fmt(lost: np.ndarray) -> str:
    return ", ".join(str(np.round(d, 3).tolist()) for d in lost)
