"""URDF -> standard DH table (course notes, chapter 3: assigning frames by common normals).

From the joint axes of a serial chain at its zero configuration (each a line: a point and a
direction, the joint's positive sense), DH frames are assigned as the notes do:

* z_{i-1} lies along joint i's axis (in its positive sense, so no joint changes sign);
* x_i lies along the common normal from z_{i-1} to z_i, and O_i where it meets z_i;
* when z_{i-1} and z_i intersect, x_i = z_{i-1} x z_i (sign chosen to follow x_{i-1}) and O_i is the
  intersection point; when they are parallel, the common normal through O_{i-1} is taken (d_i = 0);
  when they coincide, frame i takes frame i-1's x and origin;
* frame 0 is placed where x_1 meets z_0 with x_0 = x_1 (so d_1 = theta_1 = 0), and frame n at the
  tip link's origin, x_n along the normal from z_{n-1} to it and z_n as close to the tip's z as x_n
  allows (so a two-link arm's a_2 is its second link).

The table's base transform is frame 0 in the chosen base link, its tool transform the tip link in
frame n: together they absorb what DH cannot express, so the table's FK equals the URDF's. Masses,
centres of mass and inertias of the moving bodies are carried over into the DH frames.

Like DH itself, this is ill-conditioned for nearly (not exactly) parallel consecutive axes: the
common normal then lies far away and d_i grows as 1 / angle. Axes within 1e-9 rad of parallel are
treated as parallel, which costs up to ~1e-9 m of FK accuracy in that case only.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from ..dh.table import DHJoint, DHTable, dh_matrix
from ..dh.validate import moments_are_physical
from ..errors import URDFError
from .ee import default_ee
from .joints import JointKind, joint_kind
from .read import load

_EPS = 1e-9  # |z_prev x z_next| below this: parallel axes
_EPS_LEN = 1e-9  # [m] distances below this (1 nm): intersecting / coincident


def to_dh(source, base_link: str | None = None, tip_link: str | None = None, name: str | None = None) -> DHTable:
    """Standard DH table of the serial chain from ``base_link`` to ``tip_link`` of a URDF.

    Args:
        source: URDF path or XML text (read strictly, see :func:`manip.urdf.load`), or a pin.Model.
        base_link: first link of the chain (default: the URDF's root link).
        tip_link: last link (default: the end effector chosen by :func:`manip.robot.default_ee`).
        name: name of the table (default: the URDF's robot name).

    Raises:
        URDFError: unknown links, a joint of the chain that is not 1-DOF revolute or prismatic, or
            a movable joint above ``base_link``.

    Example:
        >>> from manip.dh import DHJoint, DHTable
        >>> from manip.urdf import from_dh
        >>> rr = DHTable([DHJoint("revolute", a=1.0), DHJoint("revolute", a=0.5)])
        >>> back = to_dh(from_dh(rr), tip_link="tool")
        >>> [round(j.a, 6) for j in back.joints]
        [1.0, 0.5]
    """
    # the chain's kinematics (and its inertias, as they are) are what is extracted: published models
    # whose inertias break the triangle inequality are read too
    model = source if isinstance(source, pin.Model) else load(source, inertia_check="psd")
    frames = {f.name: k for k, f in enumerate(model.frames)}
    if base_link is None:  # the URDF's root link, attached to Pinocchio's universe
        base_link = model.frames[1].name if model.nframes > 1 else "universe"
    if tip_link is None:
        tip_link = default_ee(model)
    for link, arg in ((base_link, "base_link"), (tip_link, "tip_link")):
        if link not in frames:
            raise URDFError(f"{arg} {link!r} not found; links: {', '.join(_bodies(model))}")
    data = model.createData()
    q0 = pin.neutral(model)
    pin.computeJointJacobians(model, data, q0)
    pin.updateFramePlacements(model, data)
    base_f, tip_f = model.frames[frames[base_link]], model.frames[frames[tip_link]]
    chain = _chain(model, base_f.parentJoint, tip_f.parentJoint, base_link, tip_link)
    T_w_base = data.oMf[frames[base_link]].homogeneous
    T_base_w = np.linalg.inv(T_w_base)

    lines = []
    for jid in chain:
        J = pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.WORLD).reshape(6, model.nv)
        col = J[:, model.joints[jid].idx_v]
        revolute = np.linalg.norm(col[3:]) > _EPS
        direction = col[3:] if revolute else col[:3]
        direction = T_base_w[:3, :3] @ (direction / np.linalg.norm(direction))
        point = (T_base_w @ np.append(data.oMi[jid].translation, 1.0))[:3]
        lines.append((point, direction, revolute))
    T_base_tip = T_base_w @ data.oMf[frames[tip_link]].homogeneous
    F = _dh_frames(lines, T_base_tip)

    joints = []
    for k, jid in enumerate(chain):
        A = np.linalg.solve(F[k], F[k + 1])
        theta, d, a, alpha = _dh_params(A)
        joints.append(_joint(model, jid, lines[k][2], (theta, d, a, alpha), F[k + 1], data, T_base_w))
    physical = all(j.inertia is None or moments_are_physical(np.array(j.inertia)) for j in joints)
    return DHTable(
        tuple(joints),
        convention="standard",
        name=name or model.name,
        base=F[0],
        tool=np.linalg.solve(F[-1], T_base_tip),
        inertia_check="physical" if physical else "psd",
    )


def _bodies(model) -> list[str]:
    return [f.name for f in model.frames if f.type == pin.FrameType.BODY]


def _chain(model, base_joint: int, tip_joint: int, base_link: str, tip_link: str) -> list[int]:
    """Ids of the movable joints from the base link's joint (excluded) down to the tip's."""
    chain = []
    j = tip_joint
    while j != base_joint:
        if j == 0:
            raise URDFError(f"tip_link {tip_link!r} is not below base_link {base_link!r}")
        chain.append(j)
        j = model.parents[j]
    chain.reverse()
    if base_joint != 0:
        raise URDFError(f"base_link {base_link!r} is moved by joint {model.names[base_joint]!r}; choose a fixed link")
    for jid in chain:
        jm = model.joints[jid]
        if not (jm.nq == 1 or joint_kind(jm) is JointKind.CONTINUOUS) or jm.nv != 1:
            raise URDFError(
                f"joint {model.names[jid]!r} ({jm.shortname()}) is not a 1-DOF revolute, continuous or prismatic joint"
            )
    if not chain:
        raise URDFError(f"no movable joint between {base_link!r} and {tip_link!r}")
    return chain


def _unit(v):
    return v / np.linalg.norm(v)


def _frame(origin, x, z) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    T[:3, 3] = origin
    return T


def _normal(o_prev, z_prev, x_prev, p_next, z_next):
    """Origin and x axis of the next frame: the common normal from (o_prev, z_prev) to (p_next, z_next)."""
    cross = np.cross(z_prev, z_next)
    if np.linalg.norm(cross) > _EPS:  # skew or intersecting: the unique common normal
        w = p_next - o_prev
        b = z_prev @ z_next
        denom = 1.0 - b * b
        s = (w @ z_prev - b * (w @ z_next)) / denom  # along z_prev
        t = (b * (w @ z_prev) - w @ z_next) / denom  # along z_next
        c_prev, c_next = o_prev + s * z_prev, p_next + t * z_next
        n = _unit(cross)  # the common normal's direction; only its sign is to choose
        along = (c_next - c_prev) @ n
        if abs(along) > _EPS_LEN:  # skew: x_i points from z_{i-1} to z_i
            return c_next, (n if along > 0 else -n)
        return c_next, (n if n @ x_prev >= 0 else -n)  # intersecting
    foot = p_next + ((o_prev - p_next) @ z_next) * z_next  # parallel: the normal through o_prev
    gap = foot - o_prev
    if np.linalg.norm(gap) > _EPS_LEN:
        return foot, _unit(gap)
    return o_prev.copy(), x_prev.copy()  # coincident axes


def _dh_frames(lines, tip: np.ndarray) -> list[np.ndarray]:
    """DH frames 0..n (base-link coordinates) from the joint lines [(point, direction, revolute)]."""
    p1, z0, _ = lines[0]
    helper = np.array([1.0, 0.0, 0.0]) if abs(z0[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x0 = _unit(helper - (helper @ z0) * z0)
    origins, xs, zs = [p1.copy()], [x0], [z0]
    for p_next, z_next, _ in lines[1:]:
        o, x = _normal(origins[-1], zs[-1], xs[-1], p_next, z_next)
        x = _unit(x - (x @ z_next) * z_next)
        origins.append(o)
        xs.append(x)
        zs.append(z_next)
        if len(origins) == 2:  # frame 0 where x_1 meets z_0, with x_0 = x_1
            origins[0] = p1 + ((o - p1) @ z0) * z0
            xs[0] = _unit(x - (x @ z0) * z0)
    o, z = origins[-1], zs[-1]  # frame n: at the tip when DH allows (x_n from z_{n-1} to the tip)
    d = (tip[:3, 3] - o) @ z
    r = tip[:3, 3] - o - d * z
    r = r - (r @ z) * z  # once more: a tiny offset's direction must be exactly normal to z
    if np.linalg.norm(r) <= 1e-9:  # the tip is on the axis (to 1 nm): the tool keeps the offset
        r = np.zeros(3)
    x = _unit(r) if np.linalg.norm(r) > 0 else xs[-1]
    zn = tip[:3, 2] - (tip[:3, 2] @ x) * x  # as close to the tip's z as x_n allows
    zn = _unit(zn) if np.linalg.norm(zn) > 1e-6 else z  # below: the tip's z along x_n, zn ill-conditioned
    origins.append(o + d * z + r)
    xs.append(x)
    zs.append(zn)
    return [_frame(o, x, z) for o, x, z in zip(origins, xs, zs)]


def _dh_params(A: np.ndarray) -> tuple[float, float, float, float]:
    """(theta, d, a, alpha) of a transform Rz(theta) Tz(d) Tx(a) Rx(alpha), checked."""
    theta = float(np.arctan2(A[1, 0], A[0, 0]))
    alpha = float(np.arctan2(A[2, 1], A[2, 2]))
    d = float(A[2, 3])
    a = float(A[0, 3] * np.cos(theta) + A[1, 3] * np.sin(theta))
    err = np.abs(dh_matrix(a, alpha, d, theta) - A).max()
    if err > 1e-7:  # cannot happen for frames built by _dh_frames; guard against silent nonsense
        raise URDFError(f"internal: frames are not DH-related (residual {err:.3g})")
    return theta, d, a, alpha


def _joint(model, jid, revolute, params, F_i, data, T_base_w) -> DHJoint:
    theta, d, a, alpha = params
    lo, hi = (
        model.lowerPositionLimit[model.joints[jid].idx_q],
        model.upperPositionLimit[model.joints[jid].idx_q],
    )
    continuous = joint_kind(model.joints[jid]) is JointKind.CONTINUOUS
    bounded = np.isfinite([lo, hi]).all() and hi - lo < 1e10 and not continuous
    limits = (float(lo), float(hi)) if bounded else None  # a continuous joint's table row has none
    vel = float(model.velocityLimit[model.joints[jid].idx_v])
    eff = float(model.effortLimit[model.joints[jid].idx_v])
    inertia = model.inertias[jid]
    kw: dict[str, Any] = {}
    if inertia.mass > 0:
        T_i_j = np.linalg.solve(F_i, T_base_w @ data.oMi[jid].homogeneous)  # body frame in DH frame i
        R = T_i_j[:3, :3]
        I_c = R @ inertia.inertia @ R.T
        kw = dict(
            mass=float(inertia.mass),
            com=tuple(float(c) for c in T_i_j[:3, :3] @ inertia.lever + T_i_j[:3, 3]),
            inertia=tuple(tuple(float(x) for x in row) for row in 0.5 * (I_c + I_c.T)),
        )
    return DHJoint(
        "revolute" if revolute else "prismatic",
        a=a,
        alpha=alpha,
        d=d,
        theta=theta,
        name=model.names[jid],
        limits=limits,
        velocity=vel if 0 < vel < 1e10 else None,
        effort=eff if 0 < eff < 1e10 else None,
        **kw,
    )
