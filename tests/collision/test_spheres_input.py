"""Bad input to the sphere model (manip.collision.spheres): budgets and tolerances out of range or
not numbers, shapes spheres cannot be fitted to, robots without collision geometry; each a named
error of manip.errors in the common message format."""

from __future__ import annotations

import coal
import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene, fit_shape, sphere_model
from manip.errors import ArgumentError, ArgumentTypeError, ManipError, RobotError, ShapeError


@pytest.fixture(scope="module")
def scene():
    return Scene(Robot.load("planar2"), samples=0)


@pytest.mark.parametrize(
    "value, error",
    [
        (0, ArgumentError),
        (-3, ArgumentError),
        (10**6, ArgumentError),
        (float("nan"), ShapeError),
        (2.5, ShapeError),
        (3.0, ShapeError),
        (True, ShapeError),
        ("4", ShapeError),
        ([4], ShapeError),
    ],
)
def test_a_budget_must_be_a_whole_number_from_one(scene, value, error):
    with pytest.raises(error, match=r"sphere_model: per_link = .*: expected a whole number in \[1, 1000\]"):
        sphere_model(scene, per_link=value, cache=False)
    with pytest.raises(error, match="fit_shape: per_shape"):
        fit_shape(coal.Box(0.1, 0.1, 0.1), per_shape=value)


@pytest.mark.parametrize(
    "value, error",
    [
        (0.0, ArgumentError),
        (-0.01, ArgumentError),
        (1e-9, ArgumentError),
        (1e6, ArgumentError),
        (float("nan"), ShapeError),
        (float("inf"), ShapeError),
        ("0.01", ShapeError),
        ([0.01], ShapeError),
    ],
)
def test_a_tolerance_must_be_a_distance(scene, value, error):
    with pytest.raises(error, match="sphere_model: tolerance = "):
        sphere_model(scene, tolerance=value, cache=False)
    with pytest.raises(error, match="fit_shape: tolerance = "):
        fit_shape(coal.Sphere(0.1), tolerance=value)


@pytest.mark.parametrize(
    "shape",
    [
        coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0),
        coal.Plane(np.array([0.0, 0.0, 1.0]), 0.0),
        coal.Ellipsoid(0.1, 0.2, 0.3),
        coal.Cone(0.1, 0.2),
        "box",
        None,
        3.0,
    ],
    ids=["halfspace", "plane", "ellipsoid", "cone", "text", "none", "number"],
)
def test_a_shape_spheres_cannot_be_fitted_to_is_named(shape):
    with pytest.raises(
        ArgumentError, match="fit_shape: shape = .*: expected a mesh, convex, box, cylinder, capsule or sphere"
    ):
        fit_shape(shape)


def test_a_plane_obstacle_and_a_degenerate_shape_are_refused(scene):
    s = Scene(Robot.load("planar2"), samples=0)
    floor = s.add_plane("floor", [0, 0, 1], -0.5)
    with pytest.raises(ArgumentError, match="fit_shape: shape = 'floor': expected a bounded shape, not a plane"):
        fit_shape(floor)
    with pytest.raises(ArgumentError, match="fit_shape: shape = 'Box': expected a shape that can collide"):
        fit_shape(coal.Box(0.0, 0.1, 0.1))


@pytest.mark.parametrize(
    "T, error",
    [
        (np.full((4, 4), np.nan), ShapeError),
        (np.eye(3), ShapeError),
        (np.diag([2.0, 1.0, 1.0, 1.0]), ArgumentError),
        (np.diag([-1.0, 1.0, 1.0, 1.0]), ArgumentError),
    ],
)
def test_a_placement_must_be_a_rigid_transform(T, error):
    with pytest.raises(error, match="fit_shape: T = "):
        fit_shape(coal.Sphere(0.1), T)


def test_the_scene_argument_is_a_scene_or_a_robot():
    with pytest.raises(ArgumentTypeError, match="sphere_model: scene = "):
        sphere_model("planar2")
    model = sphere_model(Robot.load("planar2"), tolerance=0.05, cache=False)  # a Robot: its own collision geometry
    assert len(model.geometry) == 5


BARE = (
    '<robot name="bare"><link name="a"/><link name="b"/><joint name="j" type="revolute"><parent link="a"/>'
    '<child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
)
BASE_ONLY = (
    '<robot name="base_only"><link name="a"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>'
    '<link name="b"/><joint name="j" type="revolute"><parent link="a"/>'
    '<child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
)


def test_a_robot_without_collision_geometry_is_refused_saying_spheres_need_it():
    with pytest.raises(RobotError, match="no <collision>.*a sphere model is fitted to the robot's collision geometry"):
        sphere_model(Robot.from_urdf(BARE), cache=False)
    with pytest.raises(ManipError, match="no <collision>"):
        Scene(Robot.from_urdf(BARE))


def test_a_robot_whose_moving_links_have_no_geometry_is_refused_by_name():
    with pytest.raises(RobotError, match=r"base_only: no moving link has collision geometry \(b\): spheres are fitted"):
        sphere_model(Scene(Robot.from_urdf(BASE_ONLY), samples=0), cache=False)
