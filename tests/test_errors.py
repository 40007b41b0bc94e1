"""The error classes (DESIGN: errors): every one lives in manip.errors, is also the builtin
exception a Python user would catch (ValueError, TypeError, KeyError, OSError, ImportError,
RuntimeError), and carries the offending input as attributes set by its constructor."""

from __future__ import annotations

import ast
import inspect
import math
import pickle
import re
from pathlib import Path

import numpy as np
import pytest

import manip
from manip import collision, control, errors, ik, kinematics, planning, sim, spatial, trajectory, workspace
from manip._util import io as util_io
from manip.robot import Robot

ROOT = Path(manip.__file__).resolve().parent
BUILTINS = (ValueError, TypeError, KeyError, OSError, ImportError, RuntimeError)


def test_every_error_class_is_also_a_builtin_exception_and_exported():
    classes = [c for _, c in inspect.getmembers(errors, inspect.isclass) if issubclass(c, errors.ManipError)]
    assert len(classes) >= 20
    for c in classes:
        if c is not errors.ManipError:
            assert issubclass(c, BUILTINS), c
            assert c.__name__ in errors.__all__, c


def test_no_module_defines_its_own_exception_or_raises_the_bare_base_class():
    for path in ROOT.rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ClassDef) and path.name != "errors.py":
                bases = {ast.unparse(b) for b in node.bases}
                assert not bases & {"Exception", "ValueError", "ManipError", "UserWarning"}, (path, node.name)
            if isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call):
                assert ast.unparse(node.exc.func) != "ManipError", f"{path}:{node.lineno}: give the class that fits"


@pytest.fixture(scope="module")
def planar():
    return Robot.load("planar2")


@pytest.mark.parametrize(
    "call, cls, attrs",
    [
        (lambda r: control.pd_gains(np.ones(2), zeta=-1.0, wn=2.0), errors.ArgumentError, {"argument": "zeta"}),
        (lambda r: trajectory.via_points(np.zeros((2, 2)), [0.0, 0.0]), errors.ArgumentError, {"argument": "t"}),
        (
            lambda r: sim.simulate(r, lambda t, q, v: np.zeros(2), -1.0, 0.01, np.zeros(2)),
            errors.ArgumentError,
            {"argument": "duration"},
        ),
        (lambda r: ik.closed.two_link(1.0, -1.0, 1.0, 1.0), errors.ArgumentError, {"argument": "l2"}),
        (
            lambda r: ik.analytic(object(), np.eye(4)),
            errors.ArgumentTypeError,
            {"argument": "table", "func": "ik.analytic"},
        ),
        (lambda r: Robot.load("no_such_robot_anywhere"), errors.ArgumentError, {"argument": "name_or_path"}),
        (lambda r: util_io.check_target(str(ROOT / "kinematics.py"), force=False), errors.FileError, {}),
    ],
)
def test_bad_arguments_raise_the_builtin_a_user_catches(planar, call, cls, attrs):
    with pytest.raises(cls) as info:
        call(planar)
    err = info.value
    assert isinstance(err, errors.ManipError)
    assert isinstance(err, (ValueError, TypeError, OSError))
    for name, value in attrs.items():
        assert getattr(err, name) == value


def test_bad_argument_errors_all_name_the_argument_and_its_value():
    from manip import spatial

    cases = [
        (lambda: spatial.rotz([1.0, 2.0]), errors.ShapeError, "theta"),
        (lambda: spatial.rot_to_euler(np.eye(3), "xyq"), errors.AngleSetError, "seq"),
        (lambda: spatial.rot_to_euler(2 * np.eye(3), "xyz"), errors.NotARotation, "R"),
        (lambda: control.pd_gains(np.ones(2), zeta=-1.0, wn=2.0), errors.ArgumentError, "zeta"),
        (lambda: manip.DHJoint("revolute", a="x"), errors.DHTableError, "a"),
    ]
    for call, cls, argument in cases:
        with pytest.raises(cls) as info:
            call()
        assert isinstance(info.value, ValueError)
        assert info.value.argument == argument and hasattr(info.value, "value")


def test_a_file_error_names_its_path(tmp_path):
    target = tmp_path / "exists.urdf"
    target.write_text("x")
    with pytest.raises(OSError) as info:
        util_io.check_target(str(target), force=False)
    assert isinstance(info.value, errors.FileError) and "--force" in str(info.value)


