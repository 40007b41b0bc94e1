"""Finite input whose result overflows is named, never returned as inf or NaN (issue 26, "silent
infinities"): every dynamics output of a Robot, the DH table's gravity, and the gain designers of
manip.control. Each case is checked on its own (a result is finite, or the ShapeError names the
argument that overflows it)."""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import warnings

import numpy as np
import pytest

from manip import Robot, control
from manip.dh import DHTable
from manip.errors import ArgumentError, DHTableError, ShapeError
from tests.support.guard import within

ROBOTS = ["puma560", "stanford", "cartesian", "scara", "panda"]  # revolute, prismatic, friction, tree

CALLS = {  # name: (call, its arguments)
    "mass_matrix": (lambda r, q: r.mass_matrix(q), "q"),
    "gravity": (lambda r, q: r.gravity(q), "q"),
    "coriolis": (lambda r, q, v: r.coriolis(q, v), "qv"),
    "nonlinear_effects": (lambda r, q, v: r.nonlinear_effects(q, v), "qv"),
    "inverse_dynamics": (lambda r, q, v, a: r.inverse_dynamics(q, v, a), "qva"),
    "inverse_dynamics, no friction": (lambda r, q, v, a: r.inverse_dynamics(q, v, a, friction=False), "qva"),
    "forward_dynamics": (lambda r, q, v, tau: r.forward_dynamics(q, v, tau), ("q", "v", "tau")),
    "kinetic_energy": (lambda r, q, v: r.kinetic_energy(q, v), "qv"),
    "potential_energy": (lambda r, q: r.potential_energy(q), "q"),
    "friction": (lambda r, v: r.friction(v), "v"),
}


@pytest.mark.filterwarnings("ignore:overflow encountered")  # numpy's, on the way to the named error
@pytest.mark.parametrize("name", ROBOTS)
def test_every_dynamics_output_names_the_argument_that_overflows_it(name):
    """One argument made huge (1e150-1e308, all entries or one, either sign), the others moderate:
    the result is finite or a ShapeError names exactly that argument."""
    robot = Robot.load(name)
    rng = np.random.default_rng(26)
    named = 0
    for (label, (call, args)), which, trial in itertools.product(CALLS.items(), range(3), range(12)):
        if which >= len(args):
            continue
        values = []
        for i, arg in enumerate(args):
            x = robot.random_q(rng) if arg == "q" else rng.uniform(-1, 1, robot.nv)
            if i == which:
                big = 10.0 ** rng.uniform(150, 308)
                if trial % 2:
                    x[:] = big * rng.choice([-1.0, 1.0], x.size)
                else:
                    x[rng.integers(x.size)] = big * rng.choice([-1.0, 1.0])
            values.append(x)
        try:
            out = call(robot, *values)
        except ShapeError as e:
            assert e.argument == args[which], (label, e)
            assert "finite" in str(e) and "overflow" in str(e), str(e)
            named += 1
            continue
        assert np.isfinite(out).all(), (label, args[which], out)
    assert named > 20


def test_the_issue_cases():
    puma = Robot.load("puma560")
    q = np.zeros(6)
    with pytest.raises(ShapeError) as info:
        puma.kinetic_energy(q, np.full(6, 1e160))  # was nan
    assert info.value.argument == "v" and "kinetic energy" in str(info.value)
    with pytest.raises(ShapeError) as info:
        puma.inverse_dynamics(q, np.full(6, 1e160), q)  # named ``a`` before: v overflows it
    assert info.value.argument == "v"
    stanford = Robot.load("stanford")  # joint 3 prismatic: M and the energies grow with d3^2
    big = stanford.neutral()
    big[2] = 1e200
    for call in (stanford.mass_matrix, stanford.potential_energy, lambda q: stanford.kinetic_energy(q, np.ones(6))):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            try:
                out = call(big)
            except ShapeError as e:
                assert e.argument == "q"
                continue
        assert np.isfinite(out).all()
    with pytest.raises(ShapeError) as info:
        stanford.mass_matrix(big)
    assert info.value.argument == "q"
    rng = np.random.default_rng(0)
    named = 0
    for _ in range(50):  # J^T F with |F| up to 1.8e308: finite, or the wrench is named
        F = np.full(6, rng.choice([-1.0, 1.0]) * rng.uniform(1e307, 1.79e308))
        try:
            assert np.isfinite(puma.inverse_dynamics(puma.random_q(rng), q, q, wrench=F)).all()
        except ShapeError as e:
            assert e.argument == "wrench"
            named += 1
    assert named > 0


def test_friction_validates_its_input():
    puma = Robot.load("puma560")
    with pytest.raises(ShapeError) as info:
        puma.friction([np.nan] * 6)  # returned nan before
    assert info.value.argument == "v"
    with pytest.raises(ShapeError):
        puma.friction(np.full(6, 1e308))


