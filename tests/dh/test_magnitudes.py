"""Extreme magnitudes in DH tables and URDFs are refused naming the field (issue 27).

Every numeric field of a DH file and every numeric attribute of a URDF's elements is set in turn to
1e300, -1e300, 1e308, inf and nan: each case must end in a DHTableError naming the row and the field
(or a URDFError naming the element and the attribute), never a numpy, OS or Pinocchio traceback and
never a silent success. The bounds are manip.limits.BOUNDS; the sweep runs in a child process under a
memory limit and a timeout.
"""

from __future__ import annotations

import json
import math

import pytest

from manip.dh import DHJoint, DHTable, Motor
from manip.errors import DHTableError
from manip.limits import BOUNDS
from tests.support.limited import limited

EXTREMES = (1e300, -1e300, 1e308, math.inf, math.nan)

DH_SWEEP = r"""
import copy, json, math, warnings
from manip import Robot
from manip.dh import DHTable
from manip.errors import DHTableError

MOTOR = {"inertia": 1e-4, "gear": 50.0, "viscous": 1e-3, "coulomb": [0.1, -0.1]}
INERTIA = {"ixx": 0.01, "iyy": 0.01, "izz": 0.01, "ixy": 0.0, "ixz": 0.0, "iyz": 0.0}
ROW = {"a": 0.3, "alpha": 0.5, "d": 0.1, "theta": 0.2, "velocity": 2.0, "effort": 10.0, "mass": 1.0,
       "com": [0.1, 0.0, 0.0], "inertia": INERTIA, "motor": MOTOR}
FILE = {
    "name": "t", "units": {"length": UNITS[0], "angle": UNITS[1]}, "gravity": [0.0, 0.0, -9.81], "radius": 0.02,
    "base": {"xyz": [0.0, 0.0, 0.1], "rpy": [0.0, 0.0, 0.1]}, "tool": {"xyz": [0.0, 0.0, 0.1], "rpy": [0.0, 0.0, 0.1]},
    "poses": {"p": [0.1, 0.1]},
    "joints": [dict(copy.deepcopy(ROW), type="revolute", limits=[-1.0, 1.0]),
               dict(copy.deepcopy(ROW), type="prismatic", limits=[0.0, 0.5])],
}
base_tool_matrix = {"matrix": [[1.0, 0, 0, 0.1], [0, 1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]]}
FILE["tool"] = base_tool_matrix if MATRIX else FILE["tool"]

def paths(d, pre=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield from paths(v, pre + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield from paths(v, pre + (i,))
    elif isinstance(d, (int, float)) and not isinstance(d, bool):
        yield pre

def expected(p):
    if p[0] == "joints":
        return p[1] + 1, ".".join(str(k) for k in p[2:] if not isinstance(k, int))
    return None, ".".join(str(k) for k in p if not isinstance(k, int))

DHTable.from_dict(FILE)  # the base file is valid
bad, cases = [], 0
for p in paths(FILE):
    for v in EXTREMES:
        d = copy.deepcopy(FILE)
        target = d
        for k in p[:-1]:
            target = target[k]
        target[p[-1]] = v
        cases += 1
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                Robot.from_dh(DHTable.from_dict(d))
            bad.append([list(p), repr(v), "accepted"])
        except DHTableError as exc:
            row, fld = expected(p)
            rows = (None, p[-1] + 1) if p[0] == "poses" else (row,)
            if exc.field != fld and not (p[0] == "tool" and exc.field.startswith("tool")) or exc.row not in rows:
                bad.append([list(p), repr(v), f"named row {exc.row} field {exc.field!r}: {exc}"])
        except Exception as exc:
            bad.append([list(p), repr(v), f"{type(exc).__name__}: {exc}"[:200]])
print(json.dumps({"cases": cases, "bad": bad}))
"""


@pytest.mark.parametrize("units, matrix", [(("m", "rad"), False), (("mm", "deg"), True)])
def test_every_numeric_field_of_a_dh_file_at_an_extreme_is_refused_naming_it(units, matrix):
    code = f"inf, nan = float('inf'), float('nan')\nEXTREMES = {EXTREMES!r}\nUNITS = {units!r}\nMATRIX = {matrix}\n"
    out = json.loads(limited(code + DH_SWEEP, timeout=120).splitlines()[-1])
    assert out["cases"] > 150
    assert out["bad"] == []


def test_bounds_are_physical_and_one_table():
    """The table's values are what the docs state, and a value just inside each bound is accepted by
    the objects (the bound is not tighter than it says)."""
    assert BOUNDS["length"].limit == 1e4 and BOUNDS["gravity"].limit == 1e6
    assert BOUNDS["damping"].limit >= BOUNDS["gear"].limit ** 2 * BOUNDS["viscous"].limit  # a DH motor fits its URDF
    assert BOUNDS["friction"].limit >= BOUNDS["gear"].limit * BOUNDS["coulomb"].limit
    edge = DHJoint(
        "revolute",
        a=1e4,
        d=-1e4,
        limits=(-1e3, 1e3),
        velocity=1e4,
        effort=1e7,
        mass=1e6,
        com=(1e4, 0, 0),
        inertia=((1e9, 0, 0), (0, 1e9, 0), (0, 0, 1e9)),
        motor=Motor(inertia=10.0, gear=-1e4, viscous=1e2, coulomb=(1e3, -1e3)),
    )
    assert edge.velocity == 1e4
    for make, fld in (
        (lambda: DHJoint("revolute", a=1.0001e4), "a"),
        (lambda: DHJoint("revolute", limits=(-1e3, 1.01e3)), "limits"),
        (lambda: DHJoint("revolute", velocity=1e308), "velocity"),
        (lambda: DHJoint("revolute", effort=1e308), "effort"),
        (lambda: DHJoint("revolute", mass=1.1e6), "mass"),
        (lambda: DHJoint("revolute", com=(0, 0, 2e4)), "com"),
        (lambda: Motor(gear=2e4), "motor.gear"),
        (lambda: DHTable([DHJoint("revolute")], gravity=(0, 0, -1e7)), "gravity"),
    ):
        with pytest.raises(DHTableError, match="manip.limits") as info:
            make()
        assert info.value.field == fld


