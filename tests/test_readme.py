"""The README's tour runs as written and prints what it says: every ```pycon block is a doctest
(in order, in one namespace), so each printed value is checked against the README's text; the
values shown are the notes' (examples 2.2, 2.6, 2.8, the two-link statics and singularities), Corke's
Toolbox's (the Puma at qz, gravload) or properties (a solution verified by FK, a limit reached)."""

import doctest
import re
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_tour_prints_what_it_says(tmp_path, monkeypatch):
    blocks = re.findall(r"```pycon\n(.*?)```", README.read_text(), flags=re.S)
    assert len(blocks) >= 8, "the README's tour is missing"
    assert "```python" not in README.read_text(), "tour blocks are doctests (```pycon) so that their output is checked"
    monkeypatch.chdir(tmp_path)  # anything the tour writes lands in a scratch directory
    parser = doctest.DocTestParser()
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS)
    globs: dict = {}
    for i, text in enumerate(blocks):
        test = parser.get_doctest(text, globs, f"README.md tour block {i + 1}", str(README), 0)
        runner.run(test, clear_globs=False)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} README examples print something else"
    assert result.attempted > 60


def test_the_tour_check_can_fail():
    """A README line whose comment promises another value fails (the check is not vacuous)."""
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    test = doctest.DocTestParser().get_doctest(">>> 1 + 1\n3\n", {}, "wrong", "README.md", 0)
    runner.run(test, out=lambda text: None)
    assert runner.summarize(verbose=False).failed == 1


def test_readme_shows_each_sub_command_help_as_it_is(monkeypatch, capsys):
    """The README's help blocks are what the parser prints (at 100 columns)."""
    import pytest

    from manip import cli

    monkeypatch.setenv("COLUMNS", "100")
    text = README.read_text()
    import importlib

    commands = [name for name, _ in importlib.import_module("manip.cli.app").COMMANDS]  # every one, new ones too
    assert {"fk", "ik", "robots"} <= set(commands)
    for command in commands:
        with pytest.raises(SystemExit):
            cli.main([command, "--help"])
        help_text = capsys.readouterr().out
        assert f"$ manip {command} --help\n{help_text}```" in text, f"README help of {command} is out of date"
