"""Strict URDF reading: lxml without DOCTYPE or entities, then Pinocchio builds the model.

yourdfpy alone quietly accepts broken files (it falls back to a forgiving parser and returns an
empty robot), and Pinocchio prints its parser's reasons to C-level stderr and raises a bare
ValueError. Here the XML is checked first, and Pinocchio's own detail is captured into the
:class:`~manip.errors.URDFError`.
"""

from __future__ import annotations

import codecs
import math
import os
import re
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
from lxml import etree

from .._util.checks import caller_stacklevel, check_urdf_names
from .._util.io import read_input
from ..errors import FileError, MimicWarning, OptionError, URDFError
from ..limits import (
    BOUNDS,
    MAX_URDF_BYTES,
    MAX_URDF_GEOMETRIES,
    MAX_URDF_INERTIA,
    MAX_URDF_JOINTS,
    MAX_URDF_LENGTH,
    MAX_URDF_LINKS,
    MAX_URDF_MASS,
    MIN_URDF_SIZE,
)
from .joints import JointKind, joint_kind

PARSER_OPTIONS = dict(resolve_entities=False, no_network=True, load_dtd=False, dtd_validation=False, huge_tree=False)


def read_source(source) -> tuple[str, str | None]:
    """(XML text, path or None) of a URDF given as a path or as XML text."""
    if isinstance(source, bytes):
        if len(source) > MAX_URDF_BYTES:
            raise URDFError(f"larger than the limit of {MAX_URDF_BYTES >> 20} MiB")
        source = decode(source)
    if isinstance(source, str) and len(source) > MAX_URDF_BYTES:
        raise URDFError(f"larger than the limit of {MAX_URDF_BYTES >> 20} MiB")
    if isinstance(source, str) and source.lstrip().startswith("<"):
        return source, None
    if not isinstance(source, (str, os.PathLike)):
        raise URDFError(f"expected a path or URDF XML text, got {type(source).__name__}")
    path = Path(source)
    try:
        data = read_input(path, "URDF", MAX_URDF_BYTES)  # a regular file only, bounded
    except FileError as exc:  # said once: "URDF PATH: cannot read the file: a FIFO, not a regular file"
        reason = str(exc).removeprefix(f"cannot read the URDF {path}: ")
        raise URDFError(f"cannot read the file: {reason}", source=str(path)) from None
    return decode(data, str(path)), str(path)


#: the text encodings a URDF's XML declaration may name (Python's codec names): XML's own two, and
#: ASCII and the Latin ones that editors write; any other (``punycode``, ``rot13``, ``idna``, ``cp037``, a
#: codec that is not a text encoding) is refused before decoding
ENCODINGS = ("utf_8", "utf_16", "utf_16_le", "utf_16_be", "ascii", "latin_1", "iso8859_15", "cp1252")


def decode(data: bytes, source: str | None = None) -> str:
    """URDF bytes as text, in the encoding its XML declaration names (UTF-8 by default; a UTF-16
    byte-order mark is honoured), one of :data:`ENCODINGS`; a named URDFError when the encoding is
    another or the bytes do not decode."""
    if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
        encoding = "utf-16"
    else:
        m = re.match(rb"\s*<\?xml[^>]*encoding\s*=\s*[\"']([^\"']{0,41})[\"']", data)
        encoding = m.group(1).decode("latin-1") if m else "utf-8"
    try:
        codec = codecs.lookup(encoding).name.replace("-", "_")
    except LookupError:
        codec = None
    if codec not in {codecs.lookup(e).name.replace("-", "_") for e in ENCODINGS}:
        raise URDFError(
            f"encoding {encoding[:40]!r} in the XML declaration is not supported: expected UTF-8 (or UTF-16, "
            "US-ASCII, ISO-8859-1, ISO-8859-15, windows-1252); save the file as UTF-8",
            source=source,
        )
    try:
        text = data.decode(encoding)
    except UnicodeError as exc:
        where = f"byte {exc.start}" if isinstance(exc, UnicodeDecodeError) else str(exc)[:80]
        raise URDFError(f"not {encoding} text ({where}); save the file as UTF-8", source=source) from None
    # the declaration's encoding is spent once decoded: drop it, so that lxml reads the text as it is
    return re.sub(r"^\s*<\?xml[^>]*\?>", "", text, count=1) if encoding.lower().replace("-", "") != "utf8" else text


