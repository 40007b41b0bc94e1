"""Hostile reachability-map files: ReachabilityMap.load refuses each with one FileError naming the
field or array, before allocating (a header claiming 10^12 elements once asked for 7.28 TiB), under a
memory limit; a map written by save() still loads equal.

The valid map is built here by hand (its centres from the grid's formula), not by reachability_map.
"""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from manip.errors import FileError
from manip.workspace import ReachabilityMap
from tests.support.limited import limited

SHAPE = (3, 2, 1)
META = {
    "shape": list(SHAPE),
    "robot": "planar2",
    "frame": "tool",
    "resolution": 0.5,
    "orientations": 1,
    "task": "planar-position",
    "seed": 0,
    "version": "test",
}


def _arrays() -> dict[str, np.ndarray]:
    origin = np.array([-0.5, -0.25, 0.0])
    K = np.stack(np.meshgrid(*(np.arange(s) for s in SHAPE), indexing="ij"), axis=-1).reshape(-1, 3)
    n = len(K)
    return {
        "centers": origin + 0.5 * K,
        "reachability": np.linspace(0.0, 1.0, n),
        "branches": np.array([0, 1, 2, 2, 1, 0], dtype=np.int64),
        "manipulability": np.array([np.nan, 0.1, 0.2, 0.3, 0.4, 0.5]),
        "origin": origin,
    }


def _npz(path: Path, arrays: dict, meta) -> str:
    members = {**arrays, "meta": np.array(meta if isinstance(meta, str) else json.dumps(meta))}
    buf = io.BytesIO()
    np.savez_compressed(buf, **members)
    path.write_bytes(buf.getvalue())
    return str(path)


def _raw_member(path: Path, name: str, header: dict, data: bytes) -> str:
    """A valid map with member ``name`` replaced by a hand-written .npy header and ``data``."""
    good = _arrays()
    buf = io.BytesIO()
    np.savez_compressed(buf, **{k: v for k, v in good.items() if k != name}, meta=np.array(json.dumps(META)))
    raw = io.BytesIO()
    np.lib.format.write_array_header_1_0(raw, header)
    raw.write(data)
    with zipfile.ZipFile(buf, "a") as z:
        z.writestr(f"{name}.npy", raw.getvalue())
    path.write_bytes(buf.getvalue())
    return str(path)


