"""Input files that are not regular files, or are too large: every kind of input manip reads (a DH
file, a URDF, an SRDF, a scene file, joint samples as CSV and .npy, a reachability map, a symbolic DH
table) is refused, named, before it is read: a FIFO (which blocked forever), /dev/zero (which ran until
killed), a folder, a dangling link, a sparse file far above the kind's bound.

The readers run in a child under a memory limit and a timeout (tests.support.limited): a hang or a
read of /dev/zero fails the test instead of blocking it.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from manip._util import io as util_io
from manip.errors import FileError
from tests.support.limited import limited

ROOT = Path(__file__).resolve().parents[2]
TABLE = ROOT / "urdf" / "planar2.dh.yaml"

#: each kind of input: the call that reads it (PATH is the hostile path), and the word its errors use
READERS = {
    "DH file": "DHTable.load(PATH)",
    "URDF": "urdf.load(PATH)",
    "SRDF": "Scene(Robot.load('planar2'), srdf=PATH)",
    "scene file": "load_scene(Robot.load('planar2'), PATH)",
    "joint samples (--traj)": "read_samples(PATH, Robot.load('planar2'), 30.0)",
    "reachability map": "ReachabilityMap.load(PATH)",
    "symbolic DH file": "symbolic_load(PATH)",
}
SUFFIX = {
    "URDF": ".urdf",
    "joint samples (--traj)": ".csv",
    "reachability map": ".npz",
    "SRDF": ".srdf",
}


def _hostile(tmp_path: Path) -> dict[str, tuple[str, str]]:
    """name -> (path, what the error must say) of each hostile input."""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    folder = tmp_path / "folder"
    folder.mkdir()
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "missing")
    sparse = tmp_path / "sparse"
    with open(sparse, "wb") as f:
        f.truncate(64 << 30)  # 64 GiB that take no disk: above every kind's bound
    link_to_fifo = tmp_path / "link_to_fifo"
    link_to_fifo.symlink_to(fifo)
    return {
        "fifo": (str(fifo), "a FIFO, not a regular file"),
        "link to a fifo": (str(link_to_fifo), "a FIFO, not a regular file"),
        "/dev/zero": ("/dev/zero", "a character device, not a regular file"),
        "/dev/null": ("/dev/null", "a character device, not a regular file"),
        "folder": (str(folder), "a directory, not a regular file"),
        "dangling link": (str(dangling), "a symbolic link to a missing file"),
        "sparse 64 GiB": (str(sparse), "larger than the limit"),
        "missing": (str(tmp_path / "none"), "No such file"),
        "long name": (str(tmp_path / ("x" * 300)), "longer than 255 bytes"),
    }


def test_every_kind_of_input_refuses_what_is_not_a_regular_file_of_bounded_size(tmp_path):
    cases = _hostile(tmp_path)
    out = limited(
        f"""
        import json
        from manip import DHTable, Robot, urdf
        from manip.collision import Scene, load_scene
        from manip.workspace import ReachabilityMap
        from manip.symbolic import load as symbolic_load
        from manip.cli.args import read_samples
        from manip.errors import FileError, URDFError
        readers = {READERS!r}
        cases = {cases!r}
        got = {{}}
        for kind, call in readers.items():
            for name, (path, _) in cases.items():
                try:
                    eval(call, globals(), {{"PATH": path}})
                    got[kind + " / " + name] = "accepted"
                except (FileError, URDFError) as exc:
                    got[kind + " / " + name] = type(exc).__name__ + ": " + str(exc)
        print(json.dumps(got))
        """,
        timeout=120,
        memory=2 << 30,
    )
    got = json.loads(out.strip().splitlines()[-1])
    assert len(got) == len(READERS) * len(cases)
    for kind in READERS:
        for name, (path, says) in cases.items():
            message = got[f"{kind} / {name}"]
            assert says in message, (kind, name, message)
            assert message.startswith("URDFError" if kind == "URDF" else "FileError"), (kind, name, message)
            if name not in ("long name", "missing") and kind != "URDF":
                assert f"cannot read the {kind} {path}" in message or kind == "symbolic DH file", message


def test_the_cli_refuses_a_fifo_or_a_device_as_each_input(tmp_path):
    fifo = str(tmp_path / "fifo.dh.yaml")
    os.mkfifo(fifo)
    out = str(tmp_path / "page.html")
    runs = [
        (["info", fifo], "cannot read the DH file"),
        (["fk", fifo, "0", "0"], "cannot read the DH file"),
        (["dh2urdf", fifo], "cannot read the DH file"),
        (["urdf2dh", fifo], "cannot read the DH file"),
        (
            ["plan", "planar2", "--scene", fifo, "--goal", "1", "1", "--out", str(tmp_path)],
            "cannot read the scene file",
        ),
        (["show", "planar2", "--traj", fifo, "--html", out], "a FIFO, not a regular file"),
        (["show", "planar2", "--traj", "/dev/zero", "--html", out], "a character device, not a regular file"),
        (["teach", "planar2", "--scene", "/dev/zero", "--out", out], "a character device, not a regular file"),
    ]
    got = limited(
        f"""
        import contextlib, io, json
        from manip import cli
        res = []
        for argv, _ in {runs!r}:
            err = io.StringIO()
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                code = cli.main(argv)
            res.append([code, err.getvalue()])
        print(json.dumps(res))
        """,
        timeout=120,
    )
    for (argv, says), (code, err) in zip(runs, json.loads(got.strip().splitlines()[-1])):
        assert code == 2 and says in err and err.count("\n") == 1 and "Traceback" not in err, (argv, err)
    assert not Path(out).exists()


def test_a_fifo_swapped_in_after_the_check_is_refused_on_the_open_file(tmp_path):
    """The race: the path is a regular file when it is checked and a FIFO when it is opened. The
    non-blocking open does not wait for a writer, and fstat on the open file refuses it."""
    regular = tmp_path / "regular.yaml"
    regular.write_text("joints: []\n")
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    out = limited(
        f"""
        import os
        from manip._util import io
        real = os.stat
        io._input_mode = lambda path, what: real({str(regular)!r})  # the check sees the regular file
        try:
            io.read_input({str(fifo)!r}, "DH file", 1 << 20)
            print("accepted")
        except io.FileError as exc:
            print(exc)
        """,
        timeout=30,
    )
    assert "a FIFO, not a regular file" in out


def test_a_regular_file_is_read_whole_and_a_file_at_the_bound_is_accepted(tmp_path):
    f = tmp_path / "a.bin"
    f.write_bytes(b"x" * 1000)
    assert util_io.read_input(f, "test input", 1000) == b"x" * 1000
    with pytest.raises(FileError, match="larger than the limit of 999 bytes for a test input"):
        util_io.read_input(f, "test input", 999)
    link = tmp_path / "link"
    link.symlink_to(f)
    assert util_io.read_input(link, "test input", 1000) == b"x" * 1000  # a link to a regular file is read
    with pytest.raises(FileError, match="expected a path, got an empty one"):
        util_io.read_input("", "test input", 10)
    with pytest.raises(FileError, match="NUL"):
        util_io.read_input("a\0b", "test input", 10)
    with pytest.raises(FileError, match="longer than 4095 bytes"):
        util_io.read_input("/".join(["d" * 200] * 30), "test input", 10)


def test_npy_headers_are_checked_before_allocating(tmp_path):
    """A joint-sample .npy whose header claims 10^12 rows, an object array, a truncated file and a
    valid one: the first three refused, named, under a 1 GiB memory limit."""
    import numpy as np

    def npy(name: str, header: dict, data: bytes) -> str:
        p = tmp_path / name
        with open(p, "wb") as f:
            np.lib.format.write_array_header_1_0(f, header)
            f.write(data)
        return str(p)

    cases = {
        npy("huge.npy", {"descr": "<f8", "fortran_order": False, "shape": (10**12, 3)}, b"\0" * 64): "header claims",
        npy("object.npy", {"descr": "|O", "fortran_order": False, "shape": (2, 3)}, b"\0" * 64): "dtype",
        npy("short.npy", {"descr": "<f8", "fortran_order": False, "shape": (4, 3)}, b"\0" * 8): "truncated",
        npy("text.npy", {"descr": "<U3", "fortran_order": False, "shape": (4, 3)}, b"\0" * 144): "dtype",
    }
    (tmp_path / "not.npy").write_bytes(b"not an array")
    cases[str(tmp_path / "not.npy")] = "not a .npy array"
    good = tmp_path / "good.npy"
    np.save(good, np.zeros((5, 2)))
    out = limited(
        f"""
        from manip import Robot
        from manip.cli.args import read_samples
        from manip.errors import FileError
        robot = Robot.load("planar2")
        for path in {list(cases)!r}:
            try:
                read_samples(path, robot, 30.0)
                print("accepted")
            except FileError as exc:
                print(exc)
        print(read_samples({str(good)!r}, robot, 10.0).duration)
        """,
        timeout=60,
        memory=1 << 30,
    )
    lines = out.strip().splitlines()
    for line, says in zip(lines, cases.values()):
        assert says in line and "--traj" in line, line
    assert float(lines[-1]) == pytest.approx(0.4)