# ---------------------------------------------------------------- the policy, walked over the public API
#
# For each numeric (or array) argument of a public call: NaN and the wrong shape are ShapeErrors; a
# negative and a too-large value are ArgumentErrors (SizeLimitError and OptionError are kinds of it);
# every one names the argument, keeps its value, and reads "func: argument = value: expected ...",
# with func the public function called.

NAN = float("nan")
Z2 = np.zeros(2)
SHAPE, RANGE = errors.ShapeError, errors.ArgumentError
POSE = np.eye(4)


def PUMA():
    return Robot.load("puma560")  # built once (the robot cache): a 6-DOF arm, whose map has orientations


@pytest.fixture(scope="module")
def scene(planar):
    return collision.Scene(planar, samples=0)


def _cases():
    """(func, argument, kind, call(robot, scene)): the table the policy is walked over. The kind says
    what is wrong and so the class: NaN or a wrong shape, a ShapeError; a value that is negative, too
    large, too small or zero, an ArgumentError."""
    tr, ctl = trajectory, control
    return [
        # trajectory
        ("trajectory.quintic", "duration", "nan", lambda r, s: tr.quintic([0.0], [1.0], NAN)),
        ("trajectory.quintic", "goal", "shape", lambda r, s: tr.quintic([0.0, 0.0], [1.0], 1.0)),
        ("trajectory.quintic", "duration", "negative", lambda r, s: tr.quintic([0.0], [1.0], -1.0)),
        ("trajectory.quintic", "duration", "large", lambda r, s: tr.quintic([0.0], [1.0], 1e7)),
        ("trajectory.cubic", "v0", "nan", lambda r, s: tr.cubic([0.0], [1.0], 1.0, v0=NAN)),
        ("trajectory.Trajectory.sample", "dt", "nan", lambda r, s: tr.linear([0.0], [1.0], 1.0).sample(NAN)),
        ("trajectory.Trajectory.sample", "dt", "negative", lambda r, s: tr.linear([0.0], [1.0], 1.0).sample(-0.1)),
        ("trajectory.Trajectory.sample", "dt", "small", lambda r, s: tr.linear([0.0], [1.0], 1.0).sample(1e-12)),
        ("trajectory.Trajectory.__call__", "t", "shape", lambda r, s: tr.linear([0.0], [1.0], 1.0)(np.zeros((2, 2)))),
        ("trajectory.lspb", "v_max", "small", lambda r, s: tr.lspb([0.0], [1.0], 1.0, v_max=0.5)),
        (
            "trajectory.cartesian_line",
            "n",
            "negative",
            lambda r, s: tr.cartesian_line(r, r.fk(Z2), r.fk(Z2 + 0.1), 1.0, n=-1),
        ),
        (
            "trajectory.time_optimal",
            "gridpoints",
            "large",
            lambda r, s: tr.time_optimal(r, np.array([Z2, Z2 + 0.1]), acc=1.0, gridpoints=10**9),
        ),
        (
            "trajectory.time_optimal",
            "acc",
            "negative",
            lambda r, s: tr.time_optimal(r, np.array([Z2, Z2 + 0.1]), acc=-1.0),
        ),
        # control
        ("control.pd_gains", "zeta", "nan", lambda r, s: ctl.pd_gains(1.0, zeta=NAN, wn=2.0)),
        ("control.pd_gains", "zeta", "negative", lambda r, s: ctl.pd_gains(1.0, zeta=-1.0, wn=2.0)),
        ("control.pd_gains", "wn", "negative", lambda r, s: ctl.pd_gains(1.0, wn=-2.0)),
        ("control.pd_gains", "mass", "negative", lambda r, s: ctl.pd_gains(-1.0, wn=2.0)),
        ("control.pd_gains", "mass", "shape", lambda r, s: ctl.pd_gains(np.ones((2, 2)), wn=2.0)),
        ("control.second_order", "wn", "negative", lambda r, s: ctl.second_order(1.0, -1.0)),
        ("control.PD", "kp", "negative", lambda r, s: ctl.PD(-1.0, 1.0, Z2)),
        ("control.PD", "kp", "nan", lambda r, s: ctl.PD(NAN, 1.0, Z2)),
        ("control.PD", "kd", "shape", lambda r, s: ctl.PD(1.0, np.ones(3), Z2)),
        ("control.PD", "kd", "negative", lambda r, s: ctl.PD(1.0, [1.0, -1.0], Z2)),
        ("control.PID", "dt", "negative", lambda r, s: ctl.PID(1.0, 1.0, 1.0, Z2, -1e-3)),
        ("control.PID", "dt", "nan", lambda r, s: ctl.PID(1.0, 1.0, 1.0, Z2, NAN)),
        (
            "control.closed_loop_rate",
            "kp",
            "negative",
            lambda r, s: ctl.closed_loop_rate(r, [-1.0, 1.0], [1.0, 1.0], Z2),
        ),
        # sim
        ("sim.simulate", "duration", "nan", lambda r, s: sim.simulate(r, None, NAN, 1e-3, Z2)),
        ("sim.simulate", "duration", "negative", lambda r, s: sim.simulate(r, None, -1.0, 1e-3, Z2)),
        ("sim.simulate", "dt", "negative", lambda r, s: sim.simulate(r, None, 1.0, -1e-3, Z2)),
        ("sim.simulate", "dt", "small", lambda r, s: sim.simulate(r, None, 1.0, 1e-12, Z2)),
        ("sim.simulate", "q0", "shape", lambda r, s: sim.simulate(r, None, 0.01, 1e-3, np.zeros(3))),
        ("sim.simulate", "runaway", "negative", lambda r, s: sim.simulate(r, None, 0.01, 1e-3, Z2, runaway=-1.0)),
        ("sim.monte_carlo", "n", "negative", lambda r, s: sim.monte_carlo(r, lambda m: None, -1, 0.01, 1e-3, Z2)),
        (
            "sim.monte_carlo",
            "payload",
            "negative",
            lambda r, s: sim.monte_carlo(r, lambda m: None, 2, 0.01, 1e-3, Z2, payload=-1.0),
        ),
        ("sim.monte_carlo", "n", "large", lambda r, s: sim.monte_carlo(r, lambda m: None, 10**9, 0.01, 1e-3, Z2)),
        # ik
        ("ik.solve", "tol", "nan", lambda r, s: ik.solve(r, r.fk(Z2), tol=NAN)),
        ("ik.solve", "tol", "negative", lambda r, s: ik.solve(r, r.fk(Z2), tol=-1e-9)),
        ("ik.solve", "max_iter", "large", lambda r, s: ik.solve(r, r.fk(Z2), max_iter=10**9)),
        ("ik.solve", "T", "shape", lambda r, s: ik.solve(r, np.eye(3))),
        ("ik.solve_batch", "restarts", "negative", lambda r, s: ik.solve_batch(r, r.fk(Z2)[None], restarts=-1)),
        ("ik.two_link", "l1", "negative", lambda r, s: ik.two_link(-1.0, 1.0, 1.0, 1.0)),
        ("ik.two_link", "x", "nan", lambda r, s: ik.two_link(1.0, 1.0, NAN, 1.0)),
        # kinematics (and the Robot beneath it)
        ("kinematics.manipulability", "J", "nan", lambda r, s: kinematics.manipulability(np.full((2, 2), NAN))),
        (
            "kinematics.resolved_rate",
            "damping",
            "negative",
            lambda r, s: kinematics.resolved_rate(r, Z2, np.zeros(6), damping=-1.0),
        ),
        (
            "kinematics.resolved_rate",
            "threshold",
            "nan",
            lambda r, s: kinematics.resolved_rate(r, Z2, np.zeros(6), threshold=NAN),
        ),
        ("kinematics.resolved_rate", "twist", "shape", lambda r, s: kinematics.resolved_rate(r, Z2, np.zeros(5))),
        ("Robot.fk", "q", "shape", lambda r, s: r.fk(np.zeros(3))),
        ("Robot.fk", "q", "nan", lambda r, s: r.fk([NAN, 0.0])),
        ("Robot.random_q", "n", "negative", lambda r, s: r.random_q(0, n=-1)),
        ("Robot.random_q", "n", "large", lambda r, s: r.random_q(0, n=10**12)),
        # collision
        ("collision.Scene", "margin", "negative", lambda r, s: collision.Scene(r, margin=-1.0)),
        ("collision.Scene", "resolution", "nan", lambda r, s: collision.Scene(r, resolution=NAN)),
        ("collision.Scene", "samples", "large", lambda r, s: collision.Scene(r, samples=10**9)),
        (
            "collision.Scene.path_free",
            "resolution",
            "negative",
            lambda r, s: s.path_free(Z2, Z2 + 1.0, resolution=-0.1),
        ),
        ("collision.Scene.path_free", "resolution", "nan", lambda r, s: s.path_free(Z2, Z2 + 1.0, resolution=NAN)),
        ("collision.Scene.path_free", "resolution", "small", lambda r, s: s.path_free(Z2, Z2 + 1.0, resolution=1e-12)),
        ("collision.Scene.path_free", "goal", "shape", lambda r, s: s.path_free(Z2, np.zeros(3))),
        ("collision.Scene.in_collision", "q", "nan", lambda r, s: s.in_collision([NAN, 0.0])),
        # planning
        ("planning.plan", "resolution", "negative", lambda r, s: planning.plan(r, s, Z2, Z2 + 0.1, resolution=-1.0)),
        ("planning.plan", "resolution", "nan", lambda r, s: planning.plan(r, s, Z2, Z2 + 0.1, resolution=NAN)),
        ("planning.plan", "time_limit", "large", lambda r, s: planning.plan(r, s, Z2, Z2 + 0.1, time_limit=1e9)),
        ("planning.plan", "start", "shape", lambda r, s: planning.plan(r, s, np.zeros(3), Z2)),
        # workspace
        (
            "workspace.reachability_map",
            "resolution",
            "negative",
            lambda r, s: workspace.reachability_map(r, resolution=-0.1),
        ),
        ("workspace.reachability_map", "resolution", "nan", lambda r, s: workspace.reachability_map(r, resolution=NAN)),
        (
            "workspace.reachability_map",
            "resolution",
            "large",
            lambda r, s: workspace.reachability_map(r, resolution=1e-6),
        ),
        (
            "workspace.reachability_map",
            "chunk_targets",
            "negative",
            lambda r, s: workspace.reachability_map(r, resolution=0.5, chunk_targets=-1),
        ),
        (
            "workspace.reachability_map",
            "bounds",
            "shape",
            lambda r, s: workspace.reachability_map(r, resolution=0.5, bounds=np.zeros(3)),
        ),
        (
            "workspace.reachability_map",
            "orientations",
            "large",
            lambda r, s: workspace.reachability_map(PUMA(), 0.2, 10**9),
        ),
        ("workspace.sample", "n", "negative", lambda r, s: workspace.sample(r, -1)),
        # spatial
        ("spatial.rotz", "theta", "nan", lambda r, s: spatial.rotz(NAN)),
        ("spatial.rotz", "theta", "shape", lambda r, s: spatial.rotz([1.0, 2.0])),
        ("spatial.axis_angle", "k", "zero", lambda r, s: spatial.axis_angle([0.0, 0.0, 0.0], 1.0)),
        ("spatial.axis_angle", "k", "shape", lambda r, s: spatial.axis_angle([1.0, 0.0], 1.0)),
        ("spatial.transform", "p", "shape", lambda r, s: spatial.transform(p=[1.0, 2.0])),
        ("spatial.quat_to_rot", "q_wxyz", "zero", lambda r, s: spatial.quat_to_rot(np.zeros(4))),
        ("spatial.apply", "points", "nan", lambda r, s: spatial.apply(POSE, [1.0, NAN, 0.0])),
    ]