def parse_strict(xml: str, source: str | None = None):
    """Parse URDF XML strictly and return the lxml root element ``<robot>``.

    Raises:
        URDFError: malformed XML, a DOCTYPE (and so any entity), or a root other than <robot>.
    """
    if re.search(r"<!DOCTYPE|<!ENTITY", xml, flags=re.I):
        raise URDFError("DOCTYPE and entity declarations are not accepted", source=source)
    parser = etree.XMLParser(**PARSER_OPTIONS)
    try:
        # the text is decoded already: whatever encoding its declaration names, its bytes here are UTF-8
        data = re.sub(r"^(\s*<\?xml[^>]*encoding\s*=\s*[\"'])[^\"']*", r"\g<1>utf-8", xml, count=1).encode()
        root = etree.fromstring(data, parser=parser)
    except etree.XMLSyntaxError as exc:
        raise URDFError(f"malformed XML: {exc}", source=source) from None
    check_namespaces(root, source)
    if root.tag != "robot":
        raise URDFError(f"root element is <{root.tag}>, expected <robot>", source=source)
    if root.getroottree().docinfo.doctype:
        raise URDFError("DOCTYPE declarations are not accepted", source=source)
    joints, links = len(root.findall("joint")), len(root.findall("link"))
    if joints > MAX_URDF_JOINTS or links > MAX_URDF_LINKS:
        raise URDFError(
            f"{joints} joints and {links} links: more than the limits of {MAX_URDF_JOINTS} joints and "
            f"{MAX_URDF_LINKS} links (manip.limits)",
            source=source,
        )
    return root


def check_namespaces(root, source=None) -> None:
    """Refuse an element in a default XML namespace (``<mesh xmlns="urn:x" .../>``). Pinocchio's parser
    (urdfdom, TinyXML) ignores namespaces and reads such an element as a plain ``<mesh>``, while a
    namespace-aware reader would pass over it: every rule here must see what Pinocchio builds. An
    element with a prefix (``<gazebo:plugin>``, ``<xacro:property>``) is ignored by both, and allowed.

    Raises:
        URDFError: naming the element, its line and its namespace.
    """
    for el in root.iter():
        if isinstance(el.tag, str) and el.tag.startswith("{") and el.prefix is None:
            ns, _, local = el.tag[1:].partition("}")
            raise URDFError(
                f"<{local[:40]}> on line {el.sourceline}: in the XML namespace {ns[:80]!r} (xmlns=...), which "
                "Pinocchio's parser ignores; remove the xmlns attribute or give the element a prefix",
                source=source,
            )


def capture_stderr(fn, *args):
    """Call ``fn(*args)`` with the C-level stderr (fd 2) captured; returns (result, exc, text)."""
    with tempfile.TemporaryFile() as tmp:
        sys.stderr.flush()
        saved = os.dup(2)
        os.dup2(tmp.fileno(), 2)
        result = exc = None
        try:
            result = fn(*args)
        except Exception as e:  # Pinocchio raises a bare ValueError / RuntimeError
            exc = e
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        tmp.seek(0)
        text = tmp.read().decode(errors="replace")
    return result, exc, text


def _clean(detail: str) -> str:
    """Pinocchio/urdfdom messages without their 'at line N in file.cpp' trailers, one line."""
    lines = [ln.strip() for ln in detail.splitlines() if ln.strip() and not ln.strip().startswith("at line")]
    lines = [ln[len("Error:") :].strip() if ln.startswith("Error:") else ln for ln in lines]
    return "; ".join(lines)


def clean_detail(detail: str, exc: BaseException | None = None, limit: int = 200) -> str:
    """Pinocchio's (or coal's) C-level message as one short line: its first line without the C++ file
    and line trailers, or the exception's text."""
    text = _clean(detail.splitlines()[0] if detail.strip() else "") or str(exc or "unknown error")
    return text[:limit]


