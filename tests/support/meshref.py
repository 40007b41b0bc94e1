"""An independent mesh check of configurations with plain Pinocchio + coal (no manip collision code).

The robot's collision geometry is built again from its URDF by Pinocchio, each obstacle becomes a
coal shape from its recorded values (kind, size, pose, mesh file and scale; a plane as coal's
Halfspace written in world coordinates), and the pairs are the ones the scene names as checked
(``Scene.pairs``: the scene's definition of what is checked, which the sphere checker must honour).
Every request has coal's contact computation on and the scene's security margin: coal's default
request (``enable_contact=False``) once missed a 1.37 mm overlap that its distance reported.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin


def _shape(ob):
    """(coal shape, pin.SE3 placement) of an obstacle from its recorded values."""
    T = np.array(ob.T, dtype=float)
    if ob.kind == "plane":  # solid where z < 0 in the obstacle's axes: n . x <= n . p in the world
        n = T[:3, 2]
        return coal.Halfspace(n, float(n @ T[:3, 3])), pin.SE3.Identity()
    if ob.kind == "mesh":
        return coal.MeshLoader().load(ob.path, np.asarray(ob.scale, dtype=float)), pin.SE3(T)
    make = {"box": coal.Box, "sphere": coal.Sphere, "cylinder": coal.Cylinder, "capsule": coal.Capsule}[ob.kind]
    return make(*ob.size), pin.SE3(T)


class MeshReference:
    """``colliding(Q)``: [N] bool, each row of Q [N x nq] in collision on the scene's checked pairs."""

    def __init__(self, scene):
        robot = scene.robot
        self.model = robot.model
        geom = pin.buildGeomFromUrdfString(self.model, robot.urdf, pin.GeometryType.COLLISION, None, robot.package_dirs)
        for ob in scene.obstacles.values():
            shape, M = _shape(ob)
            geom.addGeometryObject(pin.GeometryObject(ob.name, 0, 0, M, shape))
        index = {o.name: k for k, o in enumerate(geom.geometryObjects)}
        checked = [(index[p.a], index[p.b]) for p in scene.pairs if p.checked]
        assert len(checked) == scene.n_checked_pairs
        for i, j in checked:
            geom.addCollisionPair(pin.CollisionPair(i, j))
        self.geom, self.pairs = geom, checked
        self.data, self.gdata = self.model.createData(), geom.createData()
        for req in self.gdata.collisionRequests:
            req.enable_contact, req.num_max_contacts, req.security_margin = True, 1, float(scene.margin)
        # coal's dynamic AABB tree picks the pairs whose boxes (grown by the margin) overlap: without
        # it every pair's narrow phase runs, 0.3-5 ms per configuration on the meshes
        self.manager = pin.BroadPhaseManager_DynamicAABBTreeCollisionManager(self.model, geom, self.gdata)

    def colliding(self, Q: np.ndarray) -> np.ndarray:
        m, d, bp = self.model, self.data, self.manager
        collide = pin.computeCollisions
        return np.fromiter((collide(m, d, bp, q, True) for q in Q), dtype=bool, count=len(Q))

    def motion_colliding(self, qa: np.ndarray, qb: np.ndarray, step: float = 1e-3) -> bool:
        """Any configuration of the straight segment qa -> qb in collision, sampled so that no joint
        moves more than ``step`` between samples (both ends included)."""
        n = max(2, int(np.ceil(np.abs(qb - qa).max() / step)) + 1)
        s = np.linspace(0.0, 1.0, n)[:, None]
        return bool(self.colliding(qa + s * (qb - qa)).any())
