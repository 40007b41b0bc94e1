"""One validator per kind of object argument (issue 27): seeds, scenes, clients, task masks and result
objects, refused with a ManipError naming the argument wherever the public API takes one.

The functions are found by introspection of the public API (every ``__all__`` of manip's public
packages, their classes' public methods and constructors), by parameter name (``seed``, ``rng``,
``scene``, ``client``, ``mask``) or annotation (a ``...Result`` parameter): a new public function taking
one fails :func:`test_every_function_taking_a_kind_has_a_call_here` until it is given a call below, and
then :func:`test_hostile_values_are_refused_naming_the_argument` sweeps it. Dataclasses that only record
a field (IKResult, MonteCarloResult, ReachabilityMap, IKOptions...) are values, not takers, and are left out.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
import warnings

import numpy as np
import pytest

import manip
from manip import Robot, distributed, identify, ik, sim, urdf, workspace
from manip.collision import Scene, save_scene, sphere_model
from manip.control import max_inertia
from manip.errors import ManipError
from manip.planning import cartesian, dense_check, plan
from manip.spatial import transform
from manip.trajectory import quintic
from manip.viewer import Viewer

KINDS = {"seed": "seed", "rng": "seed", "scene": "scene", "client": "client", "mask": "mask"}

HOSTILE = {
    "seed": ["x", float("nan"), -1, 1.5, True, [1, 2], np.float64(3.0)],
    "scene": ["not a scene", 1, object(), "OTHER"],  # OTHER: a Scene of another Robot object
    "client": ["", "bogus", 3, "tcp://", "tcp://host", "tcp://h:0", "tcp://h:99999", "http://h:1", b"tcp://h:1"],
    "mask": [["x"], [1.5, 2.0], [0] * 6, [7], "bogus", [1, 1], [[0, 1]]],
    "result": ["result", None, 3, object()],
}
REQUIRED_SCENE = {
    "planning.plan",
    "planning.cartesian",
    "planning.dense_check",
    "collision.save_scene",
    "sim.Contact",
    "viewer.Viewer.show_scene",
    "viewer.Viewer.highlight",
}


def _public_callables():
    """(name, callable) of the public API: each public package's ``__all__``, classes' public methods."""
    modules = ["manip"] + [
        f"manip.{m.name}" for m in pkgutil.iter_modules(manip.__path__) if not m.name.startswith("_")
    ]
    seen = set()
    for modname in modules:
        mod = importlib.import_module(modname)
        short = modname.removeprefix("manip").lstrip(".")
        for name in getattr(mod, "__all__", ()):
            obj = getattr(mod, name)
            if not callable(obj):
                continue
            prefix = f"{short}.{name}" if short else name
            if inspect.isclass(obj):
                if dataclasses.is_dataclass(obj):
                    continue  # a value: its constructor records fields
                if obj.__init__ is not object.__init__:
                    yield prefix, obj, seen
                for attr, member in vars(obj).items():
                    if not attr.startswith("_") and callable(member):
                        yield f"{prefix}.{attr}", getattr(obj, attr), seen
            else:
                yield prefix, obj, seen


def discovered() -> set[tuple[str, str, str]]:
    """{(function, parameter, kind)} over the public API."""
    out = set()
    for name, fn, _ in _public_callables():
        try:
            params = inspect.signature(fn).parameters.values()
        except (TypeError, ValueError):
            continue
        for p in params:
            kind = KINDS.get(p.name)
            if kind is None and "Result" in str(p.annotation) and p.name != "return":
                kind = "result"
            if kind is not None:
                out.add((name, p.name, kind))
    # the same function exported twice (robot.Robot and Robot) is one taker
    return {(f.removeprefix("robot."), p, k) for f, p, k in out}


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    puma = Robot.load("puma560")
    other = Robot.load("puma560")
    scene = Scene(puma)
    scene.add_box("box", [0.1, 0.1, 0.1], transform(p=[0.0, 0.0, 2.0]))
    T = puma.fk(puma.home())
    viewer = object.__new__(Viewer)  # no server (10 s to start): the checks come before any drawing
    viewer.robot = puma
    traj = quintic(puma.home(), puma.home() + 0.1, 1.0)
    tmp = tmp_path_factory.mktemp("kinds")
    return dict(robot=puma, scene=scene, other=Scene(other), T=T, viewer=viewer, traj=traj, tmp=tmp)


def _calls(w) -> dict[str, object]:
    """function -> f(**hostile keyword): a call that is valid but for the hostile keyword."""
    r, s, T, q = w["robot"], w["scene"], w["T"], w["robot"].home()
    return {
        "Robot.random_q": lambda **kw: r.random_q(**kw),
        "collision.Scene": lambda **kw: Scene(r, **kw),
        "collision.sphere_model": lambda **kw: sphere_model(**kw, cache=False),
        "collision.save_scene": lambda **kw: save_scene(**kw, path=w["tmp"] / "scene.yaml", force=True),
        "control.max_inertia": lambda **kw: max_inertia(r, 5, **kw),
        "distributed.chunk_seed": lambda **kw: distributed.chunk_seed(k=1, **kw),
        "distributed.seeded_chunks": lambda **kw: distributed.seeded_chunks(4, 2, **kw),
        "distributed.connect": lambda **kw: distributed.connect(**kw).__enter__(),
        "distributed.run": lambda **kw: distributed.run(len, [[1]], **kw),
        "distributed.check_client": lambda **kw: distributed.check_client(**kw),
        "identify.base_parameters": lambda **kw: identify.base_parameters(r, **kw),
        "identify.excitation": lambda **kw: identify.excitation(r, iterations=0, **kw),
        "ik.choose": lambda **kw: ik.choose([q], q, **kw),
        "ik.solve": lambda **kw: ik.solve(r, T, **kw),
        "ik.solve_batch": lambda **kw: ik.solve_batch(r, [T], progress=False, **kw),
        "ik.verify": lambda **kw: ik.verify(r, q, T, **kw),
        "planning.plan": lambda **kw: plan(r, **{"scene": s, "start": q, "goal": q, **kw}),
        "planning.cartesian": lambda **kw: cartesian(
            r, **{"scene": s, "start": q, "waypoints": T, "retime": False, **kw}
        ),
        "planning.dense_check": lambda **kw: dense_check(
            r, **{"scene": s, "traj": w["traj"], "resolution": 0.02, **kw}
        ),
        "sim.Contact": lambda **kw: sim.Contact(**kw),
        "sim.ForceSensor": lambda **kw: sim.ForceSensor(**kw),
        "sim.energy": lambda **kw: sim.energy(r, **kw),
        "sim.monte_carlo": lambda **kw: sim.monte_carlo(r, lambda m: None, 2, 0.01, 0.001, q, **kw),
        "urdf.check_round_trip": lambda **kw: urdf.check_round_trip(r.table, n=2, **kw),
        "viewer.Viewer.show_scene": lambda **kw: w["viewer"].show_scene(**kw),
        "viewer.Viewer.highlight": lambda **kw: w["viewer"].highlight(q=q, **kw),
        "viewer.Viewer.play": lambda **kw: w["viewer"].play(**kw),
        "workspace.bounds": lambda **kw: workspace.bounds(r, 10, **kw),
        "workspace.radial_range": lambda **kw: workspace.radial_range(r, 10, **kw),
        "workspace.reachability_map": lambda **kw: workspace.reachability_map(r, 0.5, progress=False, **kw),
        "workspace.sample": lambda **kw: workspace.sample(r, 10, **kw),
    }


def test_every_function_taking_a_kind_has_a_call_here(world):
    calls = _calls(world)
    missing = sorted(f for f, _, _ in discovered() if f not in calls)
    assert not missing, f"public functions taking a seed/scene/client/mask/result with no call in this test: {missing}"
    kinds = {k for _, _, k in discovered()}
    assert kinds == {"seed", "scene", "client", "mask", "result"}  # the discovery finds every kind


def test_hostile_values_are_refused_naming_the_argument(world):
    calls, failures, swept = _calls(world), [], 0
    for function, param, kind in sorted(discovered()):
        values = list(HOSTILE[kind])
        if kind == "scene" and function in REQUIRED_SCENE:
            values.append(None)
        for value in values:
            value = world["other"] if isinstance(value, str) and value == "OTHER" else value
            if value is world["other"] and function in (
                "viewer.Viewer.show_scene",
                "sim.Contact",
                "ik.choose",
                "collision.sphere_model",
                "collision.save_scene",
            ):
                continue  # drawing or touching another robot's obstacles is allowed; choose and sphere_model take no robot
            swept += 1
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # mask= is deprecated
                    calls[function](**{param: value})
            except ManipError as e:
                if getattr(e, "argument", None) != param and param not in str(e):
                    failures.append(f"{function}({param}={value!r}): names {getattr(e, 'argument', None)}: {e}")
            except Exception as e:  # noqa: BLE001 - the point: anything but a ManipError is a failure
                failures.append(f"{function}({param}={value!r}): {type(e).__name__}: {e}")
            else:
                failures.append(f"{function}({param}={value!r}): accepted")
    assert swept > 150 and not failures, "\n".join(failures)


def test_valid_values_of_each_kind_are_accepted(world):
    r, s = world["robot"], world["scene"]
    rng = np.random.default_rng(3)
    assert r.random_q(rng).shape == (6,) and r.random_q(None).shape == (6,) and r.random_q(np.int64(4)).shape == (6,)
    assert ik.solve(r, world["T"], seed=None, scene=None).success
    assert ik.solve(r, world["T"], seed=np.random.default_rng(1), scene=s).success
    assert distributed.check_client(None) is None and distributed.check_client("local") == "local"
    for address in ("tcp://127.0.0.1:8786", "tcp://scheduler.example:1", "tcp://[::1]:8786"):
        assert distributed.check_client(address) == address
    assert Scene(r, seed=7).spec().seed == 7


def test_an_address_without_a_scheduler_is_refused_naming_it_in_seconds():
    from tests.support.limited import limited

    out = limited(
        """
        from manip import Robot, ik
        from manip.errors import ArgumentError
        r = Robot.load("planar2")
        try:
            ik.solve_batch(r, [r.fk(r.home())], task="planar-position", client="tcp://127.0.0.1:1", progress=False)
        except ArgumentError as e:
            print(e)
        """,
        timeout=25,  # Dask's own connect timeout was 30 s; ours is CONNECT_TIMEOUT = 5 s
    )
    assert "ik.solve_batch: client = 'tcp://127.0.0.1:1': expected a Dask scheduler answering within 5 s" in out
