"""manip.cli: the demo runs; errors become one line and exit status 2; atomic writes."""

import importlib

import pytest

from manip import cli
from manip._util.io import write_atomic
from manip.errors import ManipError

cli_main = importlib.import_module("manip.cli.app")  # the module of main() and the small commands


@pytest.fixture(scope="module")
def quick_demo(tmp_path_factory):
    """One quick demo run on the default robot, shared by the tests of its sections: (folder, stdout)."""
    import contextlib
    import io

    out_dir = tmp_path_factory.mktemp("demo")
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert cli.main(["demo", "--quick", "--out", str(out_dir)]) == 0
    return out_dir, buf.getvalue()


def test_demo_quick_end_to_end(quick_demo):
    import json

    tmp_path, out = quick_demo
    assert "qr    0.0203  -0.1501  1.5354" in out  # FK at the named pose (arm straight up); -0.15005 half up
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["robot"] == "puma560" and summary["dof"] == 6
    assert summary["dh"]["round_trip_error"] < 1e-12
    assert summary["ik"]["analytic_solutions"] == 8 and summary["ik"]["numeric_success"] is True
    assert summary["ik"]["batch_success_rate"] >= 0.99
    assert summary["jacobian"]["min_manipulability"] < 1e-6 and abs(summary["jacobian"]["min_at_s"] - 0.5) < 0.01
    assert summary["trajectory"]["velocity_ratio"] <= 1.001 and summary["trajectory"]["torque_ratio"] <= 1.001
    ct, pd = summary["control"]["computed torque"], summary["control"]["PD"]
    assert ct["peak_error"] * 10 < pd["peak_error"]
    for path in summary["outputs"]:
        assert (tmp_path / path.split("/")[-1]).exists()
        assert path in out  # each path is printed


def test_demo_force_step(quick_demo):
    """Figure 1.14 on the Puma: hybrid position/force holds 10 N while sliding; position control alone
    gives a huge force against a table 5 mm higher than modelled and none against one 5 mm lower."""
    import json

    tmp_path, out = quick_demo
    f = json.loads((tmp_path / "summary.json").read_text())["force"]
    hybrid, high, low = f["hybrid position/force"], f["position only, table +5 mm"], f["position only, table -5 mm"]
    assert "7. Force control: slide across a table at 10 N" in out
    assert hybrid["rms_force_error"] < 1.0 and hybrid["lift_off"] == 0.0
    assert hybrid["peak_position_error"] < 5e-3
    assert high["peak_force"] > 3 * 10.0 and high["rms_force_error"] > 10 * hybrid["rms_force_error"]
    assert low["peak_force"] == 0.0 and low["rms_force_error"] == pytest.approx(10.0)
    assert (tmp_path / "puma560_force.html").stat().st_size > 1000 and (tmp_path / "force.png").exists()


