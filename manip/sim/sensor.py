"""A simulated force/torque sensor (notes, ch. 1 Fig. 1.13: force control closes its loop on a measured force).

The sensor at a robot frame measures the wrench the environment exerts on the robot through the
contact spheres beyond it (on the links of its joint's subtree: those whose load the sensor carries),
as [fx fy fz tx ty tz] in the sensor frame's axes, about its origin; an ideal, massless sensor (the
inertia of the links between the sensor and the contact is not felt).

At sample k the true wrench x_k (at the sample's state) gets Gaussian noise of standard deviation
``noise`` (numpy ``default_rng(seed)``), then, with a ``cutoff`` fc [Hz], a first-order low-pass in
its exact zero-order-hold form: y_{k+1} = y_k + alpha (x_k + noise_k - y_k), alpha = 1 - exp(-2 pi fc
dt), y_0 = 0 (the filter at rest at t = 0). The reading at sample k is y_k with a filter (so a force
step at t = 0 reads F (1 - exp(-2 pi fc t_k))), x_k + noise_k without.
"""

from __future__ import annotations

import math

import numpy as np

from .._util import checks as _checks
from ..errors import ArgumentError, ArgumentTypeError
from ..robot.robot import Robot
from .contact import ContactModel


class ForceSensor:
    """A force/torque sensor at ``frame`` (default the end effector) for ``simulate(..., sensor=)``.

    Args:
        noise: the noise's standard deviation: one number for all six components, (force [N],
            torque [N m]), or six numbers; 0: none.
        cutoff: the first-order filter's cutoff frequency [Hz], or None (no filter).
        seed: the noise generator's seed (``numpy.random.default_rng(seed)``).
    """

    def __init__(self, frame: str | None = None, noise=0.0, cutoff: float | None = None, seed: int = 0):
        if frame is not None and not isinstance(frame, str):
            raise ArgumentTypeError("frame", "a robot frame name or None", type(frame).__name__, frame)
        self.frame = frame
        self.noise = _std(noise)
        self.cutoff = None if cutoff is None else _checks.positive(cutoff, "cutoff")
        self.seed = _checks.seed(seed, generator=False)

    def __repr__(self) -> str:
        return f"ForceSensor({self.frame or 'ee'}, noise={self.noise.tolist()}, cutoff={self.cutoff}, seed={self.seed})"

    def bind(self, robot: Robot, dt: float, contact: ContactModel | None) -> SensorState:
        """The sensor's state for one run of ``robot`` at step dt (FrameNotFound for an unknown frame)."""
        return SensorState(self, robot, dt, contact)


class SensorState:
    """One run's sensor: :meth:`read` gives the reading at each sample, in order."""

    def __init__(self, sensor: ForceSensor, robot: Robot, dt: float, contact: ContactModel | None):
        self.frame = robot.ee if sensor.frame is None else sensor.frame
        self.fid = robot.frame_id(self.frame)
        model = robot.model
        below = set(model.subtrees[model.frames[self.fid].parentJoint])
        self.seen: set[int] = set()
        if contact is not None:
            self.seen = {s for s, (fid, *_) in enumerate(contact.spheres) if model.frames[fid].parentJoint in below}
            if not self.seen:
                raise ArgumentError(
                    f"sensor at {self.frame!r}: none of the contact spheres ({', '.join(contact.frames)}) is on a "
                    "link beyond it, so it would read nothing",
                    argument="sensor",
                )
        self.contact = contact
        self.mask = np.array([s in self.seen for s in range(len(contact.spheres))]) if contact is not None else None
        self.std = sensor.noise if sensor.noise.any() else None
        self.rng = np.random.default_rng(sensor.seed)
        self.alpha = None if sensor.cutoff is None else 1.0 - math.exp(-2.0 * math.pi * sensor.cutoff * dt)
        self.y = np.zeros(6)

    def true_wrench(self) -> np.ndarray:
        """The seen contacts' wrench at the contact model's last evaluated state (sensor axes, about its origin)."""
        c = self.contact
        if c is None or not c.count:
            return np.zeros(6)
        out = np.empty(12)
        c.kernel.wrench(c.hit_rows, c.count, self.mask, c.placement(self.fid), out)
        return out[6:]

    def read(self) -> np.ndarray:
        x = self.true_wrench()
        if self.std is not None:
            x = x + self.std * self.rng.standard_normal(6)
        if self.alpha is None:
            return x
        out = self.y.copy()
        self.y += self.alpha * (x - self.y)
        return out


def _std(noise) -> np.ndarray:
    if isinstance(noise, bool):
        raise ArgumentTypeError("noise", "a number, (force, torque) or 6 numbers", "bool", noise)
    a = _checks.array(np.atleast_1d(noise) if np.ndim(noise) == 0 else noise, (-1,), "noise")
    if a.size not in (1, 2, 6) or (a < 0).any():
        raise ArgumentError(
            argument="noise", value=noise, expected="standard deviations >= 0: 1, 2 (force, torque) or 6"
        )
    return np.repeat(a, 3) if a.size == 2 else np.broadcast_to(a, 6).copy()


__all__ = ["ForceSensor", "SensorState"]