@pytest.mark.parametrize(
    "gravity", [(0, 0, -1e308), (0, 0, 1e7), (8e5, 8e5, 0), (1e308, 1e308, 1e308), (-1.0000001e6, 0, 0)]
)
def test_a_gravity_that_overflows_the_torques_is_refused_by_name(gravity, tmp_path):
    table = Robot.load("puma560").table
    with pytest.raises(DHTableError) as info:
        dataclasses.replace(table, gravity=gravity)
    assert info.value.field == "gravity"
    path = tmp_path / "g.yaml"
    path.write_text(f"joints:\n  - {{type: revolute, a: 1}}\ngravity: {list(gravity)}\n")
    with pytest.raises(DHTableError) as info:
        DHTable.load(path)
    assert info.value.field == "gravity"


def test_a_large_but_bounded_gravity_gives_finite_results():
    table = dataclasses.replace(Robot.load("puma560").table, gravity=(0.0, 0.0, -1e6))
    robot = Robot.from_dh(table)
    q = robot.neutral()
    assert np.isfinite(robot.gravity(q)).all() and math.isfinite(robot.potential_energy(q))
    assert robot.gravity(q) == pytest.approx(Robot.load("puma560").gravity(q) * 1e6 / 9.81, rel=1e-9, abs=1e-6)


def _designs(rng):
    """(label, call) of every gain designer at log-uniform extreme inputs."""

    def lu(lo=-300, hi=300):
        return float(10.0 ** rng.uniform(lo, hi))

    P = functools.partial
    for _ in range(60):
        m, z, w, ts, k, dt = lu(), lu(), lu(), lu(), lu(), lu()
        yield "pd_gains wn", P(control.pd_gains, m, zeta=z, wn=w)
        yield "pd_gains ts", P(control.pd_gains, [m, 1.0], zeta=z, settling_time=ts)
        yield "force_gains", P(control.force_gains, m, k, wn=w, zeta=z)
        yield "force_gains ts", P(control.force_gains, m, k, settling_time=ts, zeta=z, dt=dt)
        yield "force_loop_radius", P(control.force_loop_radius, m, k, lu(0, 300), lu(0, 300), dt)
    for _ in range(12):
        z, w = lu(-20, 20), lu()
        yield "second_order", P(control.second_order, z, w)
        yield "pd_gains exact", P(control.pd_gains, 1.0, zeta=z, settling_time=lu(-5, 5), exact=True)
        yield "step_response", P(control.step_response, z, w, np.linspace(0, lu(-300, 300), 5))


def _numbers(x):
    if dataclasses.is_dataclass(x):
        return [v for f in dataclasses.fields(x) for v in _numbers(getattr(x, f.name))]
    if isinstance(x, tuple):
        return [v for e in x for v in _numbers(e)]
    return [] if x is None else np.ravel(x).tolist()


def test_gain_designers_name_an_overflow():
    """pd_gains(zeta=1e-300) gave inf gains; every designer's result is now finite or refused with the
    inputs named (a ShapeError for an overflow, an ArgumentError for a design outside its range)."""
    assert control.pd_gains(1.0, wn=10.0) == (100.0, 20.0)
    with pytest.raises(ShapeError) as info:
        control.pd_gains(1.0, zeta=1e-300, settling_time=1.0)
    assert "zeta" in info.value.argument and "kp" in str(info.value)
    rng = np.random.default_rng(26)
    counts = {"finite": 0, "named": 0}

    def run():
        for label, call in _designs(rng):
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # ResonanceWarning, ControlRateWarning
                    out = call()
            except (ShapeError, ArgumentError) as e:
                assert e.argument, (label, e)
                counts["named"] += 1
                continue
            assert all(math.isfinite(v) for v in _numbers(out)), (label, out)
            counts["finite"] += 1

    within(300, run)
    assert counts["finite"] > 20 and counts["named"] > 20, counts


def test_second_order_over_the_whole_damping_range():
    """Heavy damping raised IndexError (zeta >= 5) and light damping gave a rise time of 1e295 s
    (zeta = 1e-300): the figures against the closed forms of both limits."""
    for zeta in (5.0, 20.0, 1e3, 1e200):  # the slow pole -1 / (2 zeta): ts -> 2 zeta ln(1 / band)
        r = control.second_order(zeta, 1.0)
        assert r.settling_time == pytest.approx(2 * zeta * math.log(50.0), rel=0.05 if zeta < 100 else 1e-3)
        assert r.rise_time == pytest.approx(2 * zeta * math.log(9.0), rel=0.05 if zeta < 100 else 1e-3)
    for zeta in (1e-5, 1e-13, 1e-300):  # y -> 1 - cos(t): rise from 10% to 90% in acos(0.1) - acos(0.9)
        r = control.second_order(zeta, 1.0)
        assert r.rise_time == pytest.approx(math.acos(0.1) - math.acos(0.9), rel=1e-4)
        assert r.settling_time == pytest.approx(math.log(50.0) / zeta, rel=1e-4)
    with pytest.raises(ShapeError):
        control.second_order(1.0, 1e-310)  # a settling time of 5.8e310 s
