"""manip's contact simulation against MuJoCo, an independent contact simulator (issue 25).

MuJoCo reads the robot's URDF with its own parser (tests/support/mujoco_ref.py); the first tests show
it then describes the same mechanism as Pinocchio (mass matrix and bias forces at random states). Both
engines then run the same controller: ``tau = g(q) + J^T w``, ``w`` a feed-forward force pushing the
tool's contact sphere down on a plane plus a spring-damper holding the other five tool directions. At
rest the plane's normal force is the commanded force by statics whatever each contact law is (Craig
ch. 9, ``tau = J^T F``), and the tool sits on the plane less each engine's own penetration: manip's
Kelvin-Voigt F / k_e (0.2 mm here), MuJoCo's soft constraint (mujoco_ref.steady_penetration: 0.6 um
for the Puma, 0.31 mm for the 3 g Cartesian robot).

Stated tolerances; before contact: the same joint motion within 1e-9 and the same landing step; at
steady state (the last sample):
* normal force: MuJoCo within 0.01 N of the commanded force; manip within 1 % of MuJoCo's;
* tool position: manip and MuJoCo within 1 mm raw, and within 20 um once each engine's penetration
  is added back along the normal; manip's penetration within 1 % of F / k_e.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot, sim
from manip.collision import Scene

pytest.importorskip("mujoco", reason="MuJoCo (pip install mujoco, in the test extra) is the contact reference")

from tests.support import mujoco_ref  # noqa: E402  (after the importorskip on purpose: it imports mujoco)

NORMAL = np.array([0.0, 0.0, 1.0])
RADIUS = 0.01  # [m] the tool's contact sphere, the same in both engines


@dataclass(frozen=True)
class Case:
    """One pressing experiment: the robot, the configuration whose tool pose is held, the gap [m] between
    the sphere and the plane at the start, the force [N], manip's contact stiffness [N/m] and damping
    [N s/m], the controller's spring [6] and damping [6] (N/m, N m/rad; N s/m, N m s/rad), the duration
    [s] and both engines' step [s]."""

    robot: Robot
    q_star: np.ndarray
    gap: float
    force: float
    k_e: float
    c_e: float
    stiffness: tuple
    damping: tuple
    duration: float
    dt: float

    @property
    def offset(self) -> float:
        """The plane's height [m]: ``gap`` below the sphere at q_star."""
        return float(self.robot.fk(self.q_star)[2, 3]) - RADIUS - self.gap

    def controller(self):
        return mujoco_ref.press_controller(self.robot, self.q_star, NORMAL, self.force, self.stiffness, self.damping)


def _puma() -> Case:
    """The Puma 560 (rigid-body inertias, rotor inertia kept) pressing 20 N, tool nearly pointing down;
    effective mass along z 5.9 kg, so k_e = 1e5 N/m and c_e = 500 N s/m give a contact mode of 131 rad/s
    with damping ratio 0.33."""
    robot, _ = mujoco_ref.physical(Robot.load("puma560"))
    return Case(
        robot, np.radians([20, 30, -160, 10, -60, 15]), 0.002, 20.0, 1e5, 500.0,
        (4000, 4000, 0, 100, 100, 100), (600, 600, 300, 10, 10, 10), 1.0, 5e-4,
    )  # fmt: skip


def _cartesian() -> Case:
    """The course's Cartesian robot (3 prismatic joints, 1 g per link): d1 presses 2 N down, d2 and d3
    hold x and y; effective mass along z 3 g, k_e = 1e4 N/m, c_e = 5.5 N s/m: 1826 rad/s, ratio 0.5."""
    return Case(
        Robot.load("cartesian"), np.array([0.3, 0.4, 0.3]), 2e-4, 2.0, 1e4, 5.5,
        (20, 20, 0, 0, 0, 0), (0.4, 0.4, 0.3, 0, 0, 0), 0.2, 1e-4,
    )  # fmt: skip


CASES = {"puma560": _puma, "cartesian": _cartesian}


@pytest.fixture(scope="module", params=list(CASES))
def case(request) -> Case:
    return CASES[request.param]()


@pytest.fixture(scope="module")
def mujoco_run(case):
    scene = mujoco_ref.build(case.robot, RADIUS, NORMAL, case.offset, timestep=case.dt)
    return scene, mujoco_ref.simulate(scene, case.controller(), case.duration, case.q_star)


