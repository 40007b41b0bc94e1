"""manip.cli: the demo runs; errors become one line and exit status 2; atomic writes."""

import pytest

from manip import cli
from manip.errors import ManipError


def test_demo_prints_the_chapter_2_tour(capsys):
    assert cli.main(["demo", "--quick"]) == 0
    out = capsys.readouterr().out
    assert "Example 2.1" in out and "1.732" in out
    assert "9.098" in out and "12.562" in out


def test_write_atomic_refuses_to_overwrite(tmp_path):
    path = tmp_path / "x.txt"
    cli.write_atomic(path, "one")
    with pytest.raises(ManipError, match="--force"):
        cli.write_atomic(path, "two")
    assert path.read_text() == "one"
    cli.write_atomic(path, "two", force=True)
    assert path.read_text() == "two"
    assert [p.name for p in tmp_path.iterdir()] == ["x.txt"]  # no temporary left behind


def test_unknown_command_exits_with_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["frobnicate"])
    assert info.value.code == 2
