"""The rigid-contact reference: a tool point held on a plane by Pinocchio's own constraint dynamics.

:func:`rigid_contact` simulates the limit k_e -> infinity of :mod:`manip.sim.contact`'s compliant
model with ``pin.constraintDynamics`` (a ``RigidConstraintModel`` of type CONTACT_3D, solved with
the contact Cholesky factorisation; ``pin.initConstraintDynamics`` first). A 3D point contact holds
the point in place: a stuck contact (infinite friction). For a frictionless contact (``sliding=True``)
the point is held to a carriage that slides on the plane: two prismatic joints along the plane's
tangents, added to a copy of the model, carrying ``carriage_mass`` (a millionth of the robot's
mass by default); the constraint then fixes the normal only, and the carriage's inertia perturbs
the tangential motion by that fraction. The constraint is bilateral: a reference run whose normal
force turns to pulling is refused (the compliant model would lift off there).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..collision.obstacles import plane_pose
from ..errors import ArgumentError
from ..robot.robot import Robot


@dataclass(frozen=True)
@_checks.read_only_arrays
class RigidResult:
    """A rigid-contact run, N + 1 samples: t [s]; q [N+1 x nq], v [N+1 x nv] (the robot's joints);
    point [N+1 x 3] (the tool point, world); force [N+1 x 3] (the contact force on the robot, world)
    and normal_force [N+1] (its component along the plane's normal, N)."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    point: np.ndarray
    force: np.ndarray
    normal_force: np.ndarray


def rigid_contact(
    robot: Robot,
    controller: Callable[[float, np.ndarray, np.ndarray], ArrayLike],
    duration: float,
    dt: float,
    q0: ArrayLike,
    normal: ArrayLike = (0.0, 0.0, 1.0),
    offset: float = 0.0,
    frame: str | None = None,
    sliding: bool = True,
    carriage_mass: float | None = None,
) -> RigidResult:
    """``robot`` under ``controller`` (t, q, v) -> tau with the origin of ``frame`` (default the end
    effector) held on the plane {n . x = offset} (rk4 at dt on Pinocchio's constraint dynamics, no
    motor friction). The point must lie on the plane at q0 (within 1 um); the robot starts at rest."""
    n_steps = int(round(_checks.positive(duration, "duration") / _checks.positive(dt, "dt")))
    q0 = _checks.array(q0, (robot.nq,), "q0")
    T_plane = plane_pose(normal, offset, "reference plane")
    fid = robot.frame_id(frame)
    p0 = robot.fk(q0, frame=frame)[:3, 3]
    n = T_plane[:3, 2]
    if abs(n @ p0 - n @ T_plane[:3, 3]) > 1e-6:
        raise ArgumentError(
            argument="q0",
            value=q0,
            expected=f"a configuration with the point on the plane (it is {n @ p0 - offset:.3g} m off)",
        )
    model = pin.Model(robot.model)
    f = model.frames[fid]
    if sliding:
        mc = 1e-6 * robot.mass if carriage_mass is None else _checks.positive(carriage_mass, "carriage_mass")
        j1 = model.addJoint(0, pin.JointModelPX(), pin.SE3(T_plane[:3, :3], T_plane[:3, 3]), "reference_carriage_x")
        j2 = model.addJoint(j1, pin.JointModelPY(), pin.SE3.Identity(), "reference_carriage_y")
        model.appendBodyToJoint(j2, pin.Inertia(mc, np.zeros(3), mc * 1e-6 * np.eye(3)), pin.SE3.Identity())
        tangential = T_plane[:3, :2].T @ (p0 - T_plane[:3, 3])
        q, anchor = np.concatenate([q0, tangential]), (j2, pin.SE3.Identity())
    else:
        q, anchor = q0.copy(), (0, pin.SE3(np.eye(3), p0))
    constraint = pin.RigidConstraintModel(
        pin.ContactType.CONTACT_3D, model, f.parentJoint, f.placement, anchor[0], anchor[1], pin.LOCAL_WORLD_ALIGNED
    )
    constraint.setBaumgarteCorrectorParameters(pin.BaumgarteCorrectorParameters(0.0, 0.2 / dt))  # velocity drift only
    return _run(robot, model, constraint, controller, q, n_steps, dt, n, fid)


def _run(robot, model, constraint, controller, q, n_steps, dt, n, fid) -> RigidResult:
    """The rk4 loop on the constrained dynamics (the controller's torque held over each step)."""
    data = model.createData()
    models = pin.StdVec_RigidConstraintModel()
    models.append(constraint)
    datas = pin.StdVec_RigidConstraintData()
    datas.append(constraint.createData())
    pin.initConstraintDynamics(model, data, models, datas)
    settings = pin.ProximalSettings(1e-12, 1e-12, 1e-8, 50)  # proximal: a rank-deficient constraint too
    nr, extra = robot.nv, model.nv - robot.nv
    v = np.zeros(model.nv)
    t = np.arange(n_steps + 1) * dt
    Q, V, P, F = (
        np.empty((n_steps + 1, robot.nq)),
        np.empty((n_steps + 1, nr)),
        np.empty((n_steps + 1, 3)),
        np.empty((n_steps + 1, 3)),
    )

    def accel(qq, vv, tau):
        return pin.constraintDynamics(model, data, qq, vv, tau, models, datas, settings)

    for k in range(n_steps + 1):
        tau = np.concatenate([np.asarray(controller(t[k], q[:nr], v[:nr]), dtype=float), np.zeros(extra)])
        a1 = accel(q, v, tau)
        Q[k], V[k], F[k] = q[:nr], v[:nr], np.array(datas[0].contact_force.linear)  # on joint1: the robot
        P[k] = (
            robot.fk(q[:nr])[:3, 3]
            if fid == robot.frame_id()
            else robot.fk(q[:nr], frame=model.frames[fid].name)[:3, 3]
        )
        if F[k] @ n < 0:
            raise ArgumentError(
                f"rigid_contact: the contact pulls at t = {t[k]:.4g} s ({F[k] @ n:.3g} N along the normal): "
                "the tool would lift off, which the bilateral reference does not model",
                argument="controller",
            )
        if k == n_steps:
            break
        h = 0.5 * dt
        a2 = accel(q + h * v, v + h * a1, tau)
        a3 = accel(q + h * (v + h * a1), v + h * a2, tau)
        a4 = accel(q + dt * (v + h * a2), v + dt * a3, tau)
        q, v = (
            q + dt / 6 * (v + 2 * (v + h * a1) + 2 * (v + h * a2) + (v + dt * a3)),
            v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4),
        )
    return RigidResult(t, Q, V, P, F, F @ n)


__all__ = ["rigid_contact", "RigidResult"]
