"""MeshCat in the browser: a live view of a Robot, animations, and one self-contained HTML page.

The viewer starts its own MeshCat server process bound to 127.0.0.1 only (meshcat's stock launcher
listens on every interface and stops once nobody reads its output pipes: here stdout and stderr are
drained by a thread), draws the robot through Pinocchio's MeshcatVisualizer (the meshes of a URDF
robot, the converter's cylinders for a DH robot), and stops the server on :meth:`Viewer.close` (or
at the end of a ``with`` block).

Example:
    >>> from manip import Robot
    >>> with Viewer(Robot.load("planar2"), verbose=False) as viewer:  # doctest: +SKIP
    ...     viewer.display([0.3, 0.5])
    ...     viewer.save_html("planar2.html")
"""

from __future__ import annotations

import contextlib
import html
import io
import os
import webbrowser
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .._util.checks import array, positive
from .._util.checks import scene as checked_scene
from .._util.io import write_atomic
from .._util.types import ArrayLike
from ..collision.spheres import SphereModel, sphere_model
from ..errors import ArgumentError, ArgumentTypeError, FrameNotFound, MissingDependency, RobotError
from ..limits import MAX_FPS, MAX_FRAMES, check_count, check_rate
from ..sim import SimResult
from ..trajectory import Trajectory
from ..urdf.geometry import build_geometry
from . import drawing as _shapes
from . import meshes as _meshes
from . import page as _page
from . import teach as _teach
from . import voxels as _voxels
from .server import Server

if TYPE_CHECKING:
    from ..collision import Scene
    from ..robot.robot import Robot
    from ..workspace import ReachabilityMap

_CAMERA = "/Cameras/default"


def _imports():
    try:
        import meshcat
        import meshcat.animation  # noqa: F401
        import meshcat.geometry  # noqa: F401
        from pinocchio.visualize import MeshcatVisualizer
    except ImportError as exc:  # pragma: no cover - a dependency
        raise MissingDependency(f"the viewer needs meshcat: pip install meshcat ({exc})", package="meshcat") from None
    return meshcat, pin, MeshcatVisualizer


