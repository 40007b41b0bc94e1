"""Robot: one Pinocchio model and its data; loaders, kinematics queries (course chapters 1 and 3).

Conventions: q [nq] and v [nv] are 1-D float arrays (rad or m); poses are 4x4 homogeneous
transforms ``T_world_frame`` (the notes' ^0T_n when the world is the base); Jacobians are 6 x nv with
rows [vx vy vz wx wy wz]: ``reference="world"`` is the course's Jacobian (velocity of the frame
origin and angular velocity, in world axes: Pinocchio's LOCAL_WORLD_ALIGNED), ``reference="local"``
the same in the frame's own axes (Pinocchio's LOCAL).
"""

from __future__ import annotations

import difflib
import hashlib
import html
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import yaml

from .._util import checks as _checks
from .._util.types import ArrayLike, PathLike
from ..dh.table import DHTable
from ..distributed import built
from ..errors import ArgumentError, FileError, FrameNotFound, MissingDependency, OptionError, RobotError
from ..limits import LIMIT_SLACK, MAX_SAMPLES
from ..urdf import check_model, from_dh, load
from ..urdf.ee import default_ee
from ..urdf.joints import JointKind, joint_kind
from ..urdf.read import find_srdf, package_roots, read_source
from . import sentinels as _sentinels
from .derivatives import RobotDerivatives
from .describe import robot_text
from .dynamics import FAST_PATH_ERRORS, RobotDynamics, mass_matrix_can_overflow, motor_terms
from .sampling import random_configurations
from .srdf import read_groups, state_configuration

