"""The README's tour runs as written: every ```python block, in order, in one namespace."""

import re
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_python_blocks_run(tmp_path, monkeypatch, capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "the README has no python tour"
    monkeypatch.chdir(tmp_path)  # anything the tour writes lands in a scratch directory
    namespace: dict = {}
    for i, code in enumerate(blocks):
        exec(compile(code, f"README.md block {i + 1}", "exec"), namespace)


def test_readme_shows_each_sub_command_help_as_it_is(monkeypatch, capsys):
    """The README's help blocks are what the parser prints (at 100 columns)."""
    import pytest

    from manip import cli

    monkeypatch.setenv("COLUMNS", "100")
    text = README.read_text()
    for command in ("dh2urdf", "urdf2dh", "info", "fk", "show", "derive", "demo", "plan"):
        with pytest.raises(SystemExit):
            cli.main([command, "--help"])
        help_text = capsys.readouterr().out
        assert f"$ manip {command} --help\n{help_text}```" in text, f"README help of {command} is out of date"
