"""What a run records: the samples' arrays and the contact quantities (private to sim but for ContactRecord)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._util import checks as _checks
from .contact import ContactModel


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

    __slots__ = ("t", "state", "q", "v", "a", "tau", "limited", "q_ref", "wrench", "contact")

    def __init__(self, n: int, dt: float, nq: int, nv: int, tracked: bool, sensed: bool, contact: ContactModel | None):
        self.t = np.arange(n + 1) * dt
        self.state = np.empty((n + 1, nq + 3 * nv))  # rows [q | v | a | tau], filled by manip.sim.steps
        self.q, self.v = self.state[:, :nq], self.state[:, nq : nq + nv]
        self.a, self.tau = self.state[:, nq + nv : nq + 2 * nv], self.state[:, nq + 2 * nv :]
        self.limited = np.zeros((n + 1, nv), dtype=bool)
        self.q_ref = np.empty((n + 1, nq)) if tracked else None
        self.wrench = np.empty((n + 1, 6)) if sensed else None
        self.contact = ContactSamples(n, contact) if contact is not None else None


class ContactSamples:
    """The arrays of a :class:`ContactRecord`, packed in one [N+1 x RECORD_COLS] array filled row by
    row by the compiled :func:`manip.sim.kernel.record` (columns in its doc)."""

    def __init__(self, n: int, contact: ContactModel):
        self.rows = np.zeros((n + 1, contact.kernel.RECORD_COLS))
        self.rows[:, 13:22] = np.nan
        self.all = np.ones(len(contact.spheres), dtype=bool)
        self.record_row = contact.kernel.record

    def write(self, k: int, contact: ContactModel, tool: int) -> None:
        """Row k from the contact model's last evaluation (the sample's state); nothing out of contact."""
        if contact.count:
            self.record_row(contact.hit_rows, contact.count, self.all, contact.placement(tool), self.rows[k])

    def record(self) -> ContactRecord:
        r = self.rows
        return ContactRecord(
            r[:, 0:6], r[:, 6:12], r[:, 12], r[:, 13:16], r[:, 16:19], r[:, 19:22], r[:, 23] > 0.5, r[:, 22]
        )


__all__ = ["ContactRecord", "Samples", "ContactSamples"]