KIND = {"nan": SHAPE, "shape": SHAPE, "negative": RANGE, "large": RANGE, "small": RANGE, "zero": RANGE}
CASES = {f"{func} {argument} {kind}": (func, argument, KIND[kind], call) for func, argument, kind, call in _cases()}
FORMAT = re.compile(r"^(?P<func>[\w.]+): (?P<argument>\w+) = (?P<value>.+?): expected (?P<expected>.+)$")


@pytest.mark.parametrize("case", list(CASES))
def test_the_error_policy_holds_over_the_public_api(planar, scene, case):
    func, argument, cls, call = CASES[case]
    with pytest.raises(errors.ManipError) as info:
        call(planar, scene)
    err = info.value
    assert type(err) is cls or (cls is RANGE and isinstance(err, RANGE)), f"{type(err).__name__}: {err}"
    assert isinstance(err, ValueError)
    assert (err.argument, err.func) == (argument, func), str(err)
    assert hasattr(err, "value")
    text = str(err)
    match = FORMAT.match(text)
    assert match, text
    assert (match["func"], match["argument"]) == (func, argument), text
    assert len(text) < 300 and "\n" not in text


def test_the_walk_covers_every_package_and_each_kind():
    """The table above gives each package named in the policy a NaN, a wrong shape and a value out of
    range (negative, too large, too small or zero), and holds each kind somewhere, so that the test
    cannot pass by leaving one out."""
    seen: dict[str, set] = {}
    for func, _argument, kind, _call in _cases():
        seen.setdefault(func.split(".")[0] if func[0].islower() else "robot", set()).add(kind)
    for package in POLICY_PACKAGES:
        assert {"nan", "shape"} <= seen[package] and seen[package] & {"negative", "large", "small", "zero"}, package
    assert set().union(*seen.values()) == set(KIND)


