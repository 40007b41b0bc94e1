"""The reachability map's file (``.npz``, written by :meth:`~manip.workspace.maps.ReachabilityMap.save`),
read strictly: nothing is allocated before it is checked.

The file must be a regular file (:func:`manip._util.io.open_input`) and a zip archive holding exactly
the arrays of :data:`ARRAYS` and ``meta`` (a JSON text). The metadata is read first and every field
checked (type, range, the grid's size); then each array's ``.npy`` header is read and checked against
the grid (dtype kind, shape) before its data is read (:func:`manip._util.io.read_npy`: no pickles, no
header claiming more than the grid needs); then its values (finite centres on the grid of
``origin + k * resolution``, indices in [0, 1], branches >= -1, manipulability >= 0 or NaN). Every
refusal is a :class:`~manip.errors.FileError` naming the file and the field or array.
"""

from __future__ import annotations

import json
import math
import os
import zipfile
import zlib
from typing import Any

import numpy as np

from .._util.io import open_input, read_npy
from ..errors import FileError

#: the map's arrays: (dtype kinds, shape per voxel: None for (N,), 3 for (N, 3), () for one (3,))
ARRAYS = {
    "centers": ("f", (3,)),
    "reachability": ("f", ()),
    "branches": ("iu", ()),
    "manipulability": ("f", ()),
    "origin": ("f", None),
}
META_FIELDS = ("shape", "robot", "frame", "resolution", "orientations", "task", "seed", "version")
MAX_META_CHARS = 1 << 16  #: the metadata's JSON text [characters]
MAX_NAME_CHARS = 1000  #: a robot, frame or version name in the metadata
MAX_RESOLUTION = 1e3  #: [m] a voxel edge
MAX_ORIENTATIONS = 10**7  #: orientations per voxel


class _Reader:
    """One map file being read: its path for the messages, the archive."""

    def __init__(self, path: str, zf: zipfile.ZipFile):
        self.path, self.zf = path, zf

    def bad(self, field: str, value: Any, expected: str) -> FileError:
        shown = repr(value) if len(repr(value)) <= 60 else repr(value)[:57] + "..."
        return FileError(f"ReachabilityMap.load: {self.path}: {field} = {shown}: expected {expected}", path=self.path)

    def array(self, name: str, kinds: str, shape: tuple[int, ...], itemsize: int = 8) -> np.ndarray:
        member = f"{name}.npy"
        try:
            with self.zf.open(member) as f:
                a = read_npy(
                    f, f"ReachabilityMap.load: {self.path}: array {name!r}", math.prod(shape) * itemsize, kinds
                )
        except FileError:
            raise
        except (zipfile.BadZipFile, zlib.error, EOFError, OSError, RuntimeError, NotImplementedError) as exc:
            raise FileError(
                f"ReachabilityMap.load: {self.path}: array {name!r} cannot be read ({exc})", path=self.path
            ) from None
        if a.shape != shape:
            raise self.bad(f"array {name!r}", f"shape {a.shape}", f"shape {shape} (the grid's)")
        return a


def read(path: str | os.PathLike, max_bytes: int, tasks: tuple[str, ...], max_voxels: int) -> dict[str, Any]:
    """The fields of the map file at ``path`` (the keyword arguments of ``ReachabilityMap``), checked.

    Args:
        max_bytes: the file's size and its arrays' uncompressed size, at most [bytes].
        tasks: the tasks a map may have.  max_voxels: the largest grid.

    Raises:
        FileError: not a regular file, too large, not a map, or a field or array that is not valid (named).
    """
    text = os.fspath(path)
    with open_input(text, "reachability map", max_bytes) as f:
        try:
            zf = zipfile.ZipFile(f)
        except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError) as exc:
            raise FileError(f"ReachabilityMap.load: {text}: not a reachability map (.npz): {exc}", path=text) from None
        with zf:
            r = _Reader(text, zf)
            infos = zf.infolist()
            size = sum(i.file_size for i in infos)
            if size > max_bytes:  # from the archive's directory (zipfile reads no more than it states)
                shown = f"{size >> 20} MiB uncompressed, above the limit"
                raise r.bad("its size", shown, f"at most {max_bytes >> 20} MiB")
            names = sorted(i.filename for i in infos)
            wanted = sorted(f"{k}.npy" for k in (*ARRAYS, "meta"))
            if names != wanted:
                raise r.bad("its arrays", names[:8], f"exactly {', '.join(wanted)} (a file of ReachabilityMap.save)")
            meta = _meta(r, tasks, max_voxels)
            return {**_arrays(r, meta), **meta}


