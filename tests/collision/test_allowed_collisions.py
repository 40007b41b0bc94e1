"""The allowed-collision matrix (issue 29): Scene.allow / disallow by link, geometry, obstacle or attached
name, the rule each pair shows in Scene.pairs, a disallow winning, and pairs / n_checked_pairs both
properties (scene.pairs() still answers, with a DeprecationWarning)."""

import coal
import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.collision import Scene
from manip.errors import SceneError
from manip.spatial import transform

WALL = ([0.2, 2.0, 0.2], transform(p=[1.5, 0.0, 0.0]))


def _scene():
    s = Scene(Robot.load("planar2"), samples=0)
    s.add_box("wall", *WALL)
    return s


def _raw_hits(s: Scene, q) -> set:
    """The colliding (body, body) pairs of the scene's checked pairs, by coal on each pair directly."""
    model, geom = s.robot.model, s.geometry_model
    data = model.createData()
    gdata = geom.createData()
    pin.updateGeometryPlacements(model, data, geom, gdata, np.asarray(q, float))
    bodies = {(p.a, p.b): (p.body_a, p.body_b) for p in s.pairs if p.checked}
    names = [o.name for o in geom.geometryObjects]
    out = set()
    for (a, b), pair in bodies.items():
        i, j = names.index(a), names.index(b)
        req, res = coal.CollisionRequest(), coal.CollisionResult()
        req.enable_contact = True
        tf = [coal.Transform3s(gdata.oMg[k].rotation, gdata.oMg[k].translation) for k in (i, j)]
        if coal.collide(geom.geometryObjects[i].geometry, tf[0], geom.geometryObjects[j].geometry, tf[1], req, res):
            out.add(pair)
    return out


def test_allow_a_link_and_an_obstacle():
    s = _scene()
    q = [0.0, 0.0]
    assert s.collisions(q) == [("link2", "wall")]
    before = s.n_checked_pairs
    s.allow("link2", "wall")
    rules = {(p.body_a, p.b): p.rule for p in s.pairs if p.b == "wall"}
    assert {r for (b, _), r in rules.items() if b == "link2"} == {"allowed by the user"}
    assert rules[("link1", "wall")] == "checked"
    assert not s.in_collision(q) and s.collisions(q) == [] and s.allowed == (("link2", "wall"),)
    assert s.n_checked_pairs == before - sum(1 for p in s.pairs if p.body_a == "link2" and p.b == "wall")
    assert s.n_checked_pairs == sum(p.checked for p in s.pairs)
    Q = s.robot.random_q(np.random.default_rng(0), 200)
    assert all((set(s.collisions(q)) == _raw_hits(s, q)) for q in Q)  # what is checked is what collides


def test_disallow_overrides_the_automatic_rules_and_an_allow():
    s = _scene()
    adjacent = [p for p in s.pairs if {p.body_a, p.body_b} == {"link1", "link2"}]
    assert {p.rule for p in adjacent} == {"adjacent"}
    s.disallow("link1", "link2")
    after = [p for p in s.pairs if {p.body_a, p.body_b} == {"link1", "link2"}]
    assert {p.rule for p in after} == {"disallowed by the user"} and all(p.checked for p in after)
    s.allow("link2", "wall")
    geometry = next(p.a for p in s.pairs if p.body_a == "link2" and p.b == "wall")
    s.disallow(geometry, "wall")  # one geometry of link2: that pair checked again, the others allowed
    rules = {p.a: p.rule for p in s.pairs if p.body_a == "link2" and p.b == "wall"}
    assert rules.pop(geometry) == "disallowed by the user" and set(rules.values()) == {"allowed by the user"}
    s.allow(geometry, "wall")  # replaces the disallow entry of the same two names
    assert {p.rule for p in s.pairs if p.body_a == "link2" and p.b == "wall"} == {"allowed by the user"}


def test_allow_names_an_attached_object_and_survives_changes():
    s = _scene()
    s.attach("rod", "link2", coal.Capsule(0.02, 0.3), transform(p=[0.3, 0, 0]))
    s.allow("rod", "wall")
    assert next(p.rule for p in s.pairs if (p.a, p.b) == ("rod", "wall")) == "allowed by the user"
    s.add_sphere("ball", 0.1, transform(p=[0.0, 3.0, 0.0]))  # entries outlive other changes
    assert next(p.rule for p in s.pairs if (p.a, p.b) == ("rod", "wall")) == "allowed by the user"
    s.remove("wall")  # and go with the names they refer to
    assert s.allowed == ()
    s.allow("rod", "rod")  # within one name: no pair, no error


def test_unknown_names_are_refused():
    s = _scene()
    for a, b in [("nope", "wall"), ("link2", 3), ("base", "wall")]:
        with pytest.raises(SceneError, match="not a link, geometry, obstacle or attached object"):
            s.allow(a, b)
    assert s.allowed == () and s.disallowed == ()


def test_pairs_is_a_property_and_the_old_call_warns():
    s = _scene()
    assert isinstance(s.n_checked_pairs, int) and isinstance(s.pairs, list)
    with pytest.warns(DeprecationWarning, match=r"Scene.pairs\(\) is deprecated; use Scene.pairs"):
        old = s.pairs()
    assert old == s.pairs
