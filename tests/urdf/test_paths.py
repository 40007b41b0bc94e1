"""Files outside a model's or a scene's folder are never read into a page (issue 26).

One rule (:func:`manip.urdf.geometry.mesh_file`) for the meshes of URDFs and of scene files: inside the
model's (scene's) folder, inside a ``package://NAME`` package (a folder with a package.xml), or inside
a folder given in ``package_dirs``. The pages are searched for the secret's bytes, raw and in every
base64 run (meshcat packs meshes as base64 msgpack) and in a saved page's packed scene; a positive control shows the search finds a mesh
that is allowed.
"""

from __future__ import annotations

import base64
import re
from pathlib import Path

import pytest

from manip import Robot, cli
from manip.collision import Scene, load_scene, scenefile
from manip.errors import SceneError, URDFError
from manip.urdf.geometry import mesh_file

ROOT = Path(__file__).resolve().parents[2]
PLANAR2 = (ROOT / "urdf" / "planar2.urdf").read_text()
CYLINDER = '<cylinder radius="0.05" length="1.0"/>'
MARK = "SECRET-7f3a9c"


def obj(marker: str) -> str:
    return f"# {marker}\nv 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n"


def leaks(page: str, marker: str) -> bool:
    """Whether ``marker`` is in the page, raw or inside any base64 run."""
    if marker in page:
        return True
    from manip.viewer import page as _page  # a saved page's scene: one gzip stream of its commands

    if any(marker.encode() in command for command in _page.commands(page)):
        return True
    for run in re.findall(r"[A-Za-z0-9+/]{24,}={0,2}", page):
        for cut in range(4):  # a run may start inside a larger token: try each alignment
            chunk = run[cut:]
            chunk = chunk[: len(chunk) - len(chunk) % 4]
            try:
                if marker.encode() in base64.b64decode(chunk):
                    return True
            except ValueError:
                pass
    return False


@pytest.fixture
def layout(tmp_path):
    """tmp/model/ (the URDF's folder, with an allowed mesh), tmp/outside/secret.obj, a symbolic link
    tmp/model/link.obj -> the secret."""
    model, outside = tmp_path / "model", tmp_path / "outside"
    model.mkdir()
    outside.mkdir()
    (outside / "secret.obj").write_text(obj(MARK))
    (model / "ok.obj").write_text(obj("ALLOWED-1b2c"))
    (model / "link.obj").symlink_to(outside / "secret.obj")
    return tmp_path


def _urdf_with(mesh: str) -> str:
    assert CYLINDER in PLANAR2
    return PLANAR2.replace(CYLINDER, mesh)  # link 2's visual and its collision


def escapes(root: Path) -> list[str]:
    secret = root / "outside" / "secret.obj"
    return [
        f'<mesh filename="{secret}"/>',
        '<mesh filename="../outside/secret.obj"/>',
        f'<mesh filename="file://{secret}"/>',
        '<mesh filename="link.obj"/>',  # a symbolic link out of the folder
        '<mesh filename="package://model/../outside/secret.obj"/>',
        '<mesh filename="package://outside/secret.obj"/>',  # a folder beside, but not a package
    ]


def test_show_html_never_embeds_a_file_outside_the_models_folder(layout, capsys):
    """``manip show --html``: each escape exits 2 naming the mesh, and no page holds the secret; the
    control (a mesh inside the folder) is embedded and found by the same search."""
    urdf = layout / "model" / "arm.urdf"
    urdf.write_text(_urdf_with('<mesh filename="ok.obj"/>'))
    page = layout / "ok.html"
    assert cli.main(["show", str(urdf), "--html", str(page)]) == 0
    assert leaks(page.read_text(), "ALLOWED-1b2c")  # the search finds what is embedded
    for k, mesh in enumerate(escapes(layout)):
        urdf.write_text(_urdf_with(mesh))
        out = layout / f"page{k}.html"
        capsys.readouterr()
        assert cli.main(["show", str(urdf), "--html", str(out)]) == 2, mesh
        err = capsys.readouterr().err
        assert "mesh" in err and "not a file inside the URDF's folder" in err, err
        ref = re.search(r'filename="([^"]+)"', mesh).group(1)
        assert ref[:60] in err, err  # the error names the path
        assert not out.exists() or not leaks(out.read_text(), MARK)


