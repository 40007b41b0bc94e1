"""Point-cloud files (.npy, .ply, .pcd): read back as written (files written here by hand), and every
malformed, truncated, hostile or oversized file refused with a FileError naming it, under a memory
limit; the scene file's point_cloud entry and `manip plan --scene` with it."""

from __future__ import annotations

import json
import os
import warnings

import coal
import numpy as np
import pinocchio as pin
import pytest

from manip import Robot, cli
from manip.collision import Scene, load_scene
from manip.collision import pointcloud as pc
from manip.errors import FileError, SceneError
from tests.support.limited import limited

RNG = np.random.default_rng(7)
P = RNG.uniform(-1, 1, (50, 3)).round(6)


def _ply(path, points, fmt="ascii", extra=True, faces=True, before=False):
    n = len(points)
    head = ["ply", f"format {fmt} 1.0", "comment written by the test"]
    if before:
        head += ["element camera 1", "property float f"]
    head += [f"element vertex {n}", "property double x", "property double y", "property double z"]
    if extra:
        head += ["property uchar red", "property float intensity"]
    if faces:
        head += ["element face 1", "property list uchar int vertex_indices"]
    head.append("end_header")
    text = ("\n".join(head) + "\n").encode()
    if fmt == "ascii":
        rows = ["1.5"] if before else []
        rows += [" ".join(f"{v!r}" for v in p) + (" 200 0.5" if extra else "") for p in points.tolist()]
        rows += ["3 0 1 2"] if faces else []
        body = ("\n".join(rows) + "\n").encode()
    else:
        o = "<" if fmt == "binary_little_endian" else ">"
        fields = [("x", o + "f8"), ("y", o + "f8"), ("z", o + "f8")] + ([("r", "u1"), ("i", o + "f4")] if extra else [])
        rec = np.zeros(n, dtype=fields)
        rec["x"], rec["y"], rec["z"] = points.T
        if extra:
            rec["r"], rec["i"] = 200, 0.5
        body = (np.array([1.5], o + "f4").tobytes() if before else b"") + rec.tobytes()
        body += (np.array([3], "u1").tobytes() + np.array([0, 1, 2], o + "i4").tobytes()) if faces else b""
    path.write_bytes(text + body)
    return path


def _pcd(path, points, data="ascii", rgb=True):
    n = len(points)
    fields = "x y z rgb" if rgb else "x y z"
    size = "4 4 4 4" if rgb else "4 4 4"
    typ = "F F F U" if rgb else "F F F"
    count = "1 1 1 1" if rgb else "1 1 1"
    head = (
        f"# .PCD v0.7\nVERSION 0.7\nFIELDS {fields}\nSIZE {size}\nTYPE {typ}\nCOUNT {count}\n"
        f"WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n"
    )
    if data == "ascii":
        body = "".join(
            " ".join(f"{float(np.float32(v))!r}" for v in p) + (" 4278190080" if rgb else "") + "\n"
            for p in points.tolist()
        ).encode()
    else:
        dt = [("x", "<f4"), ("y", "<f4"), ("z", "<f4")] + ([("rgb", "<u4")] if rgb else [])
        rec = np.zeros(n, dtype=dt)
        rec["x"], rec["y"], rec["z"] = points.T
        body = rec.tobytes()
    path.write_bytes(head.encode() + body)
    return path


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian", "binary_big_endian"])
@pytest.mark.parametrize("extra, faces, before", [(True, True, False), (False, False, False), (True, True, True)])
def test_ply_files_read_back_as_written(tmp_path, fmt, extra, faces, before):
    path = _ply(tmp_path / "c.ply", P, fmt, extra, faces, before)
    assert np.array_equal(pc.read_points(path), P)


@pytest.mark.parametrize("data", ["ascii", "binary"])
@pytest.mark.parametrize("rgb", [True, False])
def test_pcd_files_read_back_as_written(tmp_path, data, rgb):
    path = _pcd(tmp_path / "c.pcd", P, data, rgb)
    assert np.array_equal(pc.read_points(path), P.astype(np.float32).astype(float))


def test_npy_files_read_back_and_a_scene_takes_a_path(tmp_path):
    np.save(tmp_path / "c.npy", P)
    np.save(tmp_path / "i.npy", (P * 100).astype(np.int32))
    assert np.array_equal(pc.read_points(tmp_path / "c.npy"), P)
    assert np.array_equal(pc.read_points(tmp_path / "i.npy"), (P * 100).astype(np.int32))
    scene = Scene(Robot.load("planar2"), samples=0)
    ob = scene.add_point_cloud("c", str(tmp_path / "c.npy"), radius=0.02)
    assert np.array_equal(ob.points, P)


