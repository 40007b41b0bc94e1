"""Hostile and huge inputs: each class ends in one named ManipError, quickly, within a memory limit.

The inputs that once took gigabytes run in a child process under RLIMIT_AS = 2 GiB and a timeout, so a
regression fails the test instead of taking the machine's memory.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from manip import DHTable, Robot, cli
from manip import trajectory as tr
from manip.dh.file import parse_yaml
from manip.errors import DHTableError, ManipError, SizeLimitError, URDFError
from tests.support.guard import within
from tests.support.limited import limited as _limited

LAUGHS = "".join(f"{c}: &{c} [{', '.join([f'*{p}'] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi"))
BOMB = "a: &a [x, x, x, x, x, x, x, x, x]\n" + LAUGHS  # 9^9 strings once expanded


@pytest.mark.parametrize("where", ["row", "pose", "name", "number"])
def test_yaml_aliases_are_refused_before_anything_is_built(where, tmp_path):
    body = {
        "row": "joints: *i\n",
        "pose": "joints: [{type: revolute}]\nposes: {p: *i}\n",
        "name": "name: *i\njoints: [{type: revolute}]\n",
        "number": "joints: [{type: revolute, a: *i}]\n",
    }[where]
    f = tmp_path / "bomb.dh.yaml"
    f.write_text(BOMB + body)
    assert len(f.read_bytes()) < 700
    out = _limited(f"""
        import time
        from manip import DHTable
        from manip.errors import DHTableError
        t = time.perf_counter()
        try:
            DHTable.load({str(f)!r})
        except DHTableError as e:
            print(len(str(e)), "aliases" in str(e), time.perf_counter() - t)
    """)
    length, named, seconds = out.split()
    assert named == "True" and int(length) < 300 and float(seconds) < 2.0


@pytest.mark.parametrize(
    "text, field",
    [
        ("[" * 50000 + "]" * 50000, "yaml"),  # deep nesting
        ("joints: [{type: revolute, a: " + "9" * 5000 + "}]", "yaml"),  # beyond Python's int parsing limit
        ("joints: [{type: revolute, a: " + "9" * 400 + "}]", "a"),  # beyond a float
        ("{[1, 2]: 3}", "yaml"),  # an unhashable key
        ("joints: [{type: revolute, a: 1}]\njoints: []", "joints"),  # a duplicate key
    ],
)
def test_valid_yaml_that_is_no_table_is_named(text, field):
    with pytest.raises(DHTableError) as exc:
        DHTable.from_dict(parse_yaml(text))
    assert exc.value.field == field and len(str(exc.value)) < 400


def test_yaml_12_floats_are_numbers():
    t = DHTable.from_dict(parse_yaml("joints: [{type: prismatic, d: 1.0e-3, limits: [0, 5e-1]}]"))
    assert t.joints[0].d == 1e-3 and t.joints[0].limits == (0.0, 0.5)


def test_non_utf8_files_are_named(tmp_path):
    body = Path(__file__).resolve().parents[2].joinpath("urdf", "planar2.urdf").read_text().split("?>", 1)[1]
    latin = tmp_path / "latin.urdf"
    latin.write_bytes(
        ('<?xml version="1.0" encoding="ISO-8859-1"?>' + body.replace("planar2", "planar\xe9", 1)).encode("latin-1")
    )
    assert Robot.from_urdf(latin).name == "planar\xe9"  # the declaration is honoured
    utf16 = tmp_path / "utf16.urdf"
    utf16.write_bytes(('<?xml version="1.0" encoding="UTF-16"?>' + body).encode("utf-16"))
    assert Robot.from_urdf(utf16).nq == 2
    undeclared = tmp_path / "undeclared.urdf"
    undeclared.write_bytes(body.replace("planar2", "planar\xe9", 1).encode("latin-1"))
    with pytest.raises(URDFError, match="not utf-8 text"):
        Robot.from_urdf(undeclared)
    dh = tmp_path / "latin.dh.yaml"
    dh.write_bytes("name: caf\xe9\njoints: [{type: revolute}]\n".encode("latin-1"))
    for call in (lambda: DHTable.load(dh), lambda: Robot.load(str(dh))):
        with pytest.raises(DHTableError) as exc:
            call()
        assert exc.value.field == "encoding"
    assert cli.main(["derive", str(dh), "--fk"]) == 2


def test_joint_counts_are_bounded_before_pinocchio():
    with pytest.raises(DHTableError, match="limit of 64"):
        DHTable.from_dict({"joints": [{"type": "revolute", "a": 0.1}] * 300})
    chain = "".join(
        f'<link name="l{i + 1}"/><joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        for i in range(2000)
    )
    with pytest.raises(URDFError, match="limits of 256 joints"):
        Robot.from_urdf(f'<robot name="r"><link name="l0"/>{chain}</robot>')


def test_sample_counts_are_bounded_before_allocating():
    traj = tr.quintic([0.0], [1.0], 2.0)
    with pytest.raises(SizeLimitError) as exc:
        traj.sample(1e-12)
    assert exc.value.argument == "dt"
    from manip import control, sim

    robot = Robot.load("planar2")
    with pytest.raises(SizeLimitError):
        sim.simulate(robot, control.PD(1.0, 1.0, np.zeros(2)), 1.0, 1e-12, np.zeros(2))


@pytest.mark.parametrize("fps", ["0", "nan", "-5", "1e9", "inf"])
def test_show_fps_is_bounded(fps, tmp_path, capsys):
    samples = tmp_path / "q.csv"
    samples.write_text("t,q1,q2\n0,0,0\n1,0.5,0.5\n")
    out = tmp_path / "page.html"
    assert cli.main(["show", "planar2", "--traj", str(samples), "--fps", fps, "--html", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--fps" in err and not out.exists()


def test_messages_do_not_repeat_unbounded_input():
    with pytest.raises(ManipError) as exc:
        DHTable.from_dict({"joints": [{"type": "revolute", "a": "x" * 100000}]})
    assert len(str(exc.value)) < 300


# ---------------------------------------------------------------- files and processes

ROOT = Path(__file__).resolve().parents[2]
TABLE = str(ROOT / "urdf" / "planar2.dh.yaml")


def test_only_regular_files_are_replaced(tmp_path, capsys):
    import os

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    folder = tmp_path / "folder"
    folder.mkdir()
    for target, what in (
        ("/dev/null", "character device"),
        (str(fifo), "FIFO"),
        (str(folder), "directory"),
        (str(tmp_path / "newdir") + "/", "names a folder"),
    ):
        assert cli.main(["dh2urdf", TABLE, "-o", target, "--force"]) == 2
        assert what in capsys.readouterr().err
    assert Path("/dev/null").is_char_device() and fifo.is_fifo() and folder.is_dir()
    assert not (tmp_path / "newdir").exists()
    assert cli.main(["dh2urdf", TABLE, "-o", str(tmp_path / ("x" * 300 + ".urdf"))]) == 2
    assert "longer than 255 bytes" in capsys.readouterr().err
    assert cli.main(["dh2urdf", TABLE, "-o", str(tmp_path / "no" / "such" / "a.urdf")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fifo", "folder"]  # nothing left behind


def test_demo_out_refuses_earlier_outputs_and_files(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").write_text("earlier")
    assert cli.main(["demo", "--quick", "--out", str(out)]) == 2
    assert "--force" in capsys.readouterr().err and (out / "summary.json").read_text() == "earlier"
    a_file = tmp_path / "file"
    a_file.write_text("x")
    for target in (a_file, a_file / "below"):
        assert cli.main(["demo", "--quick", "--out", str(target)]) == 2
        captured = capsys.readouterr()
        assert captured.err.count("\n") == 1 and captured.out == ""  # refused before the demo's first step
    assert a_file.read_text() == "x"


def _child(code: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )


def test_sigterm_during_a_write_leaves_no_temporary_file(tmp_path):
    import signal

    out = tmp_path / "planar2.urdf"
    child = _child(f"""
        import os, time
        os.replace = lambda a, b: (print("writing", flush=True), time.sleep(60))  # stop inside the write
        from manip import cli
        cli.main(["dh2urdf", {TABLE!r}, "-o", {str(out)!r}])
    """)
    assert child.stdout.readline().strip() == "writing"
    assert any(p.name.endswith(".tmp") for p in tmp_path.iterdir())
    child.send_signal(signal.SIGTERM)
    assert child.wait(timeout=20) == 128 + signal.SIGTERM
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("how", ["SIGTERM", "SIGHUP", "SIGKILL"])
def test_the_viewer_server_dies_with_its_parent(how):
    import signal

    psutil = pytest.importorskip("psutil")
    child = _child("""
        import time
        from manip import Robot
        from manip.viewer import Viewer
        viewer = Viewer(Robot.load("planar2"), verbose=False)
        print(viewer.server_pid, flush=True)
        time.sleep(60)
    """)
    server = psutil.Process(int(child.stdout.readline()))
    assert server.is_running()
    child.send_signal(getattr(signal, how))
    child.wait(timeout=20)
    gone, _ = psutil.wait_procs([server], timeout=10)
    assert gone, f"the MeshCat server outlived its parent after {how}"


def test_a_file_size_limit_is_a_named_write_error(tmp_path):
    out = tmp_path / "puma.urdf"
    child = _child(f"""
        import resource
        resource.setrlimit(resource.RLIMIT_FSIZE, (1000, 1000))
        from manip import cli
        raise SystemExit(cli.main(["dh2urdf", {str(ROOT / "urdf" / "puma560.dh.yaml")!r}, "-o", {str(out)!r}]))
    """)
    _, err = child.communicate(timeout=60)
    assert child.returncode == 2 and "File too large" in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- API arguments

ONE_JOINT = (
    '<robot name="one"><link name="a"/><link name="b"/><joint name="j" type="revolute"><parent link="a"/>'
    '<child link="b"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
    '<link name="c"/><joint name="t" type="fixed"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/></joint></robot>'
)


def _api_cases():
    from manip import control, ik, kinematics, sim

    r = Robot.load("puma560")
    T, q, z = r.fk(np.full(6, 0.3)), np.full(6, 0.3), np.zeros(6)
    line = np.array([z, q])
    return {
        "ik max_iter=0": (lambda: ik.solve(r, T, max_iter=0), "max_iter"),
        "ik tol='x'": (lambda: ik.solve(r, T, tol="x"), "tol"),
        "ik tol<0": (lambda: ik.solve(r, T, tol=-1e-9), "tol"),
        "ik rot_tol=nan": (lambda: ik.solve(r, T, rot_tol=float("nan")), "rot_tol"),
        "ik restarts<0": (lambda: ik.solve(r, T, restarts=-1), "restarts"),
        "batch max_iter=0": (lambda: ik.solve_batch(r, T[None], max_iter=0), "max_iter"),
        "quintic duration=1e-70": (lambda: tr.quintic([0.0], [1.0], 1e-70), "duration"),
        "cubic duration=1e-300": (lambda: tr.cubic([0.0], [1.0], 1e-300), "duration"),
        "derivative order 10": (lambda: tr.quintic([0.0], [1.0], 1.0).derivative(np.array([0.5]), 10), "order"),
        "derivative order -1": (lambda: tr.quintic([0.0], [1.0], 1.0).derivative(np.array([0.5]), -1), "order"),
        "controller shape": (lambda: sim.simulate(r, lambda t, q, v: np.zeros(3), 0.01, 1e-3, z), "controller"),
        "controller string": (lambda: sim.simulate(r, lambda t, q, v: "x", 0.01, 1e-3, z), "controller"),
        "controller not callable": (lambda: sim.simulate(r, 5, 0.01, 1e-3, z), "controller"),
        "runaway nan": (lambda: sim.simulate(r, None, 0.01, 1e-3, z, runaway=float("nan")), "runaway"),
        "q a string": (lambda: r.fk("abcdef"), "q"),
        "q complex": (lambda: r.fk(z + 1j), "q"),
        "v a column": (lambda: r.inverse_dynamics(z, z[:, None], z), "v"),
        "a a column": (lambda: r.inverse_dynamics(z, z, z[:, None]), "a"),
        "tau a scalar": (lambda: r.forward_dynamics(z, z, 1.0), "tau"),
        "tau 1e308": (lambda: r.forward_dynamics(z, z, np.full(6, 1e308)), "tau"),
        "PD kp='x'": (lambda: control.PD("x", 1.0, z), "kp"),
        "PID integral_limit=nan": (
            lambda: control.PID(1.0, 1.0, 1.0, z, 1e-3, integral_limit=float("nan")),
            "integral_limit",
        ),
        "resolved_rate damping=-1": (lambda: kinematics.resolved_rate(r, q, z, damping=-1), "damping"),
        "resolved_rate damping=nan": (lambda: kinematics.resolved_rate(r, q, z, damping=float("nan")), "damping"),
        "time_optimal gridpoints=-5": (lambda: tr.time_optimal(r, line, torque=True, gridpoints=-5), "gridpoints"),
        "random_q n=-1": (lambda: r.random_q(0, n=-1), "n"),
    }


@pytest.mark.parametrize("case", list(_api_cases()))
def test_bad_api_arguments_are_named(case):
    call, argument = _api_cases()[case]
    with pytest.raises(ManipError) as exc:
        call()
    assert isinstance(exc.value, (ValueError, TypeError))
    assert getattr(exc.value, "argument", None) == argument, exc.value


def test_the_toolbox_mask_and_a_one_joint_robot():
    from manip import ik

    puma = Robot.load("puma560")
    T = puma.fk(np.full(6, 0.3))
    res = ik.solve(puma, T, task=[1, 1, 1, 0, 0, 0])  # six 0/1 flags, as the Toolbox's mask
    assert res.success and np.abs(puma.fk(res.q)[:3, 3] - T[:3, 3]).max() < 1e-9
    one = Robot.from_urdf(ONE_JOINT, ee="c")
    target = one.fk([0.7])
    assert ik.solve(one, target, task="planar-position").success
    assert ik.solve_batch(one, np.array([target] * 30), task="planar-position").success.all()


def test_symbolic_unknown_bodies_is_an_option_error():
    from manip import symbolic as sy
    from manip.errors import OptionError

    with pytest.raises(OptionError):
        sy.mass_matrix({"joints": [{"type": "revolute", "a": "l1"}]}, bodies="bogus")


# ---------------------------------------------------------------- text, names, URDF physics and paths

PLANAR2 = (ROOT / "urdf" / "planar2.urdf").read_text()


@pytest.mark.parametrize(
    "d, row, field",
    [
        ({"joints": [{"type": "revolute", "alpha": 90}]}, 1, "alpha"),  # degrees in a file without units
        ({"joints": [{"type": "revolute", "limits": [-180, 180]}]}, 1, "limits"),
        ({"name": "arm--2", "joints": [{"type": "revolute"}]}, None, "name"),  # ends an XML comment
        ({"name": "../evil", "joints": [{"type": "revolute"}]}, None, "name"),  # a file name
        ({"joints": [{"type": "revolute", "name": "j\x01"}]}, 1, "name"),  # no control characters in XML
        ({"joints": [{"type": "revolute", "name": "x" * 200}]}, 1, "name"),
    ],
)
def test_the_degree_trap_and_unusable_names_are_refused_with_their_row(d, row, field):
    with pytest.raises(DHTableError) as exc:
        DHTable.from_dict(d)
    assert (exc.value.row, exc.value.field) == (row, field)


def test_radians_declared_keep_large_angles():
    t = DHTable.from_dict({"units": {"angle": "rad"}, "joints": [{"type": "revolute", "alpha": 7.0}]})
    assert t.joints[0].alpha == 7.0


@pytest.mark.parametrize(
    "old, new, names",
    [
        ('<mass value="1.0"/>', '<mass value="-2"/>', "mass"),
        ('<mass value="1.0"/>', '<mass value="nan"/>', "mass"),
        ('ixx="0.0"', 'ixx="-1"', "positive semi-definite"),
        ('<axis xyz="0.0 0.0 1.0"/>', '<axis xyz="0 0 0"/>', "axis"),
        ('lower="-3.141592653589793" upper="3.141592653589793"', 'lower="1" upper="-1"', "lower limit"),
    ],
)
def test_urdf_physics_is_checked_naming_the_link_or_joint(old, new, names):
    assert old in PLANAR2, old
    with pytest.raises(URDFError, match=names):
        Robot.from_urdf(PLANAR2.replace(old, new, 1))


def test_meshes_outside_the_urdf_folder_are_not_read(tmp_path):
    from manip.collision import Scene
    from manip.viewer import Viewer

    secret = tmp_path / "secret"
    secret.mkdir()
    (secret / "x.stl").write_text(
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
        "endloop\nendfacet\nendsolid t\n"
    )
    robot_dir = tmp_path / "robot"
    robot_dir.mkdir()
    for ref in ("../secret/x.stl", str(secret / "x.stl")):
        urdf = PLANAR2.replace('<cylinder radius="0.05" length="1.0"/>', f'<mesh filename="{ref}"/>')
        (robot_dir / "arm.urdf").write_text(urdf)
        robot = Robot.from_urdf(robot_dir / "arm.urdf")
        with pytest.raises(URDFError, match="not a file inside the URDF's folder"):
            Viewer(robot, verbose=False)
        with pytest.raises(URDFError, match="not a file inside the URDF's folder"):
            Scene(robot)


# ---------------------------------------------------------------- precision edges


@pytest.mark.parametrize("gap", [0.0, 1e-12, 1e-10, 5e-10, 2e-9, 1e-6])
def test_axis_angle_round_trip_near_pi(gap):
    from manip import spatial

    k = np.array([-0.48, 0.6, 0.64])
    k /= np.linalg.norm(k)
    R = spatial.axis_angle(k, np.pi - gap)
    k2, t2 = spatial.to_axis_angle(R)
    assert 0.0 <= t2 <= np.pi
    assert np.abs(spatial.axis_angle(k2, t2) - R).max() < 1e-14


@pytest.mark.parametrize("seq", ["ZYX", "ZYZ", "xyz", "zyz", "XYZ", "zxz"])
@pytest.mark.parametrize("eps", [0.0, 1e-12, 1e-10, 5e-10])
def test_rot_to_euler_reproduces_r_in_the_degenerate_band(seq, eps):
    import warnings

    from manip import spatial

    proper = seq.lower()[0] == seq.lower()[2]
    R = spatial.euler_to_rot(seq, [0.3, (eps if proper else np.pi / 2 - eps), -0.7])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", spatial.GimbalLockWarning)
        a = spatial.rot_to_euler(R, seq)
    assert np.abs(spatial.euler_to_rot(seq, a) - R).max() < 1e-14
    assert -np.pi <= a[0] < np.pi and -np.pi <= a[2] < np.pi


def test_outer_angles_wrap_to_one_interval():
    import warnings

    from manip import spatial

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", spatial.GimbalLockWarning)
        assert spatial.rot_to_euler(spatial.rotx(np.pi), "xyz")[0] == -np.pi
        assert spatial.rot_to_euler(spatial.rotz(np.pi), "ZYZ")[2] == -np.pi  # the degenerate branch too


# ---------------------------------------------------------------- robots that should work


def test_continuous_joints_extract_to_a_dh_table(capsys):
    assert cli.main(["urdf2dh", "kinova"]) == 0
    out = capsys.readouterr().out
    err = float(out.split("largest error ")[1].split()[0])
    assert err < 1e-9 and "kinova: 6 joints, standard" in out


def test_fk_takes_the_arm_joints_or_none(capsys):
    panda = Robot.load("panda")
    assert cli.main(["fk", "panda", "--deg", "0", "0", "0", "-90", "0", "90", "45"]) == 0
    out, err = capsys.readouterr()
    q = panda.neutral()
    q[:7] = np.radians([0, 0, 0, -90, 0, 90, 45])
    # + 0.0: the CLI prints no -0.0 (issue 27), numpy's round keeps the sign of the y = -1e-17 here
    assert str((np.round(panda.fk(q)[:3, 3], 4) + 0.0).tolist()) in out and "panda_finger_joint1" in err
    assert cli.main(["fk", "panda"]) == 0
    assert str((np.round(panda.fk(panda.neutral())[:3, 3], 4) + 0.0).tolist()) in capsys.readouterr().out
    assert cli.main(["fk", "panda", "1", "2"]) == 2
    assert "or 7 for the chain" in capsys.readouterr().err


def test_analytic_takes_a_robot_and_bundled_names_and_version(tmp_path, capsys):
    from manip import ik

    puma = Robot.load("puma560")
    assert len(ik.analytic(puma, puma.fk(puma.table.configurations["qn"]))) == 8
    with pytest.raises(ManipError, match="use ik.solve"):
        ik.analytic(Robot.load("ur5"), np.eye(4))
    assert cli.main(["dh2urdf", "puma560", "-o", str(tmp_path / "p.urdf")]) == 0
    assert (tmp_path / "p.urdf").read_text() == (ROOT / "urdf" / "puma560.urdf").read_text()
    capsys.readouterr()
    with pytest.raises(SystemExit) as exc:
        cli.main(["--version"])
    assert exc.value.code == 0
    import manip

    assert capsys.readouterr().out.strip() == f"manip {manip.__version__}"


@pytest.mark.parametrize("name", ["kinova", "tiago"])
def test_ik_on_continuous_joints_and_on_the_chain_alone(name):
    """Kinova's arm has continuous joints; Tiago's wheels are continuous but not in the arm's chain."""
    from manip import ik

    robot = Robot.load(name)
    Q = robot.random_q(np.random.default_rng(2), 20)
    Ts = np.array([robot.fk(q) for q in Q])
    res = ik.solve(robot, Ts[0], q0=Q[1])
    assert res.success and res.q.shape == (robot.nq,) and np.abs(robot.fk(res.q) - Ts[0]).max() < 1e-8
    batch = ik.solve_batch(robot, Ts)
    assert batch.success.mean() >= 0.95
    for q, T in zip(batch.q[batch.success], Ts[batch.success]):
        assert np.abs(robot.fk(q) - T).max() < 1e-8


