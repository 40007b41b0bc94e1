"""``manip plan`` and the demo print the plan's split of times (search, simplify, retime, certify; the
first-use setup apart) and the checker used; plan.json carries them. Run as a user runs it."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

from manip import Robot
from manip.cli.plan import split, split_text
from manip.collision import Scene
from manip.planning import plan
from manip.spatial import transform

ROOT = Path(__file__).resolve().parents[2]
WALL = "obstacles:\n  - {name: wall, box: [0.2, 0.6, 0.3], xyz: [1.4, 0, 0]}\n"


def test_manip_plan_prints_the_split_and_the_checker(tmp_path):
    (tmp_path / "scene.yaml").write_text(WALL)
    argv = ["plan", "planar2", "--scene", "scene.yaml", "--start", "-0.7", "0", "--goal", "0.7", "0", "--out", "out"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-m", "manip.cli", *argv], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr
    line = next(x for x in done.stdout.splitlines() if x.strip().startswith("time:"))
    assert re.search(r"search( and simplify)? [\d.]+ ms", line) and re.search(r"retime [\d.]+ ms", line)
    assert re.search(r"certify ([\d.]+ ms|in retime)", line) and re.search(r"checker: (spheres|meshes)", line)
    record = json.loads((tmp_path / "out" / "plan.json").read_text())
    t = record["split"]
    assert set(t) == {"search_s", "simplify_s", "retime_s", "certify_s", "setup_s", "checker"}
    assert record["checker"] == t["checker"] in ("spheres", "meshes")
    assert t["search_s"] >= 0 and t["retime_s"] > 0 and t["setup_s"] >= 0
    assert t["certify_s"] is None or t["certify_s"] > 0
    assert t["retime_s"] + (t["certify_s"] or 0.0) <= record["retime_s"] + 1e-9


def test_the_split_of_a_plan_adds_up():
    arm = Robot.load("planar2")
    s = Scene(arm)
    s.add_box("wall", [0.2, 0.6, 0.3], transform(p=[1.4, 0.0, 0.0]))
    r = plan(arm, s, [-0.7, 0.0], [0.7, 0.0], seed=0)
    assert r.success
    t = split(r)
    total = t["search_s"] + (t["simplify_s"] or 0.0)
    assert np.isclose(total, r.time_s) and t["retime_s"] > 0.0
    assert np.isclose(t["retime_s"] + (t["certify_s"] or 0.0), r.retime_s)
    text = split_text(r)
    assert "retime" in text and "certify" in text and f"checker: {t['checker']}" in text