def test_a_namespaced_mesh_is_refused_not_passed_over(layout, capsys):
    """``<mesh xmlns="urn:x" filename="/abs/secret.obj"/>``: Pinocchio's parser reads it as a mesh, so
    it is refused (naming the element and the namespace) instead of escaping the location check."""
    secret = layout / "outside" / "secret.obj"
    urdf = layout / "model" / "arm.urdf"
    for mesh in (
        f'<mesh xmlns="urn:x" filename="{secret}"/>',
        f'<geometry xmlns="urn:x"><mesh filename="{secret}"/></geometry>',
    ):
        if mesh.startswith("<mesh"):
            text = _urdf_with(mesh)
        else:
            text = re.sub(r"<geometry>\s*" + re.escape(CYLINDER) + r"\s*</geometry>", mesh, PLANAR2, count=1)
        assert "secret" in text
        urdf.write_text(text)
        with pytest.raises(URDFError, match="namespace 'urn:x'"):
            Robot.from_urdf(urdf)
        out = layout / "ns.html"
        assert cli.main(["show", str(urdf), "--html", str(out)]) == 2
        assert "namespace" in capsys.readouterr().err
        assert not out.exists()


def test_prefixed_foreign_elements_stay_allowed():
    """An element with a prefix (gazebo, xacro leftovers) is ignored by Pinocchio and by manip alike."""
    text = PLANAR2.replace("</robot>", '<g:plugin xmlns:g="urn:g"><g:mesh filename="/etc/passwd"/></g:plugin></robot>')
    assert Robot.from_urdf(text).nq == 2


def test_the_home_folder_is_no_package(tmp_path):
    """``package://u/.ssh/id_rsa`` from a file below a folder named u (or beside a .ssh folder): neither
    is a package (no package.xml), so it is refused; with a package.xml the package's file is found."""
    home = tmp_path / "u"
    (home / ".ssh").mkdir(parents=True)
    (home / ".ssh" / "id_rsa").write_text(obj(MARK))
    (home / "Downloads").mkdir()
    urdf = home / "Downloads" / "arm.urdf"
    for ref in ("package://u/.ssh/id_rsa", "package://.ssh/id_rsa"):
        urdf.write_text(_urdf_with(f'<mesh filename="{ref}"/>'))
        with pytest.raises(URDFError, match="not a file inside the URDF's folder") as info:
            Scene(Robot.from_urdf(urdf), samples=0)
        assert ref in str(info.value)
    pkg = tmp_path / "ws" / "mypkg"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "package.xml").write_text("<package/>")
    (pkg / "m.obj").write_text(obj("PKG"))
    (pkg / "urdf" / "arm.urdf").write_text(_urdf_with('<mesh filename="package://mypkg/m.obj"/>'))
    scene = Scene(Robot.from_urdf(pkg / "urdf" / "arm.urdf"), samples=0)
    assert any(o.meshPath == str((pkg / "m.obj").resolve()) for o in scene.geometry_model.geometryObjects)


def test_explicit_package_dirs_and_text_urdfs(layout):
    """A URDF given as text has no folder: its meshes need package_dirs, and then lie inside them."""
    secret = layout / "outside" / "secret.obj"
    with pytest.raises(URDFError, match="pass package_dirs"):
        Scene(Robot.from_urdf(_urdf_with('<mesh filename="ok.obj"/>')), samples=0)
    robot = Robot.from_urdf(_urdf_with('<mesh filename="ok.obj"/>'), package_dirs=[str(layout / "model")])
    assert Scene(robot, samples=0).geometry_model.ngeoms > 0
    robot = Robot.from_urdf(_urdf_with(f'<mesh filename="{secret}"/>'), package_dirs=[str(layout / "model")])
    with pytest.raises(URDFError, match="outside"):
        Scene(robot, samples=0)
    robot = Robot.from_urdf(_urdf_with(f'<mesh filename="{secret}"/>'), package_dirs=[str(layout / "outside")])
    assert Scene(robot, samples=0).geometry_model.ngeoms > 0  # given explicitly: allowed


def test_the_rule_itself(layout):
    model = layout / "model"
    assert mesh_file("ok.obj", model) == (str((model / "ok.obj").resolve()), "")
    for ref in ("../outside/secret.obj", str(layout / "outside" / "secret.obj"), "link.obj", "", "a\0b", "x" * 5000):
        real, reason = mesh_file(ref, model)
        assert real is None and reason, ref
    assert "outside" in mesh_file("link.obj", model)[1]  # the symbolic link's target is named
    ok = str((model / "ok.obj").resolve())
    for ref in ("package://model/ok.obj", "package:///model/ok.obj"):  # talos_full writes package:///
        assert mesh_file(ref, None, [layout]) == (ok, "")
    assert mesh_file("package://model/../outside/secret.obj", None, [layout])[0] is None


