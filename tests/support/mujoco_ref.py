"""MuJoCo as an independent contact simulator for manip's tests (issue 25: force control).

A manip robot's URDF is read by MuJoCo's own URDF parser (no kinematics or inertia handed over from
Pinocchio), then made to describe the same mechanism as ``robot.model``:

* geometry: every ``<visual>`` / ``<collision>`` element is dropped before MuJoCo sees the file (no
  meshes to find, no robot geometry that could touch anything); the only robot geom is one contact
  sphere on the tool frame's body, the only other geom the plane. MuJoCo's contacts are filtered with
  ``contype`` / ``conaffinity`` so that the sphere-plane pair is the only one.
* inertia: ``inertiafromgeom`` off (a link without ``<inertial>`` has no mass, as in Pinocchio); static
  bodies fused (MuJoCo's default for URDF; a site marks the tool frame). MuJoCo refuses an inertia that
  is not a rigid body's, as the published Puma's links 1 and 3 are: :func:`physical` makes a copy of a
  DH robot with rigid-body inertias, and both engines are given that copy (:func:`dynamics_mismatch`
  shows they then agree to round-off).
* joints: the rotor inertia ``robot.model.armature`` as MuJoCo's ``armature``; damping, friction loss
  and joint limits off (manip's ``simulate(..., friction=False)`` has none either); gravity
  ``robot.model.gravity``.

Why the steady state can be compared at all, whatever each engine's contact law: the controller both
engines run (:func:`press_controller`) is ``tau = g(q) + J^T w`` with ``w`` a feed-forward force along
the plane's normal plus a spring-damper on every other tool direction and damping along the normal.
At rest (v = 0) the contact wrench must cancel ``w``; the sphere meets the plane at one point below
its centre, so the plane's force on the robot is ``-w`` along the normal: the normal force equals the
commanded force by statics (Craig ch. 9: ``tau = J^T F`` at equilibrium), not by either engine's
stiffness. The stiffness only sets the penetration: manip's F / k_e, MuJoCo's from its soft-constraint
parameters, :func:`steady_penetration` (micrometres for the Puma, 0.3 mm for the 3 g Cartesian robot).
Positions are compared raw (both penetrations are sub-millimetre) and with each engine's own
penetration added back along the normal.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import pytest
from lxml import etree

from manip import Robot
from manip.dh import DHTable

mujoco = pytest.importorskip("mujoco", reason="MuJoCo (pip install mujoco) is the contact reference")

#: MuJoCo contact parameters (solref, solimp): a time constant of 5 ms, critically damped, and a constant
#: impedance d = 0.99 (solimp dmin = dmax = 0.99), see :func:`steady_penetration`
SOLREF = (0.005, 1.0)
SOLIMP = (0.99, 0.99, 0.001, 0.5, 2.0)


#: the mass [kg] given to a massless link MuJoCo would refuse (its gravity load is below 1e-8 N)
MICROGRAM = 1e-9


@dataclass
class MujocoScene:
    """A compiled MuJoCo model of a manip robot with a contact sphere at its tool and a plane."""

    model: object  # mujoco.MjModel
    data: object  # mujoco.MjData
    qadr: np.ndarray  # MuJoCo qpos address of each of manip's joints, in manip's order
    dadr: np.ndarray  # MuJoCo qvel address of each of manip's joints
    tool: int  # site id of the tool frame's origin
    sphere: int  # geom id of the contact sphere
    plane: int  # geom id of the plane
    normal: np.ndarray  # the plane's unit normal [3], world


@dataclass(frozen=True)
class MujocoRun:
    """Samples of a MuJoCo run at t = 0, dt, ...: q [N+1 x nq], v [N+1 x nv], the plane's normal force on
    the robot [N+1, N], the tool's position [N+1 x 3, m] and the penetration [N+1, m] (0 without contact)."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    normal_force: np.ndarray
    tool_position: np.ndarray
    penetration: np.ndarray


def _urdf_without_geometry(robot: Robot) -> str:
    """The robot's URDF text with every <visual> and <collision> element removed."""
    root = etree.fromstring(robot.urdf.encode())
    for el in root.xpath("//visual | //collision"):
        el.getparent().remove(el)
    return etree.tostring(root, encoding="unicode")


