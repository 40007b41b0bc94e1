"""The error classes (DESIGN: errors): every one lives in manip.errors, is also the builtin
exception a Python user would catch (ValueError, TypeError, KeyError, OSError, ImportError,
RuntimeError), and carries the offending input as attributes set by its constructor."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import numpy as np
import pytest

import manip
from manip import control, errors, ik, sim, trajectory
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
            {"argument": "duration, dt"},
        ),
        (lambda r: ik.closed.two_link(1.0, -1.0, 1.0, 1.0), errors.ArgumentError, {"argument": "l1, l2"}),
        (lambda r: ik.analytic(object(), np.eye(4)), errors.ArgumentTypeError, {"argument": "ik.analytic: table"}),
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
