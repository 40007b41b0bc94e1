"""The chain to an IK frame as a robot of its own (private to manip.ik).

Numerical IK works on robots whose configuration is a vector of bounded joint values (nq = nv, finite
limits). A robot with other joints elsewhere (Tiago's wheels, a free-flying base) or with continuous
joints in the chain (Kinova Gen2, Bravo 7: Pinocchio stores their angle as cos, sin) gets a view: the
joints that do not move the frame are locked (``pin.buildReducedModel``, at the neutral
configuration; they do not change the frame's pose), and each continuous joint of the chain becomes a
revolute joint with limits [-pi, pi] (every angle is one of those). The view's FK of the frame equals
the robot's; ``embed`` puts a solution back into the robot's q (an angle as its cos, sin), keeping the
other joints' values from a reference configuration.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ...errors import RobotError
from ...robot.robot import Robot
from ...urdf.joints import JointKind, joint_kind
from .cache import cache_of

_CONTINUOUS = JointKind.CONTINUOUS


class ChainView:
    """A Robot over the chain to one frame, and the maps between its q and the robot's."""

    def __init__(self, robot, frame: str | None):
        model = robot.model
        name = model.frames[robot.frame_id(frame)].name
        chain = set(robot.chain_joint_ids(frame))
        if not chain:
            raise RobotError(f"{robot.name}: no joint moves frame {name!r}", robot=robot.name)
        for jid in sorted(chain):
            jm = model.joints[jid]
            if not (jm.nq == jm.nv == 1 or joint_kind(jm) is _CONTINUOUS):
                raise RobotError(
                    f"{robot.name}: numerical IK needs revolute, continuous or prismatic joints in the "
                    f"chain to {name!r}; {model.names[jid]!r} is {jm.shortname()}",
                    robot=robot.name,
                )
        lock = [jid for jid in range(1, model.njoints) if jid not in chain]
        reduced = pin.buildReducedModel(model, lock, pin.neutral(model)) if lock else pin.Model(model)
        self.robot = Robot(_revolute(reduced), ee=name, name=f"{robot.name} (chain to {name})")
        self.frame = name
        # (index in the robot's q, index in the view's q, continuous) per chain joint
        self._map = []
        for jid in sorted(chain):
            jm, sub = model.joints[jid], self.robot.model.joints[self.robot.model.getJointId(model.names[jid])]
            self._map.append((jm.idx_q, sub.idx_q, joint_kind(jm) is _CONTINUOUS))
        self._neutral = pin.neutral(model)

    def restrict(self, q: np.ndarray) -> np.ndarray:
        """The view's q [n] of a robot configuration q [nq]."""
        out = np.empty(self.robot.nq)
        for i, k, cont in self._map:
            out[k] = math.atan2(q[i + 1], q[i]) if cont else q[i]
        return out

    def embed(self, x: np.ndarray, reference: np.ndarray | None = None) -> np.ndarray:
        """The robot's q [nq] with the chain at the view's x [n], the rest from ``reference`` (or neutral)."""
        q = (self._neutral if reference is None else reference).copy()
        for i, k, cont in self._map:
            if cont:
                q[i], q[i + 1] = math.cos(x[k]), math.sin(x[k])
            else:
                q[i] = x[k]
        return q


def needed(robot) -> bool:
    """True when numerical IK must go through a ChainView: nq != nv, or a joint limit is not finite."""
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    return robot.nq != robot.nv or not (np.isfinite(lo).all() and np.isfinite(hi).all() and (hi - lo < 1e10).all())


def view(robot, frame: str | None) -> ChainView:
    """The robot's ChainView for ``frame`` (cached per robot)."""
    cache = cache_of(robot).views
    fid = robot.frame_id(frame)
    if fid not in cache:
        cache[fid] = ChainView(robot, frame)
    return cache[fid]


def _revolute(model: pin.Model) -> pin.Model:
    """A copy of ``model`` whose continuous joints are revolute about the same axes, with limits [-pi, pi]."""
    if not any(joint_kind(j) is _CONTINUOUS for j in model.joints[1:]):
        return model
    out = pin.Model()
    out.name = model.name
    out.gravity = model.gravity
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))  # (the motion subspaces S)
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        if joint_kind(jm) is _CONTINUOUS:
            new, lo, hi = _revolute_joint(data, jid), np.array([-math.pi]), np.array([math.pi])
        else:
            new = jm
            lo = model.lowerPositionLimit[jm.idx_q : jm.idx_q + jm.nq]
            hi = model.upperPositionLimit[jm.idx_q : jm.idx_q + jm.nq]
        eff = model.effortLimit[jm.idx_v : jm.idx_v + jm.nv]
        vel = model.velocityLimit[jm.idx_v : jm.idx_v + jm.nv]
        k = out.addJoint(model.parents[jid], new, model.jointPlacements[jid], model.names[jid], eff, vel, lo, hi)
        out.appendBodyToJoint(k, model.inertias[jid], pin.SE3.Identity())
    for f in list(model.frames)[1:]:
        out.addFrame(pin.Frame(f.name, f.parentJoint, f.parentFrame, f.placement, f.type, f.inertia), False)
    return out


_ALIGNED = (pin.JointModelRX, pin.JointModelRY, pin.JointModelRZ)


def _revolute_joint(data: pin.Data, jid: int):
    """The revolute joint about continuous joint ``jid``'s axis (its motion subspace, in the joint's
    frame): RX, RY or RZ along a coordinate axis (RUBX, RUBY, RUBZ), else about the unit axis."""
    axis = np.asarray(data.joints[jid].S).reshape(6)[3:]
    k = int(np.abs(axis).argmax())
    if axis[k] == 1.0:
        return _ALIGNED[k]()
    return pin.JointModelRevoluteUnaligned(*axis)
