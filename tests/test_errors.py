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
        (lambda r: ik.analytic(object(), np.eye(4)), errors.ArgumentTypeError, {"argument": "table", "func": "ik.analytic"}),
        (lambda r: Robot.load("no_such_robot_anywhere"), errors.ArgumentError, {"argument": "name_or_path"}),
        (lambda r: manip._util.io.check_target(str(ROOT / "errors.py"), force=False), errors.FileError, {}),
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
        manip._util.io.check_target(str(target), force=False)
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
FAR = spatial.transform(p=[3.0, 0.0, 0.0])  # beyond planar2's reach (it does not matter: refused before)


@pytest.fixture(scope="module")
def scene(planar):
    return collision.Scene(planar, samples=0)


def _cases():
    """(id, func, argument, class, call(robot, scene)): the table the policy is walked over."""
    tr, ctl = trajectory, control
    return [
        # trajectory
        ("quintic T nan", "trajectory.quintic", "T", SHAPE, lambda r, s: tr.quintic([0.0], [1.0], NAN)),
        ("quintic q1 shape", "trajectory.quintic", "q1", SHAPE, lambda r, s: tr.quintic([0.0, 0.0], [1.0], 1.0)),
        ("quintic T negative", "trajectory.quintic", "T", RANGE, lambda r, s: tr.quintic([0.0], [1.0], -1.0)),
        ("quintic T large", "trajectory.quintic", "T", RANGE, lambda r, s: tr.quintic([0.0], [1.0], 1e7)),
        ("cubic v0 nan", "trajectory.cubic", "v0", SHAPE, lambda r, s: tr.cubic([0.0], [1.0], 1.0, v0=NAN)),
        ("sample dt nan", "trajectory.Trajectory.sample", "dt", SHAPE, lambda r, s: tr.linear([0.0], [1.0], 1.0).sample(NAN)),
        ("sample dt negative", "trajectory.Trajectory.sample", "dt", RANGE,
         lambda r, s: tr.linear([0.0], [1.0], 1.0).sample(-0.1)),
        ("sample dt tiny", "trajectory.Trajectory.sample", "dt", RANGE,
         lambda r, s: tr.linear([0.0], [1.0], 1.0).sample(1e-12)),
        ("traj t shape", "trajectory.Trajectory.__call__", "t", SHAPE, lambda r, s: tr.linear([0.0], [1.0], 1.0)(np.zeros((2, 2)))),
        ("lspb v_max small", "trajectory.lspb", "v_max", RANGE, lambda r, s: tr.lspb([0.0], [1.0], 1.0, v_max=0.5)),
        ("cartesian_line n negative", "trajectory.cartesian_line", "n", RANGE,
         lambda r, s: tr.cartesian_line(r, r.fk(Z2), r.fk(Z2 + 0.1), 1.0, n=-1)),
        ("time_optimal gridpoints large", "trajectory.time_optimal", "gridpoints", RANGE,
         lambda r, s: tr.time_optimal(r, np.array([Z2, Z2 + 0.1]), acc=1.0, gridpoints=10**9)),
        ("time_optimal acc negative", "trajectory.time_optimal", "acc", RANGE,
         lambda r, s: tr.time_optimal(r, np.array([Z2, Z2 + 0.1]), acc=-1.0)),
        # control
        ("pd_gains zeta nan", "control.pd_gains", "zeta", SHAPE, lambda r, s: ctl.pd_gains(1.0, zeta=NAN, wn=2.0)),
        ("pd_gains zeta negative", "control.pd_gains", "zeta", RANGE, lambda r, s: ctl.pd_gains(1.0, zeta=-1.0, wn=2.0)),
        ("pd_gains wn negative", "control.pd_gains", "wn", RANGE, lambda r, s: ctl.pd_gains(1.0, wn=-2.0)),
        ("pd_gains mass negative", "control.pd_gains", "mass", RANGE, lambda r, s: ctl.pd_gains(-1.0, wn=2.0)),
        ("pd_gains mass shape", "control.pd_gains", "mass", SHAPE, lambda r, s: ctl.pd_gains(np.ones((2, 2)), wn=2.0)),
        ("second_order wn negative", "control.second_order", "wn", RANGE, lambda r, s: ctl.second_order(1.0, -1.0)),
        ("PD kp negative", "control.PD", "kp", RANGE, lambda r, s: ctl.PD(-1.0, 1.0, Z2)),
        ("PD kp nan", "control.PD", "kp", SHAPE, lambda r, s: ctl.PD(NAN, 1.0, Z2)),
        ("PD kd shape", "control.PD", "kd", SHAPE, lambda r, s: ctl.PD(1.0, np.ones(3), Z2)),
        ("PD kd negative entry", "control.PD", "kd", RANGE, lambda r, s: ctl.PD(1.0, [1.0, -1.0], Z2)),
        ("PID dt negative", "control.PID", "dt", RANGE, lambda r, s: ctl.PID(1.0, 1.0, 1.0, Z2, -1e-3)),
        ("PID dt nan", "control.PID", "dt", SHAPE, lambda r, s: ctl.PID(1.0, 1.0, 1.0, Z2, NAN)),
        ("closed_loop_rate kp negative", "control.closed_loop_rate", "kp", RANGE,
         lambda r, s: ctl.closed_loop_rate(r, [-1.0, 1.0], [1.0, 1.0], Z2)),
        # sim
        ("simulate duration nan", "sim.simulate", "duration", SHAPE, lambda r, s: sim.simulate(r, None, NAN, 1e-3, Z2)),
        ("simulate duration negative", "sim.simulate", "duration", RANGE,
         lambda r, s: sim.simulate(r, None, -1.0, 1e-3, Z2)),
        ("simulate dt negative", "sim.simulate", "dt", RANGE, lambda r, s: sim.simulate(r, None, 1.0, -1e-3, Z2)),
        ("simulate dt tiny", "sim.simulate", "dt", RANGE, lambda r, s: sim.simulate(r, None, 1.0, 1e-12, Z2)),
        ("simulate q0 shape", "sim.simulate", "q0", SHAPE, lambda r, s: sim.simulate(r, None, 0.01, 1e-3, np.zeros(3))),
        ("simulate runaway negative", "sim.simulate", "runaway", RANGE,
         lambda r, s: sim.simulate(r, None, 0.01, 1e-3, Z2, runaway=-1.0)),
        ("monte_carlo n negative", "sim.monte_carlo", "n", RANGE,
         lambda r, s: sim.monte_carlo(r, lambda m: None, -1, 0.01, 1e-3, Z2)),
        ("monte_carlo payload negative", "sim.monte_carlo", "payload", RANGE,
         lambda r, s: sim.monte_carlo(r, lambda m: None, 2, 0.01, 1e-3, Z2, payload=-1.0)),
        # ik
        ("solve tol nan", "ik.solve", "tol", SHAPE, lambda r, s: ik.solve(r, r.fk(Z2), tol=NAN)),
        ("solve tol negative", "ik.solve", "tol", RANGE, lambda r, s: ik.solve(r, r.fk(Z2), tol=-1e-9)),
        ("solve max_iter large", "ik.solve", "max_iter", RANGE, lambda r, s: ik.solve(r, r.fk(Z2), max_iter=10**9)),
        ("solve T shape", "ik.solve", "T", SHAPE, lambda r, s: ik.solve(r, np.eye(3))),
        ("solve_batch restarts negative", "ik.solve_batch", "restarts", RANGE,
         lambda r, s: ik.solve_batch(r, r.fk(Z2)[None], restarts=-1)),
        ("two_link l1 negative", "ik.two_link", "l1", RANGE, lambda r, s: ik.two_link(-1.0, 1.0, 1.0, 1.0)),
        ("two_link x nan", "ik.two_link", "x", SHAPE, lambda r, s: ik.two_link(1.0, 1.0, NAN, 1.0)),
        # kinematics (and the Robot beneath it)
        ("manipulability J nan", "kinematics.manipulability", "J", SHAPE,
         lambda r, s: kinematics.manipulability(np.full((2, 2), NAN))),
        ("resolved_rate damping negative", "kinematics.resolved_rate", "damping", RANGE,
         lambda r, s: kinematics.resolved_rate(r, Z2, np.zeros(6), damping=-1.0)),
        ("resolved_rate threshold nan", "kinematics.resolved_rate", "threshold", SHAPE,
         lambda r, s: kinematics.resolved_rate(r, Z2, np.zeros(6), threshold=NAN)),
        ("resolved_rate twist shape", "kinematics.resolved_rate", "twist", SHAPE,
         lambda r, s: kinematics.resolved_rate(r, Z2, np.zeros(5))),
        ("fk q shape", "Robot.fk", "q", SHAPE, lambda r, s: r.fk(np.zeros(3))),
        ("fk q nan", "Robot.fk", "q", SHAPE, lambda r, s: r.fk([NAN, 0.0])),
        ("random_q n negative", "Robot.random_q", "n", RANGE, lambda r, s: r.random_q(0, n=-1)),
        ("random_q n large", "Robot.random_q", "n", RANGE, lambda r, s: r.random_q(0, n=10**12)),
        # collision
        ("Scene margin negative", "collision.Scene", "margin", RANGE, lambda r, s: collision.Scene(r, margin=-1.0)),
        ("Scene resolution nan", "collision.Scene", "resolution", SHAPE, lambda r, s: collision.Scene(r, resolution=NAN)),
        ("Scene samples large", "collision.Scene", "samples", RANGE, lambda r, s: collision.Scene(r, samples=10**9)),
        ("path_free resolution negative", "collision.Scene.path_free", "resolution", RANGE,
         lambda r, s: s.path_free(Z2, Z2 + 1.0, resolution=-0.1)),
        ("path_free resolution nan", "collision.Scene.path_free", "resolution", SHAPE,
         lambda r, s: s.path_free(Z2, Z2 + 1.0, resolution=NAN)),
        ("path_free resolution tiny", "collision.Scene.path_free", "resolution", RANGE,
         lambda r, s: s.path_free(Z2, Z2 + 1.0, resolution=1e-12)),
        ("path_free q1 shape", "collision.Scene.path_free", "q1", SHAPE, lambda r, s: s.path_free(Z2, np.zeros(3))),
        ("in_collision q nan", "collision.Scene.in_collision", "q", SHAPE, lambda r, s: s.in_collision([NAN, 0.0])),
        # planning
        ("plan resolution negative", "planning.plan", "resolution", RANGE,
         lambda r, s: planning.plan(r, s, Z2, Z2 + 0.1, resolution=-1.0)),
        ("plan resolution nan", "planning.plan", "resolution", SHAPE,
         lambda r, s: planning.plan(r, s, Z2, Z2 + 0.1, resolution=NAN)),
        ("plan time_limit large", "planning.plan", "time_limit", RANGE,
         lambda r, s: planning.plan(r, s, Z2, Z2 + 0.1, time_limit=1e9)),
        ("plan start shape", "planning.plan", "start", SHAPE, lambda r, s: planning.plan(r, s, np.zeros(3), Z2)),
        # workspace
        ("map resolution negative", "workspace.reachability_map", "resolution", RANGE,
         lambda r, s: workspace.reachability_map(r, resolution=-0.1)),
        ("map resolution nan", "workspace.reachability_map", "resolution", SHAPE,
         lambda r, s: workspace.reachability_map(r, resolution=NAN)),
        ("map resolution tiny", "workspace.reachability_map", "resolution", RANGE,
         lambda r, s: workspace.reachability_map(r, resolution=1e-6)),
        ("map chunk_targets negative", "workspace.reachability_map", "chunk_targets", RANGE,
         lambda r, s: workspace.reachability_map(r, resolution=0.5, chunk_targets=-1)),
        ("map bounds shape", "workspace.reachability_map", "bounds", SHAPE,
         lambda r, s: workspace.reachability_map(r, resolution=0.5, bounds=np.zeros(3))),
        ("sample n negative", "workspace.sample", "n", RANGE, lambda r, s: workspace.sample(r, -1)),
        # spatial
        ("rotz theta nan", "spatial.rotz", "theta", SHAPE, lambda r, s: spatial.rotz(NAN)),
        ("rotz theta shape", "spatial.rotz", "theta", SHAPE, lambda r, s: spatial.rotz([1.0, 2.0])),
        ("axis_angle k zero", "spatial.axis_angle", "k", RANGE, lambda r, s: spatial.axis_angle([0.0, 0.0, 0.0], 1.0)),
        ("axis_angle k shape", "spatial.axis_angle", "k", SHAPE, lambda r, s: spatial.axis_angle([1.0, 0.0], 1.0)),
        ("transform p shape", "spatial.transform", "p", SHAPE, lambda r, s: spatial.transform(p=[1.0, 2.0])),
        ("quat_to_rot zero", "spatial.quat_to_rot", "q_wxyz", RANGE, lambda r, s: spatial.quat_to_rot(np.zeros(4))),
        ("apply points nan", "spatial.apply", "points", SHAPE, lambda r, s: spatial.apply(POSE, [1.0, NAN, 0.0])),
    ]