def test_a_huge_velocity_or_effort_limit_is_not_unbounded():
    """1e308 is refused with the reason: a real limit, or the key left out (the URDF writer's default)."""
    with pytest.raises(DHTableError, match=r"velocity.*not 'unbounded'.*leave the key out"):
        DHJoint("revolute", velocity=1e308)
    table = DHTable([DHJoint("revolute", a=1.0)])
    assert table.joints[0].velocity is None  # no limit given: the writer's default, noted in the URDF


def test_poses_outside_the_limits_are_refused_naming_pose_and_joint():
    joints = [DHJoint("revolute", a=1.0, limits=(-1.0, 1.0), name="shoulder"), DHJoint("prismatic", limits=(0, 0.5))]
    DHTable(joints, configurations={"home": (0.5, 0.2), "edge": (1.0, 0.5)})
    with pytest.raises(DHTableError, match=r"pose 'out': joint shoulder at 1.5 rad .* outside its limits") as info:
        DHTable(joints, configurations={"out": (1.5, 0.2)})
    assert (info.value.row, info.value.field) == (1, "poses.out")
    with pytest.raises(DHTableError, match=r"joint j2 at 0.6 m is outside its limits") as info:
        DHTable(joints, configurations={"far": (0.0, 0.6)})
    assert info.value.row == 2


URDF = """<robot name="r">
<material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
<link name="base"/>
<link name="l1">
  <inertial><origin xyz="0 0 0.1" rpy="0 0 0.1"/><mass value="1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual><origin xyz="0 0 0.2" rpy="0 0.1 0"/><geometry><box size="0.1 0.1 0.4"/></geometry>
    <material name="red"><color rgba="1 0 0 1"/></material></visual>
  <collision><origin xyz="0 0 0.2" rpy="0.1 0 0"/><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision>
  <collision><geometry><sphere radius="0.06"/></geometry></collision>
  <collision><geometry><capsule radius="0.05" length="0.2"/></geometry></collision>
</link>
<link name="l2">
  <inertial><mass value="0.5"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
</link>
<link name="l3">
  <inertial><mass value="0.5"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
</link>
<joint name="j1" type="revolute"><origin xyz="0 0 0.1" rpy="0 0 0.2"/><parent link="base"/><child link="l1"/>
  <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="2"/><dynamics damping="0.1" friction="0.2"/>
  <safety_controller soft_lower_limit="-0.9" soft_upper_limit="0.9" k_position="10" k_velocity="1"/>
  <calibration rising="0.1"/></joint>
<joint name="j2" type="prismatic"><origin xyz="0 0 0.4"/><parent link="l1"/><child link="l2"/>
  <axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="100" velocity="0.5"/></joint>
<joint name="j3" type="prismatic"><origin xyz="0 0 0.1"/><parent link="l2"/><child link="l3"/>
  <axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="100" velocity="0.5"/>
  <mimic joint="j2" multiplier="1" offset="0"/></joint>
</robot>"""

URDF_SWEEP = r"""
import json, re, warnings
import pinocchio as pin
from manip.errors import URDFError
from manip.urdf import load
from manip.urdf.geometry import build_geometry

def build(xml):
    model = load(xml)
    for kind in ("collision", "visual"):
        build_geometry(model, xml, kind)

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    build(URDF)  # the base file is valid
    bad, cases = [], 0
    for m in re.finditer(r'(\w+)="([-0-9. ]+)"', URDF):
        attr, tokens = m.group(1), m.group(2).split()
        for i in range(len(tokens)):
            for v in EXTREMES:
                new = " ".join(repr(v) if k == i else t for k, t in enumerate(tokens))
                xml = URDF[: m.start(2)] + new + URDF[m.end(2):]
                cases += 1
                owners = "material" if attr == "rgba" else "link|joint"
                owner = re.findall(rf'<(?:{owners}) name="(\w+)"', URDF[: m.start()])[-1]
                try:
                    build(xml)
                    bad.append([attr, owner, new, "accepted"])
                except URDFError as exc:
                    tag = re.findall(r"<(\w+)", URDF[: m.start()])[-1]
                    if repr(owner) not in str(exc) or not (attr in str(exc) or tag in str(exc)):
                        bad.append([attr, owner, new, str(exc)[:200]])
                except Exception as exc:
                    bad.append([attr, owner, new, f"{type(exc).__name__}: {exc}"[:200]])
print(json.dumps({"cases": cases, "bad": bad}))
"""


def test_every_numeric_attribute_of_a_urdf_at_an_extreme_is_refused_naming_it():
    code = f"inf, nan = float('inf'), float('nan')\nEXTREMES = {EXTREMES!r}\nURDF = {URDF!r}\n"
    out = json.loads(limited(code + URDF_SWEEP, timeout=120).splitlines()[-1])
    assert out["cases"] > 300
    assert out["bad"] == []
