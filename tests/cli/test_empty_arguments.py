"""The one rule for empty arguments: an empty (or blank) value given to any option or positional of
any sub-command is refused, naming it, with argparse's usage error (exit status 2); it is never read
as "not given" (``show --html ""`` started the live server, ``dh2urdf -o ""`` wrote to standard
output, ``fk --frame ""`` used the end effector)."""

from __future__ import annotations

import argparse

import pytest

from manip import cli
from manip.cli.app import build_parser
from manip.cli.args import refuse_empty


def _string_arguments():
    """(command, its parser, action) for every argument whose value is text (no type, not a flag)."""
    parser = build_parser()
    for name, sub in parser.commands.items():
        for action in sub._actions:
            if action.type is None and action.nargs != 0 and action.dest != "help" and not action.const:
                yield name, sub, action


def test_every_text_argument_of_every_command_refuses_an_empty_value(capsys):
    seen = 0
    for name, sub, action in _string_arguments():
        for empty in ("", "  "):
            args = argparse.Namespace(**{a.dest: a.default for a in sub._actions if a.dest != "help"})
            setattr(
                args, action.dest, [empty] if action.nargs in ("+", "*") or isinstance(action.nargs, int) else empty
            )
            with pytest.raises(SystemExit) as info:
                refuse_empty(sub, args)
            assert info.value.code == 2
            err = capsys.readouterr().err
            shown = "/".join(action.option_strings) or str(action.metavar or action.dest)
            assert f"manip {name}: error: argument {shown}: an empty value" in err, err
            seen += 1
    assert seen > 40  # the walk reaches every command's options (--html, -o, --frame, ROBOT, --scene, ...)


def test_defaults_and_real_values_pass():
    parser = build_parser()
    for sub in parser.commands.values():
        args = argparse.Namespace(**{a.dest: a.default for a in sub._actions if a.dest != "help"})
        refuse_empty(sub, args)  # no default is an empty string
    refuse_empty(parser.commands["show"], parser.parse_args(["show", "planar2", "--html", "x.html"]))


@pytest.mark.parametrize(
    "argv",
    [
        ["show", "planar2", "--html", ""],
        ["dh2urdf", "planar2", "-o", ""],
        ["fk", "planar2", "--frame", ""],
        ["fk", "planar2", "0", "0", "--frame", ""],  # parsed intermixed
        ["info", ""],
        ["teach", "planar2", "--out", ""],
        ["plan", "planar2", "--scene", "", "--goal", "1", "1"],
        ["workspace", "planar2", "--scheduler", ""],
        ["urdf2dh", "ur5", "--tip", " "],
    ],
)
def test_the_command_line_refuses_an_empty_argument_before_running(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as info:
        cli.main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "an empty value" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []  # nothing written, no server started
