"""Hostile symbolic entries (issue 27): full-width digits, power towers, numbers beyond the float
range and tables of many rows are refused by name before sympy sees them, under a memory limit and
a timeout (a child process); long derivations show their progress on stderr."""

from __future__ import annotations

import io
import json

import pytest

from tests.support.limited import limited

pytest.importorskip("sympy")

REFUSED = {
    "１": "not ASCII",  # full-width digit one
    "l１": "not ASCII",
    "ａ1": "not ASCII",  # full-width letter a
    "(((x**12)**12)**12)**12": "degree",
    "((x**12)**12)": "degree",
    "x**12*x**12*x": "degree",
    "(x**5)**5": "degree",
    "((2**12)**12)**12": "bits",
    "(((2**12)**12)**12)**12": "bits",
    "((((((2**12)**12)**12)**12)**12)**12)": "bits",
    "1e-999999999": "float range",
    "1e999999999": "float range",
    "1e309": "float range",
    "2.5e-400": "float range",
}
ACCEPTED = {"(x**2)**3": "x**6", "x**12*x**12": "x**24", "1e-300*l1": "1.0e-300*l1", "0e5": "0.0", "2**10": "1024"}


def test_hostile_entries_are_refused_by_field_before_sympy_runs():
    out = limited(
        f"""
        import json
        from manip import symbolic as sy
        from manip.errors import DHTableError
        refused, accepted = {REFUSED!r}, {ACCEPTED!r}
        seen = {{}}
        for text in refused:
            for field in ("a", "d", "mass"):
                row = {{"type": "revolute", "a": "a1"}}
                row[field] = text
                try:
                    sy.from_dict({{"joints": [{{"type": "revolute", "a": "l1"}}, row]}})
                except DHTableError as exc:
                    assert exc.row == 2 and exc.field == field, (text, field, exc.row, exc.field)
                    seen[text] = str(exc)
                else:
                    raise AssertionError(f"accepted {{text!r}} in {{field}}")
        values = {{}}
        for text in accepted:
            t = sy.from_dict({{"joints": [{{"type": "revolute", "a": text}}]}})
            values[text] = str(t.joints[0].a)
        print(json.dumps([seen, values]))
        """,
        timeout=60,
    )
    seen, values = json.loads(out.strip().splitlines()[-1])
    for text, why in REFUSED.items():
        assert why in seen[text], (text, seen[text])
    assert values == ACCEPTED


def test_a_table_of_many_rows_is_refused_before_its_rows_are_read():
    out = limited(
        """
        from manip import symbolic as sy
        from manip.errors import DHTableError
        from manip.symbolic.table import MAX_SYMBOLIC_ROWS
        for n in (MAX_SYMBOLIC_ROWS + 1, 64, 10_000):
            try:
                sy.from_dict({"joints": [{"type": "revolute", "a": f"l{i}"} for i in range(n)]})
            except DHTableError as exc:
                assert exc.field == "joints" and f"at most {MAX_SYMBOLIC_ROWS} rows" in str(exc), exc
            else:
                raise AssertionError(n)
        t = sy.from_dict({"joints": [{"type": "revolute", "a": f"l{i}"} for i in range(1, MAX_SYMBOLIC_ROWS + 1)]})
        print(t.n)
        """,
        timeout=60,
    )
    assert out.split()[-1] == "12"


def test_the_cli_refuses_them_in_one_line(tmp_path):
    cases = {"fullwidth": "a: １", "tower": "a: (((x**12)**12)**12)**12", "tiny": "d: '1e-999999999'"}
    for name, entry in cases.items():
        (tmp_path / f"{name}.dh.yaml").write_text(
            f"joints:\n  - {{type: revolute, a: l1}}\n  - {{type: revolute, {entry}}}\n"
        )
    rows = "".join(f"  - {{type: revolute, a: l{i}}}\n" for i in range(64))
    (tmp_path / "rows.dh.yaml").write_text(f"joints:\n{rows}")
    out = limited(
        f"""
        import contextlib, io, json
        from manip.cli import main
        report = {{}}
        for name in ("fullwidth", "tower", "tiny", "rows"):
            err = io.StringIO()
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                code = main(["derive", {str(tmp_path)!r} + f"/{{name}}.dh.yaml", "--fk"])
            report[name] = [code, err.getvalue()]
        print(json.dumps(report))
        """,
        timeout=60,
    )
    report = json.loads(out.strip().splitlines()[-1])
    for name, (code, err) in report.items():
        assert code == 2, (name, err)
        assert "Traceback" not in err and len(err.strip().splitlines()) == 1, (name, err)
    assert "field 'a'" in report["fullwidth"][1] and "FULLWIDTH DIGIT ONE" in report["fullwidth"][1]
    assert "field 'a'" in report["tower"][1] and "degree" in report["tower"][1]
    assert "field 'd'" in report["tiny"][1] and "float range" in report["tiny"][1]
    assert "field 'joints'" in report["rows"][1]


def test_progress_shows_the_step_and_the_entries_on_its_stream():
    from manip import symbolic as sy

    buf = io.StringIO()
    table = {"joints": [{"type": "revolute", "a": "a1"}, {"type": "revolute", "a": "a2"}]}
    with sy.progress("derive", file=buf, disable=False, delay=0.0) as bar:
        sy.equations_of_motion(table)
        count = bar.n
    text = buf.getvalue()
    assert count > 20 and "derive" in text and "entries" in text
    with sy.progress("quiet", file=buf, disable=True):  # nothing when disabled (not a terminal)
        sy.fk(table)
