"""SRDF groups and group states as named poses (manip.robot.srdf, Robot.named_poses / named_pose /
groups), the one mapping that --pose, the teach page's buttons and plan's group read. Reference
values come from the SRDF text itself, parsed here with the standard library."""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from manip import Robot
from manip.errors import ArgumentError, FileError, MimicWarning


@pytest.fixture(scope="module")
def panda():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MimicWarning)
        return Robot.load("panda")


def _srdf_states(path):
    root = ET.parse(path).getroot()
    return {
        s.get("name"): {j.get("name"): float(j.get("value")) for j in s.iter("joint")} for s in root.iter("group_state")
    }


def test_the_pandas_group_states_are_named_poses_the_rest_from_home(panda):
    states = _srdf_states(panda.srdf)
    assert states and set(states) <= set(panda.named_poses)
    home = panda.home()
    for name, values in states.items():
        q = panda.named_pose(name)
        want = home.copy()
        for joint, x in values.items():
            want[panda.model.joints[panda.model.getJointId(joint)].idx_q] = x
        np.testing.assert_array_equal(q, want)
        assert panda.within_limits(q)
    q = panda.named_poses["default"]
    q[0] = 1.0  # a new array each time
    assert panda.named_poses["default"][0] == states["default"]["panda_joint1"]


def test_the_pandas_groups_are_its_srdf_joints(panda):
    root = ET.parse(panda.srdf).getroot()
    top = {g.get("name"): g for g in root.findall("group")}
    arm = [j.get("name") for j in top["arm"].findall("joint")]
    assert panda.groups["arm"] == arm
    assert panda.groups["arm_and_hand"] == arm + [j.get("name") for j in top["hand"].findall("joint")]


def test_a_dh_robots_configurations_are_its_named_poses():
    puma = Robot.load("puma560")
    assert list(puma.named_poses) == list(puma.table.configurations)
    for k, v in puma.table.configurations.items():
        np.testing.assert_array_equal(puma.named_pose(k), v)
    assert puma.groups == {}
    with pytest.raises(ArgumentError) as info:
        puma.named_pose("ready")
    assert "qz" in str(info.value) and info.value.argument == "name"


def _with_srdf(panda, tmp_path, body: str) -> Robot:
    path = tmp_path / "panda.srdf"
    path.write_text(f'<?xml version="1.0"?>\n<robot name="panda">{body}</robot>')
    robot = Robot(panda.model.copy(), name="panda", srdf=str(path))
    return robot


ARM = "".join(f'<joint name="panda_joint{i}"/>' for i in range(1, 8))


def test_chains_links_and_nested_groups(panda, tmp_path):
    robot = _with_srdf(
        panda,
        tmp_path,
        '<group name="c"><chain base_link="panda_link0" tip_link="panda_link8"/></group>'
        '<group name="l"><link name="panda_leftfinger"/></group>'
        '<group name="both"><group name="c"/><group name="l"/></group>',
    )
    arm = [f"panda_joint{i}" for i in range(1, 8)]
    assert robot.groups == {"c": arm, "l": ["panda_finger_joint1"], "both": arm + ["panda_finger_joint1"]}


@pytest.mark.parametrize(
    "state, words",
    [
        (
            '<group_state name="s" group="arm"><joint name="nope" value="0"/></group_state>',
            ["'s'", "'nope'", "not a joint"],
        ),
        (
            '<group_state name="s" group="arm"><joint name="panda_joint4" value="0.5"/></group_state>',
            ["'s'", "'panda_joint4'", "limits"],
        ),
        (
            '<group_state name="s" group="arm"><joint name="panda_joint1" value="x"/></group_state>',
            ["'s'", "'panda_joint1'", "number"],
        ),
        (
            '<group_state name="s" group="arm"><joint name="panda_joint1" value="nan"/></group_state>',
            ["'s'", "'panda_joint1'", "finite"],
        ),
        ('<group_state name="s" group="legs"><joint name="panda_joint1" value="0"/></group_state>', ["'s'", "'legs'"]),
    ],
)
def test_a_bad_state_is_a_file_error_naming_it(panda, tmp_path, state, words):
    robot = _with_srdf(panda, tmp_path, f'<group name="arm">{ARM}</group>' + state)
    with pytest.raises(FileError) as info:
        _ = robot.named_poses
    for w in words:
        assert w in str(info.value)


def test_the_cli_pose_and_the_teach_page_read_the_named_poses(panda):
    from manip.cli.args import configuration
    from manip.viewer import Viewer

    np.testing.assert_array_equal(configuration(panda, None, False, "default"), panda.named_pose("default"))
    with pytest.raises(ArgumentError) as info:
        configuration(panda, None, False, "ready")
    assert "default" in str(info.value) and info.value.argument == "--pose"
    html = Viewer(panda).teach()
    assert '"poses": {"default": [' in html
