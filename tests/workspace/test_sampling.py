"""manip.workspace: sampled workspaces against the notes' ring."""

import numpy as np
import pytest

from manip import Robot, workspace
from manip.dh import DHJoint, DHTable
from manip.errors import ArgumentError


def test_two_link_points_lie_in_the_ring():
    l1, l2 = 1.0, 0.6
    arm = Robot.from_dh(
        DHTable((DHJoint("revolute", a=l1, limits=(-np.pi, np.pi)), DHJoint("revolute", a=l2, limits=(-np.pi, np.pi))))
    )
    P = workspace.sample(arm, 20000, seed=1)
    r = np.linalg.norm(P[:, :2], axis=1)
    assert (r >= abs(l1 - l2) - 1e-12).all() and (r <= l1 + l2 + 1e-12).all()
    assert np.abs(P[:, 2]).max() < 1e-15  # planar
    rmin, rmax = workspace.radial_range(arm, 20000, seed=1)
    assert rmin == pytest.approx(abs(l1 - l2), abs=0.02) and rmax == pytest.approx(l1 + l2, abs=0.02)


def test_bounds_and_return_q():
    puma = Robot.load("puma560")
    lo, hi = workspace.bounds(puma, 2000)
    assert (hi > lo).all() and hi[2] < 0.67183 + 0.4318 + 0.4318 + 1e-9
    P, Q = workspace.sample(puma, 10, seed=0, return_q=True)
    np.testing.assert_allclose(P[3], puma.fk(Q[3])[:3, 3])
    with pytest.raises(ArgumentError, match="n = 0: expected a whole number >= 1"):
        workspace.sample(puma, 0)