POLICY_PACKAGES = ("trajectory", "control", "sim", "ik", "kinematics", "collision", "planning", "workspace", "spatial")


def test_the_checks_split_shape_from_range():
    from manip._util import checks

    for bad in (NAN, "1", math.inf, [1.0], True):
        with pytest.raises(errors.ShapeError):
            checks.positive(bad, "x")
    for bad in (0.0, -1.0, -math.inf):
        with pytest.raises(errors.ArgumentError) as info:
            checks.positive(bad, "x", allow_inf=bad == -math.inf)
        assert not isinstance(info.value, errors.ShapeError) and info.value.value == bad
    assert (
        checks.positive(0.0, "x", allow_zero=True) == 0.0 and checks.positive(math.inf, "x", allow_inf=True) == math.inf
    )
    for bad in (1.5, "2", True, None):
        with pytest.raises(errors.ShapeError):
            checks.integer(bad, "n", 0, 10)
    for bad in (-1, 11, 10**100):
        with pytest.raises(errors.ArgumentError):
            checks.integer(bad, "n", 0, 10)
    assert checks.integer(np.int64(3), "n", 0, 10) == 3 and checks.integer(10**30, "n", 1) == 10**30


def test_messages_show_a_bounded_value_and_the_function_called():
    huge = [0.0] * 1_000_000 + [NAN]
    with pytest.raises(errors.ShapeError) as info:
        spatial.apply(POSE, huge)
    text = str(info.value)
    assert text.startswith("spatial.apply: points = [0.0, 0.0,") and len(text) < 200
    assert errors.show(np.zeros((1000, 1000))) == "<array of shape (1000, 1000)>"
    assert errors.show(np.float64(-1.0)) == "-1.0" and errors.show(np.array([1.0, NAN])) == "[1.0, nan]"
    assert len(errors.show("x" * 10**6)) <= 80 and len(errors.show(10**5000)) < 40

    class Unprintable:
        def __repr__(self):
            raise RuntimeError("no")

    assert errors.show(Unprintable()).startswith("<Unprintable")
    # outside any public function (here, a private helper called directly): no function, the same format
    from manip._util import checks

    with pytest.raises(errors.ArgumentError) as info:
        checks.positive(-1, "x")
    assert info.value.func is None and str(info.value) == "x = -1.0: expected a finite number > 0"