def package_roots(xml: str, folder: Path) -> list[str]:
    """Where the ``package://NAME/...`` meshes of a URDF file may live, as ROS would find them: the
    file's own folder, and for each NAME the nearest folder above the file that is the package NAME
    (its parent is then a package root) or that holds it. A package is a folder with a ``package.xml``
    (ROS's own definition): without it, ``package://u/.ssh/id_rsa`` in a file below ``/home/u`` would
    make the home folder a "package"."""
    folder = folder.resolve()
    roots = [str(folder)]
    for name in dict.fromkeys(re.findall(r"package://([^/\"'<>\s]+)/", xml)):
        if name in (".", ".."):
            continue
        for up in [folder, *folder.parents]:
            pkg = up if up.name == name else up / name
            if (pkg / "package.xml").is_file():
                roots.append(str(pkg.parent))
                break
    return list(dict.fromkeys(roots))


def find_srdf(urdf_path) -> str | None:
    """The SRDF of a URDF file where ROS packages keep it: ``NAME.srdf`` beside ``NAME.urdf``, or in
    ``../srdf/`` (example-robot-data's ``panda_description/{urdf,srdf}/panda.*``); None if neither exists."""
    path = Path(urdf_path)
    for candidate in (path.with_suffix(".srdf"), path.parent.parent / "srdf" / (path.stem + ".srdf")):
        if candidate.is_file():
            return str(candidate)
    return None


INERTIA_CHECKS = ("physical", "psd")
#: the shapes a URDF ``<geometry>`` may hold, with their attributes and how many numbers each has
SHAPES = {
    "box": (("size", 3),),
    "sphere": (("radius", 1),),
    "cylinder": (("radius", 1), ("length", 1)),
    "capsule": (("radius", 1), ("length", 1)),
    "mesh": (),
}
MAX_MESH_SCALE = 1e6  #: a mesh's scale factors lie in [1 / MAX_MESH_SCALE, MAX_MESH_SCALE] (by magnitude)
GEOMETRY_KINDS = ("collision", "visual")


def numbers(el, attr: str, n: int, what: str, source, bound: float | str | None = None) -> list[float] | None:
    """The ``n`` numbers of attribute ``attr`` of element ``el`` (None when absent), all finite and,
    with ``bound`` (a number, or a kind of :data:`manip.limits.BOUNDS`), at most ``bound`` in
    magnitude: a URDFError naming ``what`` and the attribute."""
    text = el.get(attr)
    if text is None:
        return None
    try:
        vals = [float(x) for x in text.split()]
    except ValueError:
        vals = []
    if len(vals) != n or not all(math.isfinite(x) for x in vals):
        raise URDFError(f"{what}: {attr}={text[:60]!r} is not {n} finite number(s)", source=source)
    if isinstance(bound, str):
        b = BOUNDS[bound]
        if any(abs(x) > b.limit for x in vals):
            raise URDFError(
                f"{what}: {attr}={text[:60]!r} is beyond the bound of {b.limit:.6g}"
                f"{' ' * bool(b.unit)}{b.unit} for a {bound} ({b.why}; manip.limits.BOUNDS)",
                source=source,
            )
    elif bound is not None and any(abs(x) > bound for x in vals):
        raise URDFError(f"{what}: {attr}={text[:60]!r} is beyond {bound:g} (manip.limits)", source=source)
    return vals


def check_origin(el, what: str, source) -> None:
    """An ``<origin>`` child of ``el`` (if any): xyz finite within the length bound [m], rpy within the
    URDF angle bound (:data:`manip.limits.BOUNDS`)."""
    origin = el.find("origin")
    if origin is not None:
        numbers(origin, "xyz", 3, f"{what} origin", source, "length")
        numbers(origin, "rpy", 3, f"{what} origin", source, "urdf angle")


