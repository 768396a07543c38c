"""A folder written by ``aslb-coop split``: all its agent URDFs drawn together, one colour each.

Each agent URDF is loaded as written (free-flyer root where ``graph.json`` says
``"root": "free_flyer"``) and its root link placed at ``graph.json``'s ``root_placement`` (the
agent's interface at the lumped neutral configuration; the world origin when absent, as for the
ASLB, whose agents are all rooted at F_B).  The cut nodes are gold spheres at the child agents'
roots; the legend numbers agents and nodes as ``graph.json`` does (from 0).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aslb_coop.errors import InputError
from coop_common.meshcat.markers import sphere
from coop_common.meshcat.robot_layer import (
    NODE_COLOUR,
    RobotLayer,
    agent_colour,
    rgba,
    robot_scale,
    visual_geometry,
)
from coop_common.meshcat.scene import Scene, frame_scene


@dataclass
class SplitView:
    """What the page of a split folder shows."""

    folder: str
    agents: list[str]
    root_placements: list[np.ndarray]
    geometry: list[str]  # per agent: "urdf" or "primitives"
    scene: Scene


def read_graph(folder: str | Path) -> dict[str, Any]:
    """``graph.json`` of a split folder (InputError, one line, if absent or malformed)."""
    path = Path(folder) / "graph.json"
    try:
        graph = json.loads(path.read_text())
        agents = graph["agents"]
        [a["urdf"] for a in agents]
    except FileNotFoundError:
        raise InputError(f"'{folder}' is a folder without graph.json "
                         "(not written by `aslb-coop split`)") from None
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise InputError(f"'{path}' is not a graph.json of `aslb-coop split` ({err})") from None
    return graph


def node_list(nodes: list[int]) -> str:
    """'node 3' or 'nodes 0, 1, 2' (graph.json numbering)."""
    return ("node " if len(nodes) == 1 else "nodes ") + ", ".join(map(str, nodes))


def free_flyer_q(model: Any, T: np.ndarray) -> np.ndarray:
    """Neutral configuration of ``model`` with its free-flyer root (if any) at ``T`` [4x4]."""
    import pinocchio as pin

    q = pin.neutral(model)
    if model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer":
        q[:7] = pin.SE3ToXYZQUAT(pin.SE3(T[:3, :3], T[:3, 3]))
    return q


def build_split_view(folder: str | Path, scene: Scene | None = None) -> SplitView:
    """Draw every agent URDF of ``folder`` into ``scene`` (a new offline scene by default)."""
    import pinocchio as pin

    from aslb_coop.core.export import load_agent_model

    folder = Path(folder)
    graph = read_graph(folder)
    agents = graph["agents"]
    if scene is None:
        scene = Scene.offline(title=f"{folder.name}: {len(agents)} agents (split folder)")
    placements, kinds, points = [], [], []
    scale = 0.0
    for k, a in enumerate(agents):
        urdf = folder / a["urdf"]
        if not urdf.is_file():
            raise InputError(f"'{urdf}' listed in graph.json is missing")
        model = load_agent_model(urdf, a.get("root") == "free_flyer")
        T = np.asarray(a.get("root_placement", np.eye(4)), float)
        q = free_flyer_q(model, T)
        if not (model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer"):
            T = np.eye(4)  # a fixed root sits at the world origin
        geom, kind = visual_geometry(model, urdf)
        layer = RobotLayer(scene.vis, model, geom, f"agents/{k}_{a['name']}",
                           [rgba(agent_colour(k))] * geom.ngeoms)
        layer.display(q)
        pin.framesForwardKinematics(model, layer.data, q)
        points += [layer.data.oMi[j].translation for j in range(model.njoints)]
        points += [M[:3, 3] for M in layer.placements(q).values()]
        placements.append(T)
        kinds.append(kind)
        scale = max(scale, robot_scale(model))
    r_node = 0.045 * max(scale, 0.2)
    for c in graph.get("cuts", []):
        centre = placements[int(c["child_agent"])][:3, 3]
        sphere(scene.vis, f"nodes/node_{c['parent_node']}_{c['child_node']}", centre, r_node,
               NODE_COLOUR, on_top=True)
    pts = np.array(points)
    frame_scene(scene.vis, pts.min(axis=0), pts.max(axis=0))
    scene.legend = [(f"agent {k}: {a['name']} ({node_list(a.get('nodes', []))})",
                     agent_colour(k)) for k, a in enumerate(agents)]
    scene.legend.append(("graph nodes (pairs coincide at each cut)", NODE_COLOUR))
    scene.notes = [f"folder: {folder}",
                   f"cuts: {', '.join(c['joint'] for c in graph.get('cuts', [])) or 'none'}",
                   "static: each agent URDF as written, at the lumped neutral posture"]
    return SplitView(str(folder), [a["name"] for a in agents], placements, kinds, scene)
