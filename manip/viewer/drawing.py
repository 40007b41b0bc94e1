"""What the viewer draws, as meshcat geometry (private): a URDF's visual shapes and meshes, the frames'
axes and their labels (the notes' {0}, {1}, ..., {tool}), and the transforms between meshcat's and
manip's axes. meshcat and PIL are imported where they are used."""

from __future__ import annotations

import base64
import io
import os
import uuid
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


def translate(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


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


def cloud_points(ob, color: int):
    """meshcat Points of a point cloud obstacle: every point (at most 200,000, evenly thinned), drawn as
    wide as its inflation (2 x radius), in ``color``."""
    import meshcat.geometry as g

    P = np.asarray(ob.points, dtype=np.float32)
    if len(P) > 200_000:
        P = P[:: -(-len(P) // 200_000)]
    rgb = np.array([(color >> 16) & 255, (color >> 8) & 255, color & 255], dtype=np.float32) / 255
    colors = np.repeat(rgb[:, None], len(P), axis=1)
    material = g.PointsMaterial(size=2 * float(ob.size[0]), color=color)
    return g.Points(g.PointsGeometry(P.T, colors), material)


def stacking(robot, frames: list[str], near: float = 1e-9) -> dict[str, int]:
    """Per frame, how many of the frames before it lie within ``near`` [m] of its origin at every
    configuration (tested at the neutral pose and two random ones: the DH structure, like a spherical
    wrist's, not a pose): their labels would cover one another, so they are stacked."""
    Q = [robot.neutral(), *robot.random_q(np.random.default_rng(0), 2)]
    origins = {name: np.array([robot.fk(q, frame=name)[:3, 3] for q in Q]) for name in frames}
    out: dict[str, int] = {}
    for k, name in enumerate(frames):
        out[name] = int(
            sum(np.linalg.norm(origins[name] - origins[other], axis=1).max() < near for other in frames[:k])
        )
    return out


def frame_label(name: str) -> str:
    """The notes' label of a frame: {i} for the DH frame link{i}, {tool}, else the frame's name."""
    if name.startswith("link") and name[4:].isdigit():
        return "{" + name[4:] + "}"
    return "{tool}" if name == "tool" else name


def label_png(text: str, width: int = 256) -> bytes:
    """A label as a PNG: dark text on a white rounded plate (readable on the blue background and on
    the robot's grey links), ``width`` x 128 pixels, for a texture."""
    from PIL import Image, ImageDraw, ImageFont

    font = ImageFont.load_default(size=80)
    img = Image.new("RGBA", (width, 128), (255, 255, 255, 0))
    draw = ImageDraw.Draw(img)
    draw.rounded_rectangle((4, 14, width - 5, 113), radius=24, fill=(255, 255, 255, 215))
    draw.text((width // 2, 64), text, fill=(20, 20, 20, 255), font=font, anchor="mm")
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()


def label_width(text: str) -> int:
    """The PNG width [px] that fits ``text`` at the label's font (128 px high)."""
    return 256 if len(text) <= 5 else min(64 * ((len(text) * 48 + 80) // 64 + 1), 1024)


def sprite(text: str) -> tuple[dict, float]:
    """(meshcat ``set_object`` payload of a three.js Sprite showing ``text``, its width / height): a
    label that always faces the camera, drawn over the robot (no depth test) so it is never hidden
    inside a link. Its size is the node's scale (x: width, y: height, world metres)."""
    width = label_width(text)
    png = base64.b64encode(label_png(text, width)).decode("ascii")
    image, texture, material = (str(uuid.uuid4()) for _ in range(3))
    payload = {
        "metadata": {"version": 4.5, "type": "Object"},
        "geometries": [],
        "images": [{"uuid": image, "url": "data:image/png;base64," + png}],
        "textures": [{"uuid": texture, "image": image, "wrap": [1001, 1001], "repeat": [1, 1]}],
        "materials": [
            {"uuid": material, "type": "SpriteMaterial", "map": texture, "transparent": True, "depthTest": False}
        ],
        "object": {"uuid": str(uuid.uuid4()), "type": "Sprite", "material": material, "renderOrder": 10},
    }
    return payload, width / 128


def label_pose(origin, up: float, height: float, aspect: float) -> np.ndarray:
    """The 4x4 of a label node: at ``origin`` [m, world] raised ``up`` [m] along world z (a stack of
    labels at one origin reads top to bottom whatever the frames' orientation), scaled to the
    sprite's size ``height`` [m] x ``aspect``."""
    T = np.diag([aspect * height, height, 1.0, 1.0])
    T[:3, 3] = np.asarray(origin, dtype=float) + [0.0, 0.0, up]
    return T


#: Obstacle colours by index (matplotlib's tab10 without its grey and the robot's orange: tell the
#: obstacles apart, and from the robot)
PALETTE = (0x1F77B4, 0x2CA02C, 0xD62728, 0x9467BD, 0x8C564B, 0xE377C2, 0xBCBD22, 0x17BECF)


def floor_grid(meshcat, reach: float) -> None:
    """meshcat's floor grid (z = 0) scaled to the robot: its 20 m of 0.5 m cells left a 1 m robot
    standing on two lines, the rest bunched up at the horizon; here cells of about an eighth of the
    reach (1, 2 or 5 x 10^k m), 40 of them across, so the floor reads at the default camera."""
    cell = _nice(reach / 8)
    s = cell / 0.5  # meshcat's GridHelper(20, 40): 40 cells of 0.5 m
    meshcat["/Grid"].set_transform(np.diag([s, s, s, 1.0]))


def _nice(x: float) -> float:
    k = np.floor(np.log10(x))
    m = x / 10**k
    return float((1 if m < 1.5 else 2 if m < 3.5 else 5 if m < 7.5 else 10) * 10**k)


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