@pytest.mark.slow
def test_demo_quick_on_the_panda(tmp_path, capsys):
    """The issue's other example robot: its independent-joint PD is too stiff for 1 kHz (axes 1 and
    3 line up on the reference), so the demo raises the control rate and every controller tracks."""
    import json

    assert cli.main(["demo", "--quick", "--robot", "panda", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    summary = json.loads((tmp_path / "summary.json").read_text())
    c = summary["control"]
    assert c["pd_loop_rate"] * 1e-3 > 0.5 and c["pd_loop_rate"] / c["control_rate_hz"] <= 0.5
    assert f"control rate {c['control_rate_hz'] / 1000:g} kHz" in out
    assert c["computed torque"]["peak_error"] < 1e-3 and c["PD"]["peak_error"] < 0.5
    assert summary["trajectory"]["velocity_ratio"] <= 1.001 and summary["trajectory"]["torque_ratio"] <= 1.001
    assert (tmp_path / "panda_animation.html").exists()
    force = summary["force"]  # Figure 1.14 on the redundant arm, its posture held in the null space
    assert force["hybrid position/force"]["rms_force_error"] < 0.5 and force["hybrid position/force"]["lift_off"] == 0
    assert force["position only, table +5 mm"]["peak_force"] > 3 * 10.0
    assert (tmp_path / "panda_force.html").exists()


def test_demo_refuses_a_floating_base_by_name(tmp_path, capsys):
    assert cli.main(["demo", "--quick", "--robot", "solo12", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "'root_joint' (JointModelFreeFlyer)" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()  # nothing created


def test_write_atomic_refuses_to_overwrite(tmp_path):
    path = tmp_path / "x.txt"
    write_atomic(path, "one")
    with pytest.raises(ManipError, match="--force"):
        write_atomic(path, "two")
    assert path.read_text() == "one"
    write_atomic(path, "two", force=True)
    assert path.read_text() == "two"
    assert [p.name for p in tmp_path.iterdir()] == ["x.txt"]  # no temporary left behind


def test_unknown_command_exits_with_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["frobnicate"])
    assert info.value.code == 2


# ---------------------------------------------------------------------------- dh2urdf and friends

from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
PUMA = str(ROOT / "urdf" / "puma560.dh.yaml")


def test_dh2urdf_to_stdout_matches_the_bundled_file(capsys):
    assert cli.main(["dh2urdf", PUMA]) == 0
    assert capsys.readouterr().out == (ROOT / "urdf" / "puma560.urdf").read_text()


def test_dh2urdf_check_and_output(tmp_path, capsys):
    out = tmp_path / "puma.urdf"
    assert cli.main(["dh2urdf", PUMA, "-o", str(out), "--check"]) == 0
    err = capsys.readouterr().err
    assert "100 random configurations" in err and "(ok)" in err
    largest = float(err.split("largest error ")[1].split()[0])
    assert largest < 1e-12
    from manip import Robot

    robot = Robot.from_urdf(out)
    assert robot.nq == 6
    # refuses to overwrite, leaves the file as it was
    out.write_text("keep me")
    assert cli.main(["dh2urdf", PUMA, "-o", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    assert out.read_text() == "keep me"
    assert cli.main(["dh2urdf", PUMA, "-o", str(out), "--force"]) == 0
    assert out.read_text().startswith("<?xml")


def test_dh2urdf_bad_table_one_line_exit_2_no_file(tmp_path, capsys):
    table = tmp_path / "bad.dh.yaml"
    table.write_text("joints:\n  - {type: revolute, a: 1}\n  - {type: revolute, alpha: ninety}\n")
    out = tmp_path / "bad.urdf"
    assert cli.main(["dh2urdf", str(table), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "row 2" in err and "'alpha'" in err and "ninety" in err
    assert not out.exists() and [p.name for p in tmp_path.iterdir()] == ["bad.dh.yaml"]


def test_dh2urdf_missing_file(tmp_path, capsys):
    assert cli.main(["dh2urdf", str(tmp_path / "none.yaml")]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_urdf2dh_prints_a_table_with_the_same_fk(capsys, tmp_path):
    from manip import Robot
    from manip.dh import DHTable

    assert cli.main(["urdf2dh", "ur5", "--tip", "tool0"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("standard DH table of ur5") and "q1" in text and "alpha [deg]" in text
    path = tmp_path / "ur5.dh.yaml"
    assert cli.main(["urdf2dh", "ur5", "--tip", "tool0", "-o", str(path)]) == 0
    assert path.read_text().startswith("# standard DH table of ur5")
    assert cli.main(["urdf2dh", "ur5", "--tip", "tool0", "-o", str(path)]) == 2  # exists: --force
    table = DHTable.load(path)
    robot = Robot.load("ur5")
    q = robot.random_q(7)
    np.testing.assert_allclose(table.fk(q), robot.fk(q, "tool0"), atol=1e-10)
    assert cli.main(["urdf2dh", str(ROOT / "urdf" / "scara.urdf"), "--tip", "nowhere"]) == 2
    assert "tip_link 'nowhere' not found" in capsys.readouterr().err


def test_info_names_multi_coordinate_joints_without_fake_limits(capsys):
    """A free flyer (solo12) and continuous wheels (tiago): their types, no limits where there are
    none (Pinocchio stores +-1.8e308), DOF = nv."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow from scaling +-1.8e308 to degrees
        assert cli.main(["info", "solo12"]) == 0
    out = capsys.readouterr().out
    assert "18 DOF (nq = 19, nv = 18)" in out and "inf" not in out and "e+30" not in out
    row = next(line for line in out.splitlines() if "root_joint" in line).split()
    assert row[1:3] == ["free", "flyer"] and set(row[3:]) == {"-"}
    assert cli.main(["info", "tiago"]) == 0
    wheel = next(line for line in capsys.readouterr().out.splitlines() if "wheel_left_joint" in line).split()
    assert wheel[1:4] == ["continuous", "-", "-"] and wheel[5] == "deg/s"


def test_info_and_fk(capsys):
    assert cli.main(["info", "puma560"]) == 0
    out = capsys.readouterr().out
    assert "6 DOF" in out and "-160 deg" in out and "23.45 kg" in out and "qr" in out
    assert cli.main(["fk", "puma560", "--pose", "qr"]) == 0
    out = capsys.readouterr().out
    assert "[0.0203, -0.15005, 1.53543]" in out  # arm straight up: a2 + a3, d3, d1 + a2 + d4 (d1 = 0.67183)
    assert cli.main(["fk", "planar2", "90", "-90", "--deg"]) == 0
    assert "[1.0, 1.0, 0.0]" in capsys.readouterr().out
    # the joint values may follow an option too (two unit links: 90 deg then -90 deg reach (1, 1))
    for argv in (
        ["fk", "planar2", "--deg", "90", "-90"],
        ["fk", "--deg", "planar2", "90", "-90"],
        ["fk", "planar2", "--frame", "tool", "--deg", "90", "-90"],
    ):
        assert cli.main(argv) == 0, argv
        assert "[1.0, 1.0, 0.0]" in capsys.readouterr().out, argv
    with pytest.raises(SystemExit):  # still refused: a word where a joint value goes, an extra argument
        cli.main(["fk", "planar2", "--deg", "90", "x"])
    with pytest.raises(SystemExit):
        cli.main(["info", "planar2", "extra"])
    assert cli.main(["fk", "planar2", "0.1"]) == 2
    assert "expected 2 joint values" in capsys.readouterr().err
    assert cli.main(["fk", "planar2", "0", "0", "--frame", "hand"]) == 2
    assert "frame 'hand' not found" in capsys.readouterr().err


def test_show_writes_a_page_and_live_mode_stops_cleanly(tmp_path, capsys):
    import signal
    import subprocess
    import sys

    import psutil

    csv = tmp_path / "motion.csv"
    t = np.linspace(0, 1, 11)
    csv.write_text("t,q1,q2\n" + "\n".join(f"{a},{np.sin(a)},{np.cos(a) - 1}" for a in t))
    out = tmp_path / "planar.html"
    assert cli.main(["show", "planar2", "--traj", str(csv), "--frames", "--html", str(out)]) == 0
    assert out.stat().st_size > 100_000 and out.stat().st_mode & 0o044  # readable by others, like any file
    assert cli.main(["show", "planar2", "--html", str(out)]) == 2  # no --force
    assert cli.main(["show", "planar2", "--traj", str(tmp_path / "none.csv"), "--html", str(tmp_path / "y.html")]) == 2
    capsys.readouterr()
    proc = subprocess.Popen(
        [sys.executable, "-m", "manip.cli", "show", "planar2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    line = proc.stdout.readline()
    assert "http://127.0.0.1:" in line
    children = psutil.Process(proc.pid).children(recursive=True)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=20) == 0
    for child in children:
        assert not child.is_running() or child.status() == psutil.STATUS_ZOMBIE


def test_ctrl_c_in_any_command_is_one_line_and_status_130(monkeypatch, capsys):
    """Ctrl-C while a command runs ends it through its clean-up with the shell's status for SIGINT
    (128 + 2) and one line, not a traceback; the live viewer is the exception: Ctrl-C is how it stops (0)."""

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli_main, "_cmd_info", interrupted)  # build_parser binds the name when main() calls it
    assert cli.main(["info", "planar2"]) == 130
    err = capsys.readouterr().err
    assert err.strip() == "manip info: interrupted"


def test_demo_steps_redraw_their_bar_during_a_long_step(monkeypatch):
    """On a terminal the demo's step bar is redrawn twice a second while a step runs, so its clock
    keeps going through a step longer than a second."""
    import io
    import sys
    import time

    from manip.cli.demo import _Steps

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    def draws(step_seconds):
        err = Terminal()
        monkeypatch.setattr(sys, "stderr", err)
        steps = _Steps(["slow"])
        assert steps.run("slow", lambda: time.sleep(step_seconds) or 7) == 7
        steps.close()
        return err.getvalue().count("manip demo")

    assert draws(1.3) >= draws(0.0) + 2  # redrawn at 0.5 s and 1.0 s


def test_demo_planning_step(quick_demo):
    """The obstacle step: the straight path collides (named), the planned, retimed and tracked motion does not."""
    import json

    tmp_path, out = quick_demo
    p = json.loads((tmp_path / "summary.json").read_text())["planning"]
    assert p["success"] and p["straight_path_collides"] and all("box" in pair for pair in p["straight_path_collides"])
    assert p["dense_checks"] > 50 and p["tracked_collision_free"] and p["tracking_peak_error"] < 1e-2
    assert "3. Obstacle avoidance planning" in out and "collides at s =" in out
    assert (tmp_path / "puma560_planning.html").exists()


SCENE = "obstacles:\n  - {name: wall, box: [0.2, 0.6, 0.3], xyz: [1.4, 0.0, 0.0]}\n"


def test_plan_command_writes_page_and_trajectory(tmp_path, capsys):
    import json

    scene = tmp_path / "scene.yaml"
    scene.write_text(SCENE)
    out = tmp_path / "out"
    argv = [
        "plan",
        "planar2",
        "--scene",
        str(scene),
        "--start",
        "-40",
        "0",
        "--goal",
        "40",
        "0",
        "--deg",
        "--out",
        str(out),
    ]
    assert cli.main(argv) == 0
    text = capsys.readouterr().out
    assert "straight joint-space path: collides (link2 with wall)" in text and "success: planned" in text
    data = json.loads((out / "plan.json").read_text())
    assert data["q"][0] == pytest.approx([-0.6981317, 0.0]) and data["q"][-1] == pytest.approx([0.6981317, 0.0])
    assert (out / "plan.html").stat().st_size > 1000
    assert cli.main(argv) == 2  # the outputs exist: refused without --force
    assert "exists; pass --force" in capsys.readouterr().err
    assert cli.main([*argv, "--force", "--planner", "NoSuchPlanner"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "RRTConnect" in err
    blocked = [
        "plan",
        "planar2",
        "--scene",
        str(scene),
        "--start",
        "0",
        "0",
        "--goal",
        "40",
        "0",
        "--deg",
        "--out",
        str(tmp_path / "o2"),
    ]
    assert cli.main(blocked) == 1 and "start in collision" in capsys.readouterr().out
    assert not (tmp_path / "o2").exists()