def _physical_inertia(inertia: dict) -> dict | None:
    """A DH table's inertia {ixx iyy izz ixy ixz iyz} made a rigid body's (positive principal moments that
    satisfy the triangle inequality) by raising each principal moment below half the largest to just
    above it; None when it already is one."""
    get = {k: float(inertia.get(k, 0.0)) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    matrix = np.array(
        [
            [get["ixx"], get["ixy"], get["ixz"]],
            [get["ixy"], get["iyy"], get["iyz"]],
            [get["ixz"], get["iyz"], get["izz"]],
        ]
    )
    lam, axes = np.linalg.eigh(matrix)
    if lam[0] > 1e-12 and lam[0] + lam[1] >= lam[2] * (1 + 1e-9):
        return None
    fixed = axes @ np.diag(np.maximum(lam, max(0.5 * lam[2] * (1 + 1e-6), 1e-12))) @ axes.T
    keys = {"ixx": (0, 0), "iyy": (1, 1), "izz": (2, 2), "ixy": (0, 1), "ixz": (0, 2), "iyz": (1, 2)}
    return {k: float(fixed[ij]) for k, ij in keys.items()}


def physical(robot: Robot) -> tuple[Robot, list[str]]:
    """(a copy of a DH robot whose link inertias are all a rigid body's, the names of the joints whose
    link was changed). MuJoCo refuses an inertia that is not a rigid body's (the published Puma's link 1,
    I_yy = 0.35 and the rest 0, and link 3, principal moments 0.066, 0.086, 0.0125); both engines are then
    given this same copy, motor data (rotor inertia) kept. A massless link that has inertia gets
    :data:`MICROGRAM` (MuJoCo refuses a moving body without mass)."""
    table = robot.table.to_dict()
    changed = []
    for joint in table["joints"]:
        fixed = _physical_inertia(joint.get("inertia", {}))
        if fixed is not None and (joint.get("mass", 0.0) > 0 or any(joint.get("inertia", {}).values())):
            joint["inertia"], joint["mass"] = fixed, max(float(joint.get("mass", 0.0)), MICROGRAM)
            changed.append(joint["name"])
    return Robot.from_dh(DHTable.from_dict(table), ee=robot.ee), changed


def _plane_quat(normal: np.ndarray) -> np.ndarray:
    """The quaternion [w x y z] of a frame whose z axis is ``normal``."""
    quat = np.empty(4)
    mujoco.mju_quatZ2Vec(quat, normal)
    return quat


def build(
    robot: Robot,
    radius: float,
    normal=(0.0, 0.0, 1.0),
    offset: float = 0.0,
    timestep: float = 5e-4,
    solref=SOLREF,
    solimp=SOLIMP,
) -> MujocoScene:
    """A MuJoCo model of ``robot`` (see the module doc) with a frictionless sphere of ``radius`` [m] at the
    origin of the tool frame's link ``robot.ee`` and the plane {x : normal . x = offset} (solid below it).

    MuJoCo integrates with RK4 at ``timestep`` [s]; ``solref`` / ``solimp`` are the sphere's contact
    parameters (see :data:`SOLREF`)."""
    spec = mujoco.MjSpec.from_string(_urdf_without_geometry(robot))
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.fusestatic = True
    spec.compiler.balanceinertia = False
    spec.option.gravity = np.asarray(robot.model.gravity.linear, dtype=float)
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    names = robot.joint_names
    for joint in spec.joints:
        joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
        joint.damping = 0.0 * joint.damping  # a float in MuJoCo 3, a [3] polynomial in MuJoCo 4
        joint.frictionloss = 0.0
        joint.armature = float(robot.model.armature[names.index(joint.name)])
    tool = spec.body(robot.ee)
    if tool is None:
        raise ValueError(f"{robot.name}: the tool frame {robot.ee!r} is not a link of the URDF")
    common = dict(condim=1, solref=list(solref), solimp=list(solimp), margin=0.0, gap=0.0, priority=1)
    tool.add_site(name="tool")
    tool.add_geom(
        name="contact_sphere",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[radius, 0, 0],
        contype=1,
        conaffinity=0,
        **common,
    )
    n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    spec.worldbody.add_geom(
        name="plane",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0, 0, 1],
        pos=n * offset,
        quat=_plane_quat(n),
        contype=0,
        conaffinity=1,
        **common,
    )
    model = spec.compile()
    qadr = np.array([model.jnt_qposadr[model.joint(name).id] for name in names])
    dadr = np.array([model.jnt_dofadr[model.joint(name).id] for name in names])
    return MujocoScene(
        model,
        mujoco.MjData(model),
        qadr,
        dadr,
        model.site("tool").id,
        model.geom("contact_sphere").id,
        model.geom("plane").id,
        n,
    )


def mass_and_bias(scene: MujocoScene, q, v) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's joint-space inertia (mj_fullM, armature included) and bias force (qfrc_bias = C v + g)
    at (q, v), in manip's joint order."""
    m, d = scene.model, scene.data
    d.qpos[scene.qadr], d.qvel[scene.dadr] = q, v
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    if hasattr(d, "qM"):  # MuJoCo 3: mj_fullM(m, dst, qM)
        mujoco.mj_fullM(m, full, d.qM)
    else:  # MuJoCo 4: mj_fullM(m, d, dst)
        mujoco.mj_fullM(m, d, full)
    return full[np.ix_(scene.dadr, scene.dadr)], d.qfrc_bias[scene.dadr].copy()


