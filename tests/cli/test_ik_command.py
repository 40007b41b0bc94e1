"""``manip ik``: every printed solution reaches the target by Pinocchio's own FK (the URDF read by
Pinocchio, not by manip); unreachable targets exit 1 with one clear line; bad input exits 2."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from manip import cli
from manip.robot.robot import Robot

URDF = Path(__file__).resolve().parents[2] / "urdf"


def _run(argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = cli.main(argv)
    return status, out.getvalue(), err.getvalue()


def _values(text: str, deg: bool, prismatic) -> np.ndarray:
    """The joint values of one printed ``[..]`` list, back in rad and m."""
    inside = text[text.index("[") + 1 : text.index("]")]
    q = np.array([float(v.split()[0]) for v in inside.split(",")])
    rev = ~np.asarray(prismatic)
    if deg:
        q[rev] = np.radians(q[rev])
    return q


def _pin_pose(urdf: str, frame: str, q) -> np.ndarray:
    model = pin.buildModelFromUrdf(urdf)
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
    return data.oMf[model.getFrameId(frame)].homogeneous


def _rpy_target(x, y, z, r, p, yw) -> np.ndarray:
    """X-Y-Z fixed angles: R = Rz(yaw) Ry(pitch) Rx(roll) (URDF's rpy), by Pinocchio."""
    T = np.eye(4)
    T[:3, :3] = pin.rpy.rpyToMatrix(r, p, yw)
    T[:3, 3] = [x, y, z]
    return T


@pytest.mark.parametrize("deg", [False, True])
def test_closed_form_solutions_reach_the_target(deg):
    puma = Robot.load("puma560")
    q_true = np.array([0.3, 0.7, -2.2, 0.4, 0.9, -0.5])
    T = _pin_pose(str(URDF / "puma560.urdf"), "tool", q_true)
    rpy = pin.rpy.matrixToRpy(T[:3, :3])
    angles = np.degrees(rpy) if deg else rpy
    argv = ["ik", "puma560", *(f"{v:.12g}" for v in [*T[:3, 3], *angles])] + (["--deg"] if deg else [])
    status, out, _ = _run(argv)
    assert status == 0, out
    assert "closed form (ik.analytic): 8 solutions" in out
    rows = [line for line in out.splitlines() if re.match(r"^\s+\d+\s+\[", line)]
    assert len(rows) == 8
    found = False
    for row in rows:
        q = _values(row, deg, puma.prismatic)
        T_q = _pin_pose(str(URDF / "puma560.urdf"), "tool", q)
        assert np.abs(T_q - T).max() < 5e-6, row  # printed to 1e-4 deg or 1e-6 rad
        found |= np.allclose(q, q_true, atol=1e-4)
    assert found, "the configuration the target came from is among the solutions"


def test_mixed_units_and_the_stanford_closed_form():
    status, out, _ = _run(["ik", "stanford", "0.5", "0.2", "0.9", "0", "0", "0"])
    assert status == 0 and "closed form" in out
    row = next(line for line in out.splitlines() if re.match(r"^\s+1\s+\[", line))
    assert " m, " in row and " rad" in row  # the prismatic d3 in metres
    q = _values(row, False, Robot.load("stanford").prismatic)
    T = _pin_pose(str(URDF / "stanford.urdf"), "tool", q)
    np.testing.assert_allclose(T, _rpy_target(0.5, 0.2, 0.9, 0, 0, 0), atol=2e-6)


def test_numerical_pose_and_position_on_the_panda():
    panda = Robot.load("panda")
    target = _rpy_target(0.5, 0.1, 0.5, np.pi, 0.0, 0.0)
    status, out, _ = _run(["ik", "panda", "--deg", "0.5", "0.1", "0.5", "180", "0", "0"])
    assert status == 0 and "numerical (ik.solve" in out and "residual" in out
    line = next(line for line in out.splitlines() if line.startswith("q = "))
    assert line.endswith(" m]")  # the fingers in metres
    q = _values(line, True, panda.prismatic)
    model, data = panda.model, panda.model.createData()  # Pinocchio's own FK on the model
    pin.framesForwardKinematics(model, data, q)
    T_q = data.oMf[model.getFrameId(panda.ee)].homogeneous
    assert np.abs(T_q - target).max() < 1e-5
    status, out, _ = _run(["ik", "panda", "0.4", "-0.2", "0.6", "--frame", "panda_link7"])
    assert status == 0
    q = _values(next(x for x in out.splitlines() if x.startswith("q = ")), False, panda.prismatic)
    pin.framesForwardKinematics(model, data, q)
    np.testing.assert_allclose(data.oMf[model.getFrameId("panda_link7")].translation, [0.4, -0.2, 0.6], atol=2e-6)


def test_position_only_on_a_six_joint_dh_robot_is_numerical():
    status, out, _ = _run(["ik", "puma560", "0.5", "0.1", "0.3"])
    assert status == 0 and "numerical" in out and "(any orientation)" in out
    q = _values(next(x for x in out.splitlines() if x.startswith("q = ")), False, [False] * 6)
    np.testing.assert_allclose(_pin_pose(str(URDF / "puma560.urdf"), "tool", q)[:3, 3], [0.5, 0.1, 0.3], atol=2e-6)


def test_unreachable_exits_1_with_one_clear_line():
    status, out, _ = _run(["ik", "puma560", "5", "0", "0", "0", "0", "0"])  # closed form: out of reach
    assert status == 1 and out.splitlines()[-1].startswith("unreachable: ") and "out of reach" in out
    status, out, _ = _run(["ik", "panda", "3", "0.1", "0.5"])  # numerical: no solution found
    assert status == 1 and "unreachable: " in out and "--q0" in out


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["0.1", "0.3"], "3 values (X Y Z) or 6"),
        (["nan", "0.1", "0.3"], "finite"),
        (["1e9", "0.1", "0.3"], "within +-10000 m"),
        (["0.5", "0", "0.5", "0", "0", "1e300"], "angles within"),
        (["0.5", "0", "0.5", "--frame", "nope"], "frame 'nope' not found"),
        (["0.5", "0", "0.5", "--q0", "1", "2"], "6 joint values"),
    ],
)
def test_bad_input_exits_2_in_one_line(argv, needle):
    # (an empty --frame is argparse's usage error, as for every option: tests/cli/test_empty_arguments.py)
    status, out, err = _run(["ik", "puma560", *argv])
    assert status == 2 and needle in err and "Traceback" not in err and err.count("\n") == 1, err


@pytest.mark.parametrize("name", ["elbow", "scara"])
def test_three_joint_closed_form_places_the_position(name):
    robot = Robot.load(name)
    q_true = 0.5 * (robot.lower + robot.upper) + 0.2 * (robot.upper - robot.lower) * np.array([0.3, -0.4, 0.2])
    p = _pin_pose(str(URDF / f"{name}.urdf"), "tool", q_true)[:3, 3]
    status, out, _ = _run(["ik", name, *(f"{v:.12g}" for v in p)])
    assert status == 0 and "closed form (ik.analytic)" in out and "(any orientation)" in out
    rows = [line for line in out.splitlines() if re.match(r"^\s+\d+\s+\[", line)]
    assert rows and all(" -  " in row for row in rows)  # no rotation residual: a 3-joint arm's rotation is free
    for row in rows:
        q = _values(row, False, robot.prismatic)
        np.testing.assert_allclose(_pin_pose(str(URDF / f"{name}.urdf"), "tool", q)[:3, 3], p, atol=2e-6)
