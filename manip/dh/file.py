"""The DH file format (YAML): parsing with units, strict YAML reading, writing in SI units.

See :mod:`manip.dh` for the fields and the README for a complete example. Every problem raises
:class:`~manip.errors.DHTableError` naming the row (1-based joint number), the field and the value.
The file's ``poses`` are the table's named configurations (:attr:`manip.dh.DHTable.configurations`).
"""

from __future__ import annotations

import math
import os
import re
import warnings
from pathlib import Path
from typing import Any, Mapping  # noqa: UP035

import numpy as np
import yaml

from .._util.checks import caller_stacklevel
from .._util.io import read_input
from ..errors import DHTableError, UnitsWarning
from ..limits import MAX_DH_JOINTS
from ..spatial import euler_to_rot, rot_to_euler, transform
from .table import DHJoint, DHTable, Motor
from .validate import (
    ANGLE_UNITS,
    CONVENTIONS,
    INERTIA_KEYS,
    JOINT_KEYS,
    JOINT_TYPES,
    LENGTH_UNITS,
    MOTOR_KEYS,
    TABLE_KEYS,
    check_bound,
    check_name,
    check_number,
    check_vector,
)


def table_from_dict(d: Any) -> DHTable:
    """A :class:`DHTable` from the file format (see :mod:`manip.dh`)."""
    if not isinstance(d, Mapping):
        raise DHTableError(None, "table", d, "expected a mapping with a 'joints' list")
    _no_unknown(d, TABLE_KEYS, None, "")
    L, A = units(d.get("units"))
    convention = d.get("convention", "standard")
    if convention not in CONVENTIONS:
        raise DHTableError(None, "convention", convention, f"expected one of {', '.join(CONVENTIONS)}")
    name = d.get("name")
    if name is not None:
        check_name(name, None, "name")
    if "joints" not in d:
        raise DHTableError(None, "joints", None, "missing")
    rows = d["joints"]
    if not isinstance(rows, list):
        raise DHTableError(None, "joints", rows, "expected a list of joints")
    if not rows:
        raise DHTableError(None, "joints", rows, "a table needs at least one joint")
    if len(rows) > MAX_DH_JOINTS:
        raise DHTableError(None, "joints", f"{len(rows)} rows", f"more than the limit of {MAX_DH_JOINTS} joints")
    joints = [_joint(r, i + 1, L, A) for i, r in enumerate(rows)]
    declared = isinstance(d.get("units"), Mapping) and "angle" in d["units"]
    if not declared:
        for i, r in enumerate(rows):
            _degrees_trap(r, i + 1)
        _degrees_trap_table(d, joints)
    unit_traps(rows, joints, _unit_names(d.get("units")))
    gravity = d.get("gravity", (0.0, 0.0, -9.81))
    gravity = check_vector(gravity, 3, None, "gravity")
    base = read_pose(d.get("base"), "base", L, A)
    tool = read_pose(d.get("tool"), "tool", L, A)
    named = d.get("poses")  # the file's key for the table's named configurations
    if named is not None:
        if not isinstance(named, Mapping):
            raise DHTableError(None, "poses", named, "expected {name: [q1, ..., qn]}")
        scale = [A if j.revolute else L for j in joints]
        named = {k: check_vector(q, len(joints), None, f"poses.{k}") * scale for k, q in named.items()}
    return DHTable(
        tuple(joints),
        convention=convention,
        name=name,
        base=np.eye(4) if base is None else base,
        tool=np.eye(4) if tool is None else tool,
        gravity=(float(gravity[0]), float(gravity[1]), float(gravity[2])),
        configurations=named or {},
        inertia_check=d.get("inertia_check", "physical"),
        radius=None if d.get("radius") is None else check_number(d["radius"], None, "radius") * L,
        units=_unit_names(d.get("units")),
    )


def _unit_names(u) -> tuple[str, str]:
    """The (length, angle) names of a file's ``units`` (already checked by :func:`units`)."""
    u = u or {}
    return str(u.get("length", "m")), str(u.get("angle", "rad"))


def _no_unknown(d: Mapping, allowed, row, prefix: str) -> None:
    for key in d:
        if key not in allowed:
            raise DHTableError(row, prefix + str(key), d[key], f"unknown key; expected one of {', '.join(allowed)}")


