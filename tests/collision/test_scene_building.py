"""Scene building in linear time (issue 29): 2,000 obstacles added one by one (under a timeout: they
took more than 10 minutes when every add rebuilt the scene) give the verdicts of the same scene read
at once from a scene file, and of plain Pinocchio on the same GeometryModel."""

import numpy as np
import pinocchio as pin

from manip import Robot
from manip.collision import Scene, load_scene
from manip.spatial import transform
from tests.support.guard import within

N = 2000


def _centres():
    rng = np.random.default_rng(0)
    r = rng.uniform(1.2, 2.6, N)
    a = rng.uniform(-np.pi, np.pi, N)
    return np.stack([r * np.cos(a), r * np.sin(a), rng.uniform(-0.3, 0.3, N)], axis=1)


def test_two_thousand_obstacles_one_by_one(tmp_path):
    robot = Robot.load("planar2")
    C = _centres()
    Q = robot.random_q(np.random.default_rng(1), 150)

    def build():
        s = Scene(robot, samples=0)
        for k, c in enumerate(C):
            s.add_sphere(f"s{k}", 0.02, transform(p=c))
            if k in (10, 1000):  # a query between adds: assembled, then recorded again
                s.in_collision(Q[0])
        return s, s.in_collision_batch(Q)

    s, one_by_one = within(120, build)
    rows = "".join(
        f"  - {{name: s{k}, sphere: 0.02, xyz: [{float(c[0])!r}, {float(c[1])!r}, {float(c[2])!r}]}}\n"
        for k, c in enumerate(C)
    )
    (tmp_path / "many.yaml").write_text("obstacles:\n" + rows)
    at_once = load_scene(robot, tmp_path / "many.yaml", samples=0)
    assert (at_once.in_collision_batch(Q) == one_by_one).all()
    assert 0.05 < one_by_one.mean() < 0.95
    assert s.n_checked_pairs == at_once.n_checked_pairs == sum(p.checked for p in s.pairs)
    model, geom = robot.model, s.geometry_model  # plain Pinocchio, no broadphase, on the same model
    data, gdata = model.createData(), geom.createData()
    for req in gdata.collisionRequests:
        req.enable_contact = True
    raw = [pin.computeCollisions(model, data, geom, gdata, q, True) for q in Q[:30]]
    assert raw == one_by_one[:30].tolist()
    assert [c for c in s.collisions(Q[np.argmax(one_by_one)]) if c[1].startswith("s")]
