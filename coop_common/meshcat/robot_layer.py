"""A Pinocchio robot in a meshcat scene: visual geometry (meshes or primitives), colours, frames.

Visual geometry comes from the URDF's meshes when every mesh resolves (``package://`` looked up
in the repo, example-robot-data and its share folder), otherwise from primitives built from the
model alone: a capsule from each joint to each child joint and to each frame it carries (feet,
tips; a leaf body without frames reaches twice its centre-of-mass offset), and a sphere at each
body's centre of mass (radius from its mass at 1000 kg/m^3, clamped).  Placements are in
Pinocchio's world frame (z up, metres), the same as meshcat's.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np

from coop_common.packages import erd_root, package_dirs

#: agent colours (0xRRGGBB), saturated and far apart in hue so screenshots can find them.
PALETTE = [0xE6194B, 0x3CB44B, 0x4363D8, 0xF58231, 0x911EB4, 0x42D4F4, 0xF032E6, 0x9A6324]
NODE_COLOUR = 0xFFD700


def agent_colour(k: int) -> int:
    """Colour of agent ``k`` (cycles through :data:`PALETTE`)."""
    return PALETTE[k % len(PALETTE)]


def rgba(colour: int, alpha: float = 1.0) -> np.ndarray:
    """``0xRRGGBB`` -> [r, g, b, a] in [0, 1]."""
    return np.array([(colour >> 16 & 255) / 255, (colour >> 8 & 255) / 255,
                     (colour & 255) / 255, alpha])


def mesh_dirs(urdf_path: Path) -> list[str]:
    """Folders where ``package://`` URIs of ``urdf_path`` may resolve."""
    dirs = list(package_dirs(urdf_path))
    root = erd_root()
    if root is not None:
        dirs.append(str(root.parent.parent))  # share/: package://example-robot-data/robots/...
    return dirs


def _segment_capsule(a: np.ndarray, b: np.ndarray, radius: float):
    """A coal capsule from ``a`` to ``b`` and its placement (joint frame)."""
    import coal
    import pinocchio as pin

    d = b - a
    L = float(np.linalg.norm(d))
    R = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), d / L).toRotationMatrix()
    return coal.Capsule(radius, L), pin.SE3(R, 0.5 * (a + b))  # coal: (radius, full length)


def robot_scale(model: Any) -> float:
    """Characteristic size [m]: the largest joint-to-origin distance at the neutral posture."""
    import pinocchio as pin

    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    pts = np.array([data.oMi[j].translation for j in range(model.njoints)])
    return float(max(np.max(np.linalg.norm(pts - pts[0], axis=1)), 0.1))


def primitive_geometry(model: Any) -> Any:
    """Capsules between joints and spheres at the bodies' centres of mass."""
    import coal
    import pinocchio as pin

    gm = pin.GeometryModel()
    s = robot_scale(model)
    r_link = 0.025 * s
    for j in range(1, model.njoints):
        ends = [model.jointPlacements[c].translation for c in range(j + 1, model.njoints)
                if model.parents[c] == j]
        ends += [f.placement.translation for f in model.frames
                 if f.parentJoint == j and f.type != pin.FrameType.JOINT]
        inert = model.inertias[j]
        if not ends and inert.mass > 1e-9:
            ends = [2.0 * inert.lever]  # a leaf body: reach past its centre of mass
        seen: list[np.ndarray] = []
        for b in ends:
            if np.linalg.norm(b) < 1e-6 or any(np.linalg.norm(b - e) < 1e-6 for e in seen):
                continue
            seen.append(b)
            shape, M = _segment_capsule(np.zeros(3), b, r_link)
            gm.addGeometryObject(pin.GeometryObject(f"link_{j}_{len(seen)}", j, M, shape))
        if inert.mass > 1e-9:
            r = float(np.clip((3 * inert.mass / (4 * np.pi * 1000.0)) ** (1 / 3), 0.5 * r_link,
                              0.15 * s))
            gm.addGeometryObject(pin.GeometryObject(
                f"body_{j}", j, pin.SE3(np.eye(3), inert.lever.copy()), coal.Sphere(r)))
        if not seen and inert.mass <= 1e-9:
            gm.addGeometryObject(pin.GeometryObject(f"tip_{j}", j, pin.SE3.Identity(),
                                                    coal.Sphere(r_link)))
    return gm


