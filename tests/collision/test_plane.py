"""Scene.add_plane: a half-space obstacle, checked by coal (collision, distance) and rebuilt from a spec."""

import numpy as np
import pytest

from manip import Robot
from manip.collision import Scene
from manip.errors import SceneError


@pytest.fixture(scope="module")
def planar2():
    return Robot.load("planar2")  # in the x-y plane; its joint cylinders have radius 0.08 about z


def test_the_half_space_below_the_plane_is_solid(planar2):
    scene = Scene(planar2, samples=0)
    ob = scene.add_plane("floor", normal=(0.0, 2.0, 0.0), offset=-0.5)  # y = -0.5, solid below
    assert ob.kind == "plane" and ob.size == ()
    np.testing.assert_allclose(ob.T[:3, 2], [0.0, 1.0, 0.0])
    np.testing.assert_allclose(ob.T[:3, 3], [0.0, -0.5, 0.0])
    np.testing.assert_allclose(ob.T[:3, :3].T @ ob.T[:3, :3], np.eye(3), atol=1e-12)
    q = np.zeros(2)  # both links along +x: the lowest geometry is a joint cylinder's side at y = -0.08
    assert not scene.in_collision(q)
    assert scene.distance(q).distance == pytest.approx(0.5 - 0.08, abs=1e-9)
    assert scene.in_collision(np.array([-np.pi / 2, 0.0]))  # hanging down, 2 m long: through the floor
    assert scene.collisions(np.array([-np.pi / 2, 0.0])) == [("link1", "floor"), ("link2", "floor")]
    rebuilt = scene.spec().build()
    assert rebuilt.obstacles["floor"].kind == "plane" and rebuilt.in_collision(np.array([-np.pi / 2, 0.0]))


def test_a_bad_plane_is_refused_and_changes_nothing(planar2):
    scene = Scene(planar2, samples=0)
    for kwargs, field in (
        ({"normal": (0.0, 0.0, 0.0)}, "normal"),
        ({"normal": (0.0, np.nan, 1.0)}, "normal"),
        ({"normal": (0.0, 1.0)}, "normal"),
        ({"offset": np.inf}, "offset"),
        ({"offset": "low"}, "offset"),
    ):
        with pytest.raises(SceneError) as info:
            scene.add_plane("p", **kwargs)
        assert info.value.field == field
    assert not scene.obstacles
