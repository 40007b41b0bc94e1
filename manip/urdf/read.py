"""Strict URDF reading: lxml without DOCTYPE or entities, then Pinocchio builds the model.

yourdfpy alone quietly accepts broken files (it falls back to a forgiving parser and returns an
empty robot), and Pinocchio prints its parser's reasons to C-level stderr and raises a bare
ValueError. Here the XML is checked first, and Pinocchio's own detail is captured into the
:class:`~manip.errors.URDFError`.
"""

from __future__ import annotations

import math
import os
import re
import sys
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin
from lxml import etree

from .._util.checks import check_urdf_names
from ..errors import OptionError, URDFError
from ..limits import MAX_URDF_BYTES, MAX_URDF_JOINTS, MAX_URDF_LINKS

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
    if re.search(r"<!DOCTYPE|<!ENTITY", xml, flags=re.I):
        raise URDFError("DOCTYPE and entity declarations are not accepted", source=source)
    parser = etree.XMLParser(**PARSER_OPTIONS)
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
        raise URDFError(
            f"{joints} joints and {links} links: more than the limits of {MAX_URDF_JOINTS} joints and "
            f"{MAX_URDF_LINKS} links (manip.limits)",
            source=source,
        )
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


def clean_detail(detail: str, exc: BaseException | None = None, limit: int = 200) -> str:
    """Pinocchio's (or coal's) C-level message as one short line: its first line without the C++ file
    and line trailers, or the exception's text."""
    text = _clean(detail.splitlines()[0] if detail.strip() else "") or str(exc or "unknown error")
    return text[:limit]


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


def check_meshes(xml: str, package_dirs, source=None) -> list[str]:
    """The mesh files a URDF refers to, each resolved inside its folder or one of its package roots
    (``package_dirs``: the URDF's own folder first, as :meth:`Robot.from_urdf` gives them). A mesh that
    leaves them (``../secret/x.stl``, an absolute path elsewhere) or does not exist is refused, so no
    file outside them is read or embedded in a page.

    Raises:
        URDFError: naming the mesh and the folders searched.
    """
    roots = [Path(d).resolve() for d in package_dirs]
    out = []
    for el in parse_strict(xml, source).iter("mesh"):
        name = el.get("filename", "")
        if name.startswith("package://"):
            candidates = [root / name[len("package://") :] for root in roots]
        elif name.startswith("file://"):
            candidates = [Path(name[len("file://") :])]
        else:
            candidates = [Path(name)] if Path(name).is_absolute() else [root / name for root in roots[:1]]
        found = None
        for c in candidates:
            real = c.resolve()
            if real.is_file() and any(real.is_relative_to(r) for r in roots):
                found = str(real)
                break
        if found is None:
            where = ", ".join(str(r) for r in roots[:3]) or "none (a URDF given as text: pass package_dirs)"
            raise URDFError(
                f"mesh {name[:120]!r} is not a file inside the URDF's folder or its package roots ({where})",
                source=source,
            )
        out.append(found)
    return out


INERTIA_CHECKS = ("physical", "psd")


def _floats(el, attr: str, n: int, what: str, source) -> list[float] | None:
    """The ``n`` numbers of attribute ``attr`` of element ``el`` (None when absent), all finite."""
    text = el.get(attr)
    if text is None:
        return None
    try:
        vals = [float(x) for x in text.split()]
    except ValueError:
        vals = []
    if len(vals) != n or not all(math.isfinite(x) for x in vals):
        raise URDFError(f"{what}: {attr}={text[:60]!r} is not {n} finite number(s)", source=source)
    return vals


def check_physics(root, source=None) -> None:
    """The inertial and joint data of a parsed URDF element by element: masses and inertia entries
    finite, masses >= 0; joint axes non-zero; lower <= upper; effort and velocity >= 0.

    Raises:
        URDFError: naming the link or joint and the value.
    """
    for link in root.findall("link"):
        name = link.get("name", "?")
        inertial = link.find("inertial")
        if inertial is None:
            continue
        mass = inertial.find("mass")
        m = _floats(mass, "value", 1, f"link {name!r} mass", source) if mass is not None else None
        if m is not None and m[0] < 0:
            raise URDFError(f"link {name!r}: mass {m[0]:g} kg is negative", source=source)
        el = inertial.find("inertia")
        if el is not None:
            for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                _floats(el, k, 1, f"link {name!r} inertia", source)
    for joint in root.findall("joint"):
        name, kind = joint.get("name", "?"), joint.get("type", "?")
        if kind in ("revolute", "continuous", "prismatic"):
            axis = joint.find("axis")
            xyz = _floats(axis, "xyz", 3, f"joint {name!r} axis", source) if axis is not None else None
            if xyz is not None and math.hypot(*xyz) < 1e-12:
                raise URDFError(f"joint {name!r}: axis {xyz} is zero", source=source)
        limit = joint.find("limit")
        if limit is None:
            continue
        lo, hi = (_floats(limit, k, 1, f"joint {name!r} limit", source) for k in ("lower", "upper"))
        if kind in ("revolute", "prismatic") and lo is not None and hi is not None and lo[0] > hi[0]:
            raise URDFError(f"joint {name!r}: lower limit {lo[0]:g} above upper limit {hi[0]:g}", source=source)
        for k in ("effort", "velocity"):
            x = _floats(limit, k, 1, f"joint {name!r} limit", source)
            if x is not None and x[0] < 0:
                raise URDFError(f"joint {name!r}: {k} limit {x[0]:g} is negative", source=source)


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
    check_inertias(model, path, inertia_check)
    return model
