"""manip.sim.geometry's closed-form signed distances against coal's distance (outside) and by hand (inside)."""

import coal
import numpy as np
import pytest

from manip.collision import obstacles
from manip.sim.geometry import signed_distance
from manip.spatial import euler_to_rot, transform

POSE = transform(euler_to_rot("xyz", [0.3, -0.5, 1.1]), [0.2, -0.1, 0.4])


@pytest.mark.parametrize(
    "kind,size", [("box", [0.4, 0.2, 0.3]), ("sphere", [0.25]), ("capsule", [0.1, 0.4]), ("cylinder", [0.15, 0.3])]
)
def test_outside_points_match_coal_and_the_normal_leads_to_the_surface(kind, size):
    ob = obstacles.make("o", kind, size, POSE)
    f, shape = signed_distance(ob), obstacles.geometry(ob)
    probe = coal.Sphere(1e-9)
    rng = np.random.default_rng(0)
    checked = 0
    for x in POSE[:3, 3] + rng.uniform(-0.6, 0.6, (300, 3)):
        d, *n = f(*x)
        if d < 1e-3:
            continue
        res = coal.DistanceResult()
        coal.distance(
            shape,
            coal.Transform3s(POSE[:3, :3], POSE[:3, 3]),
            probe,
            coal.Transform3s(np.eye(3), x),
            coal.DistanceRequest(),
            res,
        )
        assert d == pytest.approx(res.min_distance + 1e-9, abs=1e-7)
        assert np.linalg.norm(n) == pytest.approx(1.0)
        assert f(*(x - d * np.array(n)))[0] == pytest.approx(0.0, abs=1e-9)  # x - d n is on the surface
        checked += 1
    assert checked > 100


def test_inside_points_and_the_plane_by_hand():
    box = signed_distance(obstacles.make("b", "box", [0.4, 0.2, 0.3], np.eye(4)))
    assert box(0.15, 0.0, 0.0) == pytest.approx((-0.05, 1.0, 0.0, 0.0))  # nearest the +x face
    assert box(0.0, -0.08, 0.01) == pytest.approx((-0.02, 0.0, -1.0, 0.0))
    cyl = signed_distance(obstacles.make("c", "cylinder", [0.15, 0.3], np.eye(4)))
    assert cyl(0.0, 0.1, 0.0) == pytest.approx((-0.05, 0.0, 1.0, 0.0))
    assert cyl(0.0, 0.0, -0.12) == pytest.approx((-0.03, 0.0, 0.0, -1.0))
    plane = signed_distance(obstacles.make("p", "plane", None, obstacles.plane_pose([0, 0, 2], 0.5, "p")))
    assert plane(1.0, -2.0, 0.2) == pytest.approx((-0.3, 0.0, 0.0, 1.0))