def dynamics_mismatch(robot: Robot, scene: MujocoScene, samples: int = 20, seed: int = 0) -> tuple[float, float]:
    """The largest |M_mujoco - M_pinocchio| and |bias_mujoco - nle_pinocchio| over random states
    (q uniform in the joint limits, v standard normal), against Pinocchio's crba (armature included) and nle."""
    rng = np.random.default_rng(seed)
    data = robot.model.createData()
    dm = db = 0.0
    for _ in range(samples):
        q, v = rng.uniform(robot.lower, robot.upper), rng.standard_normal(robot.nv)
        mm, bias = mass_and_bias(scene, q, v)
        mp = np.triu(pin.crba(robot.model, data, q))  # crba fills the upper triangle
        mp = mp + np.triu(mp, 1).T
        dm = max(dm, float(np.abs(mm - mp).max()))
        db = max(db, float(np.abs(bias - pin.nonLinearEffects(robot.model, data, q, v)).max()))
    return dm, db


def steady_penetration(scene: MujocoScene, force: float) -> float:
    """MuJoCo's penetration [m] at rest under the normal force ``force`` [N], in closed form:
    r = F (1 - d) A0 timeconst^2 dampratio^2, with d the impedance (solimp, held constant), timeconst and
    dampratio the sphere's solref, and A0 MuJoCo's approximate inverse effective mass (the sphere body's
    translational ``body_invweight0``).

    Derivation (MuJoCo's soft constraint, one frictionless contact): the contact acceleration obeys
    a1 + d (b v + k r) = (1 - d) a0 with k = 1 / (d^2 timeconst^2 dampratio^2), i.e. the force is
    f = (a_ref - a0) / (A + R) with a_ref = -d (b v + k r) and R = (1 - d) / d A0. At rest (a1 = v = 0)
    under a push a0 = -F A: d k r = (1 - d) F A0 / d, hence the formula."""
    m = scene.model
    d, (timeconst, dampratio) = m.geom_solimp[scene.sphere][0], m.geom_solref[scene.sphere]
    return float(force * (1.0 - d) * m.body_invweight0[m.geom_bodyid[scene.sphere]][0] * (timeconst * dampratio) ** 2)


def _contact(scene: MujocoScene) -> tuple[float, float]:
    """(the plane's normal force on the robot [N], the penetration [m]) summed over the sphere's contacts."""
    m, d = scene.model, scene.data
    force, depth, out = 0.0, 0.0, np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        if {c.geom1, c.geom2} == {scene.sphere, scene.plane}:
            mujoco.mj_contactForce(m, d, i, out)
            force += out[0]  # contact frame: the first axis is the normal
            depth = max(depth, -c.dist)
    return force, depth


def simulate(scene: MujocoScene, controller: Callable, duration: float, q0, v0=None) -> MujocoRun:
    """Run ``controller(t, q, v) -> tau`` (manip's joint order) in MuJoCo from (q0, v0) for ``duration`` [s]:
    the torque is evaluated once per step and held over it (zero-order hold, as manip's simulate does)."""
    m, d = scene.model, scene.data
    n = int(round(duration / m.opt.timestep))
    mujoco.mj_resetData(m, d)
    d.qpos[scene.qadr] = q0
    d.qvel[scene.dadr] = 0.0 if v0 is None else v0
    mujoco.mj_forward(m, d)
    nv = len(scene.dadr)
    q, v = np.empty((n + 1, nv)), np.empty((n + 1, nv))
    force, depth, tool = np.empty(n + 1), np.empty(n + 1), np.empty((n + 1, 3))
    for k in range(n + 1):
        q[k], v[k] = d.qpos[scene.qadr], d.qvel[scene.dadr]
        force[k], depth[k] = _contact(scene)
        tool[k] = d.site_xpos[scene.tool]
        if k == n:
            break
        d.qfrc_applied[:] = 0.0
        d.qfrc_applied[scene.dadr] = controller(k * m.opt.timestep, q[k].copy(), v[k].copy())
        mujoco.mj_step(m, d)
        mujoco.mj_forward(m, d)  # contacts and forces of the new state (mj_step leaves the old ones)
    return MujocoRun(np.arange(n + 1) * m.opt.timestep, q, v, force, tool, depth)


def press_controller(robot: Robot, q_star, normal, force: float, stiffness, damping) -> Callable:
    """``tau = g(q) + J(q)^T w`` at the tool frame (world-aligned rows [vx vy vz wx wy wz]) with
    ``w = -force n + K (pose error, normal row removed) - D J v``: the robot pushes along -n with ``force``
    [N] (feed-forward, open loop: the steady normal force is ``force`` by statics), holds the tool's
    other five directions at its pose at ``q_star`` with the spring ``stiffness`` [6] (N/m, N m/rad) and
    damps all six with ``damping`` [6] (N s/m, N m s/rad)."""
    n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    target = robot.fk(q_star)
    keep = np.eye(6)
    keep[:3, :3] -= np.outer(n, n)  # no spring along the normal: the force there is the feed-forward
    kp, kd = keep @ np.diag(stiffness), np.diag(damping)
    push = np.concatenate([-force * n, np.zeros(3)])

    def controller(t, q, v):
        T, J = robot.fk(q), robot.jacobian(q)
        error = np.concatenate([target[:3, 3] - T[:3, 3], pin.log3(target[:3, :3] @ T[:3, :3].T)])
        return robot.gravity(q) + J.T @ (push + kp @ error - kd @ (J @ v))

    return controller
