"""Every mesh sent to meshcat is the file's own mesh, for every robot that resolves here: indices
within the vertex array, the file's triangle count (all its blocks) and its bounding box."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest
import umsgpack

from aslb_coop.robots.catalog import available_robots
from aslb_coop.robots.loading import load_robot
from coop_common.meshcat.robot_layer import PALETTE, RobotLayer, mesh_dirs, rgba
from coop_common.meshcat.scene import Scene

pytestmark = [pytest.mark.slow, pytest.mark.filterwarnings("ignore::DeprecationWarning")]


@functools.cache
def _reference(path: str) -> tuple[int | None, np.ndarray]:
    """(triangle count read by trimesh, or None where trimesh reads nothing; vertex bounding
    box read by Pinocchio's own loader, coal/assimp) -- two loaders independent of ours."""
    import coal
    import trimesh

    mesh = trimesh.load(path, force="mesh", process=False)
    bvh = coal.MeshLoader().load(path, np.ones(3))
    pts = np.array([bvh.vertices(i) for i in range(bvh.num_vertices)])
    return (len(mesh.faces) or None), np.array([pts.min(0), pts.max(0)])


def _sent_meshes(layer_scene: Scene) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Viewer path -> (positions (n, 3), indices (m, 3)) of every triangle mesh sent."""
    out = {}
    for packed in layer_scene.vis.window.commands():
        cmd = umsgpack.unpackb(packed)
        if cmd.get("type") != "set_object":
            continue
        for g in cmd["object"].get("geometries", []):
            attrs = g.get("data", {}).get("attributes", {})
            if "position" not in attrs or "index" not in g.get("data", {}):
                continue
            pos = np.frombuffer(attrs["position"]["array"].data, np.float32).reshape(-1, 3)
            idx = np.frombuffer(g["data"]["index"]["array"].data, np.uint32).reshape(-1, 3)
            out[cmd["path"]] = (pos, idx)
    return out


ROBOTS = [e.name for e in available_robots()]


@pytest.mark.parametrize("name", ROBOTS)
def test_meshes_sent_are_the_files_meshes(name):
    import pinocchio as pin

    robot = load_robot(name)
    path = robot.path
    try:
        gm = pin.buildGeomFromUrdf(robot.model, str(path), pin.GeometryType.VISUAL,
                                   package_dirs=mesh_dirs(Path(path)))
    except (RuntimeError, ValueError, OSError):
        pytest.skip(f"{name}: meshes do not resolve here")
    files = {o.name: (o.meshPath, np.array(o.meshScale)) for o in gm.geometryObjects
             if o.meshPath and Path(o.meshPath).is_file()}
    if not files:
        pytest.skip(f"{name}: primitives only")
    scene = Scene.offline(name)
    colours = [rgba(PALETTE[0])] * gm.ngeoms
    RobotLayer(scene.vis, robot.model, gm, "robot", colours)
    sent = _sent_meshes(scene)
    checked = 0
    for obj_name, (mesh_path, scale) in files.items():
        match = [k for k in sent if k.rstrip("/").endswith("/" + obj_name)]
        assert match, f"{obj_name} not sent"
        pos, idx = sent[match[0]]
        assert idx.max() < len(pos), f"{mesh_path}: index {idx.max()} >= {len(pos)} vertices"
        n_tri, box = _reference(mesh_path)
        if n_tri is not None:
            assert len(idx) == n_tri, mesh_path
        scaled = np.sort(box * scale, axis=0)  # a negative scale mirrors the box
        assert np.allclose([pos.min(0), pos.max(0)], scaled, atol=1e-5), mesh_path
        checked += 1
    assert checked == len(files)
