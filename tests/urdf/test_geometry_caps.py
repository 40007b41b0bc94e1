"""Stated caps on a URDF's geometry: element counts, mesh file sizes and triangle counts (issue 27).

20,000 <collision> spheres or a 100 MB STL ran past a minute. The count is refused before anything is
built (manip.limits.MAX_URDF_GEOMETRIES), and a mesh file is refused where it is found, before it is
loaded, by its size (MAX_MESH_BYTES) or by the triangles its header or text declares
(MAX_MESH_TRIANGLES): the one rule of URDF and scene-file meshes (manip.urdf.geometry.mesh_file). Each
hostile case runs in a child under a memory limit and a timeout.
"""

from __future__ import annotations

import json
import struct

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.errors import URDFError
from manip.limits import MAX_MESH_BYTES, MAX_MESH_TRIANGLES, MAX_URDF_GEOMETRIES
from manip.urdf.geometry import mesh_file, mesh_triangles
from tests.support.limited import limited

LINK = '<inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>'


def urdf(collisions: str) -> str:
    return f"""<robot name="r"><link name="base"/><link name="l1">{LINK}{collisions}</link>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""


def sphere(i: int) -> str:
    return f'<collision><origin xyz="{0.01 * i} 0 0"/><geometry><sphere radius="0.01"/></geometry></collision>'


def binary_stl(triangles: np.ndarray, claimed: int | None = None) -> bytes:
    """A binary STL of ``triangles`` [n, 3, 3]; its header claims ``claimed`` (default n) triangles."""
    n = len(triangles) if claimed is None else claimed
    body = b"".join(struct.pack("<12fH", 0, 0, 0, *t.ravel(), 0) for t in triangles)
    return b"\0" * 80 + struct.pack("<I", n) + body


TETRA = (
    np.array(
        [
            [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
            [[0, 0, 0], [0, 1, 0], [0, 0, 1]],
            [[0, 0, 0], [0, 0, 1], [1, 0, 0]],
            [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
        ],
        dtype=float,
    )
    * 0.1
)


def test_geometry_element_count_is_capped_before_the_build():
    code = f"""
    from manip import Robot
    from manip.errors import URDFError
    spheres = "".join('<collision><geometry><sphere radius="0.01"/></geometry></collision>' for _ in range(20000))
    xml = {urdf("@")!r}.replace("@", spheres)
    try:
        Robot.from_urdf(xml)
    except URDFError as exc:
        print(exc)
    """
    out = limited(code, timeout=60)
    assert f"20,000 <collision> elements: more than the limit of {MAX_URDF_GEOMETRIES}" in out
    # at the cap it loads, with every element built (counted on Pinocchio's own GeometryModel)
    robot = Robot.from_urdf(urdf("".join(sphere(i) for i in range(MAX_URDF_GEOMETRIES))))
    geom = pin.buildGeomFromUrdfString(robot.model, robot.urdf, pin.GeometryType.COLLISION)
    assert geom.ngeoms == MAX_URDF_GEOMETRIES
    with pytest.raises(URDFError, match=r"513 <visual> elements"):
        Robot.from_urdf(urdf("".join(sphere(i).replace("collision", "visual") for i in range(513))))


def test_a_huge_mesh_is_refused_before_it_is_loaded(tmp_path):
    """Each format by its size or by the triangles it declares; one child process for all five."""
    n = MAX_MESH_TRIANGLES + 1
    with open(tmp_path / "big.stl", "wb") as f:  # 100 MB of zeros without writing them: refused by size alone
        f.truncate(100 << 20)
    (tmp_path / "claims.stl").write_bytes(binary_stl(TETRA, claimed=n))
    (tmp_path / "faces.obj").write_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\n" + b"f 1 2 3\n" * n)
    (tmp_path / "faces.dae").write_text(
        f'<COLLADA><library_geometries><triangles count="{n}"/></library_geometries></COLLADA>'
    )
    (tmp_path / "faces.ply").write_text(f"ply\nformat ascii 1.0\nelement vertex 3\nelement face {n}\nend_header\n")
    cases = {
        "big.stl": "MiB, more than the limit",
        **dict.fromkeys(("claims.stl", "faces.obj", "faces.dae", "faces.ply"), "triangles, more than the limit"),
    }
    for name in cases:
        (tmp_path / f"{name}.urdf").write_text(
            urdf(f'<collision><geometry><mesh filename="{name}"/></geometry></collision>')
        )
    code = f"""
    import json
    from manip import Robot
    from manip.collision import Scene
    from manip.errors import URDFError
    out = {{}}
    for name in {list(cases)!r}:
        try:
            Scene(Robot.from_urdf({str(tmp_path)!r} + "/" + name + ".urdf"))
            out[name] = "accepted"
        except URDFError as exc:
            out[name] = str(exc)
    print(json.dumps(out))
    """
    out = json.loads(limited(code, timeout=120).splitlines()[-1])
    for name, words in cases.items():
        assert "link 'l1' collision 1: mesh" in out[name] and name in out[name] and words in out[name], out[name]
        real, reason = mesh_file(name, tmp_path)  # the same rule for a scene file's meshes
        assert real is None and words in reason


def test_a_mesh_within_the_caps_loads_and_its_triangles_are_counted(tmp_path):
    (tmp_path / "t.stl").write_bytes(binary_stl(TETRA))
    assert mesh_triangles(tmp_path / "t.stl") == 4
    ascii_stl = (
        "solid t\n"
        + "facet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n" * 3
    )
    (tmp_path / "a.stl").write_text(ascii_stl + "endsolid t\n")
    assert mesh_triangles(tmp_path / "a.stl") == 3
    (tmp_path / "r.urdf").write_text(urdf('<collision><geometry><mesh filename="t.stl"/></geometry></collision>'))
    robot = Robot.from_urdf(tmp_path / "r.urdf")
    from manip.collision import Scene

    Scene(robot)
    geom = pin.buildGeomFromUrdf(
        robot.model, str(tmp_path / "r.urdf"), pin.GeometryType.COLLISION, package_dirs=[str(tmp_path)]
    )
    assert geom.ngeoms == 1 and geom.geometryObjects[0].geometry.num_tris == 4
    assert MAX_MESH_BYTES >= 29e6  # example-robot-data's largest mesh (go1's trunk.dae) still loads