def mesh_triangles(path: str | Path, scale: Any = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(vertices [m] (n, 3), triangles (m, 3) int) of a mesh file, every block of it, scaled.

    Collada through pycollada (every ``<triangles>``/``<polylist>`` block with its node
    transform and the file's unit, indices offset per block; broken material references are
    ignored), STL and OBJ through trimesh.
    """
    path = str(path)
    if path.lower().endswith(".dae"):
        vertices, triangles = _collada_triangles(path)
    else:
        import trimesh

        mesh: Any = trimesh.load(path, force="mesh", process=False)
        vertices, triangles = np.asarray(mesh.vertices, float), np.asarray(mesh.faces)
    scale = np.asarray(scale, float).reshape(1, -1)
    return vertices * scale, np.asarray(triangles, dtype=np.int64).reshape(-1, 3)


def _node_matrix(node: Any, ns: str) -> np.ndarray:
    """4x4 transform of one ``<node>`` from its matrix/translate/rotate/scale children."""
    M = np.eye(4)
    for el in node:
        tag = el.tag.replace(ns, "")
        vals = np.array(el.text.split(), float) if el.text else np.zeros(0)
        T = np.eye(4)
        if tag == "matrix":
            T = vals.reshape(4, 4)
        elif tag == "translate":
            T[:3, 3] = vals
        elif tag == "scale":
            T[:3, :3] = np.diag(vals)
        elif tag == "rotate":
            axis, angle = vals[:3] / np.linalg.norm(vals[:3]), np.radians(vals[3])
            K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            T[:3, :3] = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
        else:
            continue
        M = M @ T
    return M


def _collada_instances(doc: Any) -> list[tuple[Any, np.ndarray]]:
    """(geometry, 4x4 matrix) of every geometry instanced in the visual scene's node tree,
    read from the XML so that a broken material binding does not drop the instance."""
    root = doc.xmlnode.getroot()
    ns = root.tag[: root.tag.index("}") + 1] if root.tag.startswith("{") else ""
    by_id = {g.id: g for g in doc.geometries}
    out: list[tuple[Any, np.ndarray]] = []

    def walk(node: Any, M: np.ndarray) -> None:
        M = M @ _node_matrix(node, ns)
        for child in node:
            tag = child.tag.replace(ns, "")
            if tag == "instance_geometry" and child.get("url", "")[1:] in by_id:
                out.append((by_id[child.get("url")[1:]], M))
            elif tag == "node":
                walk(child, M)

    for scene in root.iter(f"{ns}visual_scene"):
        for node in scene.findall(f"{ns}node"):
            walk(node, np.eye(4))
    return out or [(g, np.eye(4)) for g in doc.geometries]


def _collada_triangles(path: str) -> tuple[np.ndarray, np.ndarray]:
    import collada

    doc = collada.Collada(path, ignore=[collada.common.DaeUnsupportedError,
                                        collada.common.DaeBrokenRefError])
    unit = float(doc.assetInfo.unitmeter or 1.0)
    verts: list[np.ndarray] = []
    tris: list[np.ndarray] = []
    offset = 0
    for geometry, M in _collada_instances(doc):
        for prim in geometry.primitives:
            if isinstance(prim, collada.polylist.Polylist | collada.polygons.Polygons):
                prim = prim.triangleset()
            if not isinstance(prim, collada.triangleset.TriangleSet):
                continue  # lines
            index = np.asarray(prim.vertex_index, np.int64).reshape(-1, 3)
            used, local = np.unique(index, return_inverse=True)  # referenced vertices only
            v = np.asarray(prim.vertex, float).reshape(-1, 3)[used]
            verts.append(v @ M[:3, :3].T + M[:3, 3])
            tris.append(local.reshape(-1, 3) + offset)
            offset += len(used)
    if not verts:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
    return unit * np.vstack(verts), np.vstack(tris)


def bvh_from_triangles(vertices: np.ndarray, triangles: np.ndarray) -> Any:
    """A coal triangle mesh (what Pinocchio's meshcat loader sends as triangles)."""
    import coal

    bvh = coal.BVHModelOBBRSS()
    bvh.beginModel(len(triangles), len(vertices))
    bvh.addVertices(np.ascontiguousarray(vertices, float))
    bvh.addTriangles(np.ascontiguousarray(triangles, np.int64))
    bvh.endModel()
    return bvh


def visual_geometry(model: Any, urdf_path: Path | None) -> tuple[Any, str]:
    """(GeometryModel, "urdf"|"primitives"): the URDF visuals if they all load."""
    import pinocchio as pin

    if urdf_path is not None:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                gm = pin.buildGeomFromUrdf(model, str(urdf_path), pin.GeometryType.VISUAL,
                                           package_dirs=mesh_dirs(Path(urdf_path)))
            if gm.ngeoms > 0:
                return gm, "urdf"
        except (RuntimeError, ValueError, OSError):
            pass
    return primitive_geometry(model), "primitives"


class RobotLayer:
    """One robot drawn under ``/meshcat/<root>`` with a colour per geometry object."""

    def __init__(self, vis: Any, model: Any, geom: Any, root: str,
                 colours: list[np.ndarray]) -> None:
        import pinocchio as pin
        from pinocchio.visualize import MeshcatVisualizer

        self.model = model
        self.geom = geom
        for obj, c in zip(geom.geometryObjects, colours, strict=True):
            obj.meshColor = np.asarray(c, float)
            obj.overrideMaterial = True
            if not (obj.meshPath and Path(obj.meshPath).is_file()):
                continue
            # send the file's own triangles (scale applied) as a plain triangle mesh:
            # meshcat's Collada loader keeps the file's materials (no agent colour) and
            # coal's loader does not offset the indices of a file's second mesh block
            vertices, triangles = mesh_triangles(obj.meshPath, obj.meshScale)
            if len(triangles):
                obj.geometry = bvh_from_triangles(vertices, triangles)
                obj.meshPath = ""
                obj.meshScale = np.ones(3)
        self.viz = MeshcatVisualizer(model, None, geom)
        self.viz.initViewer(viewer=vis)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.viz.loadViewerModel(rootNodeName=root)
        self.data = self.viz.data
        self._pin = pin

    def placements(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """Viewer node name -> 4x4 world placement of every visual at ``q``."""
        from pinocchio.visualize.meshcat_visualizer import applyScalingOnHomegeneousTransform

        pin = self._pin
        pin.framesForwardKinematics(self.model, self.data, q)  # oMi and oMf
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.viz.visual_data)
        out = {}
        for k, obj in enumerate(self.geom.geometryObjects):
            T = self.viz.visual_data.oMg[k].homogeneous
            name = self.viz.getViewerNodeName(obj, pin.GeometryType.VISUAL)
            out[name] = applyScalingOnHomegeneousTransform(T, obj.meshScale)
        return out

    def display(self, q: np.ndarray) -> None:
        for name, T in self.placements(q).items():
            self.viz.viewer[name].set_transform(T)

    def record(self, frame: Any, q: np.ndarray) -> None:
        """Write the placements at ``q`` into one animation frame (``anim.at_frame(vis, i)``)."""
        for name, T in self.placements(q).items():
            frame[name].set_transform(T)
