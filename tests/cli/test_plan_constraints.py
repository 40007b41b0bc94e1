"""`manip plan` reads path constraints from the scene file (plain data there, built by the planning layer)."""

from __future__ import annotations

import json

import pytest

from manip.cli import app as cli
from manip.collision import scenefile
from manip.errors import SceneError

WALL = "obstacles:\n  - {name: wall, box: [0.2, 0.6, 0.3], xyz: [1.4, 0.0, 0.0]}\n"
ARGS = ["plan", "planar2", "--start", "-40", "0", "--goal", "40", "0", "--deg"]


def test_plan_honours_a_position_constraint_of_the_scene_file(tmp_path, capsys):
    scene = tmp_path / "scene.yaml"
    scene.write_text(WALL + "constraints:\n  - {kind: position, center: [1.0, 0.0, 0.0], size: [3.0, 4.0, 1.0]}\n")
    out = tmp_path / "out"
    assert cli.main([*ARGS, "--scene", str(scene), "--out", str(out), "--time-limit", "20"]) == 0
    assert "CBiRRT: success" in capsys.readouterr().out
    q = json.loads((out / "plan.json").read_text())["q"]
    assert len(q) > 2


def test_a_start_outside_the_constraint_is_named(tmp_path, capsys):
    scene = tmp_path / "scene.yaml"
    scene.write_text(WALL + "constraints:\n  - {kind: position, center: [1.5, 1.3, 0.0], size: [0.5, 0.5, 1.0]}\n")
    assert cli.main([*ARGS, "--scene", str(scene), "--out", str(tmp_path / "o")]) == 1
    assert "constraint unsatisfiable at start" in capsys.readouterr().out


def test_the_scene_file_checks_its_constraints_as_plain_data(tmp_path):
    good = scenefile.parse(
        {
            "units": {"length": "mm", "angle": "deg"},
            "constraints": [{"kind": "orientation", "tolerance": 10}, {"kind": "position", "size": [100, 200, 300]}],
        }
    )
    assert good["constraints"][0]["tolerance"] == pytest.approx(0.17453292519943295)
    assert good["constraints"][1]["size"] == pytest.approx([0.1, 0.2, 0.3])
    for bad in (
        [{"kind": "cone"}],
        [{"kind": "orientation", "tolerance": 0}],
        [{"kind": "position", "size": [1, -1, 1]}],
        [{"kind": "orientation", "colour": "red"}],
        {"kind": "orientation"},
        [{"kind": "position", "frame": 3}],
    ):
        with pytest.raises(SceneError):
            scenefile.parse({"constraints": bad})