def test_a_duplicate_key_in_a_row_names_the_row():
    with pytest.raises(DHTableError) as exc:
        parse_yaml("joints:\n  - {type: revolute, a: 1}\n  - type: revolute\n    a: 1\n    a: 2\n")
    assert (exc.value.row, exc.value.field) == (2, "a")


# ---------------------------------------------------------------- symbolic tables


@pytest.mark.parametrize(
    "change, field",
    [
        ({"a": "9**9**9**9"}, "a"),
        ({"a": "2**99999999"}, "a"),
        ({"a": "l1 l2"}, "a"),
        ({"a": "1/0"}, "a"),
        ({"a": "__import__('os').system('true')"}, "a"),
        ({"a": "x" * 300}, "a"),
        ({"a": float("nan")}, "a"),
        ({"mass": 1, "com": 5}, "com"),
        ({"colour": "red"}, "colour"),
        ({"mass": -1}, "mass"),
    ],
)
def test_symbolic_tables_are_checked_by_the_one_validator(change, field):
    from manip import symbolic as sy

    d = {"joints": [{"type": "revolute", "a": "l1", **change}, {"type": "revolute", "a": "l2"}]}
    with pytest.raises(DHTableError) as exc:
        within(120, lambda: sy.fk(d))  # refused before any derivation: a hang guard, not a timing
    assert exc.value.field == field and len(str(exc.value)) < 300