@pytest.fixture(scope="module")
def manip_run(case):
    scene = Scene(case.robot)
    scene.add_plane("table", normal=tuple(NORMAL), offset=case.offset)
    contact = sim.Contact(
        scene,
        spheres=[sim.ContactSphere(case.robot.ee, radius=RADIUS)],
        stiffness=case.k_e,
        damping=case.c_e,
        friction=0.0,
    )
    return sim.simulate(
        case.robot, case.controller(), case.duration, case.dt, case.q_star, friction=False, contact=contact
    )


@pytest.mark.parametrize("name", ["puma560", "cartesian", "stanford", "scara", "elbow"])
def test_mujoco_reads_the_urdf_as_pinocchio_does(name):
    """MuJoCo's mass matrix (armature included) and bias forces equal Pinocchio's crba and nle at random
    states, to round-off: the same mechanism in both engines (inertias, joint axes, rotor inertia)."""
    robot, _ = mujoco_ref.physical(Robot.load(name))
    scene = mujoco_ref.build(robot, RADIUS)
    scale = max(1.0, float(np.abs(pin.crba(robot.model, robot.model.createData(), np.zeros(robot.nq))).max()))
    dm, db = mujoco_ref.dynamics_mismatch(robot, scene)
    assert dm < 1e-10 * scale and db < 1e-9 * scale


def test_mujoco_refuses_the_published_puma_inertias():
    """Why mujoco_ref.physical exists: the published Puma's link 1 (I_yy = 0.35, the rest 0) and link 3
    (principal moments 0.066, 0.086, 0.0125: not a rigid body's) are refused by MuJoCo; the copy changes
    those two links only, and keeps the rotor inertia."""
    published = Robot.load("puma560")
    with pytest.raises(ValueError, match="inertia"):
        mujoco_ref.build(published, RADIUS)
    robot, changed = mujoco_ref.physical(published)
    assert changed == ["j1", "j3"]
    np.testing.assert_array_equal(robot.model.armature, published.model.armature)
    assert robot.model.armature.min() > 0.1  # the Puma's rotors do enter the comparison


def test_mujoco_reproduces_the_statics(case, mujoco_run):
    """At rest under tau = g(q) + J^T w the plane pushes back with the commanded force (statics), and
    the tool stands where the spring holds it: on the plane, less MuJoCo's (micrometre) penetration."""
    scene, run = mujoco_run
    assert abs(run.normal_force[-1] - case.force) < 0.01
    assert np.abs(run.v[-1]).max() < 1e-4  # at rest
    assert run.penetration[-1] == pytest.approx(mujoco_ref.steady_penetration(scene, case.force), rel=1e-3)
    assert run.penetration[-1] < 1e-3  # sub-millimetre: 0.6 um (Puma), 0.31 mm (3 g Cartesian robot)
    target = case.robot.fk(case.q_star)[:3, 3]
    np.testing.assert_allclose(run.tool_position[-1, :2], target[:2], atol=1e-6)
    assert abs(run.tool_position[-1, 2] - (case.offset + RADIUS - run.penetration[-1])) < 1e-7
    assert run.normal_force[0] == 0 and run.normal_force.max() > case.force  # it started apart and landed


def test_manip_contact_agrees_with_mujoco(case, mujoco_run, manip_run):
    """Free flight, landing step, steady normal force, penetration and tool position of manip's compliant
    contact against MuJoCo's. Both integrate RK4 with the torque held over each step, so until contact
    the two runs are the same motion to round-off."""
    _, ref = mujoco_run
    rec = manip_run.contact
    first = int(np.argmax(rec.in_contact))
    assert first > 0 and rec.in_contact[first:].all()  # landed once, stayed
    assert first == int(np.argmax(ref.penetration > 0))  # on the same step as in MuJoCo
    np.testing.assert_allclose(manip_run.q[:first], ref.q[:first], rtol=0, atol=1e-9)
    assert abs(rec.normal_force[-1] - ref.normal_force[-1]) < 0.01 * ref.normal_force[-1]
    assert abs(rec.penetration[-1] - case.force / case.k_e) < 0.01 * case.force / case.k_e  # Kelvin-Voigt at rest
    np.testing.assert_allclose(rec.wrench_world[-1], [0, 0, ref.normal_force[-1], 0, 0, 0], atol=0.01 * case.force)
    tool = case.robot.fk(manip_run.q[-1])[:3, 3]
    assert np.abs(tool - ref.tool_position[-1]).max() < 1e-3  # raw: both penetrations are sub-millimetre
    rigid_manip = tool + rec.penetration[-1] * NORMAL
    rigid_mujoco = ref.tool_position[-1] + ref.penetration[-1] * NORMAL
    assert np.abs(rigid_manip - rigid_mujoco).max() < 2e-5
