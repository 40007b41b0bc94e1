"""Scene building in linear time (issue 29), its shortcuts checked against the long way round: the fast
validation of an obstacle (the per-field checks, the reference, give the same obstacle or the same
error), the box broadphase before a fixed link's contact query (raw coal decides), the pairs written
into the GeometryModel's archive (Pinocchio's own calls build the same model), the rules of every pair
(closed-form rules and raw coal), and no assembly while obstacles are added or pairs allowed."""

from __future__ import annotations

import itertools
import math
import warnings

import coal
import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.collision import Scene, obstacles
from manip.collision import assemble as asm
from manip.collision.scene import FIXED_OVERLAP, FIXED_TOUCH
from manip.collision.scene import core as scene_core
from manip.collision.scene.geometry import obstacle_rule
from manip.errors import CollisionCoverageWarning, SceneError
from tests.collision import shapes


@pytest.fixture(scope="module")
def puma():
    return Robot.load("puma560")


def _pose(R, p):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def _outcome(call):
    try:
        ob = call()
    except Exception as exc:  # the type and the message are compared
        return type(exc).__name__, str(exc)
    assert not ob.T.flags.writeable
    return "ok", (ob.name, ob.kind, ob.size, [type(v) for v in ob.size], ob.T.tolist(), ob.path, ob.scale, ob.points)


def _poses():
    rng = np.random.default_rng(3)
    R = shapes.random_rotation(rng)
    out = [np.eye(4), _pose(R, [0.3, -0.2, 0.1]), _pose(R, [1e3, 0, 0]), _pose(R, [1e3 * (1 + 1e-15), 0, 0])]
    for eps in (1e-7, 4e-7, 6e-7, 9e-7, 1.1e-6, 1e-3):  # a rotation off by eps: near both thresholds
        out.append(_pose(R + eps * rng.normal(size=(3, 3)) / 3, [0.1, 0.0, 0.0]))
    flip = _pose(np.diag([1.0, 1.0, -1.0]), [0, 0, 0])  # a reflection
    bottom = [np.eye(4) for _ in range(3)]
    bottom[0][3, 3], bottom[1][3, 0], bottom[2][3, 3] = 1 + 1e-13, 1e-11, 0.0
    bad = [np.eye(4) for _ in range(4)]
    bad[0][0, 0], bad[1][1, 3], bad[2][2, 1], bad[3][0, 3] = np.nan, np.inf, -np.inf, 1e308
    out += [flip, *bottom, *bad, np.eye(4, dtype=np.float32), np.eye(4, dtype=int), np.eye(4)[:3], np.eye(4).tolist()]
    out += [pin.SE3(R, np.array([0.1, 0.2, 0.3])), np.asfortranarray(_pose(R, [0.1, 0, 0])), "eye", None]
    return out


def _sizes(n):
    good = [0.05] * n
    return [
        good,
        tuple(good),
        np.array(good),
        np.array(good, dtype=np.float32),
        [np.float64(0.05)] * n,
        [1] * n,
        [True] * n,
        ["0.05"] * n,
        [obstacles.MIN_SIZE] * n,
        [obstacles.MAX_SIZE] * n,
        [obstacles.MAX_SIZE * (1 + 1e-15)] * n,
        [obstacles.MIN_SIZE * (1 - 1e-15)] * n,
        [math.nan] * n,
        [math.inf] * n,
        [1e308] * n,
        [1e-300] * n,
        [-0.05] * n,
        [10**400] * n,
        good + [0.05],
        good[:-1],
        [good],
        np.array(good).reshape(1, n),
        None,
        0.05,
    ]


def test_the_fast_validation_gives_the_checked_obstacle_or_the_same_error(monkeypatch):
    """~3,000 obstacles, good and bad (sizes NaN / inf / 1e308 / 1e-300 / strings / bools, poses off a
    rotation near the 1e-6 threshold, reflections, bottom rows off by 1e-13, NaN, lists, SE3, float32):
    with the fast path and without it (the per-field checks) the same obstacle or the same error."""
    cases = [
        (name, kind, size, T)
        for kind, n in (("box", 3), ("sphere", 1), ("cylinder", 2), ("capsule", 2))
        for name, size, T in itertools.product(["ob 1", "-bad", 5], _sizes(n), _poses())
    ]
    fast = [_outcome(lambda c=c: obstacles.make(*c)) for c in cases]
    monkeypatch.setattr(obstacles, "_fast", lambda *a: None)
    slow = [_outcome(lambda c=c: obstacles.make(*c)) for c in cases]
    wrong = [(c, f, s) for c, f, s in zip(cases, fast, slow) if f != s]
    assert not wrong, wrong[:3]
    assert 200 < sum(f[0] == "ok" for f in fast) < len(cases) - 200  # both kinds of case, many of each
    assert not [f for f in fast if f[0] not in ("ok", "SceneError")]  # every refusal names the obstacle