@pytest.mark.parametrize("units, field", [("deg", "units"), ({"length": "furlong"}, "units.length")])
def test_symbolic_units_are_checked(units, field):
    from manip import symbolic as sy

    with pytest.raises(DHTableError) as exc:
        sy.fk({"units": units, "joints": [{"type": "revolute", "a": "l1"}]})
    assert exc.value.field == field


def test_symbolic_expressions_keep_their_meaning():
    import sympy

    from manip.symbolic.table import parse_expr

    l1, l2 = sympy.symbols("l1 l2", real=True)
    assert parse_expr("sin(l1)*2 + pi/2 - l2^2", 1, "a") == 2 * sympy.sin(l1) + sympy.pi / 2 - l2**2
    assert parse_expr("-(l1 + 0.5) / 2", 1, "a") == -(l1 + sympy.Float(0.5)) / 2
    assert parse_expr("l1**-2", 1, "a") == l1**-2


def test_read_only_folder_and_one_joint_demo(tmp_path, monkeypatch, capsys):
    """A folder refusing the write (root ignores permission bits, so the refusal is simulated) is one
    named error; the demo runs on a one-joint URDF without collision geometry (its planning step skipped)."""
    import errno
    import tempfile

    def refuse(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied")

    with monkeypatch.context() as m:
        m.setattr(tempfile, "mkstemp", refuse)
        assert cli.main(["dh2urdf", TABLE, "-o", str(tmp_path / "x.urdf")]) == 2
        assert "Permission denied" in capsys.readouterr().err
    one = tmp_path / "one.urdf"
    one.write_text(
        ONE_JOINT.replace(
            '<link name="b"/>',
            '<link name="b"><inertial><mass value="1"/><inertia ixx="0.01" '
            'iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>',
        )
    )
    assert cli.main(["demo", "--quick", "--robot", str(one), "--out", str(tmp_path / "out")]) == 0
    assert "skipped: the robot has no collision geometry" in capsys.readouterr().out


def test_an_empty_scene_file_has_no_obstacles(tmp_path):
    from manip.collision import load_scene

    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    assert len(load_scene(Robot.load("planar2"), empty).obstacles) == 0


def test_a_reachability_map_bomb_is_refused_before_its_arrays_are_read(tmp_path):
    """A small .npz whose reachability array unpacks to 1.25 GB (above MAX_MAP_BYTES): refused from
    the archive's directory, under the 2 GiB limit, instead of filling the memory."""
    import zipfile

    path = tmp_path / "bomb.npz"
    n = 5 * 2**30 // 4 // 8  # 1.25 GiB of float64 zeros
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as z:
        with z.open("reachability.npy", "w", force_zip64=True) as f:
            np.lib.format.write_array_header_2_0(f, {"descr": "<f8", "fortran_order": False, "shape": (n,)})
            chunk = bytes(64 << 20)
            for _ in range(n * 8 // len(chunk)):
                f.write(chunk)
    assert path.stat().st_size < 8 << 20
    out = _limited(
        f"""
        from manip.errors import FileError
        from manip.workspace import ReachabilityMap
        try:
            ReachabilityMap.load({str(path)!r})
        except FileError as exc:
            print("refused:", exc)
    """,
        timeout=120,
    )
    assert "refused:" in out and "above the limit" in out