def units(u) -> tuple[float, float]:
    """(length, angle) factors to SI of a file's ``units`` mapping ({length: m|mm, angle: deg|rad}; None:
    metres and radians); DHTableError naming ``units``, ``units.length`` or ``units.angle``."""
    if u is None:
        return 1.0, 1.0
    if not isinstance(u, Mapping):
        raise DHTableError(None, "units", u, "expected {length: m|mm, angle: deg|rad}")
    _no_unknown(u, ("length", "angle"), None, "units.")
    length, angle = u.get("length", "m"), u.get("angle", "rad")
    if length not in LENGTH_UNITS:
        raise DHTableError(None, "units.length", length, f"expected one of {', '.join(LENGTH_UNITS)}")
    if angle not in ANGLE_UNITS:
        raise DHTableError(None, "units.angle", angle, f"expected one of {', '.join(ANGLE_UNITS)}")
    return LENGTH_UNITS[length], ANGLE_UNITS[angle]


TURN = 2 * math.pi


def _degrees_trap(r: Mapping, row: int) -> None:
    """Radians by default: an alpha or theta beyond 2 pi, or revolute limits beyond two turns, are
    almost surely degrees in a file that forgot ``units: {angle: deg}``; refused (a file that declares
    ``angle: rad`` keeps them)."""
    hint = "almost surely degrees: add units: {angle: deg} (or units: {angle: rad} to keep radians)"
    for fld in ("alpha", "theta"):
        if abs(r.get(fld, 0.0)) > TURN + 1e-9:
            raise DHTableError(row, fld, r[fld], f"{abs(r[fld]):g} rad is more than a turn, {hint}")
    if r.get("type") == "revolute" and r.get("limits") is not None and max(map(abs, r["limits"])) > 2 * TURN:
        raise DHTableError(row, "limits", r["limits"], f"more than two turns in radians, {hint}")


def _degrees_trap_table(d: Mapping, joints: list[DHJoint]) -> None:
    """:func:`_degrees_trap` for the table's own angles: a base or tool rpy beyond a turn, a named pose of
    a revolute joint beyond two turns, in a file that does not declare its angle unit."""
    hint = "almost surely degrees: add units: {angle: deg} (or units: {angle: rad} to keep radians)"
    for key in ("base", "tool"):
        p = d.get(key)
        rpy = p.get("rpy") if isinstance(p, Mapping) else None
        if isinstance(rpy, list) and any(_big(x, TURN) for x in rpy):
            raise DHTableError(None, f"{key}.rpy", rpy, f"an angle of more than a turn in radians, {hint}")
    named = d.get("poses")
    for name, q in named.items() if isinstance(named, Mapping) else ():
        for i, (x, j) in enumerate(zip(q if isinstance(q, list) else (), joints)):
            if j.revolute and _big(x, 2 * TURN):
                raise DHTableError(
                    i + 1, f"poses.{name}", x, f"joint {j.name or f'j{i + 1}'}: more than two turns in radians, {hint}"
                )


def _big(x, limit: float) -> bool:
    """``x`` is a finite number beyond ``limit`` in magnitude (what is not a number is checked elsewhere)."""
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and abs(x) > limit + 1e-9


#: [rad/s] a revolute joint's velocity limit above this in a file in radians is read as degrees per
#: second (the fastest arm joints, SCARA wrists, turn at 2,600 deg/s = 45 rad/s); one below SLOW_JOINT in
#: a file in degrees is read as radians per second (2 deg/s: no arm joint is that slow)
FAST_JOINT = 60.0
SLOW_JOINT = 0.05
#: [m] a link length (a, d, a prismatic limit) above this in a file in metres reads as millimetres; a
#: file in millimetres whose every length is below SMALL_LINK (1 mm) reads as metres
LONG_LINK = 50.0
SMALL_LINK = 1e-3