def _primitive(rng, near):
    kind = ["box", "sphere", "cylinder", "capsule"][rng.integers(4)]
    size = {"box": 3, "sphere": 1, "cylinder": 2, "capsule": 2}[kind]
    return (
        kind,
        tuple(rng.uniform(0.005, 0.3, size).tolist()),
        _pose(shapes.random_rotation(rng), near + rng.normal(0, 0.25, 3)),
    )


def _surface(kind, size, T, rng):
    """Points on the shape (its extremes in x, y, z among them), in the world."""
    R, p = T[:3, :3], T[:3, 3]
    dirs = np.vstack([np.eye(3), -np.eye(3), rng.normal(size=(40, 3))])
    return np.array([shapes.support(kind, size, R, p, d / np.linalg.norm(d)) for d in dirs])


def test_the_box_broadphase_never_changes_a_fixed_link_rule(puma):
    """400 primitives about the Puma's pedestal (fixed to the world): the rule with the box test first is
    raw coal's (boxes ignored), each box holds its shape's extreme points, and overlaps are among them."""
    scene = Scene(puma, samples=0)
    rng = np.random.default_rng(7)
    fixed, geom = scene._fixed, scene._robot_geom
    boxes = scene._boxes
    (i,) = fixed
    rules = []
    for _ in range(400):
        kind, size, T = _primitive(rng, np.array([0.0, 0.0, 0.3]))
        ob = obstacles.make("ob", kind, size, T)
        shape = obstacles.geometry(ob)
        box = obstacles.world_box(ob)
        lo, hi = np.array(box[0]), np.array(box[1])
        pts = _surface(kind, size, T, rng)
        assert (pts >= lo).all() and (pts <= hi).all()
        fast = obstacle_rule(i, fixed, geom, ob, shape, boxes, box)
        assert fast == obstacle_rule(i, fixed, geom, ob, shape)  # coal's contact query, no box
        rules.append(fast)
    assert rules.count(FIXED_OVERLAP) > 20 and rules.count("fixed to the world") > 100


def _plain_model(first, rest, I, J):
    g = pin.GeometryModel()
    for obj in [*first, *rest]:
        g.addGeometryObject(obj)
    for i, j in zip(I.tolist(), J.tolist()):
        g.addCollisionPair(pin.CollisionPair(i, j))
    return g


def test_the_archive_builds_the_model_pinocchios_calls_build():
    """300 obstacles through the archive (pairs and mapping written into it) and through Pinocchio's
    addGeometryObject / addCollisionPair: the same geometries, pairs in the same order, the same mapping."""
    rng = np.random.default_rng(1)
    first = [pin.GeometryObject(f"r{k}", k % 3, 0, pin.SE3.Random(), coal.Capsule(0.05, 0.2)) for k in range(7)]
    rest = [
        asm.obstacle_object(f"o{k}", _pose(shapes.random_rotation(rng), rng.normal(size=3)), coal.Box(0.1, 0.2, 0.3))
        for k in range(300)
    ]
    I = np.concatenate([[0, 1, 2], np.tile(np.arange(1, 7), 300)])
    J = np.concatenate([[4, 5, 6], np.repeat(np.arange(7, 307), 6)])
    for keep in (np.arange(len(I)), np.arange(0, len(I), 5), np.arange(0)):
        a = asm.geometry_model(first, rest, I[keep], J[keep])
        b = _plain_model(first, rest, I[keep], J[keep])
        assert a.ngeoms == b.ngeoms == 307
        assert [o.name for o in a.geometryObjects] == [o.name for o in b.geometryObjects]
        assert all(x.placement.isApprox(y.placement, 0.0) for x, y in zip(a.geometryObjects, b.geometryObjects))
        assert [o.parentJoint for o in a.geometryObjects] == [o.parentJoint for o in b.geometryObjects]
        assert [(p.first, p.second) for p in a.collisionPairs] == [(p.first, p.second) for p in b.collisionPairs]
        assert (a.collisionPairMapping == b.collisionPairMapping).all()


def _expected_rule(scene, ob, i, entries):
    """The rule of robot geometry i against obstacle ob by the module doc of manip.collision.pairs: raw
    coal with contacts for a geometry fixed to the world, the user's entries last (a disallow wins)."""
    g = scene._robot_geom.geometryObjects[i]
    body = scene._bodies[i]
    rule = "checked"
    if g.parentJoint == 0:
        req, res = coal.CollisionRequest(), coal.CollisionResult()
        req.enable_contact, req.num_max_contacts = True, 256
        T = coal.Transform3s(ob.T[:3, :3], ob.T[:3, 3])
        coal.collide(g.geometry, scene._fixed[i], obstacles.geometry(ob), T, req, res)
        deepest = min((c.penetration_depth for c in res.getContacts()), default=0.0)
        rule = FIXED_OVERLAP if deepest < -FIXED_TOUCH else "fixed to the world"
    for allowed in (True, False):
        for a, b, flag in entries:
            if flag is allowed and {a, b} & {body, g.name} and ob.name in (a, b):
                rule = "allowed by the user" if allowed else "disallowed by the user"
    return rule