_isfinite, _fsum, _ndarray, _as_array = math.isfinite, math.fsum, np.ndarray, _checks.as_float_array
_fkin, _place, _frame_jacobian = pin.forwardKinematics, pin.updateFramePlacement, pin.computeFrameJacobian
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: the Jacobian reference frames a user may name: "world" (LOCAL_WORLD_ALIGNED, the notes' ^0J) and "local"
REFERENCES = {"world": _LWA, "local": pin.ReferenceFrame.LOCAL}
#: default end-effector frames of the example-robot-data robots we name in the docs
NAMED_EE = {"panda": "panda_hand_tcp", "ur5": "tool0", "ur10": "tool0", "ur3": "tool0"}


def robots_dir() -> Path:
    """Directory of the bundled course robots (NAME.dh.yaml, NAME.urdf).

    Installed wheels carry them as ``manip/robots``; a checkout keeps them in ``urdf/``.
    """
    here = Path(__file__).resolve().parent.parent  # manip/
    for candidate in (here / "robots", here.parent / "urdf"):
        if candidate.is_dir():
            return candidate
    raise FileError("the bundled course robots are missing from this installation (manip/robots)")


def _did_you_mean(name: str, known: list[str]) -> str:
    """ " (did you mean 'puma560'?)" for a name that differs from a known one in case only (the
    Toolbox's ``Puma560``), or is close to up to three (difflib); else ""."""
    same = [k for k in known if k.lower() == name.lower()]
    close = same or difflib.get_close_matches(name.lower(), [k.lower() for k in known], n=3, cutoff=0.75)
    spelled = {k.lower(): k for k in known}
    return f" (did you mean {' or '.join(repr(spelled[c.lower()]) for c in close)}?)" if close else ""


def bundled_robots() -> list[str]:
    """Names of the bundled course robots."""
    return sorted(p.name[: -len(".dh.yaml")] for p in robots_dir().glob("*.dh.yaml"))


@dataclass(frozen=True)
class RobotSpec:
    """What rebuilds a :class:`Robot` in another process (a Dask worker): its DH table as YAML or its
    URDF text, with the end effector, name, package folders and SRDF path. ``key`` is a SHA-256 of
    that content: a worker keeps the Robot it built under it (:meth:`build`), so two specs of the
    same model share one Robot, whatever object they came from."""

    kind: str  # "dh" or "urdf"
    text: str
    ee: str
    name: str | None = None
    package_dirs: tuple[str, ...] = ()
    srdf: str | None = None
    free_flyer: bool = False
    urdf_dir: str | None = None  # the URDF file's folder: where its meshes may be (manip.urdf.geometry)

    @property
    def key(self) -> str:
        parts = (
            self.kind,
            self.text,
            self.ee,
            self.name or "",
            "\0".join(self.package_dirs),
            self.srdf or "",
            str(self.free_flyer),
            self.urdf_dir or "",
        )
        return hashlib.sha256("\x1f".join(parts).encode()).hexdigest()

    def build(self) -> Robot:
        """The Robot of this spec, built once per thread (:func:`manip.distributed.built`: kept for
        the thread's life, at most ``MAX_BUILT`` objects; one pin.Data is never shared by two threads)."""
        return built(self.key, self._construct)

    def _construct(self) -> Robot:
        if self.kind == "dh":
            return Robot.from_dh(DHTable.from_dict(yaml.safe_load(self.text)), ee=self.ee)
        root = pin.JointModelFreeFlyer() if self.free_flyer else None
        robot = Robot.from_urdf(
            self.text, list(self.package_dirs), ee=self.ee, name=self.name, root_joint=root, srdf=self.srdf
        )
        robot.urdf_dir = self.urdf_dir
        return robot


class Robot(RobotDynamics, RobotDerivatives):
    """One robot model (a ``pin.Model``) with its ``pin.Data``; answers kinematic questions.

    Build it with :meth:`load`, :meth:`from_urdf` or :meth:`from_dh`. The model belongs to the
    Robot (a copy is taken of a model you pass in); ``robot.model`` is exposed for raw Pinocchio calls
    and must not be modified.

    Example:
        >>> robot = Robot.load("planar2")
        >>> robot.nq, robot.ee
        (2, 'tool')
        >>> robot.fk([0.0, 0.0])[:3, 3].round(6).tolist()
        [2.0, 0.0, 0.0]
    """

    def __init__(
        self,
        model: pin.Model,
        ee: str | None = None,
        name: str | None = None,
        table: DHTable | None = None,
        urdf: str | None = None,
        package_dirs: list[str] | None = None,
        srdf: str | None = None,
        urdf_dir: str | None = None,
    ):
        self._model = pin.Model(model)
        if table is not None:  # motor data: rotor inertia into the model, friction kept here
            arm, *friction = motor_terms(table, self._model.nv)
            self._model.armature = arm
        else:
            friction = [np.zeros(self._model.nv)] * 3
        self._has_friction = any(x.any() for x in friction)
        # per joint (G^2 B, |G| Tc+, |G| Tc-) as Python floats: friction is a few float operations
        self._friction_terms = list(zip(*(x.tolist() for x in friction)))
        self._data = self._model.createData()
        self._frames = {f.name: k for k, f in enumerate(self._model.frames)}
        self.name = name or self._model.name
        self.table = table
        self.urdf = urdf
        self.package_dirs = list(package_dirs or [])
        #: the folder of the URDF file the robot was read from (None: from text or a DH table): its
        #: meshes must lie inside it or inside ``package_dirs`` (:func:`manip.urdf.geometry.mesh_file`)
        self.urdf_dir = None if urdf_dir is None else str(urdf_dir)
        #: path of the robot's SRDF (its disabled self-collision pairs), found beside the URDF, or None
        self.srdf = None if srdf is None else str(srdf)
        self._ee = self.frame_id(ee) if ee is not None else self.frame_id(default_ee(self._model))
        # the fast paths' finiteness tests read one entry of their result (_sentinels)
        k = _sentinels.find(self._model, self._data, self._ee)
        self._k_rnea, self._k_nle, self._k_gravity, self._k_coriolis = k["rnea"], k["nle"], k["gravity"], k["coriolis"]
        self._k_fk, self._k_jacobian = k["fk"], k["jacobian"]
        self._m_check = mass_matrix_can_overflow(self._model)  # the mass matrix's fast path sums M's diagonal

    # ---------------------------------------------------------------- loaders

    @classmethod
    def load(cls, name_or_path: str | os.PathLike, ee: str | None = None) -> Robot:
        """A bundled course robot by name, an example-robot-data robot by name, a URDF or a DH YAML file.

        Bare names are looked up in the bundled course robots first (:func:`bundled_robots`), then in
        example-robot-data ("panda", "ur5", ...).
        """
        s = str(name_or_path)
        if s.endswith((".yaml", ".yml")):
            return cls.from_dh(s, ee=ee)
        if s.endswith((".urdf", ".xml")) or os.sep in s:
            return cls.from_urdf(s, ee=ee)
        local = robots_dir() / f"{s}.dh.yaml"
        if local.exists():
            return cls.from_dh(local, ee=ee)
        return cls._from_example_robot_data(s, ee)

    @classmethod
    def _from_example_robot_data(cls, name: str, ee: str | None) -> Robot:
        try:
            from example_robot_data import robots_loader as rl
        except ImportError:  # pragma: no cover - a dependency
            raise MissingDependency(
                "example-robot-data-loaders is not installed: pip install example-robot-data-loaders",
                package="example-robot-data-loaders",
            ) from None
        if name not in rl.ROBOTS:
            raise ArgumentError(
                f"unknown robot {name!r}{_did_you_mean(name, [*bundled_robots(), *rl.ROBOTS])}: not a file, "
                f"not a bundled robot ({', '.join(bundled_robots())}) and not an example-robot-data robot "
                f"(e.g. panda, ur5; {len(rl.ROBOTS)} known: `manip robots` lists them all)",
                argument="name_or_path",
                value=name,
            )
        loader = rl.ROBOTS[name]
        if not loader.urdf_filename:
            raise RobotError(f"example-robot-data robot {name!r} has no URDF model", robot=name)
        rel = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
        model_path = loader.model_path or rl.getModelPath(rel)
        root = pin.JointModelFreeFlyer() if loader.free_flyer else None
        srdf = loader.srdf_filename and os.path.join(model_path, loader.path, loader.srdf_subpath, loader.srdf_filename)
        return cls.from_urdf(
            os.path.join(model_path, rel),
            package_dirs=[os.path.join(model_path, "../..")],
            ee=ee or NAMED_EE.get(name),
            name=name,
            root_joint=root,
            srdf=srdf if srdf and os.path.isfile(srdf) else None,
        )

    @classmethod
    def from_urdf(
        cls,
        path_or_xml: str | PathLike,
        package_dirs: list[str] | None = None,
        ee: str | None = None,
        name: str | None = None,
        root_joint: Any | None = None,
        srdf: str | os.PathLike | None = None,
        inertia_check: str | None = None,
    ) -> Robot:
        """A Robot from a URDF file or XML text, read strictly (see :func:`manip.urdf.load`).

        ``srdf``: the robot's SRDF (self-collision pairs to skip); by default ``NAME.srdf`` beside a
        URDF file ``NAME.urdf`` or in ``../srdf/`` (:func:`manip.urdf.read.find_srdf`).
        ``inertia_check``: ``"physical"`` or ``"psd"`` (:func:`manip.urdf.read.check_inertias`; None:
        as the file declares, see :func:`manip.urdf.load`).
        """
        xml, path = read_source(path_or_xml)
        model = load(xml if path is None else path, root_joint=root_joint, inertia_check=inertia_check)
        dirs = list(package_dirs or []) + (package_roots(xml, Path(path).parent) if path else [])
        if srdf is None and path is not None:
            srdf = find_srdf(path)
        folder = None if path is None else str(Path(path).parent.resolve())
        srdf = None if srdf is None else str(srdf)
        return cls(model, ee=ee, name=name, urdf=xml, package_dirs=dirs, srdf=srdf, urdf_dir=folder)

    @classmethod
    def from_dh(cls, table_or_path: DHTable | PathLike, ee: str | None = None) -> Robot:
        """A Robot from a :class:`~manip.dh.DHTable` or a DH YAML file, through :func:`manip.urdf.from_dh`.

        The default end effector is the ``tool`` frame; ``link{i}`` is DH frame i. The model's FK is
        compared with the table's DH product at a few configurations (:func:`manip.urdf.check_model`).

        Raises:
            DHTableError: the table is invalid, or the model built from it differs from its DH product.
        """
        table = table_or_path if isinstance(table_or_path, DHTable) else DHTable.load(table_or_path)
        xml = from_dh(table)
        model = load(xml, inertia_check=table.inertia_check)
        check_model(table, model)  # the model is the table's DH product, or a DHTableError says where not
        model.gravity.linear = np.array(table.gravity)
        return cls(model, ee=ee or "tool", name=table.name, table=table, urdf=xml)

    # ---------------------------------------------------------------- properties

    @property
    def model(self) -> pin.Model:
        """The Pinocchio model (read-only by contract: do not modify it)."""
        return self._model

    @property
    def data(self) -> pin.Data:
        """The Pinocchio data the queries use (its content changes with every query)."""
        return self._data

    @property
    def nq(self) -> int:
        return self._model.nq

    @property
    def nv(self) -> int:
        return self._model.nv

    @property
    def joint_names(self) -> list[str]:
        """Names of the movable joints, in the order of q."""
        return [n for n, j in zip(self._model.names[1:], self._model.joints[1:]) if j.nv > 0]

    @property
    def lower(self) -> np.ndarray:
        """Lower position limits [nq; rad or m] (a copy)."""
        return self._model.lowerPositionLimit.copy()

    @property
    def upper(self) -> np.ndarray:
        """Upper position limits [nq; rad or m] (a copy)."""
        return self._model.upperPositionLimit.copy()

    @property
    def velocity_limit(self) -> np.ndarray:
        """Velocity limits [nv; rad/s or m/s] (a copy)."""
        return self._model.velocityLimit.copy()

    @property
    def effort_limit(self) -> np.ndarray:
        """Effort limits [nv; N m or N] (a copy)."""
        return self._model.effortLimit.copy()

    @property
    def prismatic(self) -> np.ndarray:
        """[nv] bool: True for the velocity slots in metres (prismatic joints, and the translation of a
        free flyer, planar or translation joint), False for those in radians."""
        out = np.zeros(self._model.nv, dtype=bool)
        for j in self._model.joints[1:]:
            out[j.idx_v : j.idx_v + joint_kind(j).metres] = True  # (the table's leading slots in metres)
        return out

    @property
    def frame_names(self) -> list[str]:
        """Every frame of the model (links, joints, fixed joints), in model order."""
        return [f.name for f in self._model.frames]

    @property
    def link_names(self) -> list[str]:
        """The URDF links (Pinocchio BODY frames)."""
        return [f.name for f in self._model.frames if f.type == pin.FrameType.BODY]

    @property
    def ee(self) -> str:
        """Name of the default end-effector frame."""
        return self._model.frames[self._ee].name

    @property
    def mass(self) -> float:
        """Total mass [kg]."""
        return float(pin.computeTotalMass(self._model))

    def neutral(self) -> np.ndarray:
        """The zero (neutral) configuration [nq]."""
        return pin.neutral(self._model)

    def home(self) -> np.ndarray:
        """A configuration inside the joint limits to start from [nq]: the neutral one, except that a
        coordinate whose neutral value lies outside its (finite) limits is put at the middle of its
        range. The Panda's fourth joint, whose range is [-176, -4] deg, starts at -90 deg instead of 0."""
        q = pin.neutral(self._model)
        lo, hi = self._model.lowerPositionLimit, self._model.upperPositionLimit
        bounded = (np.abs(lo) < 1e300) & (np.abs(hi) < 1e300)  # (False for inf and NaN too)
        outside = bounded & ((q < lo) | (q > hi))
        q[outside] = 0.5 * (lo[outside] + hi[outside])
        return q

    @property
    def named_poses(self) -> dict[str, np.ndarray]:
        """The robot's named configurations {name: q [nq]} (new arrays): a DH table's
        ``configurations`` (the Puma's qz, qr, ...) and the SRDF's group states (the Panda's
        ``default``), a state of a group filling the joints outside it from :meth:`home`; an SRDF
        state of the same name as a table's replaces it. Not :meth:`poses`, which are frame poses.
        FileError: an SRDF state naming an unknown group or joint, or a value outside the limits."""
        out = {}
        if self.table is not None:
            out = {k: np.array(v, dtype=float) for k, v in self.table.configurations.items()}
        if self.srdf is not None:
            home = self.home()
            for name, (_, values) in self._srdf_groups.states.items():
                out[name] = state_configuration(self._model, home, values)
        return out

    def named_pose(self, name: str) -> np.ndarray:
        """The named configuration ``name`` [nq] (:attr:`named_poses`); ArgumentError naming the others."""
        poses = self.named_poses
        if name not in poses:
            named = f"one of the named poses: {', '.join(poses)}" if poses else f"a named pose ({self.name} has none)"
            raise ArgumentError(argument="name", value=name, expected=named)
        return poses[name]

    @property
    def groups(self) -> dict[str, list[str]]:
        """The SRDF's planning groups {name: [joint names]} (1-coordinate joints, in the model's
        order; {} without an SRDF): ``plan(..., group=name)`` plans those joints."""
        return {} if self.srdf is None else {k: list(v) for k, v in self._srdf_groups.groups.items()}

    @property
    def _srdf_groups(self):
        cached = getattr(self, "_srdf_cache", None)  # read once per SRDF path
        if cached is None or cached[0] != self.srdf:
            cached = (self.srdf, read_groups(str(self.srdf), self._model))
            self._srdf_cache = cached
        return cached[1]

    def random_q(self, rng: np.random.Generator | int | None = None, n: int | None = None) -> np.ndarray:
        """Random valid configuration(s): [nq], or [n, nq] when n is given.

        Each joint is sampled in its own space: uniformly within its limits (revolute, prismatic,
        the translation of a free flyer or planar joint), a uniform angle for a continuous or planar
        joint's rotation (stored as cos, sin), a uniform unit quaternion for a free flyer's or
        spherical joint's rotation. A coordinate whose limits do not bound it (a free flyer's default translation
        limits are +-1.8e308) has no uniform distribution: that raises, naming the joint.
        """
        if n is not None:
            n = _checks.integer(n, "n", 0, MAX_SAMPLES)
        return random_configurations(self._model, self.name, _checks.rng(rng, "rng"), n)

    # ---------------------------------------------------------------- kinematics

    def frame_id(self, frame: str | None = None) -> int:
        """Index of ``frame`` in ``model.frames`` (default: the end effector); FrameNotFound lists them all."""
        if frame is None:
            return self._ee
        try:
            return self._frames[frame]
        except (KeyError, TypeError):
            raise FrameNotFound(frame, self._frames) from None

    def within_limits(self, q: np.ndarray, slack: float = LIMIT_SLACK) -> Any:
        """Whether ``q`` [nq] (-> bool) or each row of ``Q`` [N x nq] (-> [N] bool) lies inside the
        position limits, each widened by ``slack`` [rad or m]: the one test of "inside the limits" that
        IK, planning and the dense check share. NaN is outside. No validation (a fast path: pass an
        array that :meth:`check_q` accepted)."""
        model = self._model
        inside = (q >= model.lowerPositionLimit - slack) & (q <= model.upperPositionLimit + slack)
        return bool(inside.all()) if inside.ndim == 1 else inside.all(axis=1)

    def check_q(self, q: ArrayLike, name: str = "q") -> np.ndarray:
        """``q`` as a float array of nq finite values; ShapeError naming ``name`` otherwise."""
        return _checks.array(q, (self._model.nq,), name)

    def check_v(self, v: ArrayLike, name: str = "v") -> np.ndarray:
        """``v`` (a velocity, acceleration or torque) as nv finite values; ShapeError naming ``name``."""
        return _checks.array(v, (self._model.nv,), name)

    def chain_joint_ids(self, frame: str | None = None) -> list[int]:
        """Pinocchio ids of the joints that move ``frame`` (default: the end effector), root first: the
        chain from the base to it (the Panda's hand: its seven arm joints, not its fingers)."""
        j, out = self._model.frames[self.frame_id(frame)].parentJoint, []
        while j > 0:
            out.append(j)
            j = self._model.parents[j]
        return out[::-1]

    def chain_joints(self, frame: str | None = None) -> list[int]:
        """Indices in v of the joints of :meth:`chain_joint_ids`, root first."""
        joints = self._model.joints
        return [i for j in self.chain_joint_ids(frame) for i in range(joints[j].idx_v, joints[j].idx_v + joints[j].nv)]

    def fk(self, q: ArrayLike, frame: str | None = None) -> np.ndarray:
        """Pose ``T_world_frame`` [4x4] of ``frame`` (default: the end effector) at ``q`` [nq].

        For a DH robot, ``fk(q, "link{i}")`` is the notes' base @ ^0T_i and ``fk(q)`` is
        ``table.fk(q)`` (notes, chapter 3).
        """
        if frame is None:
            fid, k = self._ee, self._k_fk
        else:
            fid, k = self.frame_id(frame), None
        if type(q) is not _ndarray:  # a list or tuple of reals takes the fast path too
            q = _as_array(q)
        try:  # fast path: Pinocchio checks the size, one finiteness test (see dynamics.py)
            _fkin(self._model, self._data, q)
            if k is not None:  # the sentinel entry of the end effector's pose
                T = _place(self._model, self._data, fid).homogeneous
                if _isfinite(T.item(k)) and q.ndim == 1:  # type: ignore[union-attr]
                    return T
            elif _isfinite(_fsum(q.tolist())):  # type: ignore[union-attr]
                return _place(self._model, self._data, fid).homogeneous
        except FAST_PATH_ERRORS:  # re-validated below, with an error naming the argument
            pass
        _fkin(self._model, self._data, self.check_q(q))
        return _place(self._model, self._data, fid).homogeneous

    def poses(self, q: ArrayLike) -> dict[str, np.ndarray]:
        """``{frame: T_world_frame}`` [4x4] of every frame at ``q``."""
        pin.framesForwardKinematics(self._model, self._data, self.check_q(q))
        return {f.name: self._data.oMf[k].homogeneous for k, f in enumerate(self._model.frames)}

    def jacobian(self, q: ArrayLike, frame: str | None = None, reference: str = "world") -> np.ndarray:
        """Geometric Jacobian [6 x nv] of ``frame`` at ``q``: rows [vx vy vz wx wy wz].

        ``reference="world"``: velocity of the frame's origin and angular velocity in world axes (the
        course's Jacobian, notes chapter 5); ``"local"``: the same in the frame's own axes.
        """
        if frame is None and reference == "world":
            fid, rf, k = self._ee, _LWA, self._k_jacobian
        else:
            rf = REFERENCES.get(reference) if isinstance(reference, str) else None
            if rf is None:
                raise OptionError("reference", reference, REFERENCES)
            fid, k = self.frame_id(frame), None
        if type(q) is not _ndarray:  # a list or tuple of reals takes the fast path too
            q = _as_array(q)
        try:
            J = _frame_jacobian(self._model, self._data, q, fid, rf)
            if k is not None:  # the sentinel entry (a 2-D J)
                if _isfinite(J.item(k)) and q.ndim == 1:  # type: ignore[union-attr]
                    return J
            elif _isfinite(_fsum(q.tolist())) and J.ndim == 2:  # type: ignore[union-attr]
                return J
        except FAST_PATH_ERRORS:  # re-validated below, with an error naming the argument
            pass
        J = _frame_jacobian(self._model, self._data, self.check_q(q), fid, rf)
        return J if J.ndim == 2 else J.reshape(6, 1)  # eigenpy returns 6 x 1 as a 1-D array

    def spec(self) -> RobotSpec:
        """A :class:`RobotSpec` that rebuilds this robot elsewhere (a Dask worker); RobotError for a
        Robot built from a bare Pinocchio model (no URDF text or DH table to send)."""
        if self.table is not None:
            return RobotSpec("dh", self.table.to_yaml(), self.ee, self.name)
        if self.urdf is None:
            raise RobotError(
                f"{self.name}: built from a Pinocchio model without its URDF: it cannot be sent to "
                "workers (load it with Robot.load/from_urdf/from_dh)",
                robot=self.name,
            )
        free = self._model.njoints > 1 and joint_kind(self._model.joints[1]) is JointKind.FREE_FLYER
        dirs = tuple(self.package_dirs)
        return RobotSpec("urdf", self.urdf, self.ee, self.name, dirs, self.srdf, free, self.urdf_dir)

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, nq={self.nq}, ee={self.ee!r})"

    def describe(self) -> str:
        """The robot as ``manip info`` and ``print(robot)`` show it: DOF, mass, end effector, each
        joint's type and limits (deg and m), and for a DH robot its DH table (:meth:`DHTable.describe`)."""
        return robot_text(self)

    def __str__(self) -> str:
        return self.describe()

    def _repr_html_(self) -> str:
        """Jupyter: the same table as ``print(robot)``, preformatted."""
        return f"<pre>{html.escape(str(self))}</pre>"


__all__ = ["Robot", "RobotSpec", "default_ee", "bundled_robots", "robots_dir", "NAMED_EE"]
