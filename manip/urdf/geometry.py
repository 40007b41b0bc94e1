"""A URDF's ``<collision>`` and ``<visual>`` geometry: checked element by element, its mesh files found by
one rule, built by Pinocchio and compared with the file, so that no element vanishes silently.

urdfdom (beneath Pinocchio) drops every geometry of a link when one of its elements does not parse (a
``<capsule>``, ``size="nan ..."``, an empty or unknown ``<geometry>``, a bad ``<inertial>``), and it
accepts sizes that never collide (negative, zero). Here each element is checked before the build
(:func:`check_geometry`, a URDFError naming the link, the element and the attribute), a ``<capsule>``
becomes coal's capsule (the same solid: a cylinder of ``length`` capped by two half-spheres of
``radius``, through Pinocchio's own ``<collision_checking>`` rule), and the built GeometryModel must hold
as many objects per link as the file has elements (:func:`build_geometry`).

Mesh files, of URDFs and of scene files alike, are found by :func:`mesh_file`: inside the model's (or
scene's) folder, or inside the package folders a ``package://NAME/...`` names, or inside a folder given
explicitly in ``package_dirs``; a file elsewhere (``../secret.stl``, an absolute path, a symbolic link
out) is refused, so no file outside them is read or embedded in a page.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

import pinocchio as pin
from lxml import etree

from ..errors import URDFError
from ..limits import MAX_MESH_BYTES, MAX_MESH_TRIANGLES
from .read import capture_stderr, check_geometry, clean_detail, package_roots, parse_strict


def mesh_file(ref: str, folder, package_dirs: Sequence = ()) -> tuple[str | None, str]:
    """Where a mesh reference of a URDF or a scene file is, by the one rule of both: ``(real path, "")``,
    or ``(None, reason)`` when it is refused.

    * ``package://NAME/rest``: ``D/NAME/rest`` for the first folder ``D`` of ``package_dirs`` (with
      ``folder``, then the package roots :func:`manip.urdf.read.package_roots` finds) where it exists; it
      must lie inside ``D/NAME`` (the package).
    * a relative path: ``folder/rest`` (without a folder: the first ``D/rest`` that exists), inside it.
    * an absolute path or ``file://``: inside ``folder`` or one of the ``package_dirs`` given explicitly.

    The first file found decides (as Pinocchio would load it), its symbolic links resolved: a link
    pointing out of the folder is refused, not passed over for another file.
    """
    real, _, reason = locate(ref, folder, package_dirs)
    return real, reason


def locate(ref: str, folder, package_dirs: Sequence = ()) -> tuple[str | None, Path | None, str]:
    """:func:`mesh_file`'s answer with the folder the file was found inside: ``(real path, folder, "")``
    or ``(None, None, reason)``."""
    if not isinstance(ref, str) or not ref.strip() or "\0" in ref or len(ref) > 4096:
        return None, None, "expected a file name"
    base = None if folder is None else Path(folder).resolve()
    dirs = [Path(d).resolve() for d in package_dirs]
    candidates: list[tuple[Path, Path]] = []  # (file, the folder it must lie inside)
    if ref.startswith("package://"):
        name, _, rest = ref[len("package://") :].lstrip("/").partition("/")  # package:///NAME: as Pinocchio
        if not name or name in (".", "..") or not rest:
            return None, None, "expected package://NAME/path"
        candidates = [(d / name / rest, (d / name).resolve()) for d in ([base] if base else []) + dirs]
    else:
        path = Path(ref[len("file://") :] if ref.startswith("file://") else ref)
        if path.is_absolute():
            candidates = [(path, root) for root in ([base] if base else []) + dirs]
        elif base is not None:
            candidates = [(base / path, base)]
        else:
            candidates = [(d / path, d) for d in dirs]
    where = ", ".join(str(r)[:120] for r in ([base] if base else []) + dirs) or "none"
    absolute = not ref.startswith("package://") and Path(ref.removeprefix("file://")).is_absolute()
    for file, inside in candidates:
        if file.is_file():
            real = file.resolve()
            if real.is_relative_to(inside):
                problem = mesh_problem(real)
                return (None, None, problem) if problem else (str(real), inside, "")
            if absolute:
                continue  # an absolute path: inside one of the folders, whichever
            return None, None, f"it resolves to {str(real)[:200]!r}, outside {str(inside)[:200]!r}"
    if absolute and Path(ref.removeprefix("file://")).is_file():
        real = Path(ref.removeprefix("file://")).resolve()
        return None, None, f"it resolves to {str(real)[:200]!r}, outside the allowed folders ({where})"
    shown = str(candidates[0][0])[:200] if candidates else ref[:200]
    return None, None, f"no such file {shown!r} inside the allowed folders ({where})"


_COUNTS = {  # how each mesh format declares its triangles (or polygons, at least as many triangles)
    ".dae": re.compile(rb"<(?:triangles|polylist|polygons|trifans|tristrips)\b[^>]*\bcount\s*=\s*[\"'](\d{1,12})"),
    ".ply": re.compile(rb"^element\s+face\s+(\d{1,12})", re.M),
}


def mesh_triangles(path: Path) -> int | None:
    """How many triangles (polygons) a mesh file declares, read from its header or counted in its text
    without loading it: binary and ASCII STL, OBJ, PLY, Collada; None for another format."""
    suffix = path.suffix.lower()
    with open(path, "rb") as f:
        data = f.read(MAX_MESH_BYTES + 1)
    if suffix == ".stl":
        if data[:5].lower() == b"solid" and b"facet" in data[:1024]:
            return data.count(b"endfacet")
        return int.from_bytes(data[80:84], "little") if len(data) >= 84 else 0
    if suffix == ".obj":  # a face per line "f v1 v2 v3 ...": at least one triangle each
        return sum(data.count(b"\n" + c) for c in (b"f ", b"f\t")) + int(data[:2] in (b"f ", b"f\t"))
    pattern = _COUNTS.get(suffix)
    if pattern is None:
        return None
    return sum(int(n) for n in pattern.findall(data))


def mesh_problem(path: Path) -> str:
    """Why a mesh file is refused before it is loaded ("" if it is not): more than
    :data:`~manip.limits.MAX_MESH_BYTES` or more than :data:`~manip.limits.MAX_MESH_TRIANGLES` declared."""
    size = path.stat().st_size
    if size > MAX_MESH_BYTES:
        return f"too large: {size / 2**20:.1f} MiB, more than the limit of {MAX_MESH_BYTES >> 20} MiB (manip.limits)"
    triangles = mesh_triangles(path)
    if triangles is not None and triangles > MAX_MESH_TRIANGLES:
        return (
            f"too large: {triangles:,} triangles, more than the limit of {MAX_MESH_TRIANGLES:,} (manip.limits); "
            "decimate it"
        )
    return ""


def explicit_dirs(xml: str, folder, package_dirs: Sequence) -> list[str]:
    """The folders of ``package_dirs`` a user gave (not the URDF's folder or the package roots that
    :func:`~manip.urdf.read.package_roots` found above it): the folders where an absolute mesh path may be."""
    found = set(package_roots(xml, Path(folder))) if folder is not None else set()
    return [d for d in package_dirs if str(Path(d).resolve()) not in found]


def build_geometry(model, urdf: str, kind: str, folder=None, package_dirs: Sequence = (), source=None):
    """The ``pin.GeometryModel`` of a URDF's ``kind`` ("collision" or "visual") elements.

    Meshes are found by :func:`mesh_file` and handed to Pinocchio as the absolute paths checked (so the
    file Pinocchio reads, and a page embeds, is the one checked); a capsule becomes coal's capsule; each
    link's objects are counted against its elements.

    Raises:
        URDFError: a mesh outside the allowed folders (naming the link, the element and the path), an
            element Pinocchio could not build, or a link whose built objects differ from its elements.
    """
    root = parse_strict(urdf, source)
    check_geometry(root, source)
    explicit = explicit_dirs(urdf, folder, package_dirs)
    search = list(package_dirs)
    expected: Counter = Counter()
    for link in root.findall("link"):
        lname = link.get("name", "?")
        capsules = []
        for k, el in enumerate(link.findall(kind), 1):
            expected[lname] += 1
            shape = next(c for c in el.find("geometry") if isinstance(c.tag, str))
            if shape.tag == "mesh":
                _resolve(shape, f"link {lname!r} {kind} {k}", folder, search, explicit, source, kind == "visual")
            elif shape.tag == "capsule":  # Pinocchio's rule: a named cylinder listed as a capsule
                shape.tag = "cylinder"
                el.set("name", f"manip_capsule_{k}")
                capsules.append(f"manip_capsule_{k}")
        if capsules:
            for old in link.findall("collision_checking"):  # manip's capsules replace any such list
                link.remove(old)
            checking = etree.SubElement(link, "collision_checking")
            for name in capsules:
                etree.SubElement(checking, "capsule", name=name)
    xml = etree.tostring(root, encoding="unicode")
    gtype = pin.GeometryType.COLLISION if kind == "collision" else pin.GeometryType.VISUAL
    geom, exc, detail = capture_stderr(pin.buildGeomFromUrdfString, model, xml, gtype, None, search)
    if exc is not None:
        raise URDFError(f"Pinocchio cannot build the {kind} geometry: {clean_detail(detail, exc)}", source=source)
    built = Counter(model.frames[o.parentFrame].name for o in geom.geometryObjects)
    for lname in sorted(set(expected) | set(built)):
        if expected[lname] != built[lname]:
            why = clean_detail(detail) if detail.strip() else "no detail from Pinocchio"
            raise URDFError(
                f"link {lname!r}: {expected[lname]} <{kind}> element(s) in the URDF, {built[lname]} built by "
                f"Pinocchio ({why})",
                source=source,
            )
    return geom


def _resolve(shape, what: str, folder, search, explicit, source, textures: bool) -> None:
    ref = shape.get("filename", "")
    real, inside, reason = locate(ref, folder, search if ref.startswith("package://") or folder is None else explicit)
    if real is not None and inside is not None and textures and real.lower().endswith(".dae"):
        reason = _texture_escape(Path(real), inside)
        real = None if reason else real
    if real is None and reason.startswith("too large"):
        raise URDFError(f"{what}: mesh {ref[:200]!r} is {reason}", source=source)
    if real is None:
        hint = "" if folder is not None or search else " (a URDF given as text: pass package_dirs)"
        raise URDFError(
            f"{what}: mesh {ref[:200]!r} is not a file inside the URDF's folder or its package roots{hint}: {reason}",
            source=source,
        )
    shape.set("filename", real)


def _texture_escape(dae: Path, inside: Path) -> str:
    """Why a Collada file's textures (``<library_images>``' ``<init_from>``, which Pinocchio's viewer
    reads and embeds in the page as base64, relative to the file's folder) are refused, or "": each must
    be a file inside the folder the mesh itself was allowed in."""
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=True)
    try:
        root = etree.parse(str(dae), parser).getroot()
    except (etree.XMLSyntaxError, OSError) as exc:
        return f"its Collada text does not parse ({str(exc)[:120]})"
    for images in root.iter("{*}library_images"):
        for el in images.iter("{*}init_from"):
            p = Path((el.text or "").strip())
            real = (p if p.is_absolute() else dae.parent / p).resolve()
            if not real.is_relative_to(inside):
                return f"its texture {str(p)[:200]!r} resolves to {str(real)[:200]!r}, outside {str(inside)[:200]!r}"
            if real.exists() and not real.is_file():  # a FIFO or a device would hang the page's reader
                return f"its texture {str(p)[:200]!r} is not a regular file"
    return ""


__all__ = ["mesh_file", "locate", "build_geometry", "explicit_dirs", "mesh_problem", "mesh_triangles"]
