"""manip.dh and the DH file format: products, units, exact save/load, and malformed tables."""

import copy

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from manip.dh import DHJoint, DHTable, Motor, dh_matrix
from manip.errors import DHTableError, ManipError


def Rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def Rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def Tz(d):
    T = np.eye(4)
    T[2, 3] = d
    return T


def Tx(a):
    T = np.eye(4)
    T[0, 3] = a
    return T


num = st.floats(-2, 2)


@given(a=num, alpha=num, d=num, theta=num)
def test_dh_matrix_is_the_product_of_elementary_transforms(a, alpha, d, theta):
    np.testing.assert_allclose(
        dh_matrix(a, alpha, d, theta, "standard"), Rz(theta) @ Tz(d) @ Tx(a) @ Rx(alpha), atol=1e-14
    )
    np.testing.assert_allclose(
        dh_matrix(a, alpha, d, theta, "modified"), Rx(alpha) @ Tx(a) @ Rz(theta) @ Tz(d), atol=1e-14
    )


def test_revolute_and_prismatic_variables_add_to_the_offsets():
    r = DHJoint("revolute", a=0.3, alpha=0.2, d=0.1, theta=0.5)
    p = DHJoint("prismatic", a=0.3, alpha=0.2, d=0.1, theta=0.5)
    np.testing.assert_allclose(r.transform(0.25), dh_matrix(0.3, 0.2, 0.1, 0.75))
    np.testing.assert_allclose(p.transform(0.25), dh_matrix(0.3, 0.2, 0.35, 0.5))


def test_fk_includes_base_and_tool_and_frames_are_cumulative():
    base, tool = Rz(0.3) @ Tx(1.0), Tz(0.1)
    t = DHTable([DHJoint("revolute", a=1.0, alpha=0.5), DHJoint("prismatic", theta=0.2)], base=base, tool=tool)
    q = [0.4, 0.7]
    A1, A2 = t.link_transforms(q)
    np.testing.assert_allclose(t.fk(q), base @ A1 @ A2 @ tool)
    frames = t.frames(q)
    assert len(frames) == 4
    np.testing.assert_allclose(frames[1], base @ A1)


def test_default_names_and_units():
    t = DHTable.from_dict(
        {
            "units": {"length": "mm", "angle": "deg"},
            "joints": [
                {
                    "type": "revolute",
                    "a": 100,
                    "alpha": 90,
                    "theta": 30,
                    "limits": [-90, 90],
                    "velocity": 180,
                    "com": [10, 0, 0],
                },
                {"type": "prismatic", "d": 50, "limits": [0, 200], "velocity": 100},
            ],
            "tool": {"xyz": [0, 0, 20], "rpy": [0, 0, 90]},
            "poses": {"home": [45, 100]},
        }
    )
    j1, j2 = t.joints
    assert t.joint_names == ["j1", "j2"]
    assert j1.a == pytest.approx(0.1) and j1.alpha == pytest.approx(np.pi / 2) and j1.theta == pytest.approx(np.pi / 6)
    assert j1.limits == pytest.approx((-np.pi / 2, np.pi / 2)) and j1.velocity == pytest.approx(np.pi)
    assert j1.com == pytest.approx((0.01, 0, 0))
    assert j2.d == pytest.approx(0.05) and j2.limits == pytest.approx((0.0, 0.2)) and j2.velocity == pytest.approx(0.1)
    np.testing.assert_allclose(t.tool, Rz(np.pi / 2) @ Tz(0.02), atol=1e-15)
    assert t.configurations["home"] == pytest.approx((np.pi / 4, 0.1))


def _full_table():
    return DHTable(
        (
            DHJoint(
                "revolute",
                a=0.1,
                alpha=np.pi / 2,
                d=0.6718,
                theta=0.3,
                name="shoulder",
                limits=(-2.0, 2.5),
                velocity=2.0,
                effort=97.6,
                mass=17.4,
                com=(-0.3638, 0.006, 0.2275),
                inertia=((0.13, 0.0, 0.01), (0.0, 0.524, 0.0), (0.01, 0.0, 0.539)),
                motor=Motor(inertia=2e-4, gear=-62.6111, viscous=1.48e-3, coulomb=(0.395, -0.435)),
            ),
            DHJoint("prismatic", a=0.0203, alpha=-0.1, d=0.15005, theta=1 / 3, limits=(0.0, 0.5)),
        ),
        convention="modified",
        name="full",
        base=Rz(0.1) @ Tx(0.2),
        tool=Rx(1 / 7) @ Tz(0.05),
        gravity=(0.0, 0.0, -9.80665),
        configurations={"home": (0.1, 0.2)},
    )


