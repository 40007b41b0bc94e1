"""A table's parameter may not take a name manip gives its own symbols (issue 26: ``theta: theta1``
gave cos(2 theta1 + theta2), ``a: d1`` on a prismatic joint merged with its variable, ``a: c1`` printed
like cos(theta1)). Every reserved pattern in every field is refused with a DHTableError naming the row
and the field; the names the notes use for constants (d1 on a revolute row, a2, l1, m1 as row 1's
mass, g in the gravity) still work."""

from __future__ import annotations

import pytest

pytest.importorskip("sympy")

from manip import symbolic as sy  # noqa: E402
from manip.errors import DHTableError  # noqa: E402

R, P = "revolute", "prismatic"
FIELDS = ("a", "alpha", "d", "theta", "mass", "com", "inertia.ixx")


def _table(rows, where, name):
    """The rows (types) with ``name`` put into ``where`` = (row, field); other entries numeric."""
    joints = [{"type": t} for t in rows]
    row, field = where
    j = joints[row - 1]
    if field == "com":
        j["mass"], j["com"] = 1.0, [name, 0, 0]
    elif field.startswith("inertia."):
        j["mass"], j["inertia"] = 1.0, {"ixx": name, "iyy": 1.0, "izz": 1.0}
    else:
        j[field] = name
    return {"joints": joints}


def _refused(table, row, field):
    with pytest.raises(DHTableError) as info:
        sy.fk(table) if field != "gravity" else sy.equations_of_motion(table)
    assert info.value.row == row and info.value.field == field.split(".")[0] + (
        "." + field.split(".")[1] if "." in field else ""
    )
    assert "reserved" in str(info.value)
    return info.value


# (name, row types, expected refused): the joint variables of any joint, the printed shorthand,
# equations_of_motion's velocity / acceleration / mass symbols, the gravity symbol, sympy's constants
RESERVED = [
    ("theta1", (R, R)),
    ("theta2", (R, R)),
    ("theta3", (R, P, P)),  # a prismatic row's theta is a constant, but theta<k> is the variables' name
    ("theta12", (R,)),  # any index: c12 / s12 read it as theta1 + theta2
    ("d1", (P,)),
    ("d2", (R, P)),
    ("c1", (R, R)),
    ("s1", (R,)),
    ("c12", (R, R)),
    ("s12", (R, R)),
    ("c123", (R, R, R)),
    ("s23", (R, R, R)),
    ("c7", (R,)),
    ("theta1_dot", (R,)),
    ("theta2_ddot", (R, R)),
    ("d1_dot", (P,)),
    ("x_ddot", (R,)),
    ("m2", (R, R)),  # link 2's mass symbol, anywhere but row 2's mass
    ("g", (R,)),
    ("I", (R,)),
    ("E", (R,)),
    ("oo", (R,)),
    ("zoo", (R,)),
    ("nan", (R,)),
    ("sin", (R,)),
    ("cos", (R,)),
]


def test_every_reserved_name_is_refused_in_every_field_of_every_row():
    """26 reserved names x 7 fields x every row of their table, alone and inside an expression."""
    tried = 0
    for name, rows in RESERVED:
        for row in range(1, len(rows) + 1):
            for field in FIELDS:
                if name == "m2" and field == "mass" and row == 2:
                    continue  # row 2's own mass: allowed (below)
                for text in (name, f"l1*cos({name})" if field not in ("mass", "inertia.ixx") else f"{name}**2 + 1"):
                    err = _refused(_table(rows, (row, field), text), row, field)
                    assert err.value == text
                    tried += 1
    assert tried > 500


def test_reserved_names_in_the_gravity_and_the_issue_cases():
    table = {"joints": [{"type": R, "a": "l1"}], "gravity": [0, "-theta1", 0]}
    _refused(table, None, "gravity")
    for joints, row, field in (
        ([{"type": R, "theta": "theta1"}, {"type": R}], 1, "theta"),  # gave cos(2*theta1 + theta2)
        ([{"type": P, "a": "d1"}], 1, "a"),  # merged with the prismatic joint's variable
        ([{"type": R, "a": "c1"}, {"type": R}], 1, "a"),  # printed like cos(theta1)
        ([{"type": R}, {"type": R, "d": "theta1"}], 2, "d"),  # another joint's variable
    ):
        _refused({"joints": joints}, row, field)


def test_names_that_are_not_manip_s_own_still_work():
    """d<k> on a revolute row (the notes' offsets), a2, l1, m<k> as row k's mass, g in the gravity,
    theta / d / c / s without a number, names that only start like a reserved one."""
    from manip.symbolic.table import from_dict

    table = {
        "joints": [
            {"type": R, "d": "d1", "a": "a1", "alpha": "alpha1", "mass": "m1", "com": ["lc1", 0, 0]},
            {"type": R, "a": "c", "d": "s", "theta": "theta", "mass": "m2"},
            {"type": P, "a": "theta1x", "alpha": "cx1", "theta": "d", "mass": "mass3"},
        ],
        "gravity": [0, 0, "-g"],
    }
    t = from_dict(table)
    assert {str(x) for x in t.symbols} == {"d1", "a1", "alpha1", "m1", "lc1", "c", "s", "theta", "m2"} | {
        "theta1x",
        "cx1",
        "d",
        "mass3",
    }
    assert [str(x) for x in t.q] == ["theta1", "theta2", "d3"]
    assert {str(x) for x in t.gravity.free_symbols} == {"g"}
    T = sy.fk({"joints": [{"type": R, "a": "a1", "d": "d1"}, {"type": R, "a": "a2"}]})
    assert sy.shorthand(T[0, 3]) == "a1*c1 + a2*c12"
