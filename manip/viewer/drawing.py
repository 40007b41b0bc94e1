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