def unit_traps(rows: list, joints: list[DHJoint], units: tuple[str, str]) -> None:
    """Warn (:class:`~manip.errors.UnitsWarning`, naming the row, the field and the fix) where a DH file's
    numbers read as written in other units than ``units`` (length, angle) declares: velocities and
    limits in degrees in a radian file or the reverse, lengths in millimetres in a metre file or the
    reverse. ``rows`` are the file's rows, ``joints`` the joints built from them (SI)."""
    length, angle = units
    deg = angle == "deg"
    for i, (r, j) in enumerate(zip(rows, joints), 1):
        if j.revolute and j.velocity is not None and (j.velocity < SLOW_JOINT if deg else j.velocity > FAST_JOINT):
            fix = (
                "radians per second? the file's angles are degrees"
                if deg
                else "degrees per second? add units: {angle: deg}"
            )
            _warn_units(
                i,
                "velocity",
                r.get("velocity"),
                f"{j.velocity:.4g} rad/s ({math.degrees(j.velocity):.4g} deg/s): {fix}",
            )
        if j.revolute and j.limits is not None:
            widest = max(map(abs, j.limits))
            if deg and 0 < widest <= math.radians(2 * math.pi + 1e-6):
                _warn_units(
                    i,
                    "limits",
                    r.get("limits"),
                    "a range within +-2 pi degrees: radians? the file's angles are degrees",
                )
            elif not deg and widest > 2 * TURN:
                _warn_units(i, "limits", r.get("limits"), "more than two turns: degrees? say units: {angle: deg}")
    lengths = [abs(x) for j in joints for x in (j.a, j.d, *(j.limits if j.limits and not j.revolute else ()))]
    longest = max(lengths, default=0.0)
    if length == "m" and longest > LONG_LINK:
        row = next(
            i
            for i, j in enumerate(joints, 1)
            if longest in (abs(j.a), abs(j.d)) or (j.limits and not j.revolute and longest in map(abs, j.limits))
        )
        _warn_units(row, "a/d/limits", longest, f"a length of {longest:g} m: millimetres? add units: {{length: mm}}")
    if length == "mm" and 0 < longest < SMALL_LINK:
        _warn_units(
            None,
            "units.length",
            "mm",
            f"every length is below 1 mm (the longest {longest * 1e3:g} mm): metres? say units: {{length: m}}",
        )


def _warn_units(row, fld: str, value, reason: str) -> None:
    where = "table" if row is None else f"row {row}"
    warnings.warn(
        f"DH {where}, field {fld!r}: {value!r} reads as {reason}", UnitsWarning, stacklevel=caller_stacklevel()
    )


def _joint(r: Any, row: int, L: float, A: float) -> DHJoint:
    if not isinstance(r, Mapping):
        raise DHTableError(row, "joint", r, "expected a mapping of DH fields")
    _no_unknown(r, JOINT_KEYS, row, "")
    if "type" not in r:
        raise DHTableError(row, "type", None, f"missing; expected one of {', '.join(JOINT_TYPES)}")
    jtype = r["type"]
    if jtype not in JOINT_TYPES:
        raise DHTableError(row, "type", jtype, f"expected one of {', '.join(JOINT_TYPES)}")
    var = A if jtype == "revolute" else L  # the unit of the joint variable
    kw: dict[str, Any] = {"type": jtype}
    for fld, unit in (("a", L), ("alpha", A), ("d", L), ("theta", A)):
        if fld in r:
            kw[fld] = check_number(r[fld], row, fld) * unit
    if "name" in r:
        kw["name"] = r["name"]
    if r.get("limits") is not None:
        kw["limits"] = tuple(check_vector(r["limits"], 2, row, "limits") * var)
    if r.get("velocity") is not None:
        kw["velocity"] = check_number(r["velocity"], row, "velocity") * var
    for fld in ("effort", "mass", "inertia"):
        if r.get(fld) is not None:
            kw[fld] = r[fld]
    if r.get("com") is not None:
        kw["com"] = tuple(check_vector(r["com"], 3, row, "com") * L)
    if r.get("motor") is not None:
        kw["motor"] = _motor(r["motor"], row)
    try:
        return DHJoint(**kw)
    except DHTableError as exc:  # the dataclass names the joint; name its row
        raise DHTableError(row, exc.field, exc.value, exc.reason) from None