CASES = {case[0]: case[1:] for case in _cases()}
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
    """The table above touches each package named in the policy with NaN (or a non-number), a wrong
    shape and an out-of-range value, so that the test cannot pass by leaving one out."""
    seen = {}
    for func, _argument, cls, _call in CASES.values():
        package = func.split(".")[0] if func[0].islower() else "robot"
        seen.setdefault(package, set()).add(cls)
    for package in ("trajectory", "control", "sim", "ik", "kinematics", "collision", "planning", "workspace", "spatial"):
        assert seen.get(package) == {SHAPE, RANGE}, package


def test_the_checks_split_shape_from_range():
    from manip._util import checks

    for bad in (NAN, "1", math.inf, [1.0], True):
        with pytest.raises(errors.ShapeError):
            checks.positive(bad, "x")
    for bad in (0.0, -1.0, -math.inf):
        with pytest.raises(errors.ArgumentError) as info:
            checks.positive(bad, "x", allow_inf=bad == -math.inf)
        assert not isinstance(info.value, errors.ShapeError) and info.value.value == bad
    assert checks.positive(0.0, "x", allow_zero=True) == 0.0 and checks.positive(math.inf, "x", allow_inf=True) == math.inf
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
    for err in (errors.ShapeError("q", "shape (2,)", "shape (3,)", [1, 2, 3]), errors.ArgumentError(argument="n", value=-1, expected="n > 0"),
                errors.SizeLimitError("dt", 1e-12, "expected at most 5 samples"), errors.OptionError("rule", "x", ["a"]),
                errors.ArgumentTypeError("controller", "a callable", "int", 5), errors.FrameNotFound("f", ["a"]),
                errors.DHTableError(1, "a", "x"), errors.FileError("nope", path="/x")):  # fmt: skip
        back = pickle.loads(pickle.dumps(err))
        assert type(back) is type(err) and str(back) == str(err) and vars(back) == vars(err)


def test_the_cli_prints_the_policys_message_on_one_line(capsys):
    from manip import cli

    assert cli.main(["fk", "planar2", "0.1", "0.2", "0.3"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("manip fk: error: ")
