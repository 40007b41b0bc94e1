"""An independent dense re-check of a timed trajectory with plain Pinocchio + coal (no manip code).

The robot's collision geometry is built again from its URDF, the obstacles are added as coal shapes,
self pairs are Pinocchio's all-pairs less the SRDF's less parent/child joints, and the trajectory is
sampled so that consecutive samples are at most ``resolution`` / 2 apart in every joint.
"""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin

from manip.spatial import transform

#: benchmarks/bench_planning.py's scene for the Panda: a table and a wall, (name, size [m], T_world)
BENCH_BOXES = [
    ("table", (1.0, 1.2, 0.04), transform(p=[0.5, 0.0, -0.03])),
    ("wall", (0.05, 0.8, 0.6), transform(p=[0.45, 0.0, 0.3])),
]

SHAPES = {
    "box": lambda s: coal.Box(*s),
    "sphere": lambda s: coal.Sphere(*s),
    "cylinder": lambda s: coal.Cylinder(*s),
    "capsule": lambda s: coal.Capsule(*s),
}


def bench_scene():
    """The benchmark's scene: the Panda among BENCH_BOXES (benchmarks/bench_planning.py's problems)."""
    from manip import Robot
    from manip.collision import Scene

    s = Scene(Robot.load("panda"))
    for name, size, T in BENCH_BOXES:
        s.add_box(name, size, T)
    return s


def colliding_samples(model, urdf, package_dirs, srdf, obstacles, traj, resolution, vmax, self_collision=True):
    """(samples of ``traj`` in collision, samples); ``obstacles`` = [(kind, size, T)] (no meshes);
    ``self_collision=False`` checks the robot against the obstacles only."""
    geom = pin.buildGeomFromUrdfString(model, urdf, pin.GeometryType.COLLISION, None, package_dirs)
    n_robot = geom.ngeoms
    geom.addAllCollisionPairs()
    if srdf:
        pin.removeCollisionPairs(model, geom, srdf)
    parents, joint = model.parents, [o.parentJoint for o in geom.geometryObjects]
    keep = [
        p
        for p in geom.collisionPairs
        if self_collision and parents[joint[p.first]] != joint[p.second] and parents[joint[p.second]] != joint[p.first]
    ]
    geom.removeAllCollisionPairs()
    for p in keep:
        geom.addCollisionPair(p)
    for k, (kind, size, T) in enumerate(obstacles):
        geom.addGeometryObject(pin.GeometryObject(f"obstacle{k}", 0, 0, pin.SE3(np.array(T)), SHAPES[kind](size)))
        for i in range(n_robot):
            if joint[i] != 0:
                geom.addCollisionPair(pin.CollisionPair(i, n_robot + k))
    data, gdata = model.createData(), geom.createData()
    for req in gdata.collisionRequests:  # coal's default request can miss shallow overlaps (issue 26)
        req.enable_contact = True
    n = max(2, math.ceil(traj.duration * vmax / (resolution / 2)) + 1)
    Q = traj(np.linspace(0.0, traj.duration, n))[0]
    return sum(bool(pin.computeCollisions(model, data, geom, gdata, q, True)) for q in Q), n


class Polyline:
    """P [m x nq] as colliding_samples reads a trajectory: waypoint i at time i, straight between."""

    def __init__(self, P):
        self.P, self.duration = np.asarray(P, dtype=float), float(len(P) - 1)

    def __call__(self, t):
        k = np.minimum(np.floor(t).astype(int), len(self.P) - 2)
        f = (t - k)[:, None]
        return (self.P[k] + f * (self.P[k + 1] - self.P[k]),)


def panda_problems(scene, n: int, seed: int) -> list:
    """n (start, goal) pairs of the Panda (fingers at 0.02 m), both collision-free, whose straight
    joint-space path collides: the planning benchmark's and the tests' problems."""
    robot, rng, out = scene.robot, np.random.default_rng(seed), []
    while len(out) < n:
        qa, qb = robot.random_q(rng), robot.random_q(rng)
        qa[7:] = qb[7:] = 0.02
        if not scene.in_collision(qa) and not scene.in_collision(qb) and not scene.path_free(qa, qb):
            out.append((qa, qb))
    return out
