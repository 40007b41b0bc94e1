"""Inertial-parameter identification (issue 30): the regressor against manip's inverse dynamics and
Pinocchio's RNEA, base parameters, the excitation's limits, and the Puma 560 identified from
simulated noisy torques (recovered within its standard deviations, validated on another trajectory,
written back as a DH file and a URDF and loaded again)."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from manip import identify
from manip.errors import ArgumentError, ShapeError
from manip.identify.base import random_states
from manip.robot import Robot

NOISE = 0.5  # N m: the measured torques' Gaussian noise (standard deviation), every joint


@pytest.fixture(scope="module")
def puma():
    return Robot.load("puma560")


@pytest.fixture(scope="module")
def panda():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # its finger joints' <mimic>
        return Robot.load("panda")


@pytest.fixture(scope="module")
def puma_base(puma):
    return identify.base_parameters(puma)


def _torques(robot, Q, V, A):
    return np.array([robot.inverse_dynamics(q, v, a) for q, v, a in zip(Q, V, A)])


@pytest.mark.parametrize("name", ["puma560", "panda", "stanford", "scara"])
def test_the_regressor_times_the_parameters_is_manips_inverse_dynamics(name, puma, panda):
    robot = {"puma560": puma, "panda": panda}.get(name) or Robot.load(name)
    Q, V, A = random_states(robot, 30, seed=3)
    Y = identify.regressor(robot, Q, V, A)
    tau = _torques(robot, Q, V, A)  # RNEA + rotor inertia + manip's friction model
    assert Y.shape == (30 * robot.nv, len(identify.names(robot)))
    assert np.abs(Y @ identify.parameters(robot) - tau.reshape(-1)).max() < 1e-9 * max(1.0, np.abs(tau).max())
    if name == "puma560":  # every Puma joint has motor data: friction and rotor inertia are columns
        assert robot.has_friction and identify.names(robot)[-4:] == ["j6.Ia", "j6.fv", "j6.fc", "j6.fo"]


def test_the_columns_follow_pinocchios_order_of_the_ten_parameters(puma):
    """Column k of link3's block is what Pinocchio's RNEA adds when link3's dynamic parameters (its only
    inertia) grow by e_k: the order m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz (Pinocchio's)."""
    names = identify.names(puma)
    assert names[20:30] == [f"link3.{x}" for x in ("m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")]
    Q, V, A = random_states(puma, 3, seed=1)
    p0 = np.array([1.0, 0, 0, 0, 1, 0, 1, 0, 0, 1])  # a unit body at the origin (rnea is linear in p)

    def rnea(p, q, v, a):
        model = pin.Model(puma.model)
        for j in range(1, model.njoints):
            model.inertias[j] = pin.Inertia.Zero()
        model.inertias[3] = pin.Inertia.FromDynamicParameters(p)
        model.armature = np.zeros(6)
        return pin.rnea(model, model.createData(), q, v, a)

    for q, v, a in zip(Q, V, A):
        Y = identify.regressor(puma, q, v, a)
        for k in range(10):
            tau = rnea(p0 + np.eye(10)[k], q, v, a) - rnea(p0, q, v, a)
            assert np.allclose(Y[:, 20 + k], tau, atol=1e-9)


def test_base_parameters_of_the_puma(puma, puma_base):
    base = puma_base
    # 36 rigid-body base parameters (the Puma's classic count), 18 friction terms and the rotor
    # inertias of joints 3-6 (those of joints 1 and 2 join link1.Izz's and link2.Izz's combinations)
    assert base.b == 58 and len(base.names) == 84
    assert identify.base_parameters(puma, motor=False).b == 36
    f = base.formulas()
    # joint 3 and beyond hang at a2 = 0.4318 m along link 2's x axis
    assert f[1] == "link2.mx + 0.4318 link3.m + 0.4318 link4.m + 0.4318 link5.m + 0.4318 link6.m"
    # joint 1's axis lies in link 2's x-y plane: link2.Ixx leads a combination of its own and link2.Iyy,
    # its column spanned by the earlier ones, joins link1.Izz's
    assert f[0].startswith("link1.Izz + link2.Iyy") and f[0].endswith("+ j1.Ia")
    assert {"link1.m", "link1.mx", "link2.m", "link2.mz"} <= set(base.unidentifiable)
    assert "not identifiable" in base.describe()
    # tau = Y_b K pi on states the QR never saw, for any pi
    Q, V, A = random_states(puma, 20, seed=11)
    Y = identify.regressor(puma, Q, V, A)
    pi = np.random.default_rng(0).standard_normal(84)
    assert np.abs(base.regressor(Y) @ base.of(pi) - Y @ pi).max() < 1e-9 * np.abs(Y @ pi).max()


def test_the_excitation_stays_within_the_limits_and_lowers_the_condition_number(puma, puma_base):
    exc = identify.excitation(puma, iterations=2, base=puma_base, period=8.0, harmonics=3)
    assert exc.condition < exc.history[0]
    t = np.linspace(0, exc.period, 4001)
    q, v, a = exc(t)
    assert (q >= exc.lower - 1e-12).all() and (q <= exc.upper + 1e-12).all()
    assert (np.abs(v) <= exc.velocity + 1e-12).all() and (np.abs(a) <= exc.acceleration + 1e-12).all()
    assert (exc.lower >= puma.lower).all() and (exc.upper <= puma.upper).all()
    assert np.allclose(exc.velocity, puma.velocity_limit)
    # periodic: the end meets the start (position, velocity, acceleration)
    end = exc(np.array([exc.period]))
    assert all(np.allclose(x[0], y[0]) for x, y in zip(end, (q, v, a)))
    # a trajectory that leaves the joint limits: a named error
    import dataclasses

    big = dataclasses.replace(exc, A=exc.A * 3, B=exc.B * 3)
    with pytest.raises(ArgumentError) as info:
        big.check()
    assert info.value.argument == "excitation" and "limit" in str(info.value)


@pytest.fixture(scope="module")
def identified(puma, puma_base):
    """The Puma driven along an optimised excitation (two periods) by computed torque in manip's
    simulator (RK4, dt = 10 ms; the notes' law with the exact model and friction fed forward), its
    states and accelerations as the simulator records them, its applied torques with NOISE added;
    the prior is a wrong model (every mass 30 % heavier)."""
    import dataclasses

    from manip import sim

    exc = identify.excitation(puma, iterations=3, base=puma_base)
    kp, kd = 100.0, 20.0

    def computed_torque(t, q, v):
        (qd,), (vd,), (ad,) = exc(np.array([t]))
        M, h = puma.mass_matrix(q), puma.nonlinear_effects(q, v)
        return M @ (ad + kd * (vd - v) + kp * (qd - q)) + h + puma.friction(vd)

    start = exc(np.array([0.0]))
    run = sim.simulate(puma, computed_torque, 2 * exc.period, 0.01, start[0][0], start[1][0])
    assert np.abs(run.q - exc(run.t)[0]).max() < 0.01  # it tracks the excitation
    tau = run.tau + NOISE * np.random.default_rng(7).standard_normal(run.tau.shape)
    table = puma.table
    heavy = [dataclasses.replace(j, mass=j.mass * 1.3) if j.mass else j for j in table.joints]
    prior = Robot.from_dh(dataclasses.replace(table, joints=tuple(heavy)))
    samples = identify.samples(prior, run.q, run.v, run.a, tau)
    return prior, samples


@pytest.mark.parametrize("weighted", [False, True])
def test_the_puma_is_identified_within_its_standard_deviations(puma, puma_base, identified, weighted):
    prior, samples = identified
    est = identify.estimate(prior, samples, weighted=weighted, base=puma_base)
    truth = puma_base.of(identify.parameters(puma))
    z = (est.beta - truth) / est.std
    assert np.abs(z).max() < 3.5, np.abs(z).max()  # 58 parameters: ~3 sigma
    assert 0.5 < np.sqrt(np.mean(z**2)) < 1.5  # the standard deviations are the errors' size
    assert np.allclose(est.sigma, NOISE, rtol=0.1) and np.allclose(est.rms, NOISE, rtol=0.1)
    # a different validation trajectory: predicted torques agree with the truth to the noise level
    other = identify.excitation(puma, iterations=0, base=puma_base, period=7.0, harmonics=5, seed=42)
    _, Q, V, A = other.sample(0.05)
    error = est.predict(Q, V, A) - _torques(puma, Q, V, A)
    assert (np.sqrt(np.mean(error**2, axis=0)) < NOISE).all()


def test_the_consistent_estimate_is_physical_and_written_back(puma, puma_base, identified, tmp_path):
    prior, samples = identified
    plain = identify.estimate(prior, samples, base=puma_base)
    assert plain.problems()  # the least-change standard parameters of this data are not all physical
    with pytest.raises(ArgumentError) as info:
        plain.write(tmp_path / "plain.dh.yaml")
    assert info.value.argument == "estimate" and not (tmp_path / "plain.dh.yaml").exists()
    seen: list[int] = []  # the progress hook (manip identify's bar): evaluations so far, once per Jacobian
    est = identify.estimate(prior, samples, consistent=True, base=puma_base, progress=seen.append)
    assert seen and seen == sorted(seen) and 1 <= seen[-1] <= identify.fit.MAX_EVALUATIONS
    assert est.problems() == []
    assert identify.consistency(puma_base, est.standard) == []
    truth = puma_base.of(identify.parameters(puma))
    assert np.abs((est.beta - truth) / est.std).max() < 3.5
    assert np.allclose(est.rms, NOISE, rtol=0.1)
    # written back: a DH file and a URDF, loaded again, predict the same torques
    Q, V, A = random_states(puma, 20, seed=5)
    predicted = est.predict(Q, V, A)
    again = Robot.load(str(est.write(tmp_path / "identified.dh.yaml")))
    assert np.abs(_torques(again, Q, V, A) - predicted).max() < 1e-8 * np.abs(predicted).max()
    urdf = Robot.load(str(est.write(tmp_path / "identified.urdf")))  # the inertias (no motor data)
    rigid = np.array(
        [again.inverse_dynamics(q, v, a, friction=False) - again.model.armature * a for q, v, a in zip(Q, V, A)]
    )
    assert np.abs(_torques(urdf, Q, V, A) - rigid).max() < 1e-8 * np.abs(rigid).max()


def test_noise_free_samples_give_the_panda_s_base_parameters_exactly(panda):
    base = identify.base_parameters(panda)
    Q, V, A = random_states(panda, 40, seed=2)
    est = identify.estimate(panda, np.hstack([Q, V, A, _torques(panda, Q, V, A)]), base=base)
    truth = base.of(identify.parameters(panda))
    assert np.abs(est.beta - truth).max() < 1e-8 * np.abs(truth).max()
    # a URDF robot's identified model is built in memory (its inertias set in a copy of the model)
    again = est.robot()
    Q, V, A = random_states(panda, 5, seed=8)
    assert np.abs(_torques(again, Q, V, A) - est.predict(Q, V, A)).max() < 1e-8 * np.abs(_torques(panda, Q, V, A)).max()


def test_pseudo_inertia_is_pinocchios(puma):
    for j in range(2, 7):
        p = puma.model.inertias[j].toDynamicParameters()
        assert np.allclose(identify.pseudo_inertia(p), pin.PseudoInertia.FromDynamicParameters(p).toMatrix())


def test_the_samples_csv_with_and_without_a_header(puma, tmp_path):
    Q, V, A = random_states(puma, 12, seed=4)
    tau = _torques(puma, Q, V, A)
    n = 6
    head = ",".join(
        [f"q{i + 1}" for i in range(n)]
        + [f"v{i + 1}" for i in range(n)]
        + [f"a{i + 1}" for i in range(n)]
        + [f"tau{i + 1}" for i in range(n)]
    )
    path = tmp_path / "s.csv"
    np.savetxt(path, np.hstack([Q, V, A, tau]), delimiter=",", header=head, comments="")
    s = identify.read_samples(puma, path)
    assert np.allclose(s.q, Q) and np.allclose(s.tau, tau) and np.allclose(s.a, A)
    np.savetxt(path, np.hstack([Q, V, A, tau]), delimiter=",", header="measured on the bench")  # '# ...'
    assert np.allclose(identify.read_samples(puma, path).v, V)
    # t, q, tau: v and a by central differences of q
    t = np.linspace(0, 1, 201)
    q = np.outer(np.sin(t), np.ones(n)) * 0.3
    s = identify.from_array(puma, np.hstack([t[:, None], q, np.zeros((201, n))]))
    assert np.allclose(s.v[1:-1, 0], np.cos(t[1:-1]) * 0.3, atol=1e-4)


def test_bad_input_gets_one_named_error_each(puma, puma_base, tmp_path):
    Q, V, A = random_states(puma, 40, seed=6)
    tau = _torques(puma, Q, V, A)
    X = np.hstack([Q, V, A, tau])
    bad = X.copy()
    bad[3, 20] = np.nan
    with pytest.raises(ShapeError) as info:  # NaN
        identify.estimate(puma, bad, base=puma_base)
    assert info.value.argument == "samples" and "nan" in str(info.value)
    with pytest.raises(ShapeError) as info:  # the wrong column count
        identify.estimate(puma, X[:, :-1], base=puma_base)
    assert info.value.argument == "samples" and "23 columns" in str(info.value)
    path = tmp_path / "short.csv"
    path.write_text("\n".join(",".join(map(str, row)) for row in X[:5]) + "\n1,2,3\n")
    with pytest.raises(ShapeError) as info:  # a row of the file with another column count
        identify.read_samples(puma, path)
    assert "data row 6" in str(info.value)
    with pytest.raises(ArgumentError) as info:  # fewer equations than identifiable parameters
        identify.estimate(puma, X[:9], base=puma_base)
    assert info.value.argument == "samples" and "58 base parameters" in str(info.value)
    still = X.copy()
    still[:, 11] = 0.0  # joint 6 never moves: its friction and link 6's inertia are not excited
    still[:, 17] = 0.0
    still[:, 18:] = _torques(puma, still[:, :6], still[:, 6:12], still[:, 12:18])
    with pytest.raises(ArgumentError) as info:  # a rank-deficient excitation
        identify.estimate(puma, still, base=puma_base)
    assert "rank-deficient excitation" in str(info.value)
    out = X.copy()
    out[7, 1] = puma.upper[1] + 0.1
    with pytest.raises(ArgumentError) as info:  # a trajectory that leaves the joint limits
        identify.estimate(puma, out, base=puma_base)
    assert info.value.argument == "q" and "sample 8, joint 2" in str(info.value)


def test_the_plots_are_written(panda, tmp_path):
    base = identify.base_parameters(panda)
    exc = identify.excitation(panda, iterations=0, base=base, harmonics=2)
    assert identify.plot_excitation(exc, tmp_path / "e.png", points=100).read_bytes()[:4] == b"\x89PNG"
    Q, V, A = random_states(panda, 12, seed=2)
    tau = _torques(panda, Q, V, A) + np.random.default_rng(0).standard_normal((12, 9))
    est = identify.estimate(panda, identify.samples(panda, Q, V, A, tau), base=base)
    assert identify.plot_residuals(est, tmp_path / "r.png").read_bytes()[:4] == b"\x89PNG"