def _motor(m: Any, row: int) -> Motor:
    if not isinstance(m, Mapping):
        raise DHTableError(row, "motor", m, f"expected a mapping of {', '.join(MOTOR_KEYS)}")
    _no_unknown(m, MOTOR_KEYS, row, "motor.")
    values: dict[str, Any] = {k: (tuple(v) if isinstance(v, list) else v) for k, v in m.items()}
    try:
        return Motor(**values)
    except DHTableError as exc:  # a Motor checks itself without knowing its row: name the row
        raise DHTableError(row, exc.field, exc.value, exc.reason) from None


def read_pose(p: Any, key: str, L: float = 1.0, A: float = 1.0) -> np.ndarray | None:
    """The pose [4x4, m] of a file's ``base`` or ``tool`` entry ({xyz, rpy} or {matrix}) in lengths
    times ``L`` and angles times ``A`` (the factors of :func:`units`); None for None. DHTableError naming ``key``."""
    if p is None:
        return None
    if not isinstance(p, Mapping):
        raise DHTableError(None, key, p, "expected {xyz: [..], rpy: [..]} or {matrix: 4x4}")
    _no_unknown(p, ("xyz", "rpy", "matrix"), None, key + ".")
    if "matrix" in p:
        if "xyz" in p or "rpy" in p:
            raise DHTableError(None, key, p, "give either matrix or xyz/rpy, not both")
        M = p["matrix"]
        if not isinstance(M, list) or len(M) != 4:
            raise DHTableError(None, key + ".matrix", M, "expected 4 rows of 4 numbers")
        T = np.array([check_vector(row, 4, None, key + ".matrix") for row in M])
        T[:3, 3] *= L
        return T
    xyz = check_vector(p.get("xyz", (0, 0, 0)), 3, None, key + ".xyz") * L
    rpy = check_vector(p.get("rpy", (0, 0, 0)), 3, None, key + ".rpy") * A
    for x, y in zip(xyz, rpy):
        check_bound(float(x), None, key + ".xyz", "length")
        check_bound(float(y), None, key + ".rpy", "angle")
    return transform(euler_to_rot("xyz", rpy), xyz)  # URDF rpy: Rz(y) Ry(p) Rx(r)


# ---------------------------------------------------------------------------- writing


def table_to_dict(t: DHTable) -> dict:
    """The file format of ``t`` in SI units; :func:`table_from_dict` of it gives back ``t`` exactly."""
    out: dict[str, Any] = {}
    if t.name:
        out["name"] = t.name
    out["convention"] = t.convention
    out["units"] = {"length": "m", "angle": "rad"}
    out["gravity"] = list(t.gravity)
    if t.inertia_check != "physical":
        out["inertia_check"] = t.inertia_check
    if t.radius is not None:
        out["radius"] = t.radius
    for key in ("base", "tool"):
        T = getattr(t, key)
        if not np.array_equal(T, np.eye(4)):
            out[key] = _pose_dict(T)
    if t.configurations:
        out["poses"] = {k: list(q) for k, q in t.configurations.items()}
    out["joints"] = [_joint_dict(j) for j in t.joints]
    return out


def _pose_dict(T: np.ndarray) -> dict:
    """xyz/rpy when they reproduce T bit for bit, else the matrix (so that save -> load is exact)."""
    rpy = rot_to_euler(T[:3, :3], "xyz", on_degenerate="ignore")
    if np.array_equal(transform(euler_to_rot("xyz", rpy), T[:3, 3]), T):
        return {"xyz": T[:3, 3].tolist(), "rpy": rpy.tolist()}
    return {"matrix": T.tolist()}


def _joint_dict(j: DHJoint) -> dict:
    d: dict[str, Any] = {
        "name": j.name,
        "type": j.type,
        "a": j.a,
        "alpha": j.alpha,
        "d": j.d,
        "theta": j.theta,
    }
    if j.limits is not None:
        d["limits"] = list(j.limits)
    for fld in ("velocity", "effort", "mass"):
        if getattr(j, fld) is not None:
            d[fld] = getattr(j, fld)
    if j.com is not None:
        d["com"] = list(j.com)
    if j.inertia is not None:
        I = j.inertia  # noqa: E741
        d["inertia"] = dict(zip(INERTIA_KEYS, (I[0][0], I[1][1], I[2][2], I[0][1], I[0][2], I[1][2])))
    if j.motor is not None:
        m = j.motor
        d["motor"] = {"inertia": m.inertia, "gear": m.gear, "viscous": m.viscous, "coulomb": list(m.coulomb)}
    return d