def check_geometry(root, source=None) -> None:
    """Every ``<collision>`` and ``<visual>`` element of every link of a parsed URDF: a finite origin and
    one known shape (:data:`SHAPES`) whose sizes are finite numbers in [MIN_URDF_SIZE, MAX_URDF_LENGTH] m
    (a capsule's length may be 0), a mesh with a file name and a finite, non-zero scale; at most
    :data:`~manip.limits.MAX_URDF_GEOMETRIES` elements of each kind (before anything is built), and
    material colours of four numbers in [0, 1]. Mesh files are capped where they are found
    (:func:`manip.urdf.geometry.mesh_problem`: bytes and triangles, before they are loaded).

    Raises:
        URDFError: naming the link, the element (``collision 2`` is the link's second) and the attribute.
    """
    for kind in GEOMETRY_KINDS:
        count = len(root.findall(f"link/{kind}"))
        if count > MAX_URDF_GEOMETRIES:
            raise URDFError(
                f"{count:,} <{kind}> elements: more than the limit of {MAX_URDF_GEOMETRIES:,} (manip.limits)",
                source=source,
            )
    for material in root.iter("material"):
        color = material.find("color")
        rgba = (
            None
            if color is None
            else numbers(color, "rgba", 4, f"material {material.get('name', '?')!r} color", source)
        )
        if rgba is not None and not all(0.0 <= x <= 1.0 for x in rgba):
            raise URDFError(
                f"material {material.get('name', '?')!r} color: rgba={color.get('rgba')[:60]!r}: expected 4 numbers "
                "in [0, 1]",
                source=source,
            )
    for link in root.findall("link"):
        for kind in GEOMETRY_KINDS:
            for k, el in enumerate(link.findall(kind), 1):
                what = f"link {link.get('name', '?')!r} {kind} {k}"
                check_origin(el, what, source)
                _check_shape(el, what, source)


def _check_shape(el, what: str, source) -> None:
    geometry = el.find("geometry")
    shapes = [] if geometry is None else [c for c in geometry if isinstance(c.tag, str)]
    if len(shapes) != 1:
        found = ", ".join(f"<{c.tag}>" for c in shapes) or "nothing"
        raise URDFError(f"{what}: <geometry> holds {found}; expected exactly one of {', '.join(SHAPES)}", source=source)
    shape = shapes[0]
    if shape.tag not in SHAPES:
        raise URDFError(f"{what}: unknown geometry <{shape.tag}>; expected one of {', '.join(SHAPES)}", source=source)
    for attr, n in SHAPES[shape.tag]:
        vals = numbers(shape, attr, n, f"{what} <{shape.tag}>", source, MAX_URDF_LENGTH)
        if vals is None:
            raise URDFError(f"{what}: <{shape.tag}> has no {attr} attribute", source=source)
        low = 0.0 if (shape.tag, attr) == ("capsule", "length") else MIN_URDF_SIZE
        if min(vals) < low:
            raise URDFError(
                f"{what}: <{shape.tag}> {attr}={shape.get(attr)[:60]!r}: expected sizes >= {low:g} m "
                "(a smaller or negative size never collides)",
                source=source,
            )
    if shape.tag == "mesh":
        if not shape.get("filename", "").strip():
            raise URDFError(f"{what}: <mesh> has no filename", source=source)
        scale = numbers(shape, "scale", 3, f"{what} <mesh>", source, MAX_MESH_SCALE)
        if scale is not None and min(abs(s) for s in scale) < 1.0 / MAX_MESH_SCALE:
            raise URDFError(
                f"{what}: <mesh> scale={shape.get('scale')[:60]!r}: expected factors of magnitude in "
                f"[{1 / MAX_MESH_SCALE:g}, {MAX_MESH_SCALE:g}]",
                source=source,
            )


def check_physics(root, source=None) -> None:
    """The inertial, joint and geometry data of a parsed URDF element by element (:func:`check_links`,
    :func:`check_joints`, :func:`check_geometry`).

    Raises:
        URDFError: naming the link or joint, the element and the value.
    """
    check_links(root, source)
    check_joints(root, source)
    check_geometry(root, source)


