"""Any robot split into cooperative agents: each agent's links in its own colour, nodes marked.

The split is :func:`aslb_coop.core.split.split_model` (paper Sec. 4.3): agent ``k`` owns the lumped
joints listed in ``split.agents[k].joints``; a visual attached to joint ``j`` takes the colour
of ``j``'s agent.  Each cut carries two graph nodes (parent side, child side) that coincide at
the cut joint's placement (like nodes 1/3 and 2/4 of the paper's Fig. 5): they are drawn as one
gold sphere, on top of the meshes (no depth test), moving with the parent body.  The page
animates a slow joint-space sway (each joint ``q_j = q0_j + A sin(2 pi t / T + phi_j)``
within its limits) so the agents' boundaries show; the ASLB instead steps in place with its
5R loops closed (feet targets -> inverse kinematics -> passive angles).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from coop_common.meshcat.markers import sphere
from coop_common.meshcat.robot_layer import (
    NODE_COLOUR,
    RobotLayer,
    agent_colour,
    rgba,
    robot_scale,
    visual_geometry,
)
from coop_common.meshcat.scene import LOOP_REPETITIONS, Scene, frame_scene

SWAY_PERIOD_S = 3.0
SWAY_AMPLITUDE_RAD = 0.35
FPS = 30


@dataclass
class AgentsView:
    """What the agents page shows (for the CLI summary and tests)."""

    robot: str
    agents: list[str]
    colours: list[int]
    nodes: list[list[int]]
    cuts: list[str]
    geometry: str  # "urdf" (the URDF visuals) or "primitives" (built from the model)
    scene: Scene


def joint_owner(model: Any, split: Any) -> np.ndarray:
    """Agent index of every lumped joint (universe and unlisted joints inherit the parent's)."""
    owner = np.full(model.njoints, -1, int)
    owner[0] = 0
    for k, a in enumerate(split.agents):
        for name in a.joints:
            if model.existJointName(name):
                owner[model.getJointId(name)] = k
    for j in range(1, model.njoints):
        if owner[j] < 0:
            owner[j] = owner[model.parents[j]]
    return owner


def sway(model: Any, q0: np.ndarray, t: float) -> np.ndarray:
    """Joint-space sway at time ``t`` [s] around ``q0``; free-flyer roots stay put."""
    q = q0.copy()
    for j in range(1, model.njoints):
        jm = model.joints[j]
        if jm.nq != 1 or jm.nv != 1:
            continue
        i = jm.idx_q
        lo, hi = model.lowerPositionLimit[i], model.upperPositionLimit[i]
        amp = SWAY_AMPLITUDE_RAD
        if np.isfinite(lo) and np.isfinite(hi) and hi > lo:
            amp = min(amp, 0.45 * (hi - lo))
            centre = float(np.clip(q0[i], lo + amp, hi - amp))
        else:
            centre = float(q0[i])
        q[i] = centre + amp * np.sin(2 * np.pi * t / SWAY_PERIOD_S + 0.7 * j)
    return q


def _node_path(cut: Any) -> str:
    return f"nodes/node_{cut.parent_node}_{cut.child_node}"


def node_placement(model: Any, data: Any, cut: Any) -> np.ndarray:
    """4x4 world placement of a cut's node pair: oMi[parent] * jointPlacement[cut] (the cut
    joint's frame before its own motion; its origin is the joint's, ``data.oMi[cut]``)."""
    c = cut.lumped_joint
    return (data.oMi[int(model.parents[c])] * model.jointPlacements[c]).homogeneous


def standing_q(model: Any) -> np.ndarray:
    """Neutral posture; a free-flyer base is lifted so the lowest joint sits on z = 0."""
    import pinocchio as pin

    q = pin.neutral(model)
    if model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer":
        data = model.createData()
        pin.forwardKinematics(model, data, q)
        zmin = min(data.oMi[j].translation[2] for j in range(1, model.njoints))
        q[2] -= min(zmin, 0.0) - 0.02 * robot_scale(model)
    return q


def is_aslb(model: Any) -> bool:
    """Whether ``model`` is urdf/aslb.urdf's tree (5R legs with passive theta2/theta4)."""
    return all(model.existJointName(f"{leg}_theta{k}") for leg in ("right", "left")
               for k in range(5))


def agent_label(model: Any, agent: Any, k: int) -> str:
    """Legend name of agent ``k``; on the ASLB also the paper's numbering (Sec. 4.3)."""
    if is_aslb(model):
        joints = set(agent.joints)
        if "right_theta0" in joints:
            return f"agent 1: {agent.name}, right leg (node 2; paper Agent 2, node 3)"
        if "left_theta0" in joints:
            return f"agent 2: {agent.name}, left leg (node 3; paper Agent 3, node 4)"
        if k == 0:
            return f"agent 0: {agent.name}, body (nodes 0, 1; paper Agent 1, nodes 1, 2)"
    return agent.name


def aslb_posture(model: Any, t: float | None) -> np.ndarray:
    """ASLB standing (``t=None``) or stepping in place at time ``t`` [s]: feet at the paper's
    r2(0), r3(0) [m, F_B] (plus a swing offset), active angles by inverse kinematics, passive
    angles closing both 5R loops, base at ``nominal_base_placement()``."""
    from aslb_coop.robots.aslb.kinematics import inverse_kinematics, tree_configuration
    from aslb_coop.robots.aslb.params import INITIAL_FEET, nominal_base_placement

    base = nominal_base_placement()
    th = {}
    for leg, phase in (("right", 0.0), ("left", np.pi)):
        r = np.array(INITIAL_FEET[leg], float)
        if t is not None:
            w = 2 * np.pi * t / SWAY_PERIOD_S + phase
            r = r + np.array([0.04 * np.sin(w), 0.03 * max(0.0, np.sin(w)), 0.0])
        th[leg] = inverse_kinematics(r, leg)
    return tree_configuration(base, th["right"], th["left"], model)


def build_agents_view(robot: str, cuts: list[str] | None = None, fixed_base: bool | None = None,
                      scene: Scene | None = None, duration_s: float = 2 * SWAY_PERIOD_S
                      ) -> AgentsView:
    """Load ``robot`` (name or URDF), split it at ``cuts`` and draw it into ``scene``."""
    import meshcat.animation as ma

    from aslb_coop.core.split import split_model
    from aslb_coop.robots.loading import load_robot

    loaded = load_robot(robot, fixed_base)
    model = loaded.model
    split = split_model(model, cuts)
    owner = joint_owner(model, split)
    geom, source = visual_geometry(model, loaded.path)
    colours = [rgba(agent_colour(int(owner[o.parentJoint]))) for o in geom.geometryObjects]
    names = [a.name for a in split.agents]
    if scene is None:
        scene = Scene.offline(title=f"{loaded.name}: {len(names)} agents")
    layer = RobotLayer(scene.vis, model, geom, "robot", colours)
    aslb = is_aslb(model)
    q0 = aslb_posture(model, None) if aslb else standing_q(model)
    layer.display(q0)
    pts = np.array([T[:3, 3] for T in layer.placements(q0).values()])
    r_node = 0.045 * robot_scale(model)
    for cut in split.cuts:
        sphere(scene.vis, _node_path(cut), node_placement(model, layer.data, cut)[:3, 3], r_node,
               NODE_COLOUR, on_top=True)
    frame_scene(scene.vis, pts.min(axis=0), pts.max(axis=0))
    anim = ma.Animation(default_framerate=FPS)
    for i in range(int(duration_s * FPS) + 1):
        with anim.at_frame(scene.vis, i) as frame:
            layer.record(frame, aslb_posture(model, i / FPS) if aslb else
                         sway(model, q0, i / FPS))
            for cut in split.cuts:
                frame[_node_path(cut)].set_transform(node_placement(model, layer.data, cut))
    scene.vis.set_animation(anim, play=True, repetitions=LOOP_REPETITIONS)
    nodes = [list(a.nodes) for a in split.agents]
    def _label(k: int, a: Any) -> str:
        if is_aslb(model):  # the paper's numbering (Sec. 4.3), as in graph.json of `split aslb`
            return agent_label(model, a, k)
        many = "nodes" if len(nodes[k]) != 1 else "node"
        return f"agent {k}: {a.name} ({many} {', '.join(str(x) for x in nodes[k])})"

    scene.legend = sorted((_label(k, a), agent_colour(k)) for k, a in enumerate(split.agents))
    scene.legend.append(("graph nodes (pairs coincide at each cut)", NODE_COLOUR))
    scene.notes = [f"cuts: {', '.join(c.joint for c in split.cuts) or 'none'}",
                   "geometry: " + ("URDF visuals" if source == "urdf" else
                                   "primitives from the model")]
    return AgentsView(loaded.name, names, [agent_colour(k) for k in range(len(names))], nodes,
                      [c.joint for c in split.cuts], source, scene)
