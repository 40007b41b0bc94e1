"""Output names made from input text (issue 26, "the robot's name picks where files go"): every command
that names a file after what it read (teach, workspace, demo) goes through one rule, safe_name, and
writes inside its output folder whatever the robot's name: ../, absolute, newline, control characters,
empty, very long, unicode, '.' and '..'."""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from manip._util.io import MAX_STEM, OutputSet, output_path, safe_name
from manip.errors import FileError
from tests.support.limited import limited

ROOT = Path(__file__).resolve().parents[2]
PLAIN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")

#: robot names as a URDF spells them (XML character references where XML needs them)
HOSTILE_URDF = [
    "../../ESCAPED",
    "../../../../../../tmp/ESCAPED_ABS",
    "/tmp/ESCAPED_ABS",
    "a&#10;b",
    "&#10;",
    "a&#13;b&#9;c&#x7f;d&#x85;e",
    "",
    " ",
    "x" * 400,
    "y" * 5000,
    "ロボット",
    "Robôt",
    ".",
    "..",
    "...",
    ".hidden",
    "-rf",
    "a/b/../c",
    "..\\..\\win",
    "~",
    "$HOME",
    "*?",
    "planar2",
]


def _xml_text(attribute: str) -> str:
    """The value an XML parser reads from ``name="attribute"``."""
    return ET.fromstring(f'<robot name="{attribute}"/>').get("name") or ""


def _hostile_texts() -> list[str]:
    """The URDF names as Python text, plus control characters XML cannot carry (a DH or API name)."""
    texts = [_xml_text(n) for n in HOSTILE_URDF]
    texts += ["\x01\x02\x1f", "a\x1bb", "\u202e\u200b", "\ufeff", "a" * 100 + ".html", "_", "__.__"]
    rng = np.random.default_rng(26)
    pool = list("./\\_-. \n\t\x01aZ9éロ%~") + ["..", "../"]
    texts += ["".join(rng.choice(pool, size=rng.integers(0, 40))) for _ in range(3000)]
    return texts


def test_safe_name_gives_one_plain_bounded_name(tmp_path):
    for text in _hostile_texts():
        name = safe_name(text)
        assert PLAIN.fullmatch(name), (text, name)
        assert len(name) <= MAX_STEM and name not in (".", "..") and not name.endswith((".", "_"))
        p = output_path(tmp_path, f"{name}_reachability_xz.png")
        assert p.parent == tmp_path and p.resolve().parent == tmp_path.resolve()
    assert safe_name("") == safe_name("ロボット") == safe_name("../..") == "robot"  # the fallback
    assert safe_name("Robôt arm") == "Robot_arm" and safe_name("../../ESCAPED") == "ESCAPED"
    assert safe_name("puma560") == "puma560" and safe_name("ur5e.v2") == "ur5e.v2"  # plain names unchanged


