"""``manip robots`` lists the names ROBOT takes; an unknown name is refused with the nearest known
one and a pointer to the listing; every sub-command says what it does (``--help``'s description)."""

from __future__ import annotations

import argparse
import contextlib
import io

import pytest
from example_robot_data import robots_loader as rl

from manip import cli
from manip.cli import app
from manip.errors import ArgumentError
from manip.robot.robot import Robot, bundled_robots


def _run(argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = cli.main(argv)
    return status, out.getvalue(), err.getvalue()


def test_names_lists_every_loadable_name():
    status, out, _ = _run(["robots", "--names"])
    assert status == 0
    assert out.split() == [*bundled_robots(), *rl.ROBOTS]
    assert len(rl.ROBOTS) > 50  # the "72 known" of the refusal, all listed


def test_table_rows_say_dof_base_and_dh(monkeypatch):
    """A few example-robot-data robots (the full 72 take seconds): a fixed-base arm with a DH table,
    a floating base, one without a URDF; and every course robot."""
    subset = {name: rl.ROBOTS[name] for name in ("panda", "ur5", "anymal", "cassie") if name in rl.ROBOTS}
    monkeypatch.setattr(rl, "ROBOTS", subset)
    status, out, _ = _run(["robots"])
    assert status == 0
    rows = {line.split()[0]: line.split() for line in out.splitlines()[3:]}
    for name in bundled_robots():
        assert rows[name][1] == "course" and rows[name][4] == "yes:"
    assert rows["puma560"][2] == "6" and "(RRRRRR)" in rows["puma560"]
    assert rows["panda"][1:5] == ["example-robot-data", "9", "no", "yes:"] and "panda_hand_tcp" in rows["panda"]
    assert rows["ur5"][2] == "6" and "tool0" in rows["ur5"]
    assert rows["anymal"][3] == "yes" and "floating" in " ".join(rows["anymal"])
    if "cassie" in subset:
        assert "no URDF model" in " ".join(rows["cassie"])
    # the DOF column agrees with the Robot that Robot.load builds
    assert int(rows["panda"][2]) == Robot.load("panda").nv


@pytest.mark.parametrize(
    "name, suggestion",
    [("Puma560", "'puma560'"), ("PANDA", "'panda'"), ("ur55", "'ur5'"), ("pumaa560", "'puma560'")],
)
def test_unknown_name_suggests_the_nearest(name, suggestion):
    with pytest.raises(ArgumentError, match=f"did you mean {suggestion}") as info:
        Robot.load(name)
    assert "`manip robots` lists them" in str(info.value)


def test_unknown_name_without_a_near_one():
    with pytest.raises(ArgumentError) as info:
        Robot.load("xyzzy")
    assert "did you mean" not in str(info.value) and "manip robots" in str(info.value)
    status, _, err = _run(["info", "Puma560"])
    assert status == 2 and "did you mean 'puma560'?" in err and err.count("\n") == 1


def test_every_sub_command_has_a_description():
    parser = app.build_parser()
    subs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert set(subs.choices) == {name for name, _ in app.COMMANDS}
    for name, sub in subs.choices.items():
        assert sub.description and len(sub.description) > 40, name
        assert sub.description != sub.format_usage(), name
    assert {"ik", "robots"} <= set(subs.choices)
