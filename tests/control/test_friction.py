"""manip.control friction feed-forward: on the Puma 560 (motor friction ~25 N m on joint 1 through
its gear) the task-space controllers feed the robot's friction model forward at the reference joint
rates; the notes' Figure 1.14 press-and-slide under sim.simulate's own contact (a table as a
Scene plane, k_e 5e4 N/m, Coulomb mu 0.2) gets close to the frictionless robot's figures, and far
from those of the same controller without the feed-forward."""

import math

import numpy as np
import pytest

from manip import Robot, control, ik, sim
from manip import taskspace as ts
from manip.collision import Scene
from manip.control.terms import FRICTION_BAND, FrictionModel
from manip.errors import ArgumentTypeError

FORCE, KE, DAMPING, MU, DT = 10.0, 5e4, 200.0, 0.2, 1e-3
PRESS, SLIDE, SPEED = 0.6, 0.16, 0.1  # [s], [m], [m/s]: across y = 0, where joints 2 and 3 reverse
DOWN = np.diag([1.0, -1.0, -1.0])  # the tool's z axis along -world z


@pytest.fixture(scope="module")
def puma():
    return Robot.load("puma560")


@pytest.fixture(scope="module")
def start(puma):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = DOWN, (0.5, -SLIDE / 2, 0.1)
    res = ik.solve(puma, T, q0=np.array(dict(puma.table.configurations)["qn"]))
    assert res.success
    return res.q, puma.fk(res.q)


def test_friction_model_is_the_robots_away_from_rest(puma):
    """The coefficients read from robot.friction reproduce it at rates beyond the band (both signs),
    and ramp the Coulomb term to zero at rest."""
    f = FrictionModel(puma)
    rng = np.random.default_rng(0)
    qd = rng.uniform(0.01, 1.0, puma.nv) * rng.choice([-1.0, 1.0], puma.nv)
    np.testing.assert_allclose(f(qd), puma.friction(qd), rtol=1e-12)
    assert np.abs(f(np.zeros(puma.nv))).max() == 0.0
    half = f(np.full(puma.nv, FRICTION_BAND / 2)) - f.b * FRICTION_BAND / 2
    np.testing.assert_allclose(half, (puma.friction(np.ones(puma.nv)) - f.b) / 2, rtol=1e-12)
    assert abs(puma.friction(np.ones(puma.nv))[0]) > 20.0  # the premise: ~25 N m on joint 1


def _run(puma, start, kind, controller_friction, sim_friction):
    """The press-and-slide: (peak |f_n - 10 N|, rms, time out of contact) while sliding."""
    q0, T0 = start
    T1 = T0.copy()
    T1[1, 3] += SLIDE
    line = control.pose_line(T0, T1, SLIDE / SPEED + 1.0, v_max=SPEED)

    def ref(t):
        return line(t - PRESS)

    def press(t):  # the desired force rises smoothly over 0.3 s
        s = min(t / 0.3, 1.0)
        return FORCE * s * s * (3.0 - 2.0 * s)

    if kind == "hybrid":
        m_z = ts.task_mass(puma, q0, [0.0, 0.0, 1.0])
        g = control.force_gains(m_z, KE, wn=1.5 * math.sqrt(KE / m_z), zeta=1.0, dt=DT)
        c = control.HybridForcePosition(
            puma, ref, S=[0, 0, 1, 0, 0, 0], wrench=lambda t: np.array([0, 0, -press(t), 0, 0, 0]), kp=2500.0,
            force_kp=g.kp, force_kd=g.kd, force_ki=20.0, friction=controller_friction,
        )  # fmt: skip
    else:
        kz = 1000.0

        def sunk(t):  # the spring's rest 10 N / K_z below the surface
            T, xd, xdd = ref(t)
            T = T.copy()
            T[2, 3] -= press(t) / kz
            return T, xd, xdd

        c = control.CartesianImpedance(
            puma, sunk, stiffness=[4000.0, 4000.0, kz, 300.0, 300.0, 300.0], friction=controller_friction
        )
    scene = Scene(puma)
    scene.add_plane("table", normal=(0.0, 0.0, 1.0), offset=T0[2, 3])
    contact = sim.Contact(scene, stiffness=KE, damping=DAMPING, friction=MU)
    duration = PRESS + line.duration + 0.2
    res = sim.simulate(puma, c, duration, DT, q0, contact=contact, friction=sim_friction, integrator="semi-implicit")
    sliding = res.t >= PRESS
    err = np.abs(res.contact.normal_force[sliding] - FORCE)
    lift = float((~res.contact.in_contact[sliding]).sum() * DT)
    return float(err.max()), float(np.sqrt((err**2).mean())), lift