def check_links(root, source=None) -> None:
    """Each link's ``<inertial>``: a finite origin (within MAX_URDF_LENGTH), a ``<mass value>`` in
    [0, MAX_URDF_MASS] kg, an ``<inertia>`` with all six entries finite within MAX_URDF_INERTIA kg m^2.
    urdfdom drops a link's geometry when its inertial does not parse, so nothing of it may be missing.

    Raises:
        URDFError: naming the link and the value.
    """
    for link in root.findall("link"):
        name = link.get("name", "?")
        inertial = link.find("inertial")
        if inertial is None:
            continue
        check_origin(inertial, f"link {name!r} inertial", source)
        mass, el = inertial.find("mass"), inertial.find("inertia")
        if mass is None or el is None:
            raise URDFError(f"link {name!r}: <inertial> needs both <mass> and <inertia>", source=source)
        m = numbers(mass, "value", 1, f"link {name!r} mass", source)
        if m is None:
            raise URDFError(f"link {name!r}: <mass> has no value attribute", source=source)
        if m[0] < 0:
            raise URDFError(f"link {name!r}: mass {m[0]:g} kg is negative", source=source)
        if m[0] > MAX_URDF_MASS:
            raise URDFError(
                f"link {name!r}: mass {m[0]:g} kg is beyond {MAX_URDF_MASS:g} kg (manip.limits)", source=source
            )
        for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            if numbers(el, k, 1, f"link {name!r} inertia", source, MAX_URDF_INERTIA) is None:
                raise URDFError(f"link {name!r}: <inertia> has no {k} attribute", source=source)


def check_joints(root, source=None) -> None:
    """Each joint: a finite origin (within MAX_URDF_LENGTH), a non-zero axis for a moving joint,
    lower <= upper with a finite range, effort and velocity >= 0, finite dynamics and mimic terms.

    Raises:
        URDFError: naming the joint and the value.
    """
    check_mimic(root, source)
    for joint in root.findall("joint"):
        name, kind = joint.get("name", "?"), joint.get("type", "?")
        variable = "joint angle" if kind in ("revolute", "continuous") else "length"
        check_origin(joint, f"joint {name!r}", source)
        _bounded(joint, "dynamics", (("damping", "damping"), ("friction", "friction")), name, source)
        _bounded(joint, "mimic", (("multiplier", "ratio"), ("offset", variable)), name, source)
        _bounded(
            joint,
            "calibration",
            (("rising", variable), ("falling", variable), ("reference_position", variable)),
            name,
            source,
        )
        _bounded(
            joint,
            "safety_controller",
            (
                ("soft_lower_limit", variable),
                ("soft_upper_limit", variable),
                ("k_position", "gain"),
                ("k_velocity", "gain"),
            ),
            name,
            source,
        )
        if kind in ("revolute", "continuous", "prismatic"):
            axis = joint.find("axis")
            xyz = numbers(axis, "xyz", 3, f"joint {name!r} axis", source, "direction") if axis is not None else None
            if xyz is not None and math.hypot(*xyz) < 1e-12:
                raise URDFError(f"joint {name!r}: axis {xyz} is zero", source=source)
        limit = joint.find("limit")
        if limit is None:
            continue
        bounded = variable if kind in ("revolute", "prismatic") else None  # Pinocchio ignores the others' range
        lo, hi = (numbers(limit, k, 1, f"joint {name!r} limit", source, bounded) for k in ("lower", "upper"))
        if kind in ("revolute", "prismatic") and lo is not None and hi is not None:
            if lo[0] > hi[0]:
                raise URDFError(f"joint {name!r}: lower limit {lo[0]:g} above upper limit {hi[0]:g}", source=source)
            if not math.isfinite(hi[0] - lo[0]):
                raise URDFError(f"joint {name!r}: limits [{lo[0]:g}, {hi[0]:g}]: their range overflows", source=source)
        for k in ("effort", "velocity"):  # a real limit: a huge one is not "unbounded" (manip.limits.BOUNDS)
            x = numbers(limit, k, 1, f"joint {name!r} limit", source, k)
            if x is not None and x[0] < 0:
                raise URDFError(f"joint {name!r}: {k} limit {x[0]:g} is negative", source=source)


def _bounded(joint, tag: str, attrs, name: str, source) -> None:
    """The attributes ``attrs`` ((attribute, BOUNDS kind), ...) of a joint's ``<tag>`` child, if any."""
    sub = joint.find(tag)
    for attr, kind in attrs if sub is not None else ():
        numbers(sub, attr, 1, f"joint {name!r} {tag}", source, kind)


_MIMIC_SAID: set[tuple[str, str]] = set()  # (source, what was said): once per process, not on every load