def _meta(r: _Reader, tasks: tuple[str, ...], max_voxels: int) -> dict[str, Any]:
    """The metadata's fields, each checked (FileError naming the first that is not valid)."""
    raw = r.array("meta", "U", (), itemsize=4 * MAX_META_CHARS)
    try:
        meta = json.loads(str(raw[()]))
    except (ValueError, RecursionError) as exc:
        raise r.bad("meta", str(raw[()])[:40], f"a JSON object ({exc})") from None
    if not isinstance(meta, dict):
        raise r.bad("meta", type(meta).__name__, "a JSON object")
    missing = [k for k in META_FIELDS if k not in meta]
    extra = [k for k in meta if k not in META_FIELDS]
    if missing or extra:
        fields = ", ".join(META_FIELDS)
        raise r.bad("meta", f"missing {missing}, unknown {extra[:5]}", f"the fields {fields}")
    shape = meta["shape"]
    if not (isinstance(shape, list) and len(shape) == 3 and all(_is_int(x) and x >= 1 for x in shape)):
        raise r.bad("meta.shape", shape, "3 integers >= 1 (voxels along x, y, z)")
    if math.prod(shape) > max_voxels:
        raise r.bad("meta.shape", shape, f"at most {max_voxels:,} voxels")
    for key in ("robot", "frame", "version"):
        if not (isinstance(meta[key], str) and 0 < len(meta[key]) <= MAX_NAME_CHARS):
            raise r.bad(f"meta.{key}", meta[key], f"a name of 1 to {MAX_NAME_CHARS} characters")
    res = meta["resolution"]
    if not (_is_number(res) and math.isfinite(res) and 0 < res <= MAX_RESOLUTION):
        raise r.bad("meta.resolution", res, f"a voxel edge in (0, {MAX_RESOLUTION:g}] m")
    if not (_is_int(meta["orientations"]) and 1 <= meta["orientations"] <= MAX_ORIENTATIONS):
        raise r.bad("meta.orientations", meta["orientations"], f"an integer in [1, {MAX_ORIENTATIONS:,}]")
    if meta["task"] not in tasks:
        raise r.bad("meta.task", meta["task"], f"one of {', '.join(tasks)}")
    if not (meta["seed"] is None or (_is_int(meta["seed"]) and meta["seed"] >= 0)):
        raise r.bad("meta.seed", meta["seed"], "null or an integer >= 0")
    return {
        "shape": tuple(int(x) for x in shape),
        "robot": meta["robot"],
        "frame": meta["frame"],
        "resolution": float(res),
        "orientations": int(meta["orientations"]),
        "task": meta["task"],
        "seed": meta["seed"],
        "version": meta["version"],
    }


def _arrays(r: _Reader, meta: dict[str, Any]) -> dict[str, np.ndarray]:
    """The arrays, each header checked against the grid before its data is read, then its values."""
    n = math.prod(meta["shape"])
    out = {}
    for name, (kinds, per) in ARRAYS.items():
        shape = (3,) if per is None else (n, *per)
        out[name] = r.array(name, kinds, shape)
    origin, centers = out["origin"].astype(float), out["centers"].astype(float)
    if not np.isfinite(origin).all():
        raise r.bad("array 'origin'", origin.tolist(), "3 finite numbers [m]")
    if not np.isfinite(centers).all() or not _on_grid(centers, origin, meta["resolution"], meta["shape"]):
        raise r.bad("array 'centers'", "off the grid", "origin + k * resolution over meta.shape (C order)")
    reach = out["reachability"].astype(float)
    if not ((reach >= 0) & (reach <= 1)).all():  # NaN fails too
        raise r.bad("array 'reachability'", float(reach[~((reach >= 0) & (reach <= 1))][0]), "values in [0, 1]")
    branches = out["branches"]
    if (branches < -1).any() or (branches > 64).any():
        raise r.bad("array 'branches'", int(branches[(branches < -1) | (branches > 64)][0]), "integers in [-1, 64]")
    w = out["manipulability"].astype(float)
    wrong = ~np.isnan(w) & ~((w >= 0) & np.isfinite(w))
    if wrong.any():
        raise r.bad("array 'manipulability'", float(w[wrong][0]), "values >= 0 (NaN where nothing is reached)")
    return {
        "centers": centers,
        "reachability": reach,
        "branches": branches.astype(np.int64),
        "manipulability": w,
        "origin": origin,
    }


def _on_grid(centers: np.ndarray, origin: np.ndarray, res: float, shape: tuple[int, int, int]) -> bool:
    """True if centre i is origin + k_i * res, k_i voxel i's (x, y, z) index in C order (checked in
    chunks of 2^20 voxels: no second copy of a large map)."""
    n = len(centers)
    step = 1 << 20
    for a in range(0, n, step):
        K = np.stack(np.unravel_index(np.arange(a, min(n, a + step)), shape), axis=1)
        grid = origin + K * res
        tol = 1e-9 * max(1.0, float(np.abs(grid).max())) + 1e-12
        if not np.allclose(centers[a : a + step], grid, rtol=0.0, atol=tol):
            return False
    return True


def _is_int(x: Any) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


__all__ = ["read", "ARRAYS", "META_FIELDS"]
