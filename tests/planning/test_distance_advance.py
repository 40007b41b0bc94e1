"""Conservative advancement by coal's measured distance (manip.planning.certify.advance, a few pairs):
the query is a lower bound of the pairs' distance beyond the margin (against coal's own distance of
each pair, computed apart), a subset of pairs is advanced with it where it can be, a trajectory that
sweeps through a thin sheet or grazes it is still refused, and a certified one is free at 4,001
samples on the meshes."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin

from manip import Robot
from manip.collision import Scene
from manip.planning.certify import CLEARANCES, certify
from manip.planning.certify import advance as advance_module
from manip.planning.certify.bounds import scene_tables
from manip.spatial import transform
from manip.trajectory import cubic
from tests.support.recheck import BENCH_BOXES


def _panda(margin=0.0):
    s = Scene(Robot.load("panda"), margin=margin)
    for name, size, T in BENCH_BOXES:
        s.add_box(name, size, T)
    return s


def _coal_distance(scene, q, k):
    """coal.distance of pair k at q, the placements from Pinocchio's kinematics (not the query's code)."""
    model, geom = scene.robot.model, scene.geometry_model
    data, gdata = model.createData(), geom.createData()
    pin.updateGeometryPlacements(model, data, geom, gdata, q)
    p = geom.collisionPairs[k]
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    ga, gb = geom.geometryObjects[p.first].geometry, geom.geometryObjects[p.second].geometry
    return coal.distance(ga, gdata.oMg[p.first], gb, gdata.oMg[p.second], req, res)


def test_the_distance_query_is_a_lower_bound_of_each_pairs_distance():
    rng = np.random.default_rng(4)
    for margin in (0.0, 0.01):
        s = _panda(margin)
        names = [o.name for o in s.geometry_model.geometryObjects]
        pairs = [(p.first, p.second) for p in s.geometry_model.collisionPairs]
        wall = [k for k, (a, b) in enumerate(pairs) if "wall" in (names[a], names[b])][:3]
        own = [
            k
            for k, (a, b) in enumerate(pairs)
            if "wall" not in (names[a], names[b]) and "table" not in (names[a], names[b])
        ][:2]
        for key in (tuple(wall), tuple(own), tuple(wall[:1] + own[:1])):
            f = advance_module._distance_query(s, key, np.array(key))
            assert f is not None
            before = s.checks
            for q in s.robot.random_q(rng, 20):
                exact = min(_coal_distance(s, q, k) for k in key) - margin
                d = f(q)
                assert d <= exact and d >= exact - 2e-5 * (1.0 + abs(exact))
            assert s.checks == before + 20
        many = tuple(range(advance_module.DISTANCE_PAIRS + 1))
        assert advance_module._distance_query(s, many, np.array(many)) is None  # yes/no checks there


def _sheet(arm, offset=0.0):
    s = Scene(arm)
    s.add_box("sheet", (0.002, 0.6, 0.3), transform(p=[1.4 + offset, 0.0, 0.0]))
    return s


def _never_clear(scene) -> dict:
    """Sphere-like bounds that clear nothing: every pair left to coal's advancement, by distance."""
    P = len(scene.geometry_model.collisionPairs)
    return {
        "clearance": lambda Q: np.zeros(len(Q)),
        "pair_clearance": (lambda Q: np.zeros((len(Q), P)), np.arange(P)),
    }


def test_a_sweep_and_a_graze_are_refused_by_the_measured_distance(monkeypatch):
    arm = Robot.load("planar2")
    s = _sheet(arm)
    groups = scene_tables(s)["groups"]
    assert all(advance_module._distance_query(s, tuple(g.tolist()), g) is not None for _, g in groups)
    asked = []
    query = advance_module._distance_query
    monkeypatch.setattr(advance_module, "_distance_query", lambda *a: asked.append(1) or query(*a))
    through = cubic(np.array([-0.7, 0.0]), np.array([0.7, 0.0]), 1.0)
    cert = certify(s, through, **_never_clear(s))
    assert not cert.certified and cert.collides and cert.hit.pairs == [("link2", "sheet")]
    assert s.in_collision(cert.hit.q) and asked
    swing = cubic(np.array([-0.5, 0.0]), np.array([0.5, 0.0]), 1.0)
    Q = swing(np.linspace(0.0, 1.0, 4001))[0]
    far = _sheet(arm, 1.0)
    d = min(far.distance(q).distance for q in Q)
    graze = _sheet(arm, 1.0 - d + 1e-4)
    closest = min(graze.distance(q).distance for q in Q)
    assert 0.0 < closest < CLEARANCES[0]
    cert = certify(graze, swing, **_never_clear(graze))
    assert not cert.certified and not cert.collides and "closer than" in cert.reason
    clear = _sheet(arm, 1.0 - d + 0.01)  # 1 cm away at its closest: certified, and free at every sample
    asked.clear()
    measured = certify(clear, swing, **_never_clear(clear))
    coal_only = certify(clear, swing)
    assert measured.certified and coal_only.certified and asked and not any(clear.in_collision(q) for q in Q)
    assert measured.checks - measured.sphere_checks < coal_only.checks  # fewer coal queries than yes/no