def test_output_path_refuses_what_leaves_the_folder(tmp_path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "link.html").symlink_to(tmp_path / "elsewhere.html")
    for name in ("", ".", "..", "../x.html", "/tmp/x.html", "a/b.html", "link.html"):
        with pytest.raises(FileError):
            output_path(tmp_path / "out", name)
    with pytest.raises(FileError):
        OutputSet(tmp_path / "out", ["../x.html"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_demo_output_names_are_plain():
    from manip.cli.demo import output_names

    for text in _hostile_texts()[:200]:
        for name in output_names(text):
            assert PLAIN.fullmatch(name) and len(name) <= 255, (text, name)


# The commands themselves, in a child under a memory limit and a timeout: for each hostile name a URDF
# (the planar2 arm renamed), `manip teach` (its default out/NAME_teach.html) and `manip workspace`
# (--out o) run in a fresh folder, and the files there before and after are listed. The MeshCat server
# and the slice plot are replaced by stand-ins that write small files at the paths the commands give
# them (the real ones run in test_interrupted_outputs.py).
SWEEP = """
import json, os, sys
from pathlib import Path
import manip.viewer.viewer as vw
from manip.viewer import plot
from manip._util.io import write_atomic
from manip import cli

class PageOnly:
    def __init__(self, robot, **kw): pass
    def __enter__(self): return self
    def __exit__(self, *exc): return False
    def __getattr__(self, name): return lambda *a, **k: None
    def teach(self, q=None): return "<html>teach</html>"
    def save_html(self, path, force=False): return write_atomic(path, "<html>page</html>", force=force)

vw.Viewer = PageOnly
import manip.viewer.voxels as vx
vx.save_page = lambda viewer, m, path, force=False, **kw: write_atomic(path, "<html>page</html>", force=force)
plot.reachability = lambda m, path, **kw: write_atomic(path, b"png", force=True)  # matplotlib: 3 s a figure
names, tmp = json.loads(sys.argv[1]), Path(sys.argv[2])
src = (Path({root!r}) / "urdf" / "planar2.urdf").read_text()
report = []
WORKSPACE = {workspace!r}
for i, name in enumerate(names):
    home = tmp / f"case{{i}}" / "a" / "b"
    home.mkdir(parents=True)
    (home / "r.urdf").write_text(src.replace('<robot name="planar2">', f'<robot name="{{name}}">'))
    os.chdir(home)
    before = {{str(p) for p in tmp.parent.rglob("*")}} | {{str(p) for p in Path("/tmp").glob("ESCAPED*")}}
    codes = [cli.main(["teach", "r.urdf"])]
    if i in WORKSPACE:  # a second each: on the names of each kind
        codes.append(cli.main(["workspace", "r.urdf", "--resolution", "0.5", "--orientations", "1", "--out", "o"]))
    after = {{str(p) for p in tmp.parent.rglob("*")}} | {{str(p) for p in Path("/tmp").glob("ESCAPED*")}}
    report.append({{"name": name, "codes": codes, "new": sorted(after - before)}})
print(json.dumps(report))
"""


WORKSPACE = (0, 2, 3, 5, 6, 9, 10, 12, 13)  # ../, absolute, newlines, control, empty, long, unicode, '.', '..'


def test_commands_write_inside_their_output_folder_whatever_the_robot_name(tmp_path):
    tmp = tmp_path / "t"
    tmp.mkdir()
    code = SWEEP.format(root=str(ROOT), workspace=WORKSPACE)
    child = f"import sys; sys.argv = ['x', {json.dumps(HOSTILE_URDF)!r}, {str(tmp)!r}]\n" + code
    report = json.loads(limited(child, timeout=600).splitlines()[-1])
    assert len(report) == len(HOSTILE_URDF)
    for i, case in enumerate(report):
        home = tmp / f"case{i}" / "a" / "b"
        new = [Path(p) for p in case["new"]]
        outside = [p for p in new if home not in p.parents]
        assert not outside, (case["name"], outside)
        # each command either refuses the name (the URDF name rule, status 2, nothing written) or writes
        # inside its output folder under the one safe name
        assert set(case["codes"]) <= {0, 2}, case
        stem = safe_name(_xml_text(case["name"]))
        expect = {home / "out": [f"{stem}_teach.html"] if case["codes"][0] == 0 else []}
        if i in WORKSPACE:
            ws = sorted(f"{stem}_reachability{s}" for s in (".npz", ".html", "_xy.png"))
            expect[home / "o"] = ws if case["codes"][1] == 0 else []
        for folder, names in expect.items():
            assert sorted(p.name for p in new if p.parent == folder) == names, (case["name"], folder)
            assert all(PLAIN.fullmatch(n) for n in names)
        wanted = {f for f, names in expect.items() if names} | {f / n for f, names in expect.items() for n in names}
        assert set(new) - {home / "out", home / "o"} == wanted - {home / "out", home / "o"}, case["name"]
    assert any(c["codes"][0] == 0 and c["name"] != "planar2" for c in report)  # some hostile names written
    assert tmp.exists()
