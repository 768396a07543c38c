"""Height of every link above the ground, from the URDF's collision geometry: the fall check.

A fall is any link other than a declared contact touching the ground. :class:`LinkClearance`
keeps, per collision object of the URDF (skipping the links that carry a contact: their
collision body is the foot or sole itself), the vertices of its convex hull in its joint's
frame (a box: its 8 corners, a cylinder: two 16-gons, a sphere: its 6 poles), and
:meth:`LinkClearance.lowest` gives the lowest world point of all of them at a configuration.
The check is kinematic, so it is the same in both engines.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin


def _points(shape) -> np.ndarray | None:
    """Vertices [m] of a collision shape in its own frame (hull vertices of a mesh)."""
    import coal

    if isinstance(shape, coal.Box):
        h = np.asarray(shape.halfSide, dtype=float)
        return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1)
                         for sz in (-1, 1)]) * h
    if isinstance(shape, coal.Cylinder | coal.Capsule):
        r, hl = float(shape.radius), float(shape.halfLength)
        a = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
        ring = np.c_[r * np.cos(a), r * np.sin(a)]
        extra = r if isinstance(shape, coal.Capsule) else 0.0
        return np.vstack([np.c_[ring, np.full(16, z)] for z in (-hl - extra, hl + extra)])
    if isinstance(shape, coal.Sphere):
        r = float(shape.radius)
        return np.vstack([np.eye(3) * r, -np.eye(3) * r])
    verts = getattr(shape, "vertices", None)
    if not callable(verts):
        return None
    v = np.asarray(verts(), dtype=float).reshape(-1, 3)
    if v.shape[0] < 5:
        return v if v.size else None
    from scipy.spatial import ConvexHull, QhullError

    try:
        return v[ConvexHull(v).vertices]
    except QhullError:
        return v


class LinkClearance:
    """Lowest point of the non-contact links of ``model`` (built from ``urdf``);
    ``skip_joints``: joints whose links carry a contact."""

    def __init__(self, model: pin.Model, urdf: str | Path, skip_joints: set[int]) -> None:
        from coop_common.meshcat.robot_layer import mesh_dirs

        self.model = model
        self.data = model.createData()
        self.joints: list[int] = []
        self.names: list[str] = []
        self.points: list[np.ndarray] = []
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                geom = pin.buildGeomFromUrdf(model, str(urdf), pin.GeometryType.COLLISION,
                                             package_dirs=mesh_dirs(Path(urdf)))
        except (RuntimeError, ValueError, OSError):
            geom = None
        if geom is None or not len(geom.geometryObjects):
            self._frame_points(skip_joints)
            return
        for o in geom.geometryObjects:
            if int(o.parentJoint) in skip_joints:
                continue
            pts = _points(o.geometry)
            if pts is None:
                continue
            self.joints.append(int(o.parentJoint))
            self.names.append(str(o.name))
            self.points.append(pts @ o.placement.rotation.T + o.placement.translation)

    def _frame_points(self, skip_joints: set[int]) -> None:
        """Link segments' ends: each joint's origin and its children's placements."""
        m = self.model
        for j in range(1, m.njoints):
            if j in skip_joints:
                continue
            ends = [np.zeros(3)] + [m.jointPlacements[c].translation for c in range(1, m.njoints)
                                    if int(m.parents[c]) == j]
            self.joints.append(j)
            self.names.append(str(m.names[j]))
            self.points.append(np.array(ends, dtype=float))

    @property
    def count(self) -> int:
        """Number of collision objects checked."""
        return len(self.points)

    def _lowest_gap(self, q: np.ndarray, ground) -> tuple[float, str]:
        """(smallest z - ground(x, y) [m] of a point, its object's name) at q."""
        if not self.points:
            return float("inf"), ""
        pin.forwardKinematics(self.model, self.data, q)
        best, name = float("inf"), ""
        for j, n, p in zip(self.joints, self.names, self.points, strict=True):
            M = self.data.oMi[j]
            w = p @ M.rotation.T + M.translation
            gap = float((w[:, 2] - ground(w[:, 0], w[:, 1])).min())
            if gap < best:
                best, name = gap, n
        return best, name

    def lowest(self, q: np.ndarray) -> tuple[float, str]:
        """(lowest world z [m], its collision object's name) at q; (inf, '') with none."""
        return self._lowest_gap(q, lambda x, y: 0.0)

    def clearance(self, q: np.ndarray, ground_z: float = 0.0, terrain=None
                  ) -> tuple[float, str]:
        """(smallest height [m] of a point above the ground ``ground_z`` + ``terrain``'s
        height under it, its object's name) at q; the plane without a terrain."""
        z, name = self.lowest(q) if terrain is None else self._lowest_gap(q, terrain.height)
        return z - float(ground_z), name


def engine_link_clearance(robot) -> LinkClearance:
    """The fall check of an engine's robot (:class:`~aslb_coop.engines.engine_robot.
    EngineRobot`): its URDF's collision objects, or link frames, on its state coordinates,
    skipping the links that carry its contact points."""
    from aslb_coop.robots.loading import load_robot

    sim = robot.sim_model(0.0)
    skip = {int(sim.model.frames[f].parentJoint) for f in sim.feet.values()}
    return LinkClearance(robot.model, load_robot(robot.name).path, skip)


__all__ = ["LinkClearance", "engine_link_clearance"]
