"""Units per joint type wherever q is printed, one rounding rule for every printed number (no -0.0,
the same value printed alike), and joint values typed outside the joint limits said or refused,
naming --deg (issue 27)."""

from __future__ import annotations

import contextlib
import io
from types import SimpleNamespace

import numpy as np
import pytest

from manip import cli
from manip._util import report as rp
from manip.errors import ArgumentError
from manip.robot.robot import Robot


@pytest.fixture(scope="module")
def panda():
    return Robot.load("panda")


@pytest.fixture(scope="module")
def puma():
    return Robot.load("puma560")


def _run(argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = cli.main(argv)
    return status, out.getvalue(), err.getvalue()


# ------------------------------------------------------------------ the formatter


def test_joint_values_units_follow_the_joint_type():
    rev = np.radians([41.9, 27.6, 7.0, -109.5, -47.8, 97.9, 32.7])
    q = [*rev, 0.0269, 0.0229]
    mask = [False] * 7 + [True] * 2
    assert rp.joint_values(q, mask) == "[41.9, 27.6, 7.0, -109.5, -47.8, 97.9, 32.7 deg, 0.0269, 0.0229 m]"
    assert rp.joint_values(rev[:2], [False, False]) == "[41.9, 27.6] deg"
    assert rp.joint_values([0.1, 0.2], [True, True]) == "[0.1, 0.2] m"
    # interleaved (the Stanford arm RRPRRR): each run of one unit ends with it
    stanford = [*np.radians([10, 20]), 0.3, *np.radians([5, 6, 7])]
    assert rp.joint_values(stanford, [0, 0, 1, 0, 0, 0]) == "[10.0, 20.0 deg, 0.3 m, 5.0, 6.0, 7.0 deg]"
    assert rp.joint_values([0.0, 0.785398], [0, 0], "rad", 6) == "[0.0, 0.785398] rad"
    assert rp.joint_values([1.0, 0.0, 0.0, 0.0], [0, 0]).endswith("(rad and m)")  # nq != nv: as it is


def test_no_minus_zero_from_any_formatter():
    tiny = [-0.0, -1e-300, -1e-12, -4e-5, -0.00004999]
    for x in tiny:
        for digits in (0, 1, 3, 4):  # each rounds to zero at these decimals: printed without a sign
            assert not rp.num(x, digits).startswith("-"), (x, digits)
        assert rp.num(-4e-5, 6) == "-0.000040"  # not zero there: the sign stays
        assert not rp.short(x, 4).startswith("-")
    assert "-" not in rp.vector(tiny, 4)
    assert "-" not in rp.matrix(np.array([tiny, tiny]), 3)
    assert "-" not in rp.joint_values([-1e-9, -0.0], [False, True])
    assert "-0 " not in rp.table(["x"], [[-0.0]]) + " "
    status, out, _ = _run(["fk", "panda", "--deg", "0", "0", "0", "-90", "0", "90", "0", "0.02", "0.02"])
    assert status == 0 and "-0.0" not in out and "position [m]: [0.5545, 0.0, 0.5211]" in out


def test_one_rounding_for_the_same_value():
    """-0.15005 reached by two computations (its float neighbours) prints the same: half up on the
    value to 12 significant digits, not the binary value's tie-break that tips them apart."""
    below, above = np.nextafter(-0.15005, 0.0), np.nextafter(-0.15005, -1.0)
    assert f"{below:.4f}" != f"{above:.4f}"  # the defect: format alone prints -0.1500 and -0.1501
    assert rp.num(below) == rp.num(-0.15005) == rp.num(above) == "-0.1501"
    assert rp.num(0.00125, 4) == "0.0013" and rp.num(-2.5, 0) == "-3"
    M = rp.matrix(np.array([[below, above]]), 4)
    assert M.count("-0.1501") == 2
    rng = np.random.default_rng(0)
    x = np.round(rng.uniform(-10, 10, 2000), 5) + 5e-6 * rng.choice([-1, 1], 2000)  # ties at the 5th decimal
    for v in x:
        ulps = (np.nextafter(v, -np.inf), v, np.nextafter(v, np.inf))
        assert len({rp.num(u, 5) for u in ulps}) == 1, v
    assert rp.num(float("nan")) == "nan" and rp.num(float("inf"), 2) == "inf"


def test_fk_prints_prismatic_joints_in_metres(panda):
    status, out, _ = _run(["fk", "panda", "--deg", "0", "0", "0", "-90", "0", "90", "0", "0.02", "0.02"])
    assert status == 0
    assert "at q = [0.0, 0.0, 0.0, -90.0, 0.0, 90.0, 0.0 deg, 0.02, 0.02 m]:" in out
    status, out, _ = _run(["fk", "puma560", "--pose", "qn"])
    assert "at q = [0.0, 0.785398, -3.141593, 0.0, 0.785398, 0.0] rad:" in out


def test_demo_sections_print_units_per_joint(panda, tmp_path):
    """Sections 2 and 4 of `manip demo --robot panda`: the fingers in m, q_a printed."""
    from manip._util.io import OutputSet
    from manip.cli import demo
    from manip.urdf import to_dh

    table = to_dh(panda.model, tip_link=panda.ee, name=panda.name)
    with OutputSet(tmp_path, ["manipulability.png"], force=True) as outs:
        lines, _, _ = demo._jacobian(panda, table, outs)
    text = "\n".join(lines)
    qa_line = next(line for line in lines if line.startswith("q_a = "))
    assert qa_line.endswith(" m]") and " deg, " in qa_line
    assert "q_b = [" in text and "deg, 0.0" in text.split("q_b = ")[1]
    q_target = demo._inner(panda, 0.3)
    fingers = rp.joint_values(q_target, panda.prismatic)
    assert fingers.endswith(f"{rp.short(q_target[7], 4)}, {rp.short(q_target[8], 4)} m]")


def test_tracking_table_keeps_metres_out_of_degrees(panda):
    """Section 6: revolute errors in deg, prismatic in mm; the PD + gravity note when it peaks higher."""
    from manip.cli import demo

    n = panda.nv
    err = np.zeros((3, n))
    err[1, 5] = 0.2  # wrist 0.2 rad
    err[2, 7] = 0.05  # finger 50 mm: must not read as 2.86 deg

    class Ref:  # a reference trajectory ending at q = 0
        duration = 1.0

        def __call__(self, t):
            return (np.zeros(n),)

    res = SimpleNamespace(tracking_error=err, q=np.zeros((3, n)), tau=np.ones((3, n)))
    row = demo._tracking_row(panda, "PD", res, Ref())
    assert row[1] == rp.num(np.degrees(0.2), 4) and row[4] == "50.000"
    pd = SimpleNamespace(tracking_error=err * 0.5)
    pdg = SimpleNamespace(tracking_error=err)
    note = demo._gravity_note(panda, {"PD": pd, "PD + gravity": pdg})
    assert len(note) == 1 and "panda_joint6" in note[0] and "final errors" in note[0]
    assert demo._gravity_note(panda, {"PD": pdg, "PD + gravity": pd}) == []


# ------------------------------------------------------------------ typed values and the limits


def test_fk_warns_when_radians_were_meant_as_degrees():
    status, out, err = _run(["fk", "puma560", "0", "45", "-180", "0", "45", "0"])
    assert status == 0 and "T_world_tool" in out  # still computed: FK outside the limits is defined
    assert "outside the joint limits" in err and "--deg" in err and "j2 = 45.0 rad" in err
    status, _, err = _run(["fk", "puma560", "--deg", "0", "45", "-180", "0", "45", "0"])
    assert status == 0 and "warning" not in err
    status, _, err = _run(["fk", "puma560", "0", "0.7", "-3", "0", "0.7", "0"])  # rad, inside
    assert "warning" not in err


def test_outside_without_a_degree_reading_does_not_name_deg(panda):
    status, _, err = _run(["fk", "panda", "0", "0", "0", "0", "0", "0", "0"])  # joint 4 at 0: outside in either unit
    assert "panda_joint4 = 0.0 rad not in" in err and "--deg" not in err
    status, _, err = _run(["fk", "panda", "0", "0", "0", "-1", "0", "1", "0", "0.02", "0.3"])
    assert "panda_finger_joint2 = 0.3 m not in [0.0 m, 0.04 m]" in err


def test_one_rule_for_every_joint_value_argument(puma, tmp_path):
    from manip.cli import args

    values = [0, 45, -180, 0, 45, 0]
    buf = io.StringIO()
    with contextlib.redirect_stderr(buf):
        args.configuration(puma, values, False, None, "--q")  # show --q
        args.chain_configuration(puma, values, False, None, puma.ee)  # fk
    assert buf.getvalue().count("did you mean --deg?") == 2 and "--q:" in buf.getvalue()
    with pytest.raises(ArgumentError, match=r"--start: .*did you mean --deg\?"):
        args.configuration(puma, values, False, None, "--start", refuse=True)
    # plan refuses a start or goal outside the limits as input (exit 2), before planning
    scene = tmp_path / "scene.yaml"
    scene.write_text("obstacles:\n  - {name: wall, box: [0.2, 0.6, 0.3], xyz: [1.4, 0.0, 0.0]}\n")
    for flag in ("--start", "--goal"):
        other = "--goal" if flag == "--start" else "--start"
        argv = ["plan", "puma560", "--scene", str(scene), flag, *map(str, values), other, "qz", "--out", str(tmp_path)]
        status, _, err = _run(argv)
        assert status == 2 and f"{flag}: " in err and "--deg" in err, err
    # ik --q0 goes through the same rule
    status, _, err = _run(["ik", "puma560", "0.5", "0.1", "0.3", "--q0", *map(str, values)])
    assert "--q0: " in err and "did you mean --deg?" in err


def test_hostile_joint_values_stay_one_line():
    status, out, err = _run(["fk", "puma560", "nan", "0", "0", "0", "0", "0"])
    assert status == 2 and "warning" not in err and err.count("\n") == 1  # the finite check names it, alone
    status, out, err = _run(["fk", "puma560", "1e308", "0", "0", "0", "0", "0"])
    assert "j1 = 1e+308 rad not in" in err and "at q = [1e+308, 0.0," in out and len(out) < 1000
    assert rp.short(-1e300) == "-1e+300" and rp.num(float("-inf"), 2) == "-inf"
