"""Export a split: one URDF per agent (yourdfpy) and ``graph.json``.

Each agent URDF is written from the agent's Pinocchio model: one link per joint body carrying the
(merged) joint inertia, massless links for the other bodies and for the graph nodes (fixed joints),
and, for an agent below a cut, a massless root link ``<agent>_interface``.  Load it back with a
free-flyer root where ``graph.json`` says ``"root": "free_flyer"`` (:func:`load_agent_model`);
the result has the in-memory agent's M and h.  Visuals/collisions of links are copied from the
source URDF when given, their mesh URIs rewritten by :mod:`aslb_coop.core.mesh_uris`
(``package``: relative paths made absolute; ``absolute``; ``copy``: meshes beside the URDFs).
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import yourdfpy

from aslb_coop.core.mesh_uris import MeshRewriter
from aslb_coop.core.split import AgentModel, CoopSplit, root_joint
from aslb_coop.errors import InputError, UrdfError
from coop_common.io import atomic_output_dir

logging.getLogger("yourdfpy").setLevel(logging.ERROR)  # it logs every unresolved mesh


def _joint_kind(jm) -> tuple[str, np.ndarray]:
    """URDF joint type and axis of a 1-DoF Pinocchio joint (axis from its motion subspace)."""
    short = jm.shortname()
    if jm.nv != 1:
        raise InputError(f"cannot export joint type {short} to URDF (only 1-DoF joints)")
    jd = jm.createData()
    jm.calc(jd, np.array([1.0, 0.0]) if jm.nq == 2 else np.zeros(jm.nq))
    s = np.asarray(jd.S).reshape(6)
    if np.linalg.norm(s[3:]) > 1e-12 and np.linalg.norm(s[:3]) < 1e-12:
        return ("continuous" if jm.nq == 2 else "revolute"), s[3:] / np.linalg.norm(s[3:])
    if np.linalg.norm(s[:3]) > 1e-12 and np.linalg.norm(s[3:]) < 1e-12:
        return "prismatic", s[:3] / np.linalg.norm(s[:3])
    raise InputError(f"cannot export joint type {short} to URDF (helical or unknown)")


def _inertial(inertia: pin.Inertia) -> yourdfpy.Inertial | None:
    if inertia.mass <= 0.0:
        return None
    origin = np.eye(4)
    origin[:3, 3] = inertia.lever
    return yourdfpy.Inertial(origin=origin, mass=float(inertia.mass),
                             inertia=np.array(inertia.inertia, dtype=float))


def _fixed(name: str, parent: str, child: str, placement: pin.SE3) -> yourdfpy.Joint:
    return yourdfpy.Joint(name=name, type="fixed", parent=parent, child=child,
                          origin=np.array(placement.homogeneous))


def _main_links(m: pin.Model, agent: AgentModel) -> dict[int, str]:
    """Link name per agent joint: its first BODY frame at identity, else ``<joint>_body``."""
    names: dict[int, str] = {}
    for j in range(m.njoints):
        if agent.has_free_flyer_root and j == 1:
            names[j] = m.frames[agent.interface_frame].name
            continue
        cand = [f for f in m.frames if f.type == pin.FrameType.BODY and f.parentJoint == j
                and f.placement.isIdentity(1e-12)]
        names[j] = cand[0].name if cand else f"{m.names[j]}_body"
    return names


def agent_robot(agent: AgentModel, source: yourdfpy.URDF | None = None,
                source_dir: Path | None = None,
                mesh_uri: Callable[[str], str] | None = None) -> yourdfpy.Robot:
    """A yourdfpy Robot for one agent (see module docstring); ``mesh_uri`` rewrites URIs."""
    m = agent.model
    main = _main_links(m, agent)
    floating_root = agent.has_free_flyer_root or (m.njoints > 1 and m.parents[1] == 0
                                                  and m.joints[1].shortname()
                                                  == "JointModelFreeFlyer")
    root_j = 1 if floating_root else 0
    links: dict[str, yourdfpy.Link] = {}
    joints: list[yourdfpy.Joint] = []

    def add_link(name: str, inertial=None) -> None:
        link = yourdfpy.Link(name=name, inertial=inertial)
        if source is not None and name in source.link_map:
            src = source.link_map[name]
            link.visuals = _rewrite_meshes(src.visuals, source_dir, mesh_uri)
            link.collisions = _rewrite_meshes(src.collisions, source_dir, mesh_uri)
        links[name] = link

    add_link(main[root_j], _inertial(m.inertias[root_j]))
    for j in range(root_j + 1, m.njoints):
        kind, axis = _joint_kind(m.joints[j])
        add_link(main[j], _inertial(m.inertias[j]))
        jm = m.joints[j]
        lim = None
        if kind in ("revolute", "prismatic"):
            lo = float(m.lowerPositionLimit[jm.idx_q])
            hi = float(m.upperPositionLimit[jm.idx_q])
            if not (np.isfinite(lo) and np.isfinite(hi)) and kind == "revolute":
                kind = "continuous"
            elif not (np.isfinite(lo) and np.isfinite(hi)):
                lo, hi = -1e6, 1e6
            eff = float(np.asarray(m.upperEffortLimit)[jm.idx_v])
            vel = float(np.asarray(m.upperVelocityLimit)[jm.idx_v])
            if kind != "continuous":
                lim = yourdfpy.Limit(effort=eff if np.isfinite(eff) else 1e6,
                                     velocity=vel if np.isfinite(vel) else 1e6, lower=lo, upper=hi)
        origin = np.array(m.jointPlacements[j].homogeneous)
        joints.append(yourdfpy.Joint(name=m.names[j], type=kind, parent=main[m.parents[j]],
                                     child=main[j], origin=origin, axis=axis, limit=lim))
    used = {jt.name for jt in joints}
    for fid, f in enumerate(m.frames):
        if f.type not in (pin.FrameType.BODY, pin.FrameType.OP_FRAME, pin.FrameType.SENSOR):
            continue
        if f.name in links or fid == agent.interface_frame or f.parentJoint not in main:
            continue
        if f.parentJoint == 0 and floating_root:
            continue
        pf = m.frames[f.parentFrame]
        named = pf.type == pin.FrameType.FIXED_JOINT and f.parentFrame > 0
        jname = pf.name if named and pf.name not in used else f"{f.name}_fixed"
        used.add(jname)
        add_link(f.name)
        joints.append(_fixed(jname, main[f.parentJoint], f.name, f.placement))
    return yourdfpy.Robot(name=agent.name, links=list(links.values()), joints=joints)


def _rewrite_meshes(items, source_dir: Path | None, mesh_uri: Callable[[str], str] | None):
    import copy

    out = []
    for it in items:
        it = copy.deepcopy(it)
        geom = getattr(it, "geometry", None)
        mesh = getattr(geom, "mesh", None) if geom is not None else None
        if mesh is not None and mesh.filename:
            if mesh_uri is not None:
                mesh.filename = mesh_uri(mesh.filename)
            elif source_dir is not None and "://" not in mesh.filename and not Path(
                    mesh.filename).is_absolute():
                mesh.filename = str((source_dir / mesh.filename).resolve())
        out.append(it)
    return out


def graph_dict(split: CoopSplit, urdf_names: list[str] | None = None) -> dict[str, Any]:
    """``graph.json`` content: agents, edges, adjacency, laplacian and the cuts."""
    floating = root_joint(split.model) != 0
    g = split.graph.to_dict()
    roots = root_placements(split)
    agents = []
    for k, a in enumerate(split.agents):
        agents.append({
            "name": a.name, "nq": a.nq, "nv": a.nv, "joints": a.joints, "bodies": a.bodies,
            "nodes": a.nodes, "parent_agent": a.parent_agent,
            "root": "free_flyer" if (a.has_free_flyer_root or (k == 0 and floating)) else "fixed",
            "interface_frame": None if a.interface_frame is None
            else a.model.frames[a.interface_frame].name,
            **({"urdf": urdf_names[k]} if urdf_names else {}),
            "root_placement": np.round(roots[k], 12).tolist(),
        })
    g["agents"] = agents
    g["cuts"] = [{"joint": c.joint, "parent_agent": c.parent_agent, "child_agent": c.child_agent,
                  "parent_node": c.parent_node, "child_node": c.child_node} for c in split.cuts]
    g["lumped"] = {"name": split.model.name, "nq": split.lumped_nq, "nv": split.lumped_nv}
    g["wrench_convention"] = ("[force N, torque N m] applied by the parent agent on the child, "
                              "in the interface frame (cut joint placement on the parent body)")
    return g


def root_placements(split: CoopSplit) -> list[np.ndarray]:
    """4x4 world placement of every agent's root link at the lumped neutral configuration.

    Agent 0: the world origin; an agent below a cut: its interface, oMi[parent] *
    jointPlacement[cut] (where its exported URDF's root link sits when drawn with the others).
    """
    m = split.model
    data = m.createData()
    pin.forwardKinematics(m, data, pin.neutral(m))
    out = [np.eye(4) for _ in split.agents]
    for c in split.cuts:
        j = m.getJointId(c.joint)
        out[c.child_agent] = (data.oMi[int(m.parents[j])] * m.jointPlacements[j]).homogeneous
    return out


def load_source(source_urdf: str | Path | None) -> yourdfpy.URDF | None:
    """The source URDF (for its visuals), or None if absent or unreadable."""
    if source_urdf is None:
        return None
    try:
        return yourdfpy.URDF.load(str(source_urdf), build_scene_graph=False, load_meshes=False,
                                  build_collision_scene_graph=False, load_collision_meshes=False)
    except Exception:  # visuals are optional decoration
        return None


def write_agents(agents: list[AgentModel], out: str | Path,
                 graph: Callable[[list[str]], dict[str, Any]],
                 source_urdf: str | Path | None = None, mesh_uris: str = "package",
                 force: bool = False) -> Path:
    """Write one ``<agent>.urdf`` per agent and ``graph.json`` = ``graph(urdf_names)`` (atomic).

    ``mesh_uris``: ``package`` | ``absolute`` | ``copy`` (:mod:`aslb_coop.core.mesh_uris`);
    ``force``: see :func:`coop_common.io.atomic_output_dir`.
    """
    source = load_source(source_urdf)
    src_dir = Path(source_urdf).resolve().parent if source_urdf else None
    with atomic_output_dir(out, force=force) as tmp:
        rewrite = MeshRewriter(mesh_uris, Path(source_urdf) if source_urdf else None, tmp)
        names = []
        for a in agents:
            fname = f"{a.name}.urdf"
            yourdfpy.URDF(robot=agent_robot(a, source, src_dir, rewrite),
                          build_scene_graph=False,
                          load_meshes=False).write_xml_file(str(tmp / fname))
            names.append(fname)
        (tmp / "graph.json").write_text(json.dumps(graph(names), indent=2) + "\n")
    return Path(out)


def write_split(split: CoopSplit, out: str | Path, source_urdf: str | Path | None = None,
                mesh_uris: str = "package", force: bool = False) -> Path:
    """Write ``<agent>.urdf`` per agent and ``graph.json`` into ``out`` (all or nothing)."""
    return write_agents(split.agents, out, lambda names: graph_dict(split, names), source_urdf,
                        mesh_uris, force)


def load_agent_model(path: str | Path, free_flyer: bool) -> pin.Model:
    """A Pinocchio model from an exported agent URDF (UrdfError if Pinocchio rejects it)."""
    try:
        if free_flyer:
            return pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        return pin.buildModelFromUrdf(str(path))
    except Exception as err:
        raise UrdfError(str(path), " ".join(str(err).split())[:200]) from None
