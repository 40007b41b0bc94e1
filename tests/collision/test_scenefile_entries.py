"""The scene file's new entries (issue 29): attached objects, allow / disallow, planes; written back by
save_scene and read again to the same scene; the shipped examples/scenes/pick_place.yaml loads, and the
README's `manip plan ... --scene examples/scenes/pick_place.yaml` command runs as written."""

import re
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

from manip import Robot
from manip.collision import load_scene, save_scene
from manip.errors import SceneError

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "scenes" / "pick_place.yaml"


@pytest.fixture(scope="module")
def panda():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Robot.load("panda")


def test_the_shipped_example_loads_with_every_entry(panda):
    s = load_scene(panda, EXAMPLE, samples=0)
    assert {o.kind for o in s.obstacles.values()} == {"plane", "box", "cylinder", "capsule", "sphere", "mesh"}
    assert list(s.attached) == ["part"] and s.attached["part"].touch_links == ("panda_leftfinger", "panda_rightfinger")
    np.testing.assert_allclose(s.attached["part"].T_link_object[:3, 3], [0, 0, 0.1])
    assert s.allowed == (("panda_link0", "post"),) and s.disallowed == (("panda_link4", "panda_link6"),)
    rules = {(p.body_a, p.body_b): p.rule for p in s.pairs}
    assert rules[("panda_link0", "post")] == "allowed by the user"
    assert rules[("panda_link4", "panda_link6")] == "disallowed by the user"
    assert rules[("panda_leftfinger", "part")] == "touch link"


def test_save_and_load_give_the_same_scene(panda, tmp_path):
    shutil.copy(EXAMPLE, tmp_path / "a.yaml")
    shutil.copy(EXAMPLE.parent / "wedge.stl", tmp_path / "wedge.stl")
    s = load_scene(panda, tmp_path / "a.yaml", samples=0)
    save_scene(s, tmp_path / "b.yaml")
    t = load_scene(panda, tmp_path / "b.yaml", samples=0)
    assert [(p.a, p.b, p.rule) for p in t.pairs] == [(p.a, p.b, p.rule) for p in s.pairs]
    for name, ob in s.obstacles.items():
        np.testing.assert_allclose(t.obstacles[name].T, ob.T, atol=1e-9)
    Q = panda.random_q(np.random.default_rng(0), 200)
    assert (t.in_collision_batch(Q) == s.in_collision_batch(Q)).all()
    with pytest.raises(SceneError, match="outside the scene file's folder"):
        save_scene(s, tmp_path / "elsewhere" / "c.yaml")  # the mesh would not be read back from there


@pytest.mark.parametrize(
    "extra, match",
    [
        ("attached: [{name: x, link: nope, sphere: 0.1}]", "link"),
        ("attached: [{name: x, sphere: 0.1}]", "link"),
        ("attached: [{name: x, link: panda_hand, sphere: 0.1, touch_links: panda_hand}]", "touch_links"),
        ("attached: [{name: x, link: panda_hand, plane: [0, 0, 1]}]", "plane"),
        ("attached: [{name: x, link: panda_hand, sphere: 0.1, colour: red}]", "unknown key"),
        ("allow: [[panda_hand]]", "pair of names"),
        ("allow: [[panda_hand, nothing]]", "not a link, geometry, obstacle or attached"),
        ("disallow: 3", "at most"),
        ("obstacles: [{name: f, plane: [0, 0, 0]}]", "normal"),
        ("obstacles: [{name: f, plane: [0, 0, 1], xyz: [0, 0, 1]}]", "normal and offset"),
        ("obstacles: [{name: b, box: [1, 1, 1], offset: 2}]", "only a plane"),
    ],
)
def test_bad_entries_are_refused_by_name(panda, tmp_path, extra, match):
    (tmp_path / "s.yaml").write_text(extra + "\n")
    with pytest.raises(SceneError, match=match):
        load_scene(panda, tmp_path / "s.yaml", samples=0)


def test_the_readme_plan_command_runs_as_written(monkeypatch, tmp_path, capsys):
    from manip import cli

    text = (ROOT / "README.md").read_text()
    found = re.search(r"`(manip plan panda --scene examples/scenes/pick_place\.yaml[^`]*)`", text, flags=re.S)
    assert found, "the README's plan command names the shipped scene"
    args = found.group(1).split()[1:]
    monkeypatch.chdir(ROOT)
    code = cli.main([*args, "--out", str(tmp_path), "--force"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert (tmp_path / "plan.json").exists() and "planned" in out
