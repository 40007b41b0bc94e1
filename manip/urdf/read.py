"""Strict URDF reading: lxml without DOCTYPE or entities, then Pinocchio builds the model.

yourdfpy alone quietly accepts broken files (it falls back to a forgiving parser and returns an
empty robot), and Pinocchio prints its parser's reasons to C-level stderr and raises a bare
ValueError. Here the XML is checked first, and Pinocchio's own detail is captured into the
:class:`~manip.errors.URDFError`.
"""

from __future__ import annotations

import os
import re
import sys
import tempfile
from pathlib import Path

from ..errors import URDFError
from ..limits import MAX_URDF_BYTES, MAX_URDF_JOINTS, MAX_URDF_LINKS

_PARSER_OPTIONS = dict(resolve_entities=False, no_network=True, load_dtd=False, dtd_validation=False, huge_tree=False)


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
        with open(path, "rb") as f:
            data = f.read(MAX_URDF_BYTES + 1)
    except OSError as exc:
        raise URDFError(f"cannot read file: {exc.strerror}", source=str(path)) from None
    if len(data) > MAX_URDF_BYTES:
        raise URDFError(f"larger than the limit of {MAX_URDF_BYTES >> 20} MiB", source=str(path))
    return decode(data, str(path)), str(path)


def decode(data: bytes, source: str | None = None) -> str:
    """URDF bytes as text, in the encoding its XML declaration names (UTF-8 by default; a UTF-16
    byte-order mark is honoured); a named URDFError when they do not decode."""
    if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
        encoding = "utf-16"
    else:
        m = re.match(rb"\s*<\?xml[^>]*encoding\s*=\s*[\"']([A-Za-z0-9._-]{1,40})[\"']", data)
        encoding = m.group(1).decode() if m else "utf-8"
    try:
        text = data.decode(encoding)
    except LookupError:
        raise URDFError(f"unknown encoding {encoding!r} in the XML declaration", source=source) from None
    except UnicodeDecodeError as exc:
        raise URDFError(f"not {encoding} text (byte {exc.start}); save the file as UTF-8", source=source) from None
    # the declaration's encoding is spent once decoded: drop it, so that lxml reads the text as it is
    return re.sub(r"^\s*<\?xml[^>]*\?>", "", text, count=1) if encoding.lower().replace("-", "") != "utf8" else text


def parse_strict(xml: str, source: str | None = None):
    """Parse URDF XML strictly and return the lxml root element ``<robot>``.

    Raises:
        URDFError: malformed XML, a DOCTYPE (and so any entity), or a root other than <robot>.
    """
    from lxml import etree

    if re.search(r"<!DOCTYPE|<!ENTITY", xml, flags=re.I):
        raise URDFError("DOCTYPE and entity declarations are not accepted", source=source)
    parser = etree.XMLParser(**_PARSER_OPTIONS)
    try:
        # the text is decoded already: whatever encoding its declaration names, its bytes here are UTF-8
        data = re.sub(r"^(\s*<\?xml[^>]*encoding\s*=\s*[\"'])[^\"']*", r"\g<1>utf-8", xml, count=1).encode()
        root = etree.fromstring(data, parser=parser)
    except etree.XMLSyntaxError as exc:
        raise URDFError(f"malformed XML: {exc}", source=source) from None
    if root.tag != "robot":
        raise URDFError(f"root element is <{root.tag}>, expected <robot>", source=source)
    if root.getroottree().docinfo.doctype:
        raise URDFError("DOCTYPE declarations are not accepted", source=source)
    joints, links = len(root.findall("joint")), len(root.findall("link"))
    if joints > MAX_URDF_JOINTS or links > MAX_URDF_LINKS:
        raise URDFError(f"{joints} joints and {links} links: more than the limits of {MAX_URDF_JOINTS} joints and "
                        f"{MAX_URDF_LINKS} links (manip.limits)", source=source)  # fmt: skip
    return root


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


def package_roots(xml: str, folder: Path) -> list[str]:
    """Where the ``package://NAME/...`` meshes of a URDF file may live, as ROS would find them: the
    file's own folder, and for each NAME the nearest folder above the file that is NAME (its parent
    is then a package root) or that holds NAME."""
    folder = folder.resolve()
    roots = [str(folder)]
    for name in dict.fromkeys(re.findall(r"package://([^/\"'<>\s]+)/", xml)):
        for up in [folder, *folder.parents]:
            root = up.parent if up.name == name else (up if (up / name).is_dir() else None)
            if root is not None:
                roots.append(str(root))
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


def load(source, root_joint=None):
    """Read a URDF strictly and build its Pinocchio model.

    Args:
        source: a path, or URDF XML text.
        root_joint: optional Pinocchio root joint (e.g. ``pin.JointModelFreeFlyer()``).

    Returns:
        pin.Model

    Raises:
        URDFError: unreadable, malformed or invalid URDF, with Pinocchio's parser detail.
    """
    import pinocchio as pin

    xml, path = read_source(source)
    parse_strict(xml, path)
    args = (xml,) if root_joint is None else (xml, root_joint)
    model, exc, detail = capture_stderr(pin.buildModelFromXML, *args)
    if exc is not None:
        reason = _clean(detail) or str(exc)
        raise URDFError(f"Pinocchio cannot build the model: {reason}", source=path)
    return model