def test_the_function_is_the_one_called_not_a_callback_that_fails_inside_it(planar):
    """A user's controller that calls Robot.fk badly, inside sim.simulate: the error names Robot.fk."""

    def controller(t, q, v):
        planar.fk(np.zeros(5))

    with pytest.raises(errors.ShapeError) as info:
        sim.simulate(planar, controller, 0.01, 1e-3, Z2)
    assert info.value.func == "Robot.fk"


def test_errors_survive_pickling_with_their_attributes():
    """A Dask worker's error reaches the client whole."""
    made = [
        errors.ShapeError("q", "shape (2,)", "shape (3,)", [1, 2, 3]),
        errors.ArgumentError(argument="n", value=-1, expected="n > 0"),
        errors.SizeLimitError("dt", 1e-12, "expected at most 5 samples"),
        errors.OptionError("rule", "x", ["a"]),
        errors.ArgumentTypeError("controller", "a callable", "int", 5),
        errors.FrameNotFound("f", ["a"]),
        errors.DHTableError(1, "a", "x"),
        errors.FileError("nope", path="/x"),
    ]
    for err in made:
        back = pickle.loads(pickle.dumps(err))
        assert type(back) is type(err) and str(back) == str(err) and vars(back) == vars(err)


def test_the_cli_prints_the_policys_message_on_one_line(capsys):
    from manip import cli

    assert cli.main(["fk", "planar2", "0.1", "0.2", "0.3"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("manip fk: error: ")