class _Dumper(yaml.SafeDumper):
    pass


def _flow_lists(dumper, data):
    flow = all(isinstance(x, (int, float)) for x in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


def _float(dumper, x: float):
    text = repr(float(x)) if math.isfinite(x) else str(x)
    return dumper.represent_scalar("tag:yaml.org,2002:float", text)


_Dumper.add_representer(list, _flow_lists)
_Dumper.add_representer(float, _float)


def dump_yaml(d: dict) -> str:
    """YAML text of a file-format mapping; floats written with ``repr`` (exact round trip)."""
    return yaml.dump(d, Dumper=_Dumper, sort_keys=False, default_flow_style=False, width=120)


# ---------------------------------------------------------------------------- reading


MAX_FILE_BYTES = 1 << 20  #: a DH or scene file larger than 1 MiB is refused before it is parsed
MAX_DEPTH = 64  #: nesting of YAML collections


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that rejects duplicate keys (instead of keeping the last one silently), aliases
    (a few hundred bytes of nested aliases expand to gigabytes: "billion laughs") and nesting deeper
    than :data:`MAX_DEPTH`; floats are read as YAML 1.2 reads them (``1.0e300``, not a string)."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            where = f"line {event.start_mark.line + 1}"
            raise DHTableError(
                None,
                "yaml",
                f"*{str(event.anchor)[:40]}",
                f"{where}: YAML aliases are not accepted (write the values out)",
            )
        self._depth = getattr(self, "_depth", 0) + 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise DHTableError(None, "yaml", f"line {mark.line + 1}", f"nested deeper than {MAX_DEPTH} levels")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def _mapping(loader, node, deep=False):
    seen = set()
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            duplicate = key in seen
        except TypeError:  # a list or a mapping as a key
            raise DHTableError(None, "yaml", f"line {key_node.start_mark.line + 1}", "a key must be a name") from None
        if duplicate:
            raise DHTableError(None, str(key)[:80], None, f"duplicate key at line {key_node.start_mark.line + 1}")
        seen.add(key)
        _no_yaml11_trap(value_node, str(key)[:80])
    return loader.construct_mapping(node, deep=deep)


# YAML 1.1 (PyYAML's rules) reads these plain scalars as numbers or booleans, YAML 1.2 as text: either
# reading of ``a: 1:30`` (90, base 60), ``on`` (true), ``010`` (8, octal), ``1_000`` (1000), ``0b11`` (3) is
# a trap, so they are refused naming the key
_YAML11_TRAPS = (
    (re.compile(r"[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?"), "a base-60 number (1:30 is 90)"),
    (re.compile(r"yes|Yes|YES|no|No|NO|on|On|ON|off|Off|OFF"), "a boolean (write true or false)"),
    (re.compile(r"[-+]?0[0-9_]+"), "an octal number (010 is 8; write it without leading zeros)"),
    (re.compile(r"[-+]?0b[01_]+"), "a binary number (0b11 is 3)"),
    (re.compile(r"[-+]?[0-9._]*_[0-9._]*(?:[eE][-+]?[0-9]+)?"), "a number without its '_' (write 1000, not 1_000)"),
)


def _no_yaml11_trap(node, key: str) -> None:
    """Refuse a plain (unquoted) scalar under ``key`` (or in its lists) that YAML 1.1 and YAML 1.2 read
    differently (:data:`_YAML11_TRAPS`): DHTableError naming the key and the line."""
    if isinstance(node, yaml.SequenceNode):
        for item in node.value:
            _no_yaml11_trap(item, key)
        return
    if not isinstance(node, yaml.ScalarNode) or node.style is not None or node.tag != "tag:yaml.org,2002:str":
        return
    for pattern, what in _YAML11_TRAPS:
        if pattern.fullmatch(node.value):
            raise DHTableError(
                None,
                key,
                node.value[:40],
                f"at line {node.start_mark.line + 1}: YAML 1.1 reads it as {what}, YAML 1.2 as text: write the "
                "number out in decimal, or quote it for text",
            )


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)
# YAML 1.2's core schema, not PyYAML's YAML 1.1 rules: no base-60, octal 010, binary, '_' digit groups,
# yes/no/on/off booleans or timestamps (those are text, and refused by _no_yaml11_trap), and floats as
# YAML 1.2 reads them (1.0e300 and 1e-3, which YAML 1.1 leaves as text)
_StrictLoader.yaml_implicit_resolvers = {}
for _tag, _pattern, _first in (
    ("null", r"~|null|Null|NULL|", ["~", "n", "N", ""]),
    ("bool", r"true|True|TRUE|false|False|FALSE", list("tTfF")),
    ("int", r"[-+]?(?:0|[1-9][0-9]*)|0o[0-7]+|0x[0-9a-fA-F]+", list("-+0123456789")),
    (
        "float",
        r"[-+]?(?:[0-9]+\.[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?|[-+]?[0-9]+[eE][-+]?[0-9]+"
        r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)",
        list("-+.0123456789"),
    ),
):
    _StrictLoader.add_implicit_resolver(f"tag:yaml.org,2002:{_tag}", re.compile(f"^(?:{_pattern})$"), _first)


