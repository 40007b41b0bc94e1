"""Paths given to the command line: a name longer than NAME_MAX or a path longer than PATH_MAX, a file
where a folder goes, a trailing slash, a dangling link, a joint-sample file without finite samples:
each refused with one line naming the option, before any work, and nothing written."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from manip import cli
from manip._util import io as util_io
from manip.errors import FileError

ROOT = Path(__file__).resolve().parents[2]
TABLE = str(ROOT / "urdf" / "planar2.dh.yaml")
LONG = "x" * 300


def _refused(argv, capsys, *says) -> str:
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and "Errno" not in err, err
    for s in says:
        assert s in err, err
    return err


@pytest.fixture
def scene(tmp_path):
    p = tmp_path / "scene.yaml"
    p.write_text("obstacles:\n  - {name: ball, sphere: 0.1, xyz: [5, 5, 0]}\n")
    return str(p)


def test_a_name_longer_than_name_max_is_refused_naming_the_option(tmp_path, capsys, scene):
    out = str(tmp_path / LONG)
    for argv in (
        ["workspace", "planar2", "--out", out],
        ["plan", "planar2", "--scene", scene, "--goal", "1", "1", "--out", out],
        ["demo", "--quick", "--robot", "planar2", "--out", out],
        ["teach", "planar2", "--out", out + ".html"],
        ["dh2urdf", TABLE, "-o", out + ".urdf"],
        ["show", "planar2", "--html", out + ".html"],
    ):
        option = {"dh2urdf": "--output", "show": "--html"}.get(argv[0], "--out")
        _refused(argv, capsys, option, "longer than 255 bytes")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.yaml"]


def test_a_path_longer_than_path_max_and_a_nul_are_refused():
    deep = "/".join(["d" * 250] * 20)
    for bad, says in ((deep, "longer than 4095 bytes"), ("a\0b", "NUL"), ("", "empty")):
        for call in (
            lambda bad=bad: util_io.check_target(bad, what="--html"),
            lambda bad=bad: util_io.output_dir(bad),
            lambda bad=bad: util_io.OutputSet(bad, ["a.txt"]),
        ):
            with pytest.raises(FileError, match=says):
                call()


def test_teach_out_below_a_file_is_refused_with_or_without_force(tmp_path, capsys):
    afile = tmp_path / "afile"
    afile.write_text("keep")
    for force in ([], ["--force"]):
        _refused(
            ["teach", "planar2", "--out", str(afile / "x.html"), *force], capsys, "--out", "is a file, not a folder"
        )
        _refused(["dh2urdf", TABLE, "-o", str(afile / "sub" / "x.urdf"), *force], capsys, "is a file, not a folder")
    assert afile.read_text() == "keep" and sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_a_trailing_slash_names_a_folder(tmp_path, capsys):
    folder = tmp_path / "pages"
    from manip.cli.teach import page_path  # the teach page goes inside the folder given with a trailing slash

    assert page_path(str(folder) + "/", "planar2") == folder / "planar2_teach.html"
    assert page_path(None, "planar2") == Path("out") / "planar2_teach.html"
    assert page_path(str(folder / "p.html"), "planar2") == folder / "p.html"
    for argv in (["dh2urdf", TABLE, "-o", str(folder) + "/"], ["show", "planar2", "--html", str(folder) + "/"]):
        _refused(argv, capsys, "names a folder")  # a file option: refused, never a file named "pages"
    assert not folder.exists()


def test_a_dangling_link_counts_as_existing(tmp_path, capsys):
    link = tmp_path / "page.urdf"
    link.symlink_to(tmp_path / "missing")
    _refused(["dh2urdf", TABLE, "-o", str(link)], capsys, "--output", "a symbolic link to a missing file", "--force")
    assert link.is_symlink() and not (tmp_path / "missing").exists()
    with pytest.raises(FileError, match="symbolic link to a missing file"):
        util_io.check_target(link, what="--html")
    assert cli.main(["dh2urdf", TABLE, "-o", str(link), "--force"]) == 0  # --force replaces the link itself
    assert not link.is_symlink() and link.read_text().startswith("<?xml") and not (tmp_path / "missing").exists()


@pytest.mark.parametrize(
    "text, says",
    [
        ("nan,nan,nan\nnan,nan,nan\n", "sample 1 holds a value that is not finite"),
        ("t,q1,q2\n0,0,0\n1,inf,0\n", "sample 2 holds a value that is not finite"),
        ("t,q1,q2\n", "expected at least 2 samples"),
        ("", "no samples"),
        ("t,q1,q2\n0,0,0\n", "expected at least 2 samples"),
        ("0,0,0\n1,0\n", "not a table of numbers"),
        ("0,0\n1,0\n", "expected 3 columns"),
        ("0,0,0\n1,0,x\n", "not a table of numbers"),
        ("t,q1,q2\n0,0,0\n1,0,x\n", "not a table of numbers"),
        ("\xff\xfe", "not UTF-8"),
    ],
)
def test_show_traj_refuses_a_file_without_finite_samples(text, says, tmp_path, capsys):
    f = tmp_path / "samples.csv"
    f.write_bytes(text.encode("latin-1"))
    page = tmp_path / "page.html"
    _refused(["show", "planar2", "--traj", str(f), "--html", str(page)], capsys, "--traj", says)
    assert not page.exists()


def test_show_traj_reads_a_header_and_comments(tmp_path):
    from manip import Robot
    from manip.cli.args import read_samples

    f = tmp_path / "samples.csv"
    f.write_text("t,q1,q2\n# a comment\n1.0,0,0\n1.5,0.1,0.2\n2.0,0.2,0.4\n")
    traj = read_samples(str(f), Robot.load("planar2"), 30.0)
    assert traj.duration == pytest.approx(1.0)
    assert traj(1.0)[0].tolist() == pytest.approx([0.2, 0.4])


def test_the_output_folder_of_a_set_is_checked_before_any_work(tmp_path):
    with pytest.raises(FileError, match="--out"):
        util_io.OutputSet(tmp_path, ["y" * 300 + ".png"])
    os.mkfifo(tmp_path / "fifo")
    with pytest.raises(FileError, match="FIFO"):
        util_io.OutputSet(tmp_path, ["fifo"])
