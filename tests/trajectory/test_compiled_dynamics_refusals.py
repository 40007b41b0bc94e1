"""Models the compiled RNEA must leave to Pinocchio (the review of 2026-12-18): an unaligned revolute
axis whose length is not 1 (Pinocchio uses it as given: the kernel had normalised it, 2.91 against
Pinocchio's 6.02 N m on one body) and a gravity with an angular part (Pinocchio takes the whole
spatial vector). The torques then are Pinocchio's own, whatever evaluates them."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from manip.trajectory.timeopt.dynamics import CompiledDynamics


def _one_body(axis, angular=(0.0, 0.0, 0.0)):
    m = pin.Model()
    j = m.addJoint(0, pin.JointModelRevoluteUnaligned(np.array(axis, dtype=float)), pin.SE3.Identity(), "a")
    m.appendBodyToJoint(j, pin.Inertia(1.0, np.array([0.3, 0.0, 0.0]), 0.01 * np.eye(3)), pin.SE3.Identity())
    m.gravity = pin.Motion(np.array([0.0, -9.81, 0.0]), np.array(angular, dtype=float))
    return m


@pytest.mark.parametrize(
    "axis, angular",
    [([0.0, 0.0, 2.0], (0.0, 0.0, 0.0)), ([0.0, 0.6, 0.0], (0.0, 0.0, 0.0)), ([0.0, 0.0, 1.0], (0.0, 0.0, 0.5))],
)
def test_models_the_kernel_cannot_express_are_left_to_pinocchio(axis, angular):
    assert CompiledDynamics.of(_one_body(axis, angular)) is None


def test_a_unit_unaligned_axis_is_compiled_and_equals_pinocchio():
    axis = np.array([0.0, 0.6, 0.8])
    m = _one_body(axis)
    dyn = CompiledDynamics.of(m)
    assert dyn is not None
    rng = np.random.default_rng(2)
    Q, V, A = (rng.uniform(-2, 2, (16, 1)) for _ in range(3))
    ref = np.array([pin.rnea(m, m.createData(), q, v, a) for q, v, a in zip(Q, V, A)])
    assert np.abs(dyn(Q, V, A) - ref).max() <= 1e-12 * max(1.0, np.abs(ref).max())
