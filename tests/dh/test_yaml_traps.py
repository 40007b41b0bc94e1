"""YAML 1.1's traps in DH files (issue 27): PyYAML read ``a: 1:30`` as 90 (base 60), ``on``/``off``/``yes``/
``no`` as booleans, ``010`` as 8 (octal), ``1_000`` as 1000 and ``0b11`` as 3. A DH file is read by
YAML 1.2's core schema, and each of those plain scalars is refused naming its key (and row), as YAML 1.2
would read it as text; quoted, it is text. The independent reference for what YAML 1.1 makes of them is
PyYAML's own SafeLoader.
"""

from __future__ import annotations

import math

import pytest
import yaml

from manip.dh import DHTable
from manip.dh.file import parse_yaml
from manip.errors import DHTableError

ROW = "  - {{type: revolute, a: {a}, alpha: 0, d: 0.1, theta: 0, limits: [-1, {hi}], velocity: {v}}}\n"
FILE = "name: t\nunits: {{length: m, angle: rad}}\ngravity: [0, 0, {g}]\nposes: {{p: [0, {p}]}}\njoints:\n" + ROW + ROW

TRAPS = {  # the plain scalar, and what YAML 1.1 reads
    "1:30": 90,
    "-1:30": -90,
    "1:30.5": 90.5,
    "on": True,
    "off": False,
    "yes": True,
    "No": False,
    "010": 8,
    "-017": -15,
    "1_000": 1000,
    "1_0.5": 10.5,
    "0b11": 3,
}


def text(**kw) -> str:
    values = {"a": 0.3, "hi": 1, "v": 2, "g": -9.81, "p": 0.5} | kw
    return FILE.format(**values)


def test_yaml11_reads_each_trap_as_a_number_or_boolean():
    """The reference: what PyYAML's YAML 1.1 SafeLoader makes of each (so each is a trap, not text)."""
    for plain, value in TRAPS.items():
        got = yaml.safe_load(f"x: {plain}")["x"]
        assert got == value and type(got) is type(value), plain


@pytest.mark.parametrize("where", ["a", "hi", "v", "g", "p"])
def test_each_trap_is_refused_naming_the_key_and_row(where):
    fields = {"a": ("a", 1), "hi": ("limits", 1), "v": ("velocity", 1), "g": ("gravity", None), "p": ("p", None)}
    for plain in TRAPS:
        with pytest.raises(DHTableError, match=r"YAML 1.1 reads it as .*YAML 1.2 as text") as info:
            DHTable.from_dict(parse_yaml(text(**{where: plain})))
        assert (info.value.field, info.value.row) == fields[where], plain
        assert info.value.value == plain and "at line" in info.value.reason


def test_quoted_it_is_text_and_a_number_field_refuses_text():
    with pytest.raises(DHTableError, match="expected a number") as info:
        DHTable.from_dict(parse_yaml(text(a='"1:30"')))
    assert info.value.field == "a" and info.value.value == "1:30"
    assert parse_yaml("name: 'on'\nx: \"010\"") == {"name": "on", "x": "010"}


def test_yaml12_numbers_and_booleans_read_as_numbers():
    got = parse_yaml(
        "a: 1e-3\nb: 1.5\nc: -2\nd: 0x1f\ne: 0o17\nf: .5\ng: 5.\nh: true\ni: FALSE\nj: .inf\nk: ~\nl: 0\nm: +3"
    )
    assert got == {
        "a": 1e-3,
        "b": 1.5,
        "c": -2,
        "d": 31,
        "e": 15,
        "f": 0.5,
        "g": 5.0,
        "h": True,
        "i": False,
        "j": math.inf,
        "k": None,
        "l": 0,
        "m": 3,
    }
    assert parse_yaml("d: 2001-12-14")["d"] == "2001-12-14"  # no timestamps (a string, refused where a number is due)


def test_the_course_tables_round_trip_through_the_yaml12_reader(tmp_path):
    import glob
    from pathlib import Path

    for path in sorted(glob.glob(str(Path(__file__).parents[2] / "urdf" / "*.dh.yaml"))):
        table = DHTable.load(path)
        assert DHTable.load(table.save(tmp_path / Path(path).name)) == table


def test_single_letters_stay_text_for_symbolic_tables():
    """PyYAML (like YAML 1.2) reads y and n as text: a symbolic table may name a length n or y."""
    assert yaml.safe_load("a: n\nb: y") == parse_yaml("a: n\nb: y") == {"a": "n", "b": "y"}


@pytest.mark.parametrize("value", ["1e-999999999", "-2.5e-400", "1e309", "-1.0e99999"])
def test_a_float_the_double_cannot_hold_is_refused_naming_its_row(value):
    # float() is the independent reading: non-zero digits that become 0.0, or a finite literal that becomes inf
    assert float(value) == 0.0 or math.isinf(float(value))
    with pytest.raises(DHTableError, match="outside the range of a float") as info:
        parse_yaml(text(a=value))
    assert info.value.row == 1  # the first row's a (ROW is repeated: the first one is read first)


@pytest.mark.parametrize(
    "value, expected", [("1e-3", 1e-3), ("0.0", 0.0), ("0e5", 0.0), ("-0.0", 0.0), ("1e300", 1e300)]
)
def test_floats_the_double_holds_read_as_before(value, expected):
    assert parse_yaml(f"x: {value}")["x"] == expected