def test_save_load_is_exact(tmp_path):
    t = _full_table()
    path = t.save(tmp_path / "full.dh.yaml")
    back = DHTable.load(path)
    assert back == t
    np.testing.assert_array_equal(back.tool, t.tool)
    assert DHTable.from_dict(t.to_dict()) == t
    with pytest.raises(ManipError, match="--force"):
        t.save(path)


@given(st.lists(st.tuples(st.sampled_from(["revolute", "prismatic"]), num, num, num, num), min_size=1, max_size=6))
def test_dict_round_trip_is_exact_for_random_tables(rows):
    t = DHTable(tuple(DHJoint(k, a=a, alpha=al, d=d, theta=th) for k, a, al, d, th in rows), base=Rz(0.7) @ Tx(1 / 3))
    assert DHTable.from_dict(copy.deepcopy(t.to_dict())) == t


GOOD = {"joints": [{"type": "revolute", "a": 1.0}, {"type": "revolute", "a": 1.0}]}


def bad(path, value):
    """GOOD with the item at `path` (keys / indices) set to value; value None deletes it."""
    d = copy.deepcopy(GOOD)
    target = d
    for key in path[:-1]:
        target = target[key]
    if value is _DELETE:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return d


_DELETE = object()
MALFORMED = [
    # (table, row, field)
    ({}, None, "joints"),
    ({"joints": []}, None, "joints"),
    ({"joints": "j1"}, None, "joints"),
    ([1, 2], None, "table"),
    ({"joints": [5]}, 1, "joint"),
    (bad(("joints", 0, "type"), _DELETE), 1, "type"),
    (bad(("joints", 1, "type"), "spherical"), 2, "type"),
    (bad(("convention",), "craig"), None, "convention"),
    (bad(("joints", 0, "a"), "one"), 1, "a"),
    (bad(("joints", 0, "alpha"), float("nan")), 1, "alpha"),
    (bad(("joints", 1, "d"), float("inf")), 2, "d"),
    (bad(("joints", 0, "theta"), True), 1, "theta"),
    (bad(("joints", 0, "limits"), [1.0]), 1, "limits"),
    (bad(("joints", 0, "limits"), [1.0, -1.0]), 1, "limits"),
    (bad(("joints", 0, "velocity"), -1.0), 1, "velocity"),
    (bad(("joints", 0, "effort"), 0.0), 1, "effort"),
    (bad(("joints", 0, "mass"), -2.0), 1, "mass"),
    (bad(("joints", 1, "com"), [0.0, 1.0]), 2, "com"),
    (bad(("joints", 0, "inertia"), {"ixx": 1.0, "iyy": 1.0, "izz": 1.0}), 1, "inertia"),  # no mass
    (
        {"joints": [{"type": "revolute", "mass": 1.0, "inertia": [[1, 0, 0], [0, -1, 0], [0, 0, 1]]}]},
        1,
        "inertia",
    ),
    (
        {"joints": [{"type": "revolute", "mass": 1.0, "inertia": [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]}]},
        1,
        "inertia",
    ),
    (
        {"joints": [{"type": "revolute", "mass": 1.0, "inertia": {"ixx": 0.1, "iyy": 0.1, "izz": 1.0}}]},
        1,
        "inertia",
    ),
    ({"joints": [{"type": "revolute", "mass": 1.0, "inertia": {"ixx": 0.1, "iyy": 0.1}}]}, 1, "inertia"),
    (
        {"joints": [{"type": "revolute", "mass": 1.0, "inertia": {"ixx": 1, "iyy": 1, "izz": 1, "ixyz": 0}}]},
        1,
        "inertia",
    ),
    (bad(("units",), {"length": "cm"}), None, "units.length"),
    (bad(("units",), {"angle": "grad"}), None, "units.angle"),
    (bad(("units",), {"time": "s"}), None, "units.time"),
    (bad(("units",), "deg"), None, "units"),
    ({"joints": [{"type": "revolute", "name": "a"}, {"type": "revolute", "name": "a"}]}, 2, "name"),
    (bad(("joints", 0, "radius"), 0.1), 1, "radius"),
    (bad(("robot",), "x"), None, "robot"),
    (bad(("gravity",), [0, -9.81]), None, "gravity"),
    (bad(("base",), {"xyz": [0, 0, 1], "matrix": np.eye(4).tolist()}), None, "base"),
    (bad(("tool",), {"rpy": [0, 0]}), None, "tool.rpy"),
    (bad(("base",), {"matrix": [[1, 1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}), None, "base"),
    (bad(("joints", 0, "motor"), {"gear": 0.0}), 1, "motor.gear"),
    (bad(("joints", 0, "motor"), {"inertia": -1e-4}), 1, "motor.inertia"),
    (bad(("joints", 0, "motor"), {"coulomb": [-0.1, 0.1]}), 1, "motor.coulomb"),
    (bad(("joints", 0, "motor"), {"ratio": 50}), 1, "motor.ratio"),
    (bad(("joints", 0, "name"), 7), 1, "name"),
    (bad(("name",), ["puma"]), None, "name"),
    (bad(("inertia_check",), "loose"), None, "inertia_check"),
    (bad(("poses",), {"home": [0.0]}), None, "poses.home"),
]


@pytest.mark.parametrize("table, row, field", MALFORMED)
def test_malformed_tables_name_row_field_and_value(table, row, field):
    with pytest.raises(DHTableError) as info:
        DHTable.from_dict(table)
    err = info.value
    assert (err.row, err.field) == (row, field), str(err)
    assert field in str(err) and (row is None or f"row {row}" in str(err))
    assert "np." not in str(err), str(err)  # values read as the user wrote them, not as numpy reprs


def test_there_are_at_least_25_malformed_cases():
    assert len(MALFORMED) >= 25


def test_triangle_inequality_can_be_relaxed_for_published_models():
    rows = [{"type": "revolute", "mass": 4.8, "inertia": {"ixx": 0.066, "iyy": 0.086, "izz": 0.0125}}]
    with pytest.raises(DHTableError, match="triangle"):
        DHTable.from_dict({"joints": rows})
    t = DHTable.from_dict({"joints": rows, "inertia_check": "psd"})
    assert t.joints[0].inertia[1][1] == 0.086


def test_yaml_errors(tmp_path):
    (tmp_path / "dup.yaml").write_text("joints:\n  - {type: revolute, a: 1, a: 2}\n")
    with pytest.raises(DHTableError, match="duplicate key"):
        DHTable.load(tmp_path / "dup.yaml")
    (tmp_path / "syntax.yaml").write_text("joints: [\n")
    with pytest.raises(DHTableError) as info:
        DHTable.load(tmp_path / "syntax.yaml")
    assert info.value.field == "yaml"
    (tmp_path / "obj.yaml").write_text("joints: !!python/object/apply:os.system ['true']\n")
    with pytest.raises(DHTableError):
        DHTable.load(tmp_path / "obj.yaml")
    with pytest.raises(ManipError, match="cannot read"):
        DHTable.load(tmp_path / "missing.yaml")


def test_fk_rejects_bad_q():
    t = DHTable.from_dict(GOOD)
    with pytest.raises(ManipError, match="q"):
        t.fk([0.0])
    with pytest.raises(ManipError, match="q"):
        t.fk([0.0, np.nan])


def test_radius_key_sets_the_generated_links_and_round_trips(tmp_path):
    """A per-table ``radius`` (in the file's length unit) sizes the URDF's visual and collision cylinders."""
    from manip.urdf import from_dh

    d = {"units": {"length": "mm", "angle": "deg"}, "radius": 30, "joints": [{"type": "revolute", "a": 500}]}
    t = DHTable.from_dict(d)
    assert t.radius == pytest.approx(0.03)
    assert DHTable.from_dict(t.to_dict()) == t
    xml = from_dh(t)
    assert xml.count("<collision") == xml.count("<visual") > 0
    assert 'radius="0.03"' in xml
    for bad in (0, -1, 2000, "x"):
        with pytest.raises(DHTableError) as exc:
            DHTable.from_dict({**d, "radius": bad})
        assert exc.value.field == "radius"


def test_named_configurations_are_not_frame_poses():
    """DHTable.configurations (the file's ``poses``) are named joint values; Robot.poses(q) are frame
    poses. The table's old name, ``poses``, works for one release and warns."""
    import pickle

    t = _full_table()
    assert dict(t.configurations) == {"home": (0.1, 0.2)}
    with pytest.warns(DeprecationWarning, match="DHTable.poses is deprecated; use DHTable.configurations"):
        assert t.poses is t.configurations
    with pytest.warns(DeprecationWarning, match="DHTable: poses= is deprecated; use configurations="):
        old = DHTable(t.joints, t.convention, t.name, t.base, t.tool, t.gravity, poses={"home": (0.1, 0.2)})
    assert old == t
    state = t.__getstate__()
    state["poses"] = state.pop("configurations")  # a table pickled before the rename
    back = DHTable.__new__(DHTable)
    back.__setstate__(state)
    assert back == t and pickle.loads(pickle.dumps(back)) == t