def _median_run(puma, start, kind, controller_friction, sim_friction, n):
    """:func:`_run`'s figures, the median over ``n`` starts (the first exact, the others moved by
    1e-13 rad, rounding's size): where joints 2 and 3 reverse, the sim's Coulomb friction switches
    when a joint's rate crosses zero, and the instant of that switch follows the last bits of the
    state; perturbations of 1e-13 rad moved the feed-forward's peak error between 3.06 and 3.21 N
    (hybrid) and 3.7 and 5.1 N (impedance), and another processor's last bits (numpy's sin and cos
    differ by an ulp between its SIMD paths) gave one of those values on the unperturbed start."""
    q0, _ = start
    rng = np.random.default_rng(7)
    runs = []
    for k in range(n):
        q = q0 + (1e-13 * rng.standard_normal(q0.shape) if k else 0.0)
        runs.append(_run(puma, (q, puma.fk(q)), kind, controller_friction, sim_friction))
    return tuple(float(v) for v in np.median(np.array(runs), axis=0))


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["hybrid", "impedance"])
def test_friction_feed_forward_recovers_the_frictionless_press_and_slide(puma, start, kind):
    """Peak and RMS normal-force error while sliding, for the robot with friction under the controller
    with and without the feed-forward, and for the frictionless robot (the goal; about 0.15 N / 0.35 N
    peak), each the median over starts a rounding apart (:func:`_median_run`). With the feed-forward
    the peak stays within 3.5 N (hybrid) / 5 N (impedance) of the goal and the RMS within 1 N / 2 N,
    with no lift-off; what is left is Coulomb's switch where joints 2 and 3 reverse mid-slide: the
    sim's friction switches when the joint's true rate crosses zero, the feed-forward when its
    reference rate does. Without the feed-forward the RMS error is more than twice as large (hybrid;
    the peak 1.2 times) or four times (impedance, the peak three times; its 1000 N/m spring along the
    normal lets the tool lift off)."""
    goal = _median_run(puma, start, kind, False, False, 1)
    fed = _median_run(puma, start, kind, True, True, 5)
    bare = _median_run(puma, start, kind, False, True, 3)
    peak, rms, worse = {"hybrid": (3.5, 1.0, (1.2, 2.0)), "impedance": (5.0, 2.0, (3.0, 4.0))}[kind]
    assert fed[0] < goal[0] + peak and fed[1] < goal[1] + rms
    assert fed[2] == 0.0 and goal[2] == 0.0
    assert bare[0] > worse[0] * fed[0] and bare[1] > worse[1] * fed[1]
    if kind == "impedance":
        assert bare[2] > 0.1  # [s] out of contact without the feed-forward


def test_friction_option_is_a_bool(puma):
    T0 = puma.fk(np.zeros(6))
    with pytest.raises(ArgumentTypeError):
        control.OperationalSpace(puma, T0, friction="yes")
    with pytest.raises(ArgumentTypeError):
        control.Admittance(puma, T0, mass=1.0, damping=10.0, stiffness=100.0, friction=None)
    assert (
        control.OperationalSpace(puma, T0).friction and not control.OperationalSpace(puma, T0, friction=False).friction
    )
    panda = Robot.load("panda")
    assert not control.OperationalSpace(panda, panda.fk(panda.neutral())).friction  # no motor data