def test_every_pair_of_300_obstacles_has_the_rule_of_the_rules(puma):
    """300 mixed obstacles, some through the pedestal, an attached object, allow / disallow entries: each
    robot-obstacle pair's rule is the closed-form rule (raw coal for the pedestal), the robot's and the
    held object's pairs are those of the same scene without obstacles, the model's pairs are the checked
    ones in order with their mapping, and in_collision agrees with plain Pinocchio on 60 configurations."""
    rng = np.random.default_rng(5)
    scene = Scene(puma, samples=0)
    obs = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CollisionCoverageWarning)
        for k in range(300):
            kind, size, T = _primitive(rng, np.array([0.0, 0.0, 0.3]) if k % 3 else np.array([0.5, 0.0, 0.5]))
            obs.append(getattr(scene, f"add_{kind}")(f"ob{k}", *([size] if kind == "box" else size), T))
        obs.append(scene.add_sphere("far", 0.1, _pose(np.eye(3), [2.0, 2.0, 2.0])))
    scene.attach("held", "link6", coal.Box(0.05, 0.05, 0.1), _pose(np.eye(3), [0, 0, 0.1]))
    entries = [("link3", "ob1", True), ("ob2", "link6", True), ("link0", "far", False), ("link3", "ob1", False)]
    entries += [("ob7", "link2_0", True), ("ob8", "link2", False)]
    for a, b, allowed in entries:
        (scene.allow if allowed else scene.disallow)(a, b)
    entries = [(a, b, v) for (a, b), v in {tuple(sorted((a, b))): v for a, b, v in entries}.items()]
    n = scene.n_robot_geometries
    got = {(p.a, p.b): p.rule for p in scene.pairs}
    names = [o.name for o in scene._robot_geom.geometryObjects]
    for ob in obs:
        for i in range(n):
            assert got[(names[i], ob.name)] == _expected_rule(scene, ob, i, entries), (names[i], ob.name)
        assert got[("held", ob.name)] == "checked"
    bare = Scene(puma, samples=0)
    bare.attach("held", "link6", coal.Box(0.05, 0.05, 0.1), _pose(np.eye(3), [0, 0, 0.1]))
    for p in bare.pairs:
        assert got[(p.a, p.b)] == p.rule
    assert len(got) == len(bare.pairs) + len(obs) * (n + 1)
    geom = scene.geometry_model
    index = {o.name: k for k, o in enumerate(geom.geometryObjects)}
    checked = [(index[p.a], index[p.b]) for p in scene.pairs if p.checked]
    assert [(p.first, p.second) for p in geom.collisionPairs] == checked == scene._built().checked
    M = geom.collisionPairMapping
    assert all(M[i, j] == M[j, i] == k for k, (i, j) in enumerate(checked))
    assert (M >= 0).sum() == 2 * len(checked)
    model, data, gdata = puma.model, puma.model.createData(), geom.createData()
    for req in gdata.collisionRequests:
        req.enable_contact = True
    Q = puma.random_q(np.random.default_rng(2), 60)
    raw = [pin.computeCollisions(model, data, geom, gdata, q, True) for q in Q]
    assert raw == scene.in_collision_batch(Q).tolist()
    # the broadphase was made with the geometries disabled (coal's tree; manip.collision.assemble): all
    # are enabled again, and a second broadphase (clearance_check's) answers alike
    assert not any(o.disableCollision for o in geom.geometryObjects)
    check = scene.clearance_check(0.0)
    assert [check(q) for q in Q] == raw


def test_adding_obstacles_and_allowing_pairs_do_not_assemble(puma, monkeypatch):
    """The work of an add does not grow with the scene: 400 adds, a removal and allow / disallow entries
    assemble nothing (the next query assembles once), and a bad name in an entry is refused at once."""
    calls = []
    real = scene_core.assemble
    monkeypatch.setattr(scene_core, "assemble", lambda *a: calls.append(1) or real(*a))
    scene = Scene(puma, samples=0)
    for k in range(400):
        scene.add_sphere(f"s{k}", 0.01, _pose(np.eye(3), [1.0 + 0.03 * (k % 20), 0.03 * (k // 20), 0.5]))
    scene.remove("s3")
    scene.allow("link3", "s5")
    scene.disallow("s7", "link2")
    with pytest.raises(SceneError, match="not a link, geometry, obstacle or attached object"):
        scene.allow("link3", "s3")  # removed
    assert calls == []
    scene.in_collision(puma.home())
    scene.in_collision(puma.random_q(np.random.default_rng(0), 1)[0])
    assert len(calls) == 1
    rules = {(p.body_a, p.b): p.rule for p in scene.pairs}
    assert rules[("link3", "s5")] == "allowed by the user" and rules[("link2", "s7")] == "disallowed by the user"
