"""``manip derive --fk`` names its result by what symbolic.fk returns: base * ^0T_n * tool."""

from __future__ import annotations

import contextlib
import io

import pytest

from manip import cli

pytest.importorskip("sympy")

TWO_LINK = "joints:\n  - {type: revolute, a: a1}\n  - {type: revolute, a: a2}\n"


def _derive(path) -> tuple[int, str]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = cli.main(["derive", str(path), "--fk"])
    return status, out.getvalue()


def test_plain_chain_is_T_0_n(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text(TWO_LINK)
    status, out = _derive(path)
    assert status == 0 and out.startswith("T_0_2 =") and "T_world_tool" not in out and "T_0_n" not in out


@pytest.mark.parametrize("extra", ["tool: {xyz: [0.1, 0, 0]}\n", "base: {xyz: [0, 0, 0.5]}\n"])
def test_base_or_tool_makes_it_world_to_tool(tmp_path, extra):
    path = tmp_path / "two.yaml"
    path.write_text(TWO_LINK + extra)
    status, out = _derive(path)
    assert status == 0
    assert out.splitlines()[0].startswith("T_world_tool = base * T_0_2 * tool")
    assert "T_world_tool =\n" in out and "T_0_n =" not in out
    entry = "c12/10" if "tool" in extra else "1/2"  # the tool's 0.1 m along x_2, or the base's 0.5 m up
    assert entry in out