class Viewer:
    """A MeshCat view of ``robot`` on a loopback-only server; prints its URL unless ``verbose=False``.

    Args:
        robot: a :class:`~manip.robot.Robot` (its URDF gives the visuals).
        open: open the page in the default browser.
    """

    def __init__(self, robot: Robot, open: bool = False, verbose: bool = True):
        meshcat, pin, MeshcatVisualizer = _imports()
        self.robot = robot
        self._pin = pin
        self.visual_model = _visual_model(robot, pin)  # checked first: a refused mesh starts no server
        self._server = Server()

        with contextlib.redirect_stdout(io.StringIO()):  # meshcat's own "You can open ..." banner
            self.meshcat = meshcat.Visualizer(zmq_url=self._server.zmq_url)
        # no collision model: Pinocchio would draw every mesh a second time, hidden (half the page)
        self._viz = MeshcatVisualizer(robot.model, None, self.visual_model)
        self._viz.initViewer(viewer=self.meshcat, loadModel=False)
        self._root = robot.name or "robot"
        self._viz.loadViewerModel(rootNodeName=self._root)
        self._compact_meshes()
        self._visual_data = self.visual_model.createData()
        self._data = robot.model.createData()
        self._frames: dict[str, int] = {}  # frames drawn by show_frames: node name -> frame id
        # the frames' labels: node -> (frame, rise [m], height [m], width / height)
        self._labels: dict[str, tuple[str, float, float, float]] = {}
        self._obstacles_shown = False
        self._spheres: dict[str, int] = {}  # the sphere model's groups drawn by show_spheres: node -> joint id
        self._held: dict[str, tuple[int, np.ndarray]] = {}  # attached objects: node -> (joint, placement)
        self._last_q: np.ndarray | None = None
        self.set_camera()
        _shapes.floor_grid(self.meshcat, _shapes.reach(robot))
        self.display(
            robot.home()
            if robot.table is None or not robot.table.configurations
            else np.array(next(iter(robot.table.configurations.values())))
        )
        if verbose:
            print(f"MeshCat viewer of {robot.name}: {self.url}")
        if open:
            webbrowser.open(self.url, new=2)

    def _compact_meshes(self) -> None:
        """Each Collada visual redrawn as indexed, quantized meshes (:mod:`.meshes`: the same
        triangles and colours, a quarter of the bytes, no XML to parse in the page); a file outside
        the subset read there keeps Pinocchio's Collada object."""
        cache: dict[str, dict | None] = {}
        for obj in self.visual_model.geometryObjects:
            path = getattr(obj, "meshPath", "")
            if not path.lower().endswith(".dae") or getattr(obj, "overrideMaterial", False):
                continue
            if path not in cache:
                cache[path] = _meshes.collada_object(path)
            compact = cache[path]
            if compact is not None:
                node = self.meshcat[self._viz.getViewerNodeName(obj, self._pin.GeometryType.VISUAL)]
                node.window.send(_SetObject(node.path.lower(), compact))

    # ---------------------------------------------------------------- basics

    @property
    def url(self) -> str:
        """The page to open (http://127.0.0.1:PORT/static/)."""
        return self._server.web_url

    @property
    def server_pid(self) -> int:
        return self._server.pid

    def close(self) -> None:
        """Stop the server (no process or port is left behind)."""
        self._server.stop()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def set_camera(self, position: ArrayLike | None = None, target: ArrayLike | None = None) -> None:
        """Place the camera at ``position`` [m, world], looking at ``target`` (default: the centre
        of the robot's frames at its neutral pose, so that the robot fills the middle of the page).
        Pinocchio's setCameraPosition fails with meshcat 0.3.2: the camera node is set directly, and
        the saved page (:meth:`static_html`) sets the orbit controls' target, which meshcat-python cannot."""
        reach = _shapes.reach(self.robot)
        if target is None:
            P = np.array([T[:3, 3] for T in self.robot.poses(self.robot.neutral()).values()])
            target = 0.5 * (P.min(axis=0) + P.max(axis=0))
        self._target = np.asarray(target, dtype=float)
        position = (
            self._target + np.array([1.25, 1.0, 0.45]) * reach if position is None else np.asarray(position, float)
        )
        # meshcat's camera is a child of /Cameras/default/rotated, whose frame is y-up
        self.meshcat[_CAMERA + "/rotated/<object>"].set_property("position", [float(x) for x in _shapes.y_up(position)])

    def display(self, q: ArrayLike) -> None:
        """Show the robot at configuration q [nq] (and the frames drawn by :meth:`show_frames` with it)."""
        q = self.robot.check_q(q)
        self._viz.display(q)
        self._last_q = q
        for path, T in {**self._frame_poses(q), **self._sphere_poses(q)}.items():
            self.meshcat[path].set_transform(T)

    def _frame_poses(self, q) -> dict[str, np.ndarray]:
        """World poses of the frames drawn by show_frames at q (their nodes carry the axes and labels)."""
        if not self._frames:
            return {}
        pin, model = self._pin, self.robot.model
        pin.forwardKinematics(model, self._data, q)
        out = {
            f"frames/{name}": pin.updateFramePlacement(model, self._data, fid).homogeneous
            for name, fid in self._frames.items()
        }
        for path, (name, up, height, aspect) in self._labels.items():
            out[path] = _shapes.label_pose(out[f"frames/{name}"][:3, 3], up, height, aspect)
        return out

    def _transforms(self, q) -> dict[str, np.ndarray]:
        pin = self._pin
        pin.forwardKinematics(self.robot.model, self._data, q)
        pin.updateGeometryPlacements(self.robot.model, self._data, self.visual_model, self._visual_data)
        out = {}
        for k, obj in enumerate(self.visual_model.geometryObjects):
            name = self._viz.getViewerNodeName(obj, pin.GeometryType.VISUAL)
            S = np.diag(np.concatenate([obj.meshScale, [1.0]]))
            out[name] = self._visual_data.oMg[k].homogeneous @ S
        out.update(self._frame_poses(q))  # the frames move with their links, in the animation too
        out.update(self._sphere_poses(q))
        return out

    def _sphere_poses(self, q) -> dict[str, np.ndarray]:
        """World poses of the joints whose spheres show_spheres drew (each group's node), and of the
        attached objects show_scene drew (T_world_joint times the object's placement)."""
        if not self._spheres and not self._held:
            return {}
        self._pin.forwardKinematics(self.robot.model, self._data, q)
        out = {path: self._data.oMi[j].homogeneous for path, j in self._spheres.items()}
        out.update({path: self._data.oMi[j].homogeneous @ M for path, (j, M) in self._held.items()})
        return out

    # ---------------------------------------------------------------- decorations

    def show_frames(
        self, frames: list[str] | None = None, q: ArrayLike | None = None, scale: float | None = None
    ) -> None:
        """Draw x (red), y (green), z (blue) axes at ``frames`` (default: the DH frames link0..link{n}
        and the tool of a DH robot, else every joint), labelled as in the notes' frame figures ({0},
        {1}, ..., {tool}), with axes thick enough to see beside the links (``scale``: their length
        [m], default 12% of the reach). The frames belong to their links: :meth:`display` and
        :meth:`play` move them with the robot. The "frames" entry of MeshCat's controls hides them."""
        import meshcat.geometry as g

        q = self.robot.home() if q is None else self.robot.check_q(q)
        if frames is None:
            frames = (
                [f"link{i}" for i in range(self.robot.table.n + 1)] + ["tool"]
                if self.robot.table
                else self.robot.joint_names
            )
        known = set(self.robot.frame_names)
        length = float(scale or 0.2 * _shapes.reach(self.robot))
        radius = 0.04 * length
        for name in frames:
            if name not in known:
                raise FrameNotFound(name, known)
        stack = _shapes.stacking(self.robot, frames, near=length)  # labels a frame's length apart or less
        for name in frames:
            base = f"frames/{name}"
            axes = (("x", 0xE03030, _shapes.ROT_Y_TO_X), ("y", 0x30B030, np.eye(4)), ("z", 0x3060E0, _shapes.Y_TO_Z))
            for axis, color, R in axes:
                node = self.meshcat[f"{base}/{axis}"]  # meshcat's cylinder runs along its y axis
                node.set_object(g.Cylinder(length, radius), g.MeshLambertMaterial(color=color))
                T = R.copy()
                T[:3, 3] = R[:3, :3] @ np.array([0.0, 0.5 * length, 0.0])
                node.set_transform(T)
            # a sprite facing the camera, stacked along world z when frames share an origin (the
            # Puma's {4} {5} {6} at the wrist), beside the origin rather than on it
            payload, aspect = _shapes.sprite(_shapes.frame_label(name))
            node = self.meshcat[f"frames/labels/{name}"]
            node.window.send(_SetObject(node.path.lower(), payload))
            self._labels[f"frames/labels/{name}"] = (name, (0.3 + 0.4 * stack[name]) * length, 0.34 * length, aspect)
            self._frames[name] = self.robot.frame_id(name)
        for path, T in self._frame_poses(q).items():
            self.meshcat[path].set_transform(T)

    def show_scene(self, scene: Scene, color: int | None = None, opacity: float = 0.7, labels: bool = True) -> None:
        """Draw the obstacles of a :class:`~manip.collision.Scene` (live, and kept by :meth:`save_html`),
        each in its own colour (:data:`~.drawing.PALETTE` by obstacle index, or ``color`` for all)
        and, with ``labels``, its name above it (a label facing the camera)."""
        import meshcat.geometry as g

        scene = checked_scene(scene, optional=False)
        self._obstacles_shown = self._obstacles_shown or bool(scene.obstacles) or bool(scene.attached)
        for k, ob in enumerate(scene.obstacles.values()):
            shade = _shapes.PALETTE[k % len(_shapes.PALETTE)] if color is None else int(color)
            material = g.MeshLambertMaterial(color=shade, opacity=opacity, transparent=opacity < 1.0)
            if labels:
                self._obstacle_label(ob)
            if ob.kind == "plane":  # a slab reaching past the robot, its top face the plane
                box, T = _shapes.plane_box(ob, 1.5 * _shapes.reach(self.robot))
                self.meshcat[f"obstacles/{ob.name}"].set_object(box, material)
                self.meshcat[f"obstacles/{ob.name}"].set_transform(T)
                continue
            if ob.kind == "point_cloud" and ob.points is not None:  # its points, as wide as their inflation
                self.meshcat[f"obstacles/{ob.name}"].set_object(_shapes.cloud_points(ob, shade))
                self.meshcat[f"obstacles/{ob.name}"].set_transform(np.array(ob.T))
                continue
            for suffix, shape, T_local in self._shape_nodes(ob):
                node = self.meshcat[f"obstacles/{ob.name}{suffix}"]
                node.set_object(shape, material)
                node.set_transform(np.array(ob.T) @ T_local)
        self._show_attached(scene, color, opacity)

    def _shape_nodes(self, ob) -> list:
        """[(node suffix, meshcat geometry, pose in the object's frame)] of a bounded obstacle's shape."""
        import meshcat.geometry as g

        if ob.kind == "box":
            return [("", g.Box(list(ob.size)), np.eye(4))]
        if ob.kind == "sphere":
            return [("", g.Sphere(ob.size[0]), np.eye(4))]
        if ob.kind in ("cylinder", "capsule"):  # meshcat's cylinder runs along its y axis
            r, length = ob.size
            out = [("", g.Cylinder(length, r), _shapes.Y_TO_Z)]
            if ob.kind == "capsule":
                out += [
                    (f"_{end}", g.Sphere(r), _shapes.translate_z(z))
                    for end, z in (("a", length / 2), ("b", -length / 2))
                ]
            return out
        return [("", _shapes.mesh_geometry(ob), np.diag([*ob.scale, 1.0]))]

    def _show_attached(self, scene: Scene, color: int | None, opacity: float) -> None:
        """The scene's attached objects, each under a node that moves with its link (display, play)."""
        import meshcat.geometry as g

        self.meshcat["attached"].delete()
        self._held = {}
        shade = 0xE08A1E if color is None else int(color)
        material = g.MeshLambertMaterial(color=shade, opacity=opacity, transparent=opacity < 1.0)
        objs = {o.name: o for o in scene.geometry_model.geometryObjects}
        for name, at in scene.attached.items():
            for suffix, shape, T_local in self._shape_nodes(at.obstacle):
                node = self.meshcat[f"attached/{name}/shape{suffix}"]
                node.set_object(shape, material)
                node.set_transform(T_local)
            self._held[f"attached/{name}"] = (objs[name].parentJoint, objs[name].placement.homogeneous)
        self.display(self.robot.home() if self._last_q is None else self._last_q)

    def show_spheres(
        self,
        spheres: SphereModel | Scene | None = None,
        visible: bool = True,
        color: int = 0x22AA88,
        opacity: float = 0.35,
    ) -> int:
        """Draw the robot's sphere model (:func:`~manip.collision.sphere_model`: a SphereModel, or a
        Scene's; default: the robot's own) as translucent spheres that move with their joints (in
        :meth:`display`, :meth:`play` and :meth:`save_html`); the "spheres" entry of MeshCat's controls
        toggles them, as ``visible`` does (``show_spheres(visible=False)`` hides the model drawn).
        Returns the number of spheres drawn."""
        import meshcat.geometry as g

        root = self.meshcat["spheres"]
        if spheres is None and self._spheres:
            root.set_property("visible", bool(visible))
            return 0
        given = self.robot if spheres is None else spheres
        model = spheres if isinstance(spheres, SphereModel) else sphere_model(given)
        if model.joint.size and int(model.joint.max()) >= self.robot.model.njoints:
            raise ArgumentError(argument="spheres", value=model, expected=f"the sphere model of {self.robot.name}")
        root.delete()
        self._spheres = {}
        material = g.MeshLambertMaterial(color=int(color), opacity=float(opacity), transparent=opacity < 1.0)
        names = self.robot.model.names
        for k, (j, c, r) in enumerate(zip(model.joint.tolist(), model.centre, model.radius.tolist())):
            group = f"spheres/{names[j]}"
            self._spheres[group] = j
            node = self.meshcat[f"{group}/{k}"]
            node.set_object(g.Sphere(r), material)
            node.set_transform(_shapes.translate(c))
        q = self.robot.home()
        for path, T in self._sphere_poses(q).items():
            self.meshcat[path].set_transform(T)
        root.set_property("visible", bool(visible))
        return len(model)

    def _obstacle_label(self, ob) -> None:
        """The obstacle's name on a sprite above its centre (a plane's: above its point nearest the
        robot's base), a label as high as a frame's."""
        payload, aspect = _shapes.sprite(ob.name)
        node = self.meshcat[f"obstacles/labels/{ob.name}"]
        node.window.send(_SetObject(node.path.lower(), payload))
        height = 0.05 * _shapes.reach(self.robot)
        T = np.array(ob.T)
        top = T[:3, 3] + [0.0, 0.0, _half_height(ob) + 0.8 * height]
        if ob.kind == "point_cloud" and ob.points is not None:  # above the cloud's middle
            lo, hi = ob.points.min(axis=0), ob.points.max(axis=0)
            top = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2] + ob.size[0] + 0.8 * height])
        node.set_transform(_shapes.label_pose(top, 0.0, height, aspect))

    def highlight(self, scene: Scene, q: ArrayLike, color: int = 0xFF2222) -> list[tuple[str, str]]:
        """Show the robot at q with its colliding links drawn over in translucent red (a copy of each of
        their visual shapes); returns the colliding pairs (:meth:`Scene.collisions`)."""
        import meshcat.geometry as g

        scene = checked_scene(scene, robot=self.robot, optional=False)
        q = self.robot.check_q(q)
        pairs = scene.collisions(q)
        self.display(q)
        bodies = {b for pair in pairs for b in pair}
        self.meshcat["highlight"].delete()
        material = g.MeshLambertMaterial(color=color, opacity=0.8, transparent=True)
        placed = self._transforms(q)
        for obj in self.visual_model.geometryObjects:
            link = self.robot.model.frames[obj.parentFrame].name
            if link not in bodies and link.removesuffix("_root") not in bodies:
                continue
            shape = _shapes.primitive(obj)
            if shape is None:
                continue
            name = self._viz.getViewerNodeName(obj, self._pin.GeometryType.VISUAL)
            node = self.meshcat[f"highlight/{name.replace('/', '_')}"]
            node.set_object(shape[0], material)
            node.set_transform(placed[name] @ shape[1])
        return pairs

    def trace(self, points: ArrayLike, color: int = 0xDD2222, name: str = "trace") -> None:
        """Draw a polyline through points [N x 3, m, world] (e.g. an end-effector path)."""
        import meshcat.geometry as g

        P = array(points, (-1, 3), "points")
        geometry = g.PointsGeometry(P.T.astype(np.float32))
        self.meshcat[f"traces/{name}"].set_object(g.Line(geometry, g.LineBasicMaterial(color=color, linewidth=2)))

    def show_map(
        self,
        map: ReachabilityMap,
        min_reachability: float = 0.0,
        floor: bool | float | None = True,
        opacity: float = _voxels.OPACITY,
        name: str = "reachability",
    ) -> int:
        """Draw a :class:`~manip.workspace.ReachabilityMap`'s reached voxels (index above
        ``min_reachability``) as the workspace page does (:func:`manip.viewer.voxels.show`): translucent
        points coloured by their index (viridis: dark for few orientations, yellow for all), none below
        the floor where the base stands (``floor=True``; a height [m]; None: every voxel). Kept in
        :meth:`save_html`; :func:`manip.viewer.voxels.save_page` adds the legend and the cut-away panel.
        Returns the number of points drawn."""
        drawn = _voxels.show(self, map, min_reachability, floor=floor, opacity=opacity, name=name)
        return int(drawn["drawn"])

    # ---------------------------------------------------------------- motion

    def play(
        self, motion: Trajectory | SimResult, fps: float = 30.0, loop: bool = True, force_scale: float | None = None
    ) -> None:
        """Animate a Trajectory or a SimResult at ``fps`` frames per second of motion time.

        A SimResult with contact (``simulate(..., contact=)``) also shows the contact point (red) and
        the contact force on the robot as an arrow from it, ``force_scale`` [m/N] long per newton
        (default: the largest force drawn a third of the robot's reach long), moving with the robot.
        The animation lives in the scene: the live page can play, pause and scrub it, and
        :meth:`save_html` keeps it.
        """
        import meshcat.animation as ma

        t, Q = _frames(motion, fps, self.robot.nq)
        contact = getattr(motion, "contact", None) if isinstance(motion, SimResult) else None
        if contact is not None:
            at = np.clip(np.searchsorted(motion.t, t - 1e-12), 0, len(motion.t) - 1)  # type: ignore[union-attr]
            points, forces = contact.point[at], contact.wrench_world[at, :3]
            reach = _shapes.reach(self.robot)
            if force_scale is None:
                peak = float(np.nanmax(np.linalg.norm(forces, axis=1), initial=0.0))
                force_scale = reach / 3 / peak if peak > 0 else 0.0
            scale = float(positive(force_scale, "force_scale", allow_zero=True))
            _shapes.contact_nodes(self.meshcat, 0.02 * reach)
        anim = ma.Animation(default_framerate=float(fps))
        for k, q in enumerate(Q):
            with anim.at_frame(self.meshcat, k) as frame:
                for name, T in self._transforms(q).items():
                    frame[name].set_transform(T)
                if contact is not None:
                    _shapes.contact_frame(frame, points[k], forces[k], scale)
        # three.js repeats a looping clip `repetitions` times: Infinity (a msgpack float) loops forever
        self.meshcat.set_animation(anim, play=True, repetitions=float("inf") if loop else 1)

    def static_html(self) -> str:
        """One self-contained HTML page of the current scene (animation included), usable offline."""
        page = _page.compact(self.meshcat.static_html())
        target = [float(x) for x in _shapes.y_up(self._target)]
        x, y, z = target
        script = (
            f"<script>(function f() {{ if (typeof viewer === 'undefined' || !viewer.controls) "
            f"{{ setTimeout(f, 50); return; }} viewer.controls.target.set({x}, {y}, {z}); "
            "viewer.controls.update(); viewer.set_dirty(); })();</script>"
        )
        return page.replace("</body>", script + "</body>") if "</body>" in page else page + script

    def save_html(self, path: str | os.PathLike, force: bool = False) -> Path:
        """Write :meth:`static_html` to ``path`` atomically; returns the path. An existing file is
        replaced only with ``force=True`` (FileError otherwise), as every writer of manip does."""
        return write_atomic(path, self.static_html(), force=force)

    def teach(self, q: ArrayLike | None = None) -> str:
        """The teach page: this viewer's scene as one self-contained HTML page with a slider (and a
        number box) per joint within its limits, in deg or m, starting at ``q`` (default: the robot's
        :meth:`~manip.robot.Robot.home`, the panel saying why when it is not the neutral pose); the
        end effector's pose read out live (position, the X-Y-Z fixed angles by
        :func:`~manip.spatial.rot_to_euler`'s convention, gimbal lock included, as ``manip fk``
        prints them; the 4x4 matrix); the named poses as buttons; the
        DH table of a DH robot; the manipulability and a "near a singularity" flag; the frames and
        obstacles drawn here toggled. Forward kinematics runs in the page, from the model's kinematic
        tree exported here: no server is needed (``manip teach ROBOT``)."""
        q = self.robot.home() if q is None else self.robot.check_q(q)
        kinematics = _teach.kinematics(
            self.robot,
            self.visual_model,
            self._viz.getViewerNodeName,
            self._frames,
            self._labels,
            self._obstacles_shown,
            q,
            self._pin,
        )
        return _teach.page(self.static_html(), kinematics)

    def _repr_html_(self) -> str:
        """Jupyter: the scene inline, as an iframe whose ``srcdoc`` is :meth:`static_html` (it works
        offline and in a saved notebook; the live view stays at :attr:`url`)."""
        page = html.escape(self.static_html(), quote=True)
        return f'<iframe srcdoc="{page}" style="width: 100%; height: 480px; border: 0"></iframe>'


