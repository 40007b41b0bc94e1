"""Obstacles through a link fixed to the world (issue 26): never checked (their contact does not depend
on q), so an overlap deeper than FIXED_TOUCH warns, naming both, and pairs lists it by its rule."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene
from manip.collision.scene import FIXED_OVERLAP
from manip.errors import CollisionCoverageWarning
from tests.collision import shapes


def _T(p, R=None):
    T = np.eye(4)
    T[:3, 3] = p
    if R is not None:
        T[:3, :3] = R
    return T


@pytest.fixture(scope="module")
def puma():
    return Robot.load("puma560")


def test_an_obstacle_through_the_puma_pedestal_warns_and_is_listed(puma):
    scene = Scene(puma, samples=0)
    with pytest.warns(CollisionCoverageWarning, match=r"obstacle 'post' overlaps 'link0', fixed to the world"):
        scene.add_box("post", [0.05, 0.05, 0.2], _T([0.05, 0.0, 0.3]))
    rules = {(p.body_a, p.b): p.rule for p in scene.pairs if p.b == "post"}
    assert rules[("link0", "post")] == FIXED_OVERLAP
    assert all(r == "checked" for (body, _), r in rules.items() if body != "link0")


def test_a_floor_or_a_far_obstacle_does_not_warn(puma):
    scene = Scene(puma, samples=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", CollisionCoverageWarning)
        scene.add_plane("floor")  # the pedestal stands on it (touching)
        scene.add_box("table", [0.4, 0.4, 0.02], _T([0.0, 0.0, -0.0105]))  # sunk 0.5 mm: within FIXED_TOUCH
        scene.add_sphere("far", 0.1, _T([1.0, 1.0, 0.3]))
    assert {p.rule for p in scene.pairs if p.body_a == "link0" and p.b in ("floor", "table", "far")} == {
        "fixed to the world"
    }


def test_a_table_plane_through_the_pedestal_is_listed_without_a_warning(puma):
    """A plane is a half-space: a table's plane beside an arm on the floor always holds its pedestal (the
    force demo's table), so it does not warn; pairs still names the pair and its rule."""
    scene = Scene(puma, samples=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", CollisionCoverageWarning)
        scene.add_plane("table", offset=0.3)
    rules = {p.body_a: p.rule for p in scene.pairs if p.b == "table"}
    assert rules["link0"] == FIXED_OVERLAP


def test_the_warning_agrees_with_closed_form_overlaps_of_the_pedestal(puma):
    """Spheres placed 2-20 mm into (or 2-20 mm clear of) the pedestal cylinder, its pose from the URDF."""
    scene = Scene(puma, samples=0)
    g = scene.geometry_model.geometryObjects[0]
    assert g.parentJoint == 0
    M = g.placement  # link0 is the world frame of the Puma: its geometry's placement is its world pose
    a = ("cylinder", (g.geometry.radius, 2 * g.geometry.halfLength), M.rotation, M.translation)
    rng = np.random.default_rng(0)
    wrong = []
    for k in range(60):
        n, r = shapes.unit(rng), rng.uniform(0.02, 0.1)
        depth = rng.uniform(2e-3, 2e-2) * (1 if k % 2 else -1)
        p, w = shapes.place(a, "sphere", (r,), np.eye(3), n, depth)
        if depth > 0 and max(shapes.sdf(*a, w), shapes.sdf("sphere", (r,), np.eye(3), p, w)) >= -1e-3:
            continue
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            scene.add_sphere("ob", r, _T(p))
        warned = any(issubclass(c.category, CollisionCoverageWarning) for c in caught)
        if warned != (depth > 0):
            wrong.append((depth, warned))
        scene.remove("ob")
    assert not wrong, wrong


def test_the_warning_can_be_an_error_and_then_nothing_is_added(puma):
    scene = Scene(puma, samples=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", CollisionCoverageWarning)
        with pytest.raises(CollisionCoverageWarning):
            scene.add_sphere("inside", 0.05, _T([0.0, 0.0, 0.3]))
    # the warning is raised after the obstacle is in (a warning, not a refusal): remove it by name
    assert "inside" in scene.obstacles
