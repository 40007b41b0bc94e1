"""Compact meshes for the saved pages (private): a Collada (.dae) visual as a three.js Group of
indexed, quantized meshes, one per material, in place of the Collada text.

What the page shows is what meshcat's own ColladaLoader path shows (three.js r129 as bundled with
meshcat 0.3.2): the same triangles placed by the same node matrices (meshcat ignores the file's
``<unit>`` and ``<up_axis>``: so does this), the same Phong/Lambert/constant colours, opacity and
shininess rules. Positions are 16-bit integers over each part's bounding box (a step of 1/65535 of
its size: 3 um on a 0.2 m link), indices 16-bit where a part has fewer than 65,536 vertices, and a
part whose triangles carry one normal per face (the Panda's meshes: Blender's flat export) is drawn
with ``flatShading`` instead of storing the normals: the same face normals, derived in the shader.
A smooth part keeps its normals as 8-bit unit vectors. The Panda's 10.5 MB of Collada become 2.6 MB.

Anything this reader does not cover (textures, ``<polygons>``, instanced nodes, a file that does not
parse) returns None: the caller keeps meshcat's Collada object, so nothing is ever drawn wrong.
"""

from __future__ import annotations

import uuid
from pathlib import Path

import numpy as np
import umsgpack
from lxml import etree

_NS = "{http://www.collada.org/2005/11/COLLADASchema}"


def collada_object(path: str | Path) -> dict | None:
    """meshcat's ``set_object`` payload (three.js JSON, a Group with one Mesh per material) of the
    Collada file ``path``, or None when the file uses something outside the subset read here."""
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=True)
    try:
        root = etree.parse(str(path), parser).getroot()
        if root.find(f"{_NS}library_images/{_NS}image") is not None or root.find(f".//{_NS}instance_node") is not None:
            return None
        parts = list(_parts(root))
    except (etree.XMLSyntaxError, OSError, KeyError, ValueError, IndexError, TypeError, AttributeError):
        return None
    if not parts:
        return None
    out: dict = {"metadata": {"version": 4.5, "type": "Object"}, "geometries": [], "materials": []}
    children = []
    for k, (positions, triangles, normals, material, matrix) in enumerate(parts):
        geometry, dequantize, flat = _geometry(positions, triangles, normals)
        material = dict(material, uuid=str(uuid.uuid4()))
        if flat:
            material["flatShading"] = True
        out["geometries"].append(geometry)
        out["materials"].append(material)
        children.append(
            {
                "uuid": str(uuid.uuid4()),
                "type": "Mesh",
                "name": f"part{k}",
                "geometry": geometry["uuid"],
                "material": material["uuid"],
                "matrix": (matrix @ dequantize).T.ravel().tolist(),  # three.js: column-major
            }
        )
    out["object"] = {
        "uuid": str(uuid.uuid4()),
        "type": "Group",
        "children": children,
        "matrix": np.eye(4).ravel().tolist(),
    }
    return out


def _floats(el) -> np.ndarray:
    return np.array((el.text or "").split(), dtype=float)


def _sources(mesh) -> dict[str, np.ndarray]:
    out = {}
    for src in mesh.iter(f"{_NS}source"):
        arr = src.find(f"{_NS}float_array")
        acc = src.find(f"{_NS}technique_common/{_NS}accessor")
        if arr is None or acc is None:
            continue
        stride = int(acc.get("stride", "1"))
        out[src.get("id")] = _floats(arr).reshape(-1, stride)
    for v in mesh.iter(f"{_NS}vertices"):
        for inp in v.iter(f"{_NS}input"):
            if inp.get("semantic") == "POSITION":
                out[v.get("id")] = out[inp.get("source").lstrip("#")]
    return out