def _cases(tmp_path: Path) -> dict[str, tuple[str, str]]:
    """name -> (path, what the message must say)."""
    good, out = _arrays(), {}

    def meta_with(**kw):
        m = {**META, **kw}
        return {k: v for k, v in m.items() if v is not _DROP}

    def add(name, says, arrays=None, meta=None):
        out[name] = (
            _npz(tmp_path / f"{name}.npz", good if arrays is None else arrays, META if meta is None else meta),
            says,
        )

    for value in (-0.5, 0.0, float("nan"), float("inf"), "0.5", True, None, [0.5], 1e9):
        add(f"resolution {value!r}", "meta.resolution", meta=meta_with(resolution=value))
    for value in ([3, 2], [3, 2, 0], [3, 2, 1.0], "321", [3, 2, True], [10**6, 10**6, 10**6], [3, 1, 2]):
        add(f"shape {value!r}", "meta.shape" if value != [3, 1, 2] else "array 'centers'", meta=meta_with(shape=value))
    for key in META:
        add(f"no {key}", "missing ['" + key + "']", meta=meta_with(**{key: _DROP}))
    add("an unknown key", "unknown ['extra']", meta=meta_with(extra=1))
    for key, value in (("robot", 3), ("robot", ""), ("frame", None), ("version", ["x"]), ("robot", "x" * 5000)):
        add(f"{key} {str(value)[:10]}", f"meta.{key}", meta=meta_with(**{key: value}))
    for value in (0, -1, 2.5, "1", 10**9):
        add(f"orientations {value!r}", "meta.orientations", meta=meta_with(orientations=value))
    add("task", "meta.task", meta=meta_with(task="teleport"))
    for value in (-1, 1.5, "0"):
        add(f"seed {value!r}", "meta.seed", meta=meta_with(seed=value))
    for meta, says in (([1, 2], "a JSON object"), ("not json", "a JSON object"), ("3", "a JSON object")):
        add(f"meta {meta!r}", says, meta=meta)
    add("a missing array", "exactly", arrays={k: v for k, v in good.items() if k != "branches"})
    add("an extra array", "exactly", arrays={**good, "more": np.zeros(2)})
    for k, (name, bad, says) in enumerate(
        (
            ("reachability", np.full(6, 1.5), "values in [0, 1]"),
            ("reachability", np.full(6, np.nan), "values in [0, 1]"),
            ("manipulability", np.full(6, -1.0), "values >= 0"),
            ("manipulability", np.full(6, np.inf), "values >= 0"),
            ("branches", np.full(6, -2), "integers in [-1, 64]"),
            ("branches", np.zeros(6), "dtype"),
            ("centers", good["centers"] + 0.1, "off the grid"),
            ("centers", np.zeros((6, 2)), "shape"),
            ("origin", np.array([np.nan, 0, 0]), "array 'origin'"),
            ("reachability", np.zeros(7), "shape"),
            ("reachability", np.array(["a"] * 6), "dtype"),
        )
    ):
        add(f"array {k} {name}", says, arrays={**good, name: bad})
    huge = {"descr": "<f8", "fortran_order": False, "shape": (10**12, 3)}
    out["header 10^12"] = (_raw_member(tmp_path / "huge.npz", "centers", huge, b"\0" * 64), "header claims")
    obj = {"descr": "|O", "fortran_order": False, "shape": (6,)}
    out["pickle"] = (_raw_member(tmp_path / "obj.npz", "reachability", obj, b"\x80\x04N."), "dtype")
    short = {"descr": "<f8", "fortran_order": False, "shape": (6,)}
    out["truncated"] = (_raw_member(tmp_path / "short.npz", "reachability", short, b"\0" * 8), "truncated")
    (tmp_path / "empty.npz").write_bytes(b"")
    out["empty"] = (str(tmp_path / "empty.npz"), "not a reachability map")
    np.save(tmp_path / "plain.npy", np.zeros(3))
    out["plain .npy"] = (str(tmp_path / "plain.npy"), "not a reachability map")
    out["/dev/null"] = ("/dev/null", "a character device, not a regular file")
    (tmp_path / "junk.npz").write_bytes(b"PK\x03\x04" + b"\xff" * 100)
    out["junk zip"] = (str(tmp_path / "junk.npz"), "not a reachability map")
    return out


_DROP = object()


def test_every_hostile_map_file_is_refused_naming_the_field_before_allocating(tmp_path):
    cases = _cases(tmp_path)
    got = limited(
        f"""
        import json
        from manip.workspace import ReachabilityMap
        from manip.errors import FileError
        res = {{}}
        for name, (path, _) in {cases!r}.items():
            try:
                ReachabilityMap.load(path)
                res[name] = "accepted"
            except FileError as exc:
                res[name] = str(exc)
            except Exception as exc:
                res[name] = "NOT A FileError: " + type(exc).__name__ + ": " + str(exc)
        print(json.dumps(res))
        """,
        timeout=120,
        memory=1 << 30,
    )
    res = json.loads(got.strip().splitlines()[-1])
    assert len(cases) == 62
    for name, (path, says) in cases.items():
        assert says in res[name] and path in res[name], (name, res[name])
        assert len(res[name]) < 400, res[name]  # one bounded line


def test_a_map_written_by_save_loads_equal(tmp_path):
    a = _arrays()
    m = ReachabilityMap(
        a["centers"], a["reachability"], a["branches"], a["manipulability"], SHAPE, a["origin"],
        "planar2", "tool", 0.5, 1, "planar-position", None,
    )  # fmt: skip
    m.save(tmp_path / "m.npz")
    back = ReachabilityMap.load(tmp_path / "m.npz")
    for k in ("centers", "reachability", "branches", "manipulability", "origin"):
        np.testing.assert_array_equal(getattr(back, k), getattr(m, k))
        assert getattr(back, k).dtype == getattr(m, k).dtype
    assert (back.shape, back.resolution, back.seed, back.task, back.version) == (SHAPE, 0.5, None, m.task, m.version)
    assert back.summary() == m.summary()
    with pytest.raises(FileError, match="exists"):
        m.save(tmp_path / "m.npz")