def _hostile(tmp_path) -> dict[str, tuple[bytes | None, str]]:
    """{file name: (content, what the error says)}: each one a FileError naming the file."""
    vertex = (
        "ply\nformat ascii 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
    )
    binary = vertex.replace("ascii", "binary_little_endian")
    pcd = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {n}\nHEIGHT 1\nPOINTS {n}\nDATA {d}\n"
    return {
        "nan.ply": ((vertex.format(n=2) + "0 0 0\nnan 0 0\n").encode(), "NaN or inf, the first row 1"),
        "inf.pcd": ((pcd.format(n=1, d="ascii") + "inf 0 0\n").encode(), "NaN or inf"),
        "empty.ply": (vertex.format(n=0).encode(), "empty cloud"),
        "empty.pcd": (pcd.format(n=0, d="binary").encode(), "empty cloud"),
        "short.ply": ((vertex.format(n=5) + "0 0 0\n").encode(), "truncated"),
        "short.bin.ply": ((binary.format(n=5)).encode() + b"\0" * 13, "truncated"),
        "huge.ply": ((binary.format(n=10**11)).encode(), "vertices; expected at most"),
        "huge.pcd": ((pcd.format(n=10**9, d="binary")).encode(), "POINTS"),
        "words.ply": ((vertex.format(n=1) + "a b c\n").encode(), "not numbers"),
        "noend.ply": (b"ply\nformat ascii 1.0\n" + b"comment x\n" * 20000, "no 'end_header'"),
        "notply.ply": (b"solid cube\nend_header\n", "not 'ply'"),
        "bigend.ply": (b"ply\nformat ascii 2.0\nend_header\n", "not PLY"),
        "noxyz.ply": (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float a\nend_header\n1\n", "x, y, z"),
        "noverts.ply": (b"ply\nformat ascii 1.0\nelement face 0\nend_header\n", "no 'vertex'"),
        "compressed.pcd": ((pcd.format(n=1, d="binary_compressed")).encode() + b"\0" * 12, "binary_compressed"),
        "badtype.pcd": (
            pcd.format(n=1, d="ascii").replace("TYPE F F F", "TYPE F F Q").encode() + b"0 0 0\n",
            "not a PCD field",
        ),
        "twice.pcd": (("FIELDS x\n" + pcd.format(n=1, d="ascii")).encode() + b"0 0 0\n", "one each"),
        "nofields.pcd": (b"VERSION 0.7\nPOINTS 1\nDATA ascii\n0 0 0\n", "FIELDS"),
        "binary.pcd": (b"\xff\xfe\x00garbage\n" * 3, "not text"),
        "shape.npy": (None, "shape (4, 2)"),
        "object.npy": (None, "not a .npy array"),
        "strings.npy": (None, "array of numbers"),
        "far.npy": (None, "unit mistake"),
        "cloud.txt": (b"0 0 0\n", "expected a .npy, .ply, .pcd file"),
    }


def test_every_malformed_file_is_a_file_error_naming_it(tmp_path):
    cases = _hostile(tmp_path)
    np.save(tmp_path / "shape.npy", np.zeros((4, 2)))
    np.save(tmp_path / "object.npy", np.array([{"a": 1}], dtype=object), allow_pickle=True)
    np.save(tmp_path / "strings.npy", np.array([["a", "b", "c"]]))
    np.save(tmp_path / "far.npy", np.array([[5e3, 0, 0]]))
    for name, (content, _) in cases.items():
        if content is not None:
            (tmp_path / name).write_bytes(content)
    code = f"""
        from pathlib import Path
        from manip.collision import pointcloud as pc
        from manip.errors import FileError
        for name, want in {[(k, v[1]) for k, v in cases.items()]!r}:
            try:
                pc.read_points(Path({str(tmp_path)!r}) / name)
            except FileError as exc:
                assert name in str(exc) and want in str(exc), (name, str(exc))
                assert exc.path.endswith(name)
            else:
                raise AssertionError(name + " was read")
        print("ok")
    """
    assert limited(code, timeout=120, memory=1 << 30).strip() == "ok"


def test_a_missing_file_a_folder_a_fifo_and_an_oversized_file_are_refused_unread(tmp_path):
    with pytest.raises(FileError, match="cannot be read"):
        pc.read_points(tmp_path / "none.ply")
    (tmp_path / "d.ply").mkdir()
    with pytest.raises(FileError, match="not a regular file"):
        pc.read_points(tmp_path / "d.ply")
    os.mkfifo(tmp_path / "f.pcd")
    with pytest.raises(FileError, match="not a regular file"):
        pc.read_points(tmp_path / "f.pcd")
    big = tmp_path / "big.npy"
    with open(big, "wb") as f:
        f.truncate(pc.MAX_CLOUD_BYTES + 1)
    with pytest.raises(FileError, match="MiB, more than the limit"):
        pc.read_points(big)


def _wall_cloud(spacing=0.02):
    """planar2's test wall (a 0.2 x 0.6 x 0.3 box at x = 1.4) sampled through its volume."""
    axes = [np.arange(-s / 2, s / 2 + 1e-9, spacing) for s in (0.2, 0.6, 0.3)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)


def test_the_scene_file_takes_a_point_cloud_entry(tmp_path):
    _ply(tmp_path / "scan.ply", _wall_cloud() * 1000, "binary_little_endian", faces=False)  # in mm
    path = tmp_path / "scene.yaml"
    path.write_text(
        "units: {length: mm, angle: deg}\nobstacles:\n"
        "  - {name: scan, point_cloud: scan.ply, radius: 20, resolution: 10, xyz: [1400, 0, 0], rpy: [0, 0, 90]}\n"
    )
    scene = load_scene(Robot.load("planar2"), path)
    ob = scene.obstacles["scan"]
    assert ob.kind == "point_cloud" and ob.size == (0.02, 0.01)
    assert np.allclose(ob.points.min(0), [1.4 - 0.3, -0.1, -0.15]) and np.allclose(ob.points.max(0), [1.7, 0.1, 0.15])
    cases = {
        "{name: c, point_cloud: ../scan.ply}": "inside the scene file's folder",
        "{name: c, point_cloud: nothere.ply}": "inside the scene file's folder",
        "{name: c, point_cloud: [1, 2]}": "expected a .npy, .ply or .pcd file path",
        "{name: c, point_cloud: bad.ply}": "not 'ply'",
        "{name: c, point_cloud: scan.ply, scale: 2}": "no scale",
        "{name: c, point_cloud: scan.ply, radius: -1}": "radius",
        "{name: c, point_cloud: scan.ply, radius: [1]}": "radius",
        "{name: c, box: [1, 1, 1], radius: 0.1}": "only a point cloud",
        "{name: c, sphere: 0.1, resolution: 0.1}": "only a point cloud",
    }
    (tmp_path / "bad.ply").write_bytes(b"solid\nend_header\n")
    (tmp_path.parent / "scan.ply").write_bytes((tmp_path / "scan.ply").read_bytes())
    for entry, want in cases.items():
        path.write_text(f"obstacles:\n  - {entry}\n")
        with pytest.raises(SceneError, match=want):
            load_scene(Robot.load("planar2"), path)


def test_manip_plan_plans_around_a_point_cloud_from_the_scene_file(tmp_path, capsys):
    """planar2 around its test wall given as a cloud: plan.json's every sample is clear of the box the
    cloud was sampled from (raw Pinocchio + coal: the cloud holds the box)."""
    _pcd(tmp_path / "wall.pcd", _wall_cloud(), "binary", rgb=False)
    path = tmp_path / "scene.yaml"
    path.write_text("obstacles:\n  - {name: wall, point_cloud: wall.pcd, radius: 0.02, xyz: [1.4, 0, 0]}\n")
    argv = ["plan", "planar2", "--scene", str(path), "--start", "-0.7", "0", "--goal", "0.7", "0"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        code = cli.main([*argv, "--out", str(tmp_path / "out")])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "1 obstacles (wall)" in out
    record = json.loads((tmp_path / "out" / "plan.json").read_text())
    robot = Robot.load("planar2")
    model = robot.model
    geom = pin.buildGeomFromUrdfString(model, robot.urdf, pin.GeometryType.COLLISION, None, robot.package_dirs)
    data, gdata = model.createData(), geom.createData()
    wall, T_wall = coal.Box(0.2, 0.6, 0.3), coal.Transform3s(np.eye(3), np.array([1.4, 0.0, 0.0]))
    for q in np.array(record["q"]):
        pin.updateGeometryPlacements(model, data, geom, gdata, q)
        for k, obj in enumerate(geom.geometryObjects):
            M = gdata.oMg[k]
            res = coal.CollisionResult()
            T = coal.Transform3s(M.rotation, M.translation)
            assert not coal.collide(obj.geometry, T, wall, T_wall, coal.CollisionRequest(), res)
