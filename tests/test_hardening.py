"""Hostile and huge inputs: each class ends in one named ManipError, quickly, within a memory limit.

The inputs that once took gigabytes run in a child process under RLIMIT_AS = 2 GiB and a timeout, so a
regression fails the test instead of taking the machine's memory.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from manip import DHTable, Robot, cli
from manip import trajectory as tr
from manip.dhfile import parse_yaml
from manip.errors import DHTableError, ManipError, SizeLimitError, URDFError

LIMITED = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
sys.path.insert(0, {root!r})
"""


def _limited(code: str, timeout: float = 60.0) -> str:
    """Run ``code`` in a child under a 2 GiB address-space limit; its stdout (it must exit 0)."""
    root = str(Path(__file__).resolve().parent.parent)
    out = subprocess.run([sys.executable, "-c", LIMITED.format(root=root) + textwrap.dedent(code)],
                         capture_output=True, text=True, timeout=timeout)  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    return out.stdout


LAUGHS = "".join(f"{c}: &{c} [{', '.join([f'*{p}'] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi"))
BOMB = "a: &a [x, x, x, x, x, x, x, x, x]\n" + LAUGHS  # 9^9 strings once expanded


@pytest.mark.parametrize("where", ["row", "pose", "name", "number"])
def test_yaml_aliases_are_refused_before_anything_is_built(where, tmp_path):
    body = {
        "row": "joints: *i\n",
        "pose": "joints: [{type: revolute}]\nposes: {p: *i}\n",
        "name": "name: *i\njoints: [{type: revolute}]\n",
        "number": "joints: [{type: revolute, a: *i}]\n",
    }[where]
    f = tmp_path / "bomb.dh.yaml"
    f.write_text(BOMB + body)
    assert len(f.read_bytes()) < 700
    out = _limited(f"""
        import time
        from manip import DHTable
        from manip.errors import DHTableError
        t = time.perf_counter()
        try:
            DHTable.load({str(f)!r})
        except DHTableError as e:
            print(len(str(e)), "aliases" in str(e), time.perf_counter() - t)
    """)
    length, named, seconds = out.split()
    assert named == "True" and int(length) < 300 and float(seconds) < 2.0


@pytest.mark.parametrize(
    "text, field",
    [
        ("[" * 50000 + "]" * 50000, "yaml"),  # deep nesting
        ("joints: [{type: revolute, a: " + "9" * 5000 + "}]", "yaml"),  # beyond Python's int parsing limit
        ("joints: [{type: revolute, a: " + "9" * 400 + "}]", "a"),  # beyond a float
        ("{[1, 2]: 3}", "yaml"),  # an unhashable key
        ("joints: [{type: revolute, a: 1}]\njoints: []", "joints"),  # a duplicate key
    ],
)
def test_valid_yaml_that_is_no_table_is_named(text, field):
    with pytest.raises(DHTableError) as exc:
        DHTable.from_dict(parse_yaml(text))
    assert exc.value.field == field and len(str(exc.value)) < 400


def test_yaml_12_floats_are_numbers():
    t = DHTable.from_dict(parse_yaml("joints: [{type: prismatic, d: 1.0e-3, limits: [0, 5e-1]}]"))
    assert t.joints[0].d == 1e-3 and t.joints[0].limits == (0.0, 0.5)


def test_non_utf8_files_are_named(tmp_path):
    body = Path(__file__).resolve().parent.parent.joinpath("urdf", "planar2.urdf").read_text().split("?>", 1)[1]
    latin = tmp_path / "latin.urdf"
    latin.write_bytes(
        ('<?xml version="1.0" encoding="ISO-8859-1"?>' + body.replace("planar2", "planar\xe9", 1)).encode("latin-1")
    )
    assert Robot.from_urdf(latin).name == "planar\xe9"  # the declaration is honoured
    utf16 = tmp_path / "utf16.urdf"
    utf16.write_bytes(('<?xml version="1.0" encoding="UTF-16"?>' + body).encode("utf-16"))
    assert Robot.from_urdf(utf16).nq == 2
    undeclared = tmp_path / "undeclared.urdf"
    undeclared.write_bytes(body.replace("planar2", "planar\xe9", 1).encode("latin-1"))
    with pytest.raises(URDFError, match="not utf-8 text"):
        Robot.from_urdf(undeclared)
    dh = tmp_path / "latin.dh.yaml"
    dh.write_bytes("name: caf\xe9\njoints: [{type: revolute}]\n".encode("latin-1"))
    for call in (lambda: DHTable.load(dh), lambda: Robot.load(str(dh))):
        with pytest.raises(DHTableError) as exc:
            call()
        assert exc.value.field == "encoding"
    assert cli.main(["derive", str(dh), "--fk"]) == 2


def test_joint_counts_are_bounded_before_pinocchio():
    with pytest.raises(DHTableError, match="limit of 64"):
        DHTable.from_dict({"joints": [{"type": "revolute", "a": 0.1}] * 300})
    chain = "".join(
        f'<link name="l{i + 1}"/><joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        for i in range(2000)
    )
    with pytest.raises(URDFError, match="limits of 256 joints"):
        Robot.from_urdf(f'<robot name="r"><link name="l0"/>{chain}</robot>')


def test_sample_counts_are_bounded_before_allocating():
    traj = tr.quintic([0.0], [1.0], 2.0)
    with pytest.raises(SizeLimitError) as exc:
        traj.sample(1e-12)
    assert exc.value.argument == "dt"
    from manip import control, sim

    robot = Robot.load("planar2")
    with pytest.raises(SizeLimitError):
        sim.simulate(robot, control.PD(1.0, 1.0, np.zeros(2)), 1.0, 1e-12, np.zeros(2))


@pytest.mark.parametrize("fps", ["0", "nan", "-5", "1e9", "inf"])
def test_show_fps_is_bounded(fps, tmp_path, capsys):
    samples = tmp_path / "q.csv"
    samples.write_text("t,q1,q2\n0,0,0\n1,0.5,0.5\n")
    out = tmp_path / "page.html"
    assert cli.main(["show", "planar2", "--traj", str(samples), "--fps", fps, "--html", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--fps" in err and not out.exists()


def test_messages_do_not_repeat_unbounded_input():
    with pytest.raises(ManipError) as exc:
        DHTable.from_dict({"joints": [{"type": "revolute", "a": "x" * 100000}]})
    assert len(str(exc.value)) < 300