def check_mimic(root, source=None) -> None:
    """The ``<mimic joint="...">`` joints of a parsed URDF are modelled as independent joints (Pinocchio's
    default; its ``mimic=True`` would take their coordinates away, and every joint-space size with them):
    one :class:`~manip.errors.MimicWarning` per file names them and the joints they mimic (or says the
    file has no such moving joint: alex_psyonic_hands' ``index_q1``), once per process for each file (the
    Panda's fingers would otherwise repeat it on every load of a tour)."""
    moving = {j.get("name") for j in root.findall("joint") if j.get("type", "fixed") != "fixed"}
    said = []
    for joint in root.findall("joint"):
        mimic = joint.find("mimic")
        if mimic is None:
            continue
        name, leader = str(joint.get("name", "?"))[:60], str(mimic.get("joint"))[:60]
        if leader not in moving or leader == name:
            said.append(f"{name!r} mimics {leader!r}, which is not another moving joint of the file")
        else:
            k, c = mimic.get("multiplier", "1")[:20], mimic.get("offset", "0")[:20]
            said.append(f"{name!r} = {k} x {leader!r} + {c}")
    shown = "; ".join(said[:4]) + (f"; and {len(said) - 4} more" if len(said) > 4 else "")
    if said and (str(source), shown) not in _MIMIC_SAID:
        _MIMIC_SAID.add((str(source), shown))
        warnings.warn(
            f"URDF robot {str(root.get('name'))[:60]!r}: <mimic> joints are modelled as independent joints "
            f"(manip does not enforce the coupling; keep them so yourself): {shown}",
            MimicWarning,
            stacklevel=caller_stacklevel(),
        )


def check_built(model, source=None) -> None:
    """The rules of :func:`check_links` and :func:`check_joints` once more on what Pinocchio built (the
    model is what every later computation reads, whatever the parser made of the text): at most
    MAX_URDF_JOINTS joints and MAX_URDF_LINKS bodies; each joint placement and frame placement finite
    within MAX_URDF_LENGTH; each body's mass in [0, MAX_URDF_MASS], its centre of mass within
    MAX_URDF_LENGTH; lower <= upper; a non-zero axis.

    Raises:
        URDFError: naming the joint or frame.
    """
    if model.njoints - 1 > MAX_URDF_JOINTS or model.nframes > 2 * MAX_URDF_LINKS + MAX_URDF_JOINTS + 2:
        raise URDFError(f"{model.njoints - 1} joints and {model.nframes} frames: beyond manip.limits", source=source)
    for k in range(1, model.njoints):
        t, lever = model.jointPlacements[k].translation, model.inertias[k].lever
        if not (np.isfinite(t).all() and np.abs(t).max() <= MAX_URDF_LENGTH):
            raise URDFError(
                f"joint {model.names[k]!r}: origin {t.tolist()} m beyond {MAX_URDF_LENGTH:g} m", source=source
            )
        if not (0 <= model.inertias[k].mass <= MAX_URDF_MASS and np.abs(lever).max() <= MAX_URDF_LENGTH):
            raise URDFError(
                f"body of joint {model.names[k]!r}: mass {model.inertias[k].mass:g} kg, centre of mass "
                f"{lever.tolist()} m: beyond manip.limits ({MAX_URDF_MASS:g} kg, {MAX_URDF_LENGTH:g} m)",
                source=source,
            )
        axis = getattr(model.joints[k].extract(), "axis", None)
        if axis is not None and not np.linalg.norm(axis) > 1e-12:
            raise URDFError(f"joint {model.names[k]!r}: axis {np.asarray(axis).tolist()} is zero", source=source)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    for k in range(1, model.njoints):  # the rule of check_joints, on the bounded coordinates
        j = model.joints[k]
        if joint_kind(j) in (JointKind.REVOLUTE, JointKind.PRISMATIC) and (lo[j.idx_q] > hi[j.idx_q]):
            raise URDFError(
                f"joint {model.names[k]!r}: lower limit {lo[j.idx_q]:g} above upper limit {hi[j.idx_q]:g}",
                source=source,
            )
    for f in model.frames:
        t = f.placement.translation
        if not (np.isfinite(t).all() and np.abs(t).max() <= MAX_URDF_LENGTH):
            raise URDFError(f"frame {f.name!r}: placement {t.tolist()} m beyond {MAX_URDF_LENGTH:g} m", source=source)


