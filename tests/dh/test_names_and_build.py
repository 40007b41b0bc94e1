"""A DH table's names never clash with the generated frames, and a model built from a table is the
table's DH product or is refused (issue 26: "a frame by the wrong name", "models that disagree with
their own table")."""

from __future__ import annotations

import json

import numpy as np
import pytest

from manip import Robot, cli
from manip.dh import DHJoint, DHTable
from manip.errors import DHTableError
from manip.robot.robot import bundled_robots
from manip.spatial import euler_to_rot, transform
from manip.urdf import check_model, from_dh, load
from tests.support.limited import limited

RESERVED = [
    "base",
    "tool",
    "universe",
    "base_to_link0",
    "link0",
    "link1",
    "link2",
    "link17",
    "link1_root",
    "link2_root_to_link2",
    "link2_to_tool",
]
NEAR_MISSES = [
    "Link1",
    "link1_",
    "link",
    "link1root",
    "tool0",
    "base_link",
    "j1_to_tool",
    "link1_root_to_tool",
    "linkA",
]


def _table(names, convention="standard") -> DHTable:
    rows = [DHJoint("revolute", a=0.5, alpha=0.3 * k, d=0.1, name=n) for k, n in enumerate(names)]
    return DHTable(rows, convention=convention)


# ---------------------------------------------------------------------------- names


@pytest.mark.parametrize("name", RESERVED)
def test_a_joint_named_like_a_generated_frame_is_refused(name):
    with pytest.raises(DHTableError, match="clashes with") as exc:
        DHTable.from_dict({"joints": [{"type": "revolute", "name": "j1"}, {"type": "revolute", "name": name}]})
    assert exc.value.row == 2 and exc.value.field == "name" and exc.value.value == name
    with pytest.raises(DHTableError, match="clashes with"):
        DHJoint("revolute", name=name)


def test_no_two_frames_of_a_built_model_share_a_name():
    """The class: for the bundled robots and tables whose names come close to the generated ones (both
    conventions), every frame of the Pinocchio model has its own name, and link{i} is DH frame i."""
    tables = [Robot.load(n).table for n in bundled_robots()]
    tables += [_table(NEAR_MISSES[:4]), _table(NEAR_MISSES[4:], "modified")]
    for table in tables:
        robot = Robot.from_dh(table)
        names = [f.name for f in robot.model.frames]
        assert len(names) == len(set(names)), table.name
        q = robot.random_q(np.random.default_rng(0), 1)[0]
        for i, T in enumerate(table.frames(q)[:-1]):
            np.testing.assert_allclose(robot.fk(q, f"link{i}"), T, atol=1e-12)


def test_the_cli_refuses_a_table_with_a_clashing_name(tmp_path, capsys):
    path = tmp_path / "names.yaml"
    path.write_text("joints:\n  - {name: link1, type: revolute, a: 1}\n  - {name: link0, type: revolute, a: 1}\n")
    for argv in (["fk", str(path), "0", "0", "--frame", "link0"], ["dh2urdf", str(path), "--check"]):
        assert cli.main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "row 1" in err and "link1" in err and "clashes" in err
        assert "Traceback" not in err


# ---------------------------------------------------------------------------- the inputs that made a model drift


@pytest.mark.parametrize("field", ["alpha", "theta"])
@pytest.mark.parametrize("value", [1e300, -1e20, 1e6, 13.0, 4 * np.pi + 1e-9])
def test_an_angle_beyond_two_turns_is_refused(field, value):
    with pytest.raises(DHTableError, match="two turns") as exc:
        DHTable.from_dict({"units": {"angle": "rad"}, "joints": [{"type": "prismatic", field: value}]})
    assert exc.value.row == 1 and exc.value.field == field
    with pytest.raises(DHTableError, match="two turns"):
        DHJoint("revolute", **{field: value})


def test_angles_up_to_two_turns_build_the_table_s_model():
    for value in (4 * np.pi, -4 * np.pi, 2 * np.pi, -3.0):
        table = DHTable([DHJoint("revolute", a=1.0, theta=value), DHJoint("revolute", a=0.5, alpha=value)])
        assert check_model(table, Robot.from_dh(table).model) < 1e-12
    # degrees: 720 deg is two turns
    table = DHTable.from_dict({"units": {"angle": "deg"}, "joints": [{"type": "revolute", "a": 1, "theta": 720}]})
    assert abs(table.joints[0].theta - 4 * np.pi) < 1e-12