def _primitives(mesh):
    """(symbol, positions [N x 3], triangles [M x 3], normals per corner [M x 3 x 3] or None) per
    ``<triangles>`` or triangle-only ``<polylist>`` of a ``<mesh>``."""
    sources = _sources(mesh)
    for tag in mesh:
        name = etree_name(tag)
        if name in ("source", "vertices", "extra", "lines", "linestrips"):
            continue  # lines: meshcat draws a Collada file's meshes alone (its merge_geometries)
        if name not in ("triangles", "polylist"):
            raise ValueError(f"unsupported Collada: {name}")
        if name == "polylist":
            vcount = tag.find(f"{_NS}vcount")
            if vcount is not None and set((vcount.text or "").split()) - {"3"}:
                raise ValueError("unsupported Collada: polygons")
        inputs = {
            i.get("semantic"): (int(i.get("offset")), i.get("source").lstrip("#")) for i in tag.iter(f"{_NS}input")
        }
        if set(inputs) - {"VERTEX", "NORMAL", "TEXCOORD"} or "VERTEX" not in inputs:
            raise ValueError("unsupported Collada: inputs")
        width = 1 + max(o for o, _ in inputs.values())
        p = np.array((tag.find(f"{_NS}p").text or "").split(), dtype=np.int64).reshape(-1, 3, width)
        offset, src = inputs["VERTEX"]
        positions = sources[src][:, :3]
        normals = None
        if "NORMAL" in inputs:
            n_off, n_src = inputs["NORMAL"]
            normals = sources[n_src][:, :3][p[:, :, n_off]]
        yield tag.get("material"), positions, p[:, :, offset], normals


def etree_name(el) -> str:
    tag = el.tag if isinstance(el.tag, str) else ""
    return tag.rsplit("}", 1)[-1]


def _node_matrix(node) -> np.ndarray:
    T = np.eye(4)
    for el in node:
        name = etree_name(el)
        v = _floats(el) if name in ("matrix", "translate", "rotate", "scale") else np.zeros(0)
        if name == "matrix":
            T = T @ v.reshape(4, 4)
        elif name == "translate":
            M = np.eye(4)
            M[:3, 3] = v
            T = T @ M
        elif name == "scale":
            T = T @ np.diag(np.append(v, 1.0))
        elif name == "rotate":
            axis, angle = v[:3] / np.linalg.norm(v[:3]), np.radians(v[3])
            K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            M = np.eye(4)
            M[:3, :3] = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
            T = T @ M
        elif name in ("lookat", "skew"):
            raise ValueError(f"unsupported Collada: {name}")
    return T


def _parts(root):
    """(positions, triangles, normals, material JSON, 4x4 placement) per drawn primitive of the
    file's visual scene (every node's matrices applied, as three.js's ColladaLoader does)."""
    geometries = {g.get("id"): g.find(f"{_NS}mesh") for g in root.iter(f"{_NS}geometry")}
    materials = {
        m.get("id"): m.find(f"{_NS}instance_effect").get("url").lstrip("#") for m in root.iter(f"{_NS}material")
    }
    effects = {e.get("id"): e for e in root.iter(f"{_NS}effect")}
    scene = root.find(f"{_NS}scene/{_NS}instance_visual_scene")
    scenes = {s.get("id"): s for s in root.iter(f"{_NS}visual_scene")}
    if not scenes:
        raise ValueError("unsupported Collada: no visual scene")
    top = scenes[scene.get("url").lstrip("#")] if scene is not None else next(iter(scenes.values()))

    def walk(node, T):
        for child in node:
            name = etree_name(child)
            if name == "node":
                yield from walk(child, T @ _node_matrix(child))
            elif name == "instance_geometry":
                mesh = geometries[child.get("url").lstrip("#")]
                if mesh is None:
                    raise ValueError("unsupported Collada: not a mesh")
                bound = {im.get("symbol"): im.get("target").lstrip("#") for im in child.iter(f"{_NS}instance_material")}
                for symbol, positions, triangles, normals in _primitives(mesh):
                    target = bound.get(symbol)
                    effect = effects[materials[target]] if target in materials else None
                    yield positions, triangles, normals, _material(effect), T
            elif name in ("instance_camera", "instance_light"):
                continue

    yield from walk(top, np.eye(4))


def _color(el) -> list[float] | None:
    c = el.find(f"{_NS}color") if el is not None else None
    return None if c is None else [float(x) for x in (c.text or "").split()][:4]


def _hex(rgb) -> int:
    r, g, b = (min(max(x, 0.0), 1.0) for x in rgb[:3])
    return (round(r * 255) << 16) | (round(g * 255) << 8) | round(b * 255)


