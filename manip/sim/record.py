"""What a run records: the samples' arrays and the contact quantities (private to sim but for ContactRecord)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._util import checks as _checks
from .contact import ContactModel
from .sensor import wrench_about


@dataclass(frozen=True)
@_checks.read_only_arrays
class ContactRecord:
    """The contact at each sample of a run (at the sample's state), N + 1 rows.

    Attributes:
        wrench_world [N+1 x 6]: the wrench the environment exerts on the robot, summed over the touching
            spheres, in world axes about the tool frame's origin (the robot's end effector).
        wrench_tool [N+1 x 6]: the same wrench in the tool frame's axes.
        penetration [N+1, m]: the deepest sphere's penetration (0 out of contact).
        point [N+1 x 3]: the deepest sphere's contact point (world; NaN out of contact).
        normal [N+1 x 3]: the obstacle's outward normal there (NaN out of contact).
        slip [N+1 x 3]: the tangential (slip) velocity of that point [m/s] (NaN out of contact).
        in_contact [N+1] bool; normal_force [N+1, N]: the sum of the touching spheres' f_n (>= 0).
    """

    wrench_world: np.ndarray
    wrench_tool: np.ndarray
    penetration: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    slip: np.ndarray
    in_contact: np.ndarray
    normal_force: np.ndarray


class Samples:
    """The arrays a run fills, one row per sample k = 0..n at t = k dt."""

    __slots__ = ("t", "q", "v", "a", "tau", "limited", "q_ref", "wrench", "contact")

    def __init__(self, n: int, dt: float, nq: int, nv: int, tracked: bool, sensed: bool, contact: bool):
        self.t = np.arange(n + 1) * dt
        self.q = np.empty((n + 1, nq))
        self.v, self.a, self.tau = np.empty((n + 1, nv)), np.empty((n + 1, nv)), np.empty((n + 1, nv))
        self.limited = np.zeros((n + 1, nv), dtype=bool)
        self.q_ref = np.empty((n + 1, nq)) if tracked else None
        self.wrench = np.empty((n + 1, 6)) if sensed else None
        self.contact = ContactSamples(n) if contact else None


class ContactSamples:
    """The arrays of a :class:`ContactRecord`, filled row by row."""

    def __init__(self, n: int):
        nan3 = np.full((n + 1, 3), np.nan)
        self.wrench_world, self.wrench_tool = np.zeros((n + 1, 6)), np.zeros((n + 1, 6))
        self.penetration, self.normal_force = np.zeros(n + 1), np.zeros(n + 1)
        self.point, self.normal, self.slip = nan3, nan3.copy(), nan3.copy()
        self.in_contact = np.zeros(n + 1, dtype=bool)

    def write(self, k: int, contact: ContactModel, tool: int) -> None:
        """Row k from the contact model's last evaluation (the sample's state); nothing out of contact."""
        hits = contact.hits
        if not hits:
            return
        deep = max(hits, key=lambda h: h.depth)
        M = pin.updateFramePlacement(contact.model, contact.data, tool)
        w = wrench_about(hits, M.translation)
        self.wrench_world[k] = w
        R = M.rotation
        self.wrench_tool[k, :3], self.wrench_tool[k, 3:] = R.T @ w[:3], R.T @ w[3:]
        self.penetration[k], self.point[k], self.normal[k], self.slip[k] = (
            deep.depth,
            deep.point,
            deep.normal,
            deep.slip,
        )
        self.in_contact[k] = True
        self.normal_force[k] = sum(h.normal_force for h in hits)

    def record(self) -> ContactRecord:
        return ContactRecord(
            self.wrench_world,
            self.wrench_tool,
            self.penetration,
            self.point,
            self.normal,
            self.slip,
            self.in_contact,
            self.normal_force,
        )


__all__ = ["ContactRecord", "Samples", "ContactSamples"]
