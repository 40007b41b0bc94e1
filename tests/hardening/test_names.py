"""One rule for names (issue 26, "script injection in the teach page"): the names of robots, joints,
links and frames, visuals, named poses and obstacles reach HTML pages, XML and file names, so markup,
path separators, control and invisible formatting characters are refused by name wherever a name is
read (DH tables and files, URDFs, scenes), and no page is written. The pages' own defence below the
rule is tests/viewer/test_page_injection.py."""

from __future__ import annotations

import pytest

from manip import Robot, cli
from manip._util.checks import MAX_NAME, name_problem
from manip.collision import Scene, load_scene
from manip.dh import DHTable
from manip.errors import DHTableError, SceneError, URDFError
from tests.support.guard import within

ACCEPTED = [
    "j1",
    "panda_link0",
    "base_link",
    "Puma 560",
    "r:shoulder_pan",
    "link-1.2",
    "Gelenk_ä",
    "関節1",
    "x" * MAX_NAME,
    "qz",
    "__proto__",
]
REFUSED = [
    "<img src=x onerror=alert(document.domain)>",
    "</script><script>alert(1)</script>",
    '"><svg onload=alert(1)>',
    "'><b>",
    "a&b",
    "&lt;b&gt;",
    "a=b",
    "a`b",
    "${alert(1)}",
    "../../ESCAPED",
    "/abs",
    "a\\b",
    "a/b",
    "",
    " lead",
    "trail ",
    ".hidden",
    "-option",
    "a--b",
    "x" * (MAX_NAME + 1),
    "emoji\U0001f600",
    "rtl\u202eoverride",
    "zero\u200bwidth",
    "nb\u00a0space",
    "fullwidth\uff1c",
    *[f"c{chr(c)}" for c in [*range(32), 127, 0x85, 0x2028, 0x2029, 0xFEFF]],
    None,
    7,
    b"bytes",
]


def test_the_name_rule_accepts_names_and_refuses_markup_paths_and_controls():
    assert [n for n in ACCEPTED if name_problem(n) is not None] == []
    assert [n for n in REFUSED if name_problem(n) is None] == []
    assert "letters, digits" in name_problem("<b>")  # the message says what a name may hold
    huge = "<" * 10**7  # refused by its length before any character is looked at
    assert "longer than" in within(5, lambda: name_problem(huge))


def _dh(**fields):
    d = {"name": "arm", "joints": [{"type": "revolute", "a": 0.5, "name": "j1"}], "poses": {"home": [0.0]}}
    for k, v in fields.items():
        if k == "joint":
            d["joints"][0]["name"] = v
        elif k == "pose":
            d["poses"] = {v: [0.0]}
        else:
            d[k] = v
    return d


def test_dh_robot_joint_and_pose_names_keep_the_rule():
    for bad in REFUSED:
        if not isinstance(bad, str) or not bad:
            continue
        for key, row, fld in (("name", None, "name"), ("joint", 1, "name"), ("pose", None, "poses")):
            with pytest.raises(DHTableError) as exc:
                DHTable.from_dict(_dh(**{key: bad}))
            assert (exc.value.row, exc.value.field) == (row, fld), (key, bad)
    for good in ACCEPTED[:-1]:
        t = DHTable.from_dict(_dh(name=good, joint=good, pose=good))
        assert t.name == good and t.joints[0].name == good and list(t.configurations) == [good]


URDF = """<robot name="{robot}" {ns}>
  <link name="{base}"/>
  <link name="{tip}">
    <visual name="{visual}"><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
    <collision name="{collision}"><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <{jtag} name="{joint}" type="revolute">
    <parent link="{base}"/><child link="{tip}"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </{jtag}>
</robot>"""
GOOD = {"robot": "arm", "base": "base", "tip": "tip", "visual": "", "collision": "", "joint": "j1"}


def _xml(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")


def test_urdf_robot_link_joint_visual_and_collision_names_keep_the_rule():
    assert Robot.from_urdf(URDF.format(**GOOD, ns="", jtag="joint")).name == "arm"
    for bad in ("<img src=x onerror=alert(1)>", "</script>", "a/b", "../x", "a--b", "zero\u200bwidth", "nb\u00a0sp"):
        for key in GOOD:
            names = dict(GOOD, **{key: _xml(bad)})
            with pytest.raises(URDFError, match=f"<{'link' if key in ('base', 'tip') else key}> name"):
                Robot.from_urdf(URDF.format(**names, ns="", jtag="joint"))
        # a joint in a foreign namespace is judged by its local name (another check may refuse it first)
        names = dict(GOOD, joint=_xml(bad))
        with pytest.raises(URDFError):
            Robot.from_urdf(URDF.format(**names, ns='xmlns:x="urn:x"', jtag="x:joint"))


def test_obstacle_names_keep_the_rule(tmp_path):
    robot = Robot.load("planar2")
    scene = Scene(robot)
    for bad in ("<img src=x onerror=alert(1)>", "a/b", "", "x" * 101, "a\nb", "a--b"):
        with pytest.raises(SceneError) as exc:
            scene.add_box(bad, [0.1, 0.1, 0.1])
        assert exc.value.field == "name"
    (tmp_path / "s.yaml").write_text('obstacles:\n  - {name: "<b onmouseover=alert(1)>", box: [0.1, 0.1, 0.1]}\n')
    with pytest.raises(SceneError, match="name"):
        load_scene(robot, tmp_path / "s.yaml")


def test_the_teach_command_refuses_a_table_with_markup_and_writes_no_page(tmp_path, capsys):
    table = tmp_path / "evil.yaml"
    table.write_text('name: evil\njoints:\n  - {type: revolute, a: 0.5, name: "<img src=x onerror=alert(1)>"}\n')
    page = tmp_path / "page.html"
    assert cli.main(["teach", str(table), "--out", str(page)]) == 2
    assert "name" in capsys.readouterr().err
    assert not page.exists() and list(tmp_path.iterdir()) == [table]