def _material(effect) -> dict:
    """three.js material JSON as r129's ColladaLoader builds it from an ``<effect>`` (None: three.js's
    default MeshBasicMaterial, white, as the loader gives a primitive with no material bound)."""
    if effect is None:
        return {"type": "MeshBasicMaterial", "color": 0xFFFFFF}
    technique = effect.find(f"{_NS}profile_COMMON/{_NS}technique")
    shading = next((el for el in technique if etree_name(el) in ("phong", "blinn", "lambert", "constant")), None)
    if shading is None or effect.find(f".//{_NS}texture") is not None:
        raise ValueError("unsupported Collada: shading")
    kind = etree_name(shading)
    out: dict = {
        "type": {"phong": "MeshPhongMaterial", "blinn": "MeshPhongMaterial", "lambert": "MeshLambertMaterial"}.get(
            kind, "MeshBasicMaterial"
        )
    }
    params = {etree_name(el): el for el in shading}
    if (c := _color(params.get("diffuse"))) is not None:
        out["color"] = _hex(c)
    if out["type"] == "MeshPhongMaterial":
        if (c := _color(params.get("specular"))) is not None:
            out["specular"] = _hex(c)
        shininess = params.get("shininess")
        f = shininess.find(f"{_NS}float") if shininess is not None else None
        if f is not None and float(f.text):  # r129: `if (parameter.float && material.shininess)`
            out["shininess"] = float(f.text)
    if out["type"] != "MeshBasicMaterial" and (c := _color(params.get("emission"))) is not None:
        out["emissive"] = _hex(c)
    opacity = _opacity(params)
    if opacity < 1.0:
        out.update(opacity=opacity, transparent=True)
    if (
        effect.find(f".//{_NS}double_sided") is not None
        and (effect.find(f".//{_NS}double_sided").text or "").strip() == "1"
    ):
        out["side"] = 2
    return out


def _opacity(params) -> float:
    transparent, transparency = params.get("transparent"), params.get("transparency")
    if transparent is None and transparency is None:
        return 1.0
    value = 1.0
    if transparency is not None:
        f = transparency.find(f"{_NS}float")
        value = float(f.text) if f is not None else 1.0
    color = _color(transparent) if transparent is not None else [1.0, 1.0, 1.0, 1.0]
    color = (color or [1.0, 1.0, 1.0, 1.0]) + [1.0] * (4 - len(color or []))
    opaque = transparent.get("opaque", "A_ONE") if transparent is not None else "A_ONE"
    return {
        "A_ONE": color[3] * value,
        "RGB_ZERO": 1 - color[0] * value,
        "A_ZERO": 1 - color[3] * value,
        "RGB_ONE": color[0] * value,
    }.get(opaque, 1.0)


def _geometry(positions: np.ndarray, triangles: np.ndarray, normals: np.ndarray | None):
    """(BufferGeometry JSON, 4x4 dequantization, flat?) of the triangles: the vertices used, as int16
    over their bounding box; normals dropped when each triangle has one (flat shading)."""
    flat = normals is None or bool(np.all(np.abs(normals - normals[:, :1]).max(axis=(1, 2)) < 1e-6))
    if flat:
        used, index = np.unique(triangles.ravel(), return_inverse=True)
        P = positions[used]
        N = None
    else:  # a smooth part: one vertex per (position, normal) corner
        corners = np.asarray(normals, dtype=float).reshape(-1, 3)
        keys = np.concatenate([triangles.reshape(-1, 1).astype(float), np.round(corners, 6)], axis=1)
        uniq, index = np.unique(keys, axis=0, return_inverse=True)
        P = positions[uniq[:, 0].astype(np.int64)]
        N = uniq[:, 1:]
    lo, hi = P.min(axis=0), P.max(axis=0)
    half = np.maximum((hi - lo) / 2, 1e-12)
    mid = (hi + lo) / 2
    q = np.round((P - mid) / half * 32767).astype(np.int16)
    dequantize = np.diag([*half, 1.0])
    dequantize[:3, 3] = mid
    index_dtype, code, name = (np.uint16, 0x14, "Uint16Array") if len(P) < 65536 else (np.uint32, 0x16, "Uint32Array")
    attributes = {
        "position": {
            "itemSize": 3,
            "type": "Int16Array",
            "array": umsgpack.Ext(0x13, q.tobytes()),
            "normalized": True,
        }
    }
    if N is not None:
        # the quantized part is the real one scaled by 1/half per axis: its normals are N * half
        M = N * half
        n = np.round(M / np.linalg.norm(M, axis=1, keepdims=True).clip(1e-12) * 127).astype(np.int8)
        attributes["normal"] = {
            "itemSize": 3,
            "type": "Int8Array",
            "array": umsgpack.Ext(0x11, n.tobytes()),
            "normalized": True,
        }
    geometry = {
        "uuid": str(uuid.uuid4()),
        "type": "BufferGeometry",
        "data": {
            "attributes": attributes,
            "index": {
                "itemSize": 1,
                "type": name,
                "array": umsgpack.Ext(code, index.astype(index_dtype).ravel().tobytes()),
            },
        },
    }
    return geometry, dequantize, flat


__all__ = ["collada_object"]
