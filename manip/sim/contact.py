"""Compliant contact between spheres on the robot and the Scene's obstacles (notes, ch. 1 Fig. 1.13/1.14).

A :class:`ContactSphere` is rigidly attached to a robot frame (radius 0: the point itself, e.g. the
tool point). Against each obstacle (plane, box, sphere, capsule, cylinder: :mod:`manip.sim.geometry`)
it penetrates by ``d = radius - signed distance`` of its centre; where d > 0 the environment pushes
on the robot at the sphere's deepest point ``p = c - radius n`` (n the obstacle's outward normal)
with F = f_n n + f_t:

* normal force, never pulling (f_n >= 0), from the penetration d [m] and its rate d' = -n . v_p:
  ``"kelvin-voigt"``: f_n = max(0, k_e d + c d'), c = ``damping`` [N s/m];
  ``"hunt-crossley"``: f_n = max(0, k_e d (1 + c d')), c = ``damping`` [s/m] (Hunt and Crossley 1975
  with exponent 1; c = 3 (1 - e) / (2 v_in) gives the restitution e at the impact speed v_in).
  k_e is the environment stiffness [N/m] of Craig's "mass against a spring of stiffness k_e" (ch. 9);
* Coulomb friction, regularised: f_t = -mu f_n v_t / max(|v_t|, v_s), v_t the tangential (slip)
  velocity of p: the full mu f_n against the slip beyond the stick band |v_t| > v_s =
  ``stick_velocity``, a viscous mu f_n / v_s within it (a stuck contact creeps at v_t = |f_t| v_s /
  (mu f_n) under a tangential load f_t). The band is a damping rate mu f_n / (v_s m_eff) that the
  step must resolve (dt below ~2 / that rate with rk4); a smaller v_s chatters within the band
  (bounded by mu f_n, not checked by :meth:`ContactModel.check_step`).

F acts on the robot through J_c^T F, J_c the world-aligned linear Jacobian of the point p (the frame
Jacobian shifted to p: v_p = v_o + w x (p - o)); :func:`manip.sim.simulate` adds it to the joint
torque at every integrator stage, each at its own state.

Stability: an explicit step rings the contact mode omega = sqrt(k_e / m_eff) (m_eff the robot's
effective mass along the normal at the sphere, 1 / (n^T J_c M^-1 J_c^T n)) and its damping rate
c / m_eff; :meth:`ContactModel.check_step` refuses a dt with dt omega or dt c / m_eff above
:data:`STEP_LIMITS` (rk4: 2.0, inside its stability bound 2.83 on the imaginary axis and 2.78 on the
real one; semi-implicit Euler: 1.0, inside its 2.0), evaluated at q0 for every sphere and obstacle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._util import checks as _checks
from ..collision import Scene
from ..errors import ArgumentError, ArgumentTypeError, OptionError
from ..robot.robot import Robot
from ..taskspace import task_mass
from . import geometry

LAWS = ("kelvin-voigt", "hunt-crossley")
STEP_LIMITS = {"rk4": 2.0, "semi-implicit": 1.0}  # max dt * omega and dt * c / m_eff, per integrator
HUNT_CROSSLEY_DEPTH = 0.01  # [m]: the depth at which the step check takes Hunt-Crossley's damping k_e c d
_LWA = pin.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class ContactSphere:
    """A contact sphere of ``radius`` [m] (0: a point) centred at ``offset`` [3, m, in the frame's axes]
    from the origin of the robot frame ``frame``."""

    frame: str
    radius: float = 0.0
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        if not isinstance(self.frame, str):
            raise ArgumentTypeError("frame", "a robot frame name", type(self.frame).__name__, self.frame)
        object.__setattr__(self, "radius", _checks.positive(self.radius, "radius", allow_zero=True))
        off = _checks.array(self.offset, (3,), "offset")
        object.__setattr__(self, "offset", (float(off[0]), float(off[1]), float(off[2])))


class Contact:
    """Compliant contact of the robot of ``scene`` with its obstacles, for ``simulate(..., contact=)``.

    Args:
        scene: a :class:`~manip.collision.Scene`; its obstacles are read when the simulation starts.
        spheres: :class:`ContactSphere` s (or frame names: points); default the end effector's point.
        stiffness: k_e [N/m] > 0.  damping: c >= 0 ([N s/m] Kelvin-Voigt, [s/m] Hunt-Crossley).
        law: ``"kelvin-voigt"`` or ``"hunt-crossley"`` (see the module doc).
        friction: the Coulomb coefficient mu >= 0 (0: frictionless).
        stick_velocity: v_s [m/s] > 0, the regularisation band of the friction law.
        obstacles: the names of the obstacles touched (default all of the scene's).

    Raises:
        ArgumentError: no obstacle in the scene, an unknown obstacle name, a mesh obstacle, a value out
            of range (ShapeError for NaN); FrameNotFound: a sphere's frame.
    """

    def __init__(
        self,
        scene: Scene,
        spheres: Sequence[ContactSphere | str] | None = None,
        stiffness: float = 1e5,
        damping: float = 0.0,
        law: str = "kelvin-voigt",
        friction: float = 0.0,
        stick_velocity: float = 1e-3,
        obstacles: Sequence[str] | None = None,
    ):
        _checks.scene(scene, optional=False)
        if law not in LAWS:
            raise OptionError("law", law, LAWS)
        self.scene, self.law = scene, law
        self.stiffness = _checks.positive(stiffness, "stiffness")
        self.damping = _checks.positive(damping, "damping", allow_zero=True)
        self.friction = _checks.positive(friction, "friction", allow_zero=True)
        self.stick_velocity = _checks.positive(stick_velocity, "stick_velocity")
        robot = scene.robot
        if spheres is None:
            spheres = [ContactSphere(robot.ee)]
        if isinstance(spheres, (str, ContactSphere)) or not isinstance(spheres, Sequence) or not spheres:
            raise ArgumentTypeError("spheres", "a non-empty list of ContactSphere", type(spheres).__name__, spheres)
        self.spheres = tuple(s if isinstance(s, ContactSphere) else ContactSphere(s) for s in spheres)
        for s in self.spheres:
            robot.frame_id(s.frame)  # FrameNotFound names the frame and lists the robot's
        self.obstacles = None if obstacles is None else tuple(obstacles)
        self.touched()  # checked now: nothing is simulated with a bad obstacle

    def touched(self) -> list:
        """The scene's obstacles this contact touches, as they are now (checked: named, not meshes)."""
        known = self.scene.obstacles
        if not known:
            raise ArgumentError("contact requested with no obstacle in the scene", argument="scene")
        names = list(known) if self.obstacles is None else list(self.obstacles)
        unknown = [n for n in names if n not in known]
        if unknown or not names:
            raise ArgumentError(
                argument="obstacles",
                value=unknown or names,
                expected=f"names of the scene's obstacles: {', '.join(known)}",
            )
        for n in names:
            geometry.signed_distance(known[n])  # a mesh is refused by name here
        return [known[n] for n in names]

    def __repr__(self) -> str:
        return (
            f"Contact({len(self.spheres)} sphere(s) on {', '.join(dict.fromkeys(s.frame for s in self.spheres))}; "
            f"{self.law}, k_e = {self.stiffness:g} N/m, damping = {self.damping:g}, mu = {self.friction:g})"
        )


class Hit:
    """One sphere touching one obstacle at a state: depth [m], point [3, world], normal n [3], the force
    F [3, N, on the robot at the point], slip velocity [3, m/s], f_n [N] and the sphere's index."""

    __slots__ = ("depth", "point", "normal", "force", "slip", "normal_force", "sphere")

    def __init__(self, row: np.ndarray):
        self.sphere, self.depth, self.normal_force = int(row[0]), float(row[1]), float(row[14])
        self.point, self.normal, self.force, self.slip = row[2:5], row[5:8], row[8:11], row[11:14]


class ContactModel:
    """A :class:`Contact` bound to the simulated robot: :meth:`evaluate` is called at every stage.

    The arithmetic runs in the compiled :func:`manip.sim.kernel.evaluate`, once per frame carrying
    spheres, from Pinocchio's frame Jacobian and placement (``computeFrameJacobian`` computes the
    kinematics of the frame's chain); the hits of the last evaluation stay in ``self.hit_rows[:count]``.
    """

    def __init__(self, contact: Contact, robot: Robot):
        ref = contact.scene.robot
        if robot is not ref and (robot.nv != ref.nv or robot.frame_names != ref.frame_names):
            raise ArgumentError(
                f"contact: its scene is of robot {ref.name!r}, not of the simulated {robot.name!r}", argument="contact"
            )
        from . import kernel  # numba: imported (and compiled) with the first contact

        self.kernel, self.robot = kernel, robot
        self.model, self.data = robot.model, robot.model.createData()
        self.spheres = [(robot.frame_id(s.frame), s.radius, s.offset, any(s.offset)) for s in contact.spheres]
        self.frames = [s.frame for s in contact.spheres]
        obs = contact.touched()
        self.obstacle_names = [ob.name for ob in obs]
        self.shapes = [geometry.signed_distance(ob) for ob in obs]
        self.shape_rows = np.array([geometry.encode(ob) for ob in obs]).reshape(-1, kernel.SHAPE_COLS)
        self.k, self.c, self.mu, self.vs = contact.stiffness, contact.damping, contact.friction, contact.stick_velocity
        self.hunt_crossley = contact.law == "hunt-crossley"
        self.law = np.array([self.k, self.c, self.mu, self.vs, float(self.hunt_crossley)])
        fids = list(dict.fromkeys(fid for fid, *_ in self.spheres))
        rows = [[r, *off, float(s)] for s, (_, r, off, _) in enumerate(self.spheres)]
        self.groups = [(fid, np.array([rows[s] for s, sp in enumerate(self.spheres) if sp[0] == fid])) for fid in fids]
        model = self.model
        self.chain = {j for fid in fids for j in model.supports[model.frames[fid].parentJoint]}
        self.placements: dict[int, np.ndarray] = {}
        self.tau = np.zeros(model.nv)
        self.hit_rows = np.zeros((len(self.spheres) * len(obs), kernel.HIT_COLS))
        self.count = 0
        self.q: np.ndarray | None = None

    @property
    def hits(self) -> list[Hit]:
        """The touching spheres of the last evaluation (views of ``hit_rows``)."""
        return [Hit(row) for row in self.hit_rows[: self.count]]

    def centre(self, s: int) -> tuple[pin.SE3, float, float, float]:
        """(the frame's placement, the world centre of sphere s) from the kinematics in ``self.data``."""
        fid, _, off, shifted = self.spheres[s]
        M = pin.updateFramePlacement(self.model, self.data, fid)
        x, y, z = M.translation.tolist()
        if shifted:
            dx, dy, dz = (M.rotation @ np.array(off)).tolist()
            x, y, z = x + dx, y + dy, z + dz
        return M, x, y, z

    def evaluate(self, q: np.ndarray, v: np.ndarray) -> np.ndarray | None:
        """The generalized contact force sum J_c^T F [nv] at (q, v) (a buffer that the next call
        overwrites), or None out of contact; the hits are left in ``hit_rows[:count]``."""
        model, data, evaluate, placements = self.model, self.data, self.kernel.evaluate, self.placements
        shapes, law, tau, hits = self.shape_rows, self.law, self.tau, self.hit_rows
        row = 0
        for fid, spheres in self.groups:
            J = pin.computeFrameJacobian(model, data, q, fid, _LWA)
            H = pin.updateFramePlacement(model, data, fid).homogeneous
            placements[fid] = H
            row = evaluate(H, J if J.ndim == 2 else J.reshape(6, -1), v, spheres, shapes, law, tau, hits, row)
        self.count, self.q = row, q
        return tau if row else None

    def placement(self, fid: int) -> np.ndarray:
        """H [4x4]: the world placement of frame ``fid`` at the last evaluated state."""
        H = self.placements.get(fid)
        if H is not None:
            return H
        model, data = self.model, self.data
        if model.frames[fid].parentJoint not in self.chain:  # its joints were not moved by evaluate
            pin.forwardKinematics(model, data, self.q)
        return pin.updateFramePlacement(model, data, fid).homogeneous

    def check_step(self, q0: np.ndarray, dt: float, integrator: str) -> None:
        """Refuse a dt that the stiffest contact mode near q0 makes unstable (see the module doc)."""
        limit = STEP_LIMITS[integrator]
        m, where = self.smallest_mass(q0)
        if not math.isfinite(m):
            return
        omega = math.sqrt(self.k / m)
        c = self.k * self.c * HUNT_CROSSLEY_DEPTH if self.hunt_crossley else self.c
        rate = c / m
        if dt * omega <= limit and dt * rate <= limit:
            return
        if dt * omega > limit:
            why = (
                f"k_e = {self.k:g} N/m on an effective mass of {m:.3g} kg ({where}) rings at "
                f"{omega / (2 * math.pi):.4g} Hz (omega = {omega:.4g} rad/s)"
            )
            fix, bound = "a softer stiffness", limit / omega
        else:
            why = f"its damping {c:g} N s/m on an effective mass of {m:.3g} kg ({where}) decays at {rate:.4g} 1/s"
            fix, bound = "less damping", limit / rate
        raise ArgumentError(
            f"dt = {dt:g} s is too large for this contact: {why}; {integrator} is stable here for "
            f"dt * omega and dt * c / m_eff <= {limit:g}: use dt <= {bound:.3g} s or {fix}",
            argument="dt",
            value=dt,
        )

    def smallest_mass(self, q0: np.ndarray) -> tuple[float, str]:
        """The smallest effective mass [kg] along an obstacle's normal over the spheres and obstacles at
        q0 (each obstacle's normal at the point nearest to the sphere; :func:`manip.taskspace.task_mass`
        at the sphere's deepest point), and where it is."""
        pin.forwardKinematics(self.model, self.data, q0)
        best, where = math.inf, ""
        for s, (_, radius, _, _) in enumerate(self.spheres):
            _, x, y, z = self.centre(s)
            for shape, name in zip(self.shapes, self.obstacle_names):
                _, nx, ny, nz = shape(x, y, z)
                if abs(nx * nx + ny * ny + nz * nz - 1.0) > 1e-6:  # no normal there (a centre on an axis)
                    continue
                point = (x - radius * nx, y - radius * ny, z - radius * nz)
                m = task_mass(self.robot, q0, (nx, ny, nz), self.frames[s], point=point)
                if m < best:
                    best, where = m, f"sphere {s} on {self.frames[s]!r} against {name!r}"
        return best, where


__all__ = ["Contact", "ContactSphere", "ContactModel", "Hit", "LAWS", "STEP_LIMITS", "HUNT_CROSSLEY_DEPTH"]