def _yaml_float(loader, node) -> float:
    """A YAML float, refused where the double cannot hold it: ``1e-999999999`` (non-zero digits read as
    0.0) and ``1e309`` (read as inf) would otherwise pass as a silently different number."""
    value = loader.construct_yaml_float(node)
    text = node.value.lower()
    digits = text.lstrip("+-").split("e")[0]
    if "inf" not in text and "nan" not in text:
        if math.isinf(value) or (value == 0.0 and any(c in "123456789" for c in digits)):
            raise DHTableError(
                None,
                "yaml",
                node.value[:40],
                f"at line {node.start_mark.line + 1}: outside the range of a float (read as {value}): write a number "
                "within 1e-300 and 1e300 in magnitude, or 0",
            )
    return value


_StrictLoader.add_constructor("tag:yaml.org,2002:float", _yaml_float)


def parse_yaml(text: str, source: str = "<string>") -> Any:
    """Parse YAML text strictly (safe types only, no duplicate keys, no aliases, bounded nesting)."""
    if len(text) > MAX_FILE_BYTES:
        raise DHTableError(None, "file", source, f"larger than {MAX_FILE_BYTES // 1024} KiB")
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 (a SafeLoader subclass)
    except DHTableError as exc:
        line = re.match(r"(?:duplicate key )?at line (\d+)", exc.reason)
        row = _row_at(text, int(line.group(1)) - 1) if line else None
        if row is not None:  # a duplicate inside a joint's row: name the row
            raise DHTableError(row, exc.field, exc.value, exc.reason) from None
        raise
    except yaml.YAMLError as exc:
        raise DHTableError(None, "yaml", source, str(exc).replace("\n", " ")[:300]) from None
    except RecursionError:  # pragma: no cover - MAX_DEPTH stops nesting first
        raise DHTableError(None, "yaml", source, "nested too deeply") from None
    except (ValueError, TypeError) as exc:  # e.g. an integer of more than 4300 digits
        raise DHTableError(None, "yaml", source, str(exc)[:160]) from None


def _row_at(text: str, line: int) -> int | None:
    """The 1-based joint row whose mapping spans ``line`` (0-based) of the YAML text, or None."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError:
        return None
    if not isinstance(root, yaml.MappingNode):
        return None
    for key, value in root.value:
        if getattr(key, "value", None) == "joints" and isinstance(value, yaml.SequenceNode):
            for i, item in enumerate(value.value):
                if item.start_mark.line <= line <= item.end_mark.line:
                    return i + 1
    return None


def read_yaml(path: str | os.PathLike[str], what: str = "DH file") -> Any:
    """Read and parse a YAML file strictly: UTF-8 text of at most :data:`MAX_FILE_BYTES`, a regular
    file (:func:`manip._util.io.read_input`; ``what`` names it: "DH file", "scene file")."""
    path = Path(path)
    data = read_input(path, what, MAX_FILE_BYTES)  # a regular file only, bounded (FileError otherwise)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DHTableError(
            None, "encoding", f"byte {exc.start}", "the file is not UTF-8 text; save it as UTF-8"
        ) from None
    return parse_yaml(text, str(path))