def test_teach_scene_never_embeds_a_mesh_outside_the_scene_folder(layout, capsys):
    """A scene's ``mesh: ../outside/secret.obj``, an absolute path or a symbolic link out: SceneError
    naming the path, ``manip teach --scene`` exits 2 and writes no page holding the secret."""
    scenes = layout / "model"
    secret = layout / "outside" / "secret.obj"
    ok = scenes / "ok.yaml"
    ok.write_text("obstacles:\n  - {name: part, mesh: ok.obj, xyz: [1.5, 0, 0]}\n")
    page = layout / "ok_teach.html"
    assert cli.main(["teach", "planar2", "--scene", str(ok), "--out", str(page)]) == 0
    assert leaks(page.read_text(), "ALLOWED-1b2c")  # the control: an allowed mesh is found in the page
    for k, ref in enumerate(["../outside/secret.obj", str(secret), "link.obj", f"file://{secret}"]):
        bad = scenes / f"bad{k}.yaml"
        bad.write_text(f"obstacles:\n  - {{name: part, mesh: '{ref}', xyz: [1.5, 0, 0]}}\n")
        with pytest.raises(SceneError, match="not a file inside the scene file's folder") as info:
            scenefile.read(bad)
        assert str(secret) in str(info.value) or ref in str(info.value)  # the path it names
        with pytest.raises(SceneError, match="mesh"):
            load_scene(Robot.load("planar2"), bad)
    out = layout / "teach.html"  # the command (one case: each run starts a viewer)
    capsys.readouterr()
    assert cli.main(["teach", "planar2", "--scene", str(scenes / "bad0.yaml"), "--out", str(out)]) == 2
    assert "mesh" in capsys.readouterr().err
    assert not out.exists() or not leaks(out.read_text(), MARK)


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_example_robot_data_meshes_still_resolve(name):
    """The Panda's and the UR5's package://example-robot-data meshes are inside their package: both
    their collision and visual models build, every element of the file an object."""
    from manip.urdf.geometry import build_geometry

    robot = Robot.load(name)
    for kind in ("collision", "visual"):
        geom = build_geometry(robot.model, robot.urdf, kind, robot.urdf_dir, robot.package_dirs, name)
        assert geom.ngeoms > 0
        meshes = [o.meshPath for o in geom.geometryObjects if o.meshPath.startswith("/")]  # not "BOX"
        assert meshes and all(Path(m).is_file() for m in meshes)
    spec = robot.spec()
    assert spec.urdf_dir == robot.urdf_dir and spec.build().urdf_dir == robot.urdf_dir


DAE = """<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<library_images><image id="t"><init_from>{texture}</init_from></image></library_images>
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" count="9">0 0 0 0.1 0 0 0 0.1 0</float_array>
<technique_common><accessor source="#pa" count="3" stride="3"><param name="X" type="float"/>
<param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node><instance_geometry url="#g"/></node></visual_scene>
</library_visual_scenes><scene><instance_visual_scene url="#s"/></scene></COLLADA>
"""


def test_a_collada_texture_outside_the_folder_is_refused(layout):
    """Pinocchio's viewer embeds a .dae's textures (base64) in the page: a texture that leaves the
    mesh's folder (``../outside/secret.png``, an absolute path) refuses the mesh, naming the texture;
    one beside it is allowed."""
    from manip.urdf.geometry import build_geometry

    def _visual_model(robot):
        return build_geometry(robot.model, robot.urdf, "visual", robot.urdf_dir, robot.package_dirs, robot.name)

    model = layout / "model"
    (layout / "outside" / "secret.png").write_bytes(b"\x89PNG" + MARK.encode())
    (model / "tex.png").write_bytes(b"\x89PNG")
    urdf = model / "arm.urdf"
    urdf.write_text(_urdf_with('<mesh filename="m.dae"/>'))
    (model / "m.dae").write_text(DAE.format(texture="tex.png"))
    assert _visual_model(Robot.from_urdf(urdf)).ngeoms > 0
    for texture in ("../outside/secret.png", str(layout / "outside" / "secret.png")):
        (model / "m.dae").write_text(DAE.format(texture=texture))
        with pytest.raises(URDFError, match="texture") as info:
            _visual_model(Robot.from_urdf(urdf))
        assert "secret.png" in str(info.value)
