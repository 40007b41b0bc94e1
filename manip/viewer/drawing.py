"""What the viewer draws, as meshcat geometry (private): a URDF's visual shapes and meshes, the frames'
axes and their labels (the notes' {0}, {1}, ..., {tool}), and the transforms between meshcat's and
manip's axes. meshcat and PIL are imported where they are used."""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from ..errors import ArgumentError


def primitive(obj):
    """(meshcat geometry, 4x4 correction) of a visual GeometryObject; the correction undoes the mesh
    scale that :meth:`Viewer._transforms` applies and turns meshcat's y-axis cylinder onto z."""
    import meshcat.geometry as g

    shape, kind = obj.geometry, type(obj.geometry).__name__
    unscale = np.diag([1.0 / s if s else 1.0 for s in obj.meshScale] + [1.0])
    if kind == "Box":
        return g.Box(list(2 * shape.halfSide)), unscale
    if kind == "Sphere":
        return g.Sphere(shape.radius), unscale
    if kind == "Cylinder":
        return g.Cylinder(2 * shape.halfLength, shape.radius), unscale @ Y_TO_Z
    path = getattr(obj, "meshPath", "")
    loader = mesh_loader(path)
    return (loader.from_file(path), np.eye(4)) if loader and os.path.isfile(path) else None


def mesh_loader(path: str):
    """meshcat's loader class for a mesh file by its suffix (.stl, .obj, .dae), or None."""
    import meshcat.geometry as g

    return {".stl": g.StlMeshGeometry, ".obj": g.ObjMeshGeometry, ".dae": g.DaeMeshGeometry}.get(
        Path(path).suffix.lower()
    )


Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])  # meshcat's cylinder axis y -> z


def translate_z(z: float) -> np.ndarray:
    T = np.eye(4)
    T[2, 3] = z
    return T


def mesh_geometry(ob):
    loader = mesh_loader(ob.path)
    if loader is None:
        raise ArgumentError(
            f"viewer: obstacle {ob.name!r}: meshcat shows .stl, .obj and .dae meshes, not {Path(ob.path).suffix}",
            argument="scene",
        )
    return loader.from_file(ob.path)


def stacking(robot, frames: list[str]) -> dict[str, int]:
    """Per frame, how many of the frames before it share its origin at every configuration (tested at
    the neutral pose and two random ones: the DH structure, like a spherical wrist's, not a pose)."""
    Q = [robot.neutral(), *robot.random_q(np.random.default_rng(0), 2)]
    origins = {name: np.array([robot.fk(q, frame=name)[:3, 3] for q in Q]) for name in frames}
    out: dict[str, int] = {}
    for k, name in enumerate(frames):
        out[name] = int(sum(np.abs(origins[name] - origins[other]).max() < 1e-9 for other in frames[:k]))
    return out


def frame_label(name: str) -> str:
    """The notes' label of a frame: {i} for the DH frame link{i}, {tool}, else the frame's name."""
    if name.startswith("link") and name[4:].isdigit():
        return "{" + name[4:] + "}"
    return "{tool}" if name == "tool" else name


def label_png(text: str) -> bytes:
    """A label as a PNG (dark text on transparent), for a texture."""
    from PIL import Image, ImageDraw, ImageFont

    font = ImageFont.load_default(size=96) if hasattr(ImageFont, "load_default") else None
    img = Image.new("RGBA", (256, 128), (255, 255, 255, 0))
    ImageDraw.Draw(img).text((128, 64), text, fill=(20, 20, 20, 255), font=font, anchor="mm")
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()


def translate_x(x: float) -> np.ndarray:
    T = np.eye(4)
    T[0, 3] = x
    return T


ROT_Y_TO_X = np.array([[0.0, 1.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


def reach(robot) -> float:
    pts = np.array([T[:3, 3] for T in robot.poses(robot.neutral()).values()])
    return float(max(np.linalg.norm(pts, axis=1).max(), 0.3))


def y_up(v: np.ndarray) -> np.ndarray:
    """meshcat's camera frame has y up: world (x, y, z) -> (x, z, -y)."""
    return np.array([v[0], v[2], -v[1]])


def rotation_y_to(u: np.ndarray) -> np.ndarray:
    """A rotation [3x3] whose y axis is the unit vector u (meshcat's cylinders run along y)."""
    a = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = np.cross(u, a)
    x /= np.linalg.norm(x)
    return np.column_stack([x, u, np.cross(x, u)])


def plane_box(ob, extent: float):
    """(meshcat Box, 4x4) drawing a plane obstacle as a thin square slab of side 2 ``extent`` whose top
    face is the plane (the solid half-space lies below it)."""
    import meshcat.geometry as g

    return g.Box([2 * extent, 2 * extent, 0.004]), np.array(ob.T) @ translate_z(-0.002)


ARROW_HEAD = 0.2  # the head's share of an arrow's length


def contact_nodes(meshcat, size: float) -> None:
    """The contact point (a red sphere) and the contact-force arrow (a shaft and a head, along y, of
    unit length before the animation scales it), under ``contact/``."""
    import meshcat.geometry as g

    red = g.MeshLambertMaterial(color=0xE02020)
    meshcat["contact/point"].set_object(g.Sphere(0.6 * size), red)
    yellow = g.MeshLambertMaterial(color=0xF0B000)
    shaft = meshcat["contact/arrow/shaft"]
    shaft.set_object(g.Cylinder(1.0 - ARROW_HEAD, 0.25 * size), yellow)
    shaft.set_transform(_translate_y((1.0 - ARROW_HEAD) / 2))
    head = meshcat["contact/arrow/head"]
    head.set_object(g.Cylinder(ARROW_HEAD, radiusTop=0.0, radiusBottom=0.6 * size), yellow)
    head.set_transform(_translate_y(1.0 - ARROW_HEAD / 2))


def contact_frame(frame, point: np.ndarray, force: np.ndarray, scale: float) -> None:
    """One animation frame of the contact nodes: the point at ``point`` and the arrow from it along the
    contact force (the environment's on the robot) of length |force| * scale; both hidden (scaled to
    nothing) out of contact (``point`` NaN)."""
    hidden = [1e-6, 1e-6, 1e-6]
    magnitude = float(np.linalg.norm(force))
    if not np.isfinite(point).all() or magnitude == 0.0:
        for node in ("contact/point", "contact/arrow"):
            frame[node].set_property("scale", "vector3", hidden)
        return
    T = np.eye(4)
    T[:3, 3] = point
    frame["contact/point"].set_transform(T)
    frame["contact/point"].set_property("scale", "vector3", [1.0, 1.0, 1.0])
    T[:3, :3] = rotation_y_to(force / magnitude)
    frame["contact/arrow"].set_transform(T)
    frame["contact/arrow"].set_property("scale", "vector3", [1.0, magnitude * scale, 1.0])


def _translate_y(y: float) -> np.ndarray:
    T = np.eye(4)
    T[1, 3] = y
    return T