def _half_height(ob) -> float:
    """How far an obstacle reaches above its centre along world z [m] (a bound for a label's place)."""
    size = np.asarray(ob.size, dtype=float)
    if ob.kind == "box":
        return float(0.5 * np.abs(np.array(ob.T)[2, :3]) @ size)
    if ob.kind == "sphere":
        return float(size[0])
    if ob.kind in ("cylinder", "capsule"):
        return float(size[0] + 0.5 * size[1])
    if ob.kind == "plane":
        return 0.0
    return float(np.max(np.abs(size))) if size.size else 0.1


class _SetObject:
    """A ``set_object`` command of a ready three.js JSON object (meshcat-python's ``window.send``
    takes anything with ``lower()``)."""

    def __init__(self, path: str, obj: dict):
        self.path, self.obj = path, obj

    def lower(self) -> dict:
        return {"type": "set_object", "path": self.path, "object": self.obj}


def _visual_model(robot, pin):
    if robot.urdf is None:
        raise RobotError(
            f"{robot.name}: the viewer needs the robot's URDF (load it with Robot.load/from_urdf/from_dh)",
            robot=robot.name,
        )

    # the meshes checked (inside the URDF's folder or its packages) are the files read and embedded
    return build_geometry(
        robot.model, robot.urdf, "visual", getattr(robot, "urdf_dir", None), robot.package_dirs, robot.name
    )


def _frames(motion, fps: float, nq: int):
    fps = check_rate("fps", fps, MAX_FPS)
    if isinstance(motion, (Trajectory, SimResult)):
        duration = motion.duration if isinstance(motion, Trajectory) else float(motion.t[-1])
        check_count("fps", fps, duration * fps + 1, MAX_FRAMES, "animation frames")
    if isinstance(motion, Trajectory):
        t = np.arange(0.0, motion.duration + 1e-12, 1.0 / fps)
        return t, motion(t)[0]
    if isinstance(motion, SimResult):
        t = np.arange(0.0, motion.t[-1] + 1e-12, 1.0 / fps)
        Q = np.column_stack([np.interp(t, motion.t, motion.q[:, j]) for j in range(nq)])
        return t, Q
    raise ArgumentTypeError("motion", "a Trajectory or a SimResult", type(motion).__name__, motion)


__all__ = ["Viewer"]