@pytest.mark.parametrize("key", ["base", "tool"])
@pytest.mark.parametrize("how", ["shear 1e-7", "shear 1e-9", "scale 1e-9", "reflection -1", "scale 2"])
def test_a_base_or_tool_that_is_not_a_rotation_is_refused(key, how):
    T = np.eye(4)
    T[:3, 3] = [0.1, 0.2, 0.3]
    kind, amount = how.split()
    if kind == "shear":
        T[0, 1] = float(amount)
    elif kind == "scale":
        T[:3, :3] *= 1 + float(amount) if amount != "2" else 2.0
    else:
        T[2, 2] = -1.0
    with pytest.raises(DHTableError, match="not a rotation") as exc:
        DHTable([DHJoint("revolute", a=1.0)], **{key: T})
    assert exc.value.field == key
    with pytest.raises(DHTableError, match="not a rotation"):
        DHTable.from_dict({key: {"matrix": T.tolist()}, "joints": [{"type": "revolute", "a": 1}]})


def test_base_and_tool_rotations_from_angles_are_accepted():
    rng = np.random.default_rng(4)
    for _ in range(40):
        R = euler_to_rot("xyz", rng.uniform(-np.pi, np.pi, 3))
        T = transform(R, rng.uniform(-1, 1, 3))
        table = DHTable([DHJoint("revolute", a=0.4), DHJoint("prismatic", alpha=1.0)], base=T, tool=T)
        assert check_model(table, load(from_dh(table))) < 1e-12


def test_check_model_refuses_a_model_that_is_not_the_table_s():
    table = DHTable([DHJoint("revolute", a=1.0), DHJoint("revolute", a=1.0)], name="arm")
    other = DHTable([DHJoint("revolute", a=1.0), DHJoint("revolute", a=1.0 + 1e-8)])
    with pytest.raises(DHTableError, match="not its DH product") as exc:
        check_model(table, load(from_dh(other)))
    assert exc.value.value == "arm" and "link2" in str(exc.value)
    assert check_model(table, load(from_dh(table))) < 1e-14


def test_every_bundled_robot_is_its_table_s_dh_product():
    """The reference is the table's own product (pure numpy), at random configurations beyond the few
    that the build checks."""
    for name in bundled_robots():
        robot = Robot.load(name)
        for q in robot.random_q(np.random.default_rng(5), 50):
            np.testing.assert_allclose(robot.fk(q), robot.table.fk(q), atol=1e-12)


def test_hostile_tables_are_refused_by_name_under_a_memory_limit():
    out = limited(
        """
        import json
        import numpy as np
        from manip import Robot, DHTable
        from manip.errors import DHTableError
        cases = {
            "theta 1e300": {"units": {"angle": "rad"}, "joints": [{"type": "revolute", "a": 1, "theta": 1e300}]},
            "alpha -1e308 deg": {"units": {"angle": "deg"}, "joints": [{"type": "revolute", "alpha": -1e308}]},
            "base 1e-7 off": {"base": {"matrix": [[1, 1e-7, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]},
                              "joints": [{"type": "revolute", "a": 1}]},
            "tool reflection": {"tool": {"matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 0], [0, 0, 0, 1]]},
                                "joints": [{"type": "revolute", "a": 1}]},
            "name link0": {"joints": [{"type": "revolute", "name": "link0"}, {"type": "revolute"}]},
            "name tool": {"joints": [{"type": "revolute"}, {"type": "revolute", "name": "tool"}]},
        }
        out = {}
        for key, d in cases.items():
            try:
                Robot.from_dh(DHTable.from_dict(d))
                out[key] = "built"
            except DHTableError as exc:
                out[key] = [exc.field, len(str(exc))]
        print(json.dumps(out))
        """,
        timeout=120,
    )
    got = json.loads(out)
    assert got == {
        "theta 1e300": ["theta", got["theta 1e300"][1]],
        "alpha -1e308 deg": ["alpha", got["alpha -1e308 deg"][1]],
        "base 1e-7 off": ["base", got["base 1e-7 off"][1]],
        "tool reflection": ["tool", got["tool reflection"][1]],
        "name link0": ["name", got["name link0"][1]],
        "name tool": ["name", got["name tool"][1]],
    }
    assert all(n < 600 for _, n in got.values())  # bounded messages
