"""planning.cartesian: straight tool lines with IK continuity and collision checks (issue 29).

References are independent: the step poses by plain Pinocchio FK on the path's configurations
against the segment (distance to it) and the slerp (the rotation at the step's fraction)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.collision import Scene
from manip.errors import ArgumentError
from manip.planning import CartesianStop, cartesian
from manip.spatial import transform

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.02, 0.02])


@pytest.fixture(scope="module")
def panda():
    return Robot.load("panda")


def _fk(robot, Q):
    """Plain Pinocchio FK of the end effector at each row of Q, [k x 4 x 4]."""
    model, data = robot.model, robot.model.createData()
    fid = model.getFrameId(robot.ee)
    out = []
    for q in Q:
        pin.framesForwardKinematics(model, data, q)
        out.append(data.oMf[fid].homogeneous.copy())
    return np.array(out)


def _distance_to_segment(p, a, b):
    d = b - a
    s = np.clip(np.dot(p - a, d) / np.dot(d, d), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + s * d))), float(s)


def test_a_free_line_is_complete_and_every_step_is_on_the_line(panda):
    scene = Scene(panda)
    T0 = panda.fk(READY)
    T1 = transform(p=T0[:3, 3] + [0.15, 0.1, -0.2]) @ np.block(
        [[T0[:3, :3] @ pin.exp3(np.array([0.0, 0.0, 0.6])), np.zeros((3, 1))], [np.zeros((1, 3)), np.ones((1, 1))]]
    )
    r = cartesian(panda, scene, READY, T1, step=0.01)
    assert r.success and r.fraction == 1.0 and r.stop is CartesianStop.COMPLETE, r.reason
    assert r.certified and r.trajectory is not None
    poses = _fk(panda, r.path)
    dR = pin.log3(T0[:3, :3].T @ T1[:3, :3])
    for k, T in enumerate(poses):
        dist, s = _distance_to_segment(T[:3, 3], T0[:3, 3], T1[:3, 3])
        assert dist < 1e-6, (k, dist)
        R_ref = T0[:3, :3] @ pin.exp3(s * dR)  # the slerp at the step's own fraction along the line
        assert np.linalg.norm(pin.log3(R_ref.T @ T[:3, :3])) < 1e-6, k
    assert np.linalg.norm(poses[-1][:3, 3] - T1[:3, 3]) < 1e-6
    # the retimed trajectory passes through the steps: its ends are the path's
    Q = r.trajectory(np.array([0.0, r.trajectory.duration]))[0]
    assert np.abs(Q - r.path[[0, -1]]).max() < 1e-9


def test_a_line_through_a_box_stops_before_it_naming_the_box(panda):
    scene = Scene(panda)
    T0 = panda.fk(READY)
    scene.add_box("crate", [0.06, 0.3, 0.06], transform(p=T0[:3, 3] + [0.2, 0.0, 0.0]))
    assert not scene.in_collision(READY)
    T1 = T0.copy()
    T1[:3, 3] += [0.35, 0.0, 0.0]
    r = cartesian(panda, scene, READY, T1, step=0.01)
    assert not r.success and r.stop is CartesianStop.COLLISION
    assert 0.0 < r.fraction < 1.0
    assert "crate" in r.reason and any("crate" in pair for pair in r.pairs)
    # what was achieved is free, and the tool stopped short of the box's near face
    assert all(not scene.in_collision(q) for q in r.path)
    assert _fk(panda, r.path[-1:])[0][0, 3] < T0[0, 3] + 0.2 - 0.03
    assert r.trajectory is not None and r.certified, r.trajectory_reason


def test_a_segment_between_free_steps_that_collides_is_caught(panda):
    """One step of 30 cm across a 2 cm plate: both ends free, the segment between them not."""
    from manip.ik import solve

    scene = Scene(panda)
    T0 = panda.fk(READY)
    scene.add_box("plate", [0.02, 0.4, 0.1], transform(p=T0[:3, 3] + [0.15, 0.0, 0.0]))
    T1 = T0.copy()
    T1[:3, 3] += [0.3, 0.0, 0.0]
    end = solve(panda, T1, q0=READY, restarts=0)
    assert end.success and not scene.in_collision(READY) and not scene.in_collision(end.q)
    r = cartesian(panda, scene, READY, T1, step=0.3, rotation_step=1.0, jump_threshold=math.inf, retime=False)
    assert r.steps == 1
    assert r.stop is CartesianStop.COLLISION and r.fraction == 0.0 and "plate" in r.reason, r.reason


def test_a_jump_beyond_the_threshold_stops_the_walk(panda):
    scene = Scene(panda)
    T1 = panda.fk(READY) @ transform(p=[0.0, 0.0, 0.1])
    r = cartesian(panda, scene, READY, T1, step=0.01, jump_threshold=1e-3, retime=False)
    assert r.stop is CartesianStop.JUMP and r.fraction == 0.0 and "jumps by" in r.reason
    free = cartesian(panda, scene, READY, T1, step=0.01, jump_threshold=math.inf, retime=False)
    assert free.fraction == 1.0
    # the threshold is the largest joint motion in one step: just above the largest taken, complete
    largest = np.abs(np.diff(free.path, axis=0)).max()
    again = cartesian(panda, scene, READY, T1, step=0.01, jump_threshold=largest * 1.01, retime=False)
    assert again.fraction == 1.0
    assert (
        cartesian(panda, scene, READY, T1, step=0.01, jump_threshold=largest * 0.99, retime=False).stop
        is CartesianStop.JUMP
    )


def test_waypoints_are_visited_in_order_and_unreachable_ones_stop(panda):
    scene = Scene(panda)
    T0 = panda.fk(READY)
    A, B = T0.copy(), T0.copy()
    A[:3, 3] += [0.1, 0.0, 0.0]
    B[:3, 3] += [0.1, 0.1, 0.0]
    r = cartesian(panda, scene, READY, [A, B], step=0.02, retime=False)
    assert r.fraction == 1.0 and r.steps == 10
    assert np.linalg.norm(_fk(panda, r.path[5:6])[0][:3, 3] - A[:3, 3]) < 1e-6
    far = T0.copy()
    far[:3, 3] += [2.0, 0.0, 0.0]
    r = cartesian(panda, scene, READY, far, step=0.05, jump_threshold=math.inf, retime=False)
    assert r.stop in (CartesianStop.IK_FAILURE, CartesianStop.JOINT_LIMIT) and 0.0 < r.fraction < 1.0


def test_bad_arguments_are_refused_by_name(panda):
    scene = Scene(panda)
    T = panda.fk(READY)
    for kwargs, name in (({"step": 0.0}, "step"), ({"jump_threshold": -1.0}, "jump_threshold")):
        with pytest.raises(ArgumentError, match=name):
            cartesian(panda, scene, READY, T, retime=False, **kwargs)
    far = T.copy()
    far[:3, 3] += [1.0, 0.0, 0.0]
    with pytest.raises(ArgumentError, match="MAX_CARTESIAN_POSES"):  # 10**6 steps: refused before any IK
        cartesian(panda, scene, READY, far, step=1e-6, retime=False)
    with pytest.raises(ArgumentError, match="waypoints"):
        cartesian(panda, scene, READY, [], retime=False)


def test_cartesian_line_says_it_ignores_the_scene():
    from manip.trajectory import cartesian_line

    assert "ignores" in cartesian_line.__doc__ and "planning.cartesian" in cartesian_line.__doc__
