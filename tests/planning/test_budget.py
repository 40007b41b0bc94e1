"""A deterministic search budget (issue 27: the same seed failed within 1 s at load 5 and planned at
load 1): with ``max_checks`` the search stops on a count of collision checks, so the same seed gives
the same path however busy the machine or slow the checks; the time limit stays the default."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from manip import Robot
from manip.cli import main
from manip.collision import Scene
from manip.errors import ArgumentError, ShapeError
from manip.planning import PlanStatus, plan
from manip.spatial import transform
from tests.support.recheck import panda_problems


@pytest.fixture(scope="module")
def panda_scene():
    robot = Robot.load("panda")
    s = Scene(robot, samples=200)
    s.add_box("table", (1.0, 1.2, 0.04), transform(p=[0.5, 0.0, -0.03]))
    s.add_box("wall", (0.05, 0.8, 0.6), transform(p=[0.45, 0.0, 0.3]))
    return s


@pytest.fixture
def burner():
    """A busy process beside the test (a pure-Python loop), killed after it."""
    p = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    yield p
    p.kill()
    p.wait()


class _SlowScene:
    """The scene with every collision query slowed (a busy-wait): what a loaded machine does to a search."""

    def __init__(self, scene, spin: int = 2000):
        self._scene, self._spin = scene, spin

    def __getattr__(self, name):
        attr = getattr(self._scene, name)
        if name not in ("in_collision", "path_free", "first_collision"):
            return attr

        def slowed(*args, **kwargs):
            sum(range(self._spin))
            return attr(*args, **kwargs)

        return slowed


def test_the_same_seed_and_check_budget_give_the_same_path_beside_a_busy_process(panda_scene, burner):
    s = panda_scene
    qa, qb = panda_problems(s, 1, 5)[0]
    a = plan(s.robot, s, qa, qb, seed=3, retime=False, max_checks=20_000)
    assert burner.poll() is None  # still running beside the second call
    b = plan(s.robot, s, qa, qb, seed=3, retime=False, max_checks=20_000)
    assert a.success and b.success, (a.reason, b.reason)
    assert np.array_equal(a.path, b.path) and a.checks == b.checks


def test_success_does_not_depend_on_time(monkeypatch):
    """Slow checks change nothing under a check budget; a tiny budget fails the same way every time."""
    arm = Robot.load("planar2")
    scene = Scene(arm)
    scene.add_box("wall", [0.2, 0.6, 0.3], transform(p=[1.4, 0.0, 0.0]))
    fast = plan(arm, scene, [-0.7, 0.0], [0.7, 0.0], seed=0, retime=False, max_checks=2000)
    from manip.planning import planner as _planner

    real_search = _planner._search

    def slow_search(robot, scene, *args):
        return real_search(robot, _SlowScene(scene), *args)

    monkeypatch.setattr(_planner, "_search", slow_search)
    slow = plan(arm, scene, [-0.7, 0.0], [0.7, 0.0], seed=0, retime=False, max_checks=2000)
    assert fast.success and slow.success and np.array_equal(fast.path, slow.path)
    assert fast.checks == slow.checks
    tiny = [plan(arm, scene, [-0.7, 0.0], [0.7, 0.0], seed=0, retime=False, max_checks=20) for _ in range(2)]
    assert [r.status for r in tiny] == [PlanStatus.SEARCH_FAILED] * 2
    assert "check budget 20 collision checks" in tiny[0].reason
    assert tiny[0].checks == tiny[1].checks
    # both budgets: the reason names both
    both = plan(arm, scene, [-0.7, 0.0], [0.7, 0.0], seed=0, retime=False, max_checks=20, time_limit=5.0)
    assert both.status is PlanStatus.SEARCH_FAILED and "time limit 5 s or check budget 20" in both.reason


@pytest.mark.parametrize(
    ("value", "error"),
    [
        (0, ArgumentError),
        (-5, ArgumentError),
        (10**12, ArgumentError),
        (1.5, ShapeError),
        ("100", ShapeError),
        (True, ShapeError),
        (float("nan"), ShapeError),
    ],
)
def test_bad_check_budgets_are_refused_by_name(value, error):
    arm = Robot.load("planar2")
    scene = Scene(arm)
    with pytest.raises(error, match="max_checks"):
        plan(arm, scene, [-0.7, 0.0], [0.7, 0.0], max_checks=value)


def test_the_cli_takes_a_check_budget(tmp_path, capsys):
    scene = tmp_path / "scene.yaml"
    scene.write_text("obstacles:\n  - {name: wall, box: [0.2, 0.6, 0.3], xyz: [1.4, 0.0, 0.0]}\n")
    args = ["plan", "planar2", "--scene", str(scene), "--start", "-0.7", "0", "--goal", "0.7", "0"]
    assert main([*args, "--max-checks", "20", "--out", str(tmp_path / "a")]) == 1
    assert "check budget 20 collision checks" in capsys.readouterr().out
    assert main([*args, "--max-checks", "0", "--out", str(tmp_path / "b")]) == 2
    assert "--max-checks" in capsys.readouterr().err