def check_counts(root, model, root_joint: bool = False, source=None) -> None:
    """As many links (BODY frames) and joints (JOINT and FIXED_JOINT frames, less the universe and a
    root joint) in the built model as ``<link>`` and ``<joint>`` elements in the file: none dropped.

    Raises:
        URDFError: naming both counts.
    """
    kinds = [f.type for f in model.frames]
    bodies = kinds.count(pin.FrameType.BODY)
    joints = kinds.count(pin.FrameType.JOINT) + kinds.count(pin.FrameType.FIXED_JOINT) - 1 - int(root_joint)
    links_xml, joints_xml = len(root.findall("link")), len(root.findall("joint"))
    if (bodies, joints) != (links_xml, joints_xml):
        raise URDFError(
            f"{links_xml} <link> and {joints_xml} <joint> elements, but Pinocchio built {bodies} links and "
            f"{joints} joints",
            source=source,
        )


def check_inertias(model, source=None, inertia_check: str = "physical") -> None:
    """Each body's inertia as Pinocchio assembles it (links welded by fixed joints summed), by the DH
    tables' rules: symmetric positive semi-definite and, with ``"physical"``, principal moments that
    meet the triangle inequality (tolerance 1e-9 relative, 1e-12 kg m^2 absolute). Checked on the
    bodies, not on each URDF link: published models carry negligible non-physical links (Tiago's 1 mg
    antennas) that their bodies absorb.

    Raises:
        URDFError: naming the body's joint; OptionError: an unknown ``inertia_check``.
    """
    if inertia_check not in INERTIA_CHECKS:
        raise OptionError("inertia_check", inertia_check, INERTIA_CHECKS)
    for k in range(1, model.njoints):
        inertia = model.inertias[k]
        if inertia.mass < 0 or not math.isfinite(inertia.mass):
            raise URDFError(f"body of joint {model.names[k]!r}: mass {inertia.mass:g} kg", source=source)
        eig = np.sort(np.linalg.eigvalsh(inertia.inertia))
        tol = 1e-12 + 1e-9 * abs(eig[2])
        if eig[0] < -tol:
            raise URDFError(
                f"body of joint {model.names[k]!r}: inertia not positive semi-definite "
                f"(eigenvalue {eig[0]:.3g} kg m^2)",
                source=source,
            )
        if inertia_check == "physical" and eig[0] + eig[1] < eig[2] - tol:
            raise URDFError(
                f"body of joint {model.names[k]!r}: principal moments {eig.round(9).tolist()} kg m^2 "
                "violate the triangle inequality (inertia_check='psd' accepts a published model "
                "that does)",
                source=source,
            )


_DECLARED = re.compile(r"<!--\s*manip:\s*inertia_check=(\w+)")


def load(source, root_joint=None, inertia_check: str | None = None):
    """Read a URDF strictly, check its physics (:func:`check_physics`) and build its Pinocchio model.

    Args:
        source: a path, or URDF XML text.
        root_joint: optional Pinocchio root joint (e.g. ``pin.JointModelFreeFlyer()``).
        inertia_check: ``"physical"`` or ``"psd"``, as for DH tables; None (default): what the file
            declares in a ``<!-- manip: inertia_check=psd -->`` comment (manip writes one for a DH
            table that says ``inertia_check: psd``), else ``"physical"``.

    Returns:
        pin.Model

    Raises:
        URDFError: unreadable, malformed or invalid URDF, with Pinocchio's parser detail, or bad
            inertial or joint data naming the link or joint.
    """
    xml, path = read_source(source)
    root = parse_strict(xml, path)
    check_urdf_names(root, path)  # the one rule for names (manip._util.checks.name_problem)
    check_physics(root, path)
    args = (xml,) if root_joint is None else (xml, root_joint)
    model, exc, detail = capture_stderr(pin.buildModelFromXML, *args)
    if exc is not None:
        reason = _clean(detail) or str(exc)
        raise URDFError(f"Pinocchio cannot build the model: {reason}", source=path)
    if inertia_check is None:
        declared = _DECLARED.search(xml[:4096])
        inertia_check = declared.group(1) if declared else "physical"
    check_built(model, path)
    check_counts(root, model, root_joint is not None, path)
    check_inertias(model, path, inertia_check)
    return model
