"""Split a lumped Pinocchio tree into cooperating agents at cut joints (paper Sec. 4.3-4.5).

Conventions
-----------
* A *cut* is a movable lumped joint ``c``.  The agent below the cut owns ``c`` and every joint under
  it down to the next cut.  The root agent owns the rest (the lumped free flyer, if any).
* The *interface frame* of a cut is the frame rigidly attached to the parent body at the cut joint's
  placement ``jointPlacements[c]`` (i.e. before the joint's own motion).  The child agent has a
  free-flyer root whose configuration duplicates that frame's placement (``[xyz, quat xyzw]``,
  nq 7 / nv 6) and whose velocity is that frame's LOCAL spatial velocity ``[v; w]``.  So a biped
  leg with 3 joints has nv = 6 + 3 = 9, as q2, q3 in R9 of Sec. 4.3.
* Graph: one node per side of every cut.  Nodes are numbered agent by agent (agents in topological
  order): first the agent's own interface node (if below a cut), then one node per cut below it.
  Each cut gives a unit-weight bidirectional edge parent-node <-> child-node; for two legs under a
  body this is exactly the adjacency of eq. (23).
"""


from __future__ import annotations

from typing import cast

import numpy as np
import pinocchio as pin

from aslb_coop.core.agents import AgentModel, CoopSplit, CutInfo
from aslb_coop.core.graph import CoopGraph, GraphAgent, GraphEdge
from aslb_coop.errors import CutError

__all__ = ["AgentModel", "CoopSplit", "CutInfo", "default_cuts", "massless_subtrees",
           "root_joint", "split_model"]

_NQ_ARRAYS = ("lowerPositionLimit", "upperPositionLimit")
_NV_ARRAYS = (
    "armature", "damping", "friction", "lowerEffortLimit", "upperEffortLimit",
    "lowerVelocityLimit", "upperVelocityLimit", "rotorInertia", "rotorGearRatio",
    "lowerDryFrictionLimit", "upperDryFrictionLimit",
)


# ------------------------------------------------------------------------- construction
def root_joint(model: pin.Model) -> int:
    """The root body's joint: the lumped free flyer if it is universe's only child, else 0."""
    kids = [j for j in range(1, model.njoints) if model.parents[j] == 0]
    if len(kids) == 1 and model.joints[kids[0]].shortname() == "JointModelFreeFlyer":
        return kids[0]
    return 0


def default_cuts(model: pin.Model) -> list[str]:
    """Every joint hanging directly from the root body (Sec. 4.3: body | each leg)."""
    r = root_joint(model)
    return [model.names[j] for j in range(1, model.njoints) if model.parents[j] == r and j != r]


def massless_subtrees(model: pin.Model, tol: float = 1e-12) -> list[str]:
    """Joints whose whole subtree has no mass and no rotational inertia (singular M)."""
    weight = np.zeros(model.njoints)
    for j in range(model.njoints - 1, 0, -1):
        ine = model.inertias[j]
        weight[j] += ine.mass + float(np.trace(ine.inertia))
        weight[model.parents[j]] += weight[j]
    return [model.names[j] for j in range(1, model.njoints)
            if weight[j] <= tol and model.joints[j].nv > 0]


def _validate_cuts(model: pin.Model, cuts: list[str]) -> list[int]:
    names = list(model.names)
    r = root_joint(model)
    movable = [n for j, n in enumerate(names) if j > 0 and j != r]
    fixed = {f.name for f in model.frames if f.type == pin.FrameType.FIXED_JOINT}
    seen: set[str] = set()
    ids = []
    for c in cuts:
        if not isinstance(c, str) or not c:
            raise CutError(str(c), "cut joint names must be non-empty strings", movable)
        if c in seen:
            raise CutError(c, "listed twice", movable)
        seen.add(c)
        if c in fixed and c not in names:
            raise CutError(c, "is a fixed joint (merged into its parent body); cut a movable joint",
                           movable)
        if c not in names or c == "universe":
            raise CutError(c, "no such movable joint in the model", movable)
        j = names.index(c)
        if j == r:
            raise CutError(c, "is the root (free-flyer) joint; it cannot be cut", movable)
        if model.joints[j].nv == 0:
            raise CutError(c, "has no degree of freedom", movable)
        ids.append(j)
    return sorted(ids)


def _copy_limits(src: pin.Model, dst: pin.Model, pairs_q, pairs_v) -> None:
    iq_s, iq_d = (np.array(p, int) for p in pairs_q) if pairs_q[0] else (np.zeros(0, int),) * 2
    iv_s, iv_d = (np.array(p, int) for p in pairs_v) if pairs_v[0] else (np.zeros(0, int),) * 2
    for name, (i_s, i_d) in [(n, (iq_s, iq_d)) for n in _NQ_ARRAYS] + [
        (n, (iv_s, iv_d)) for n in _NV_ARRAYS
    ]:
        if not hasattr(src, name):
            continue
        arr = np.array(getattr(dst, name), dtype=float)
        arr[i_d] = np.asarray(getattr(src, name))[i_s]
        setattr(dst, name, arr)


def _build_agent(lumped: pin.Model, name: str, owned: list[int], cut: int | None) -> AgentModel:
    """Agent model: optional free-flyer root at the cut's interface frame + owned joints/bodies."""
    m = pin.Model()
    m.name = name
    m.gravity = lumped.gravity
    jmap: dict[int, int] = {0: 0} if cut is None else {}
    fmap: dict[int, int] = {0: 0}
    interface = None
    if cut is not None:
        ff = m.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), f"{name}_root_joint")
        fj = m.addJointFrame(ff, 0)
        interface = m.addFrame(
            pin.Frame(f"{name}_interface", ff, fj, pin.SE3.Identity(), pin.FrameType.OP_FRAME),
            False,
        )
        jmap[lumped.parents[cut]] = ff
        fmap[0] = interface  # frames whose parent lies outside hang from the interface
    pq: tuple[list[int], list[int]] = ([], [])
    pv: tuple[list[int], list[int]] = ([], [])
    for j in owned:
        placement = pin.SE3.Identity() if j == cut else lumped.jointPlacements[j]
        jid = m.addJoint(jmap[lumped.parents[j]], lumped.joints[j], placement, lumped.names[j])
        m.appendBodyToJoint(jid, lumped.inertias[j], pin.SE3.Identity())
        jmap[j] = jid
        ls, ad = lumped.joints[j], m.joints[jid]
        pq[0].extend(range(ls.idx_q, ls.idx_q + ls.nq))
        pq[1].extend(range(ad.idx_q, ad.idx_q + ad.nq))
        pv[0].extend(range(ls.idx_v, ls.idx_v + ls.nv))
        pv[1].extend(range(ad.idx_v, ad.idx_v + ad.nv))
    if pq[0]:
        _copy_limits(lumped, m, pq, pv)
    bodies = []
    for fid in range(1, lumped.nframes):
        f = lumped.frames[fid]
        if f.parentJoint not in jmap or (cut is not None and f.parentJoint == lumped.parents[cut]):
            continue
        new = pin.Frame(f.name, jmap[f.parentJoint], fmap.get(f.parentFrame, fmap[0]),
                     f.placement, f.type)
        fmap[fid] = m.addFrame(new, False)
        if f.type == pin.FrameType.BODY:
            bodies.append(f.name)
    agent = AgentModel(
        name=name, model=m, data=m.createData(), joints=[lumped.names[j] for j in owned],
        bodies=bodies, nodes=[], parent_agent=None, interface_frame=interface,
        has_free_flyer_root=cut is not None,
        lumped_iq=np.array(pq[0], int), agent_iq=np.array(pq[1], int),
        lumped_iv=np.array(pv[0], int), agent_iv=np.array(pv[1], int),
        joint_map={lj: aj for lj, aj in jmap.items() if lj in owned or (lj == 0 and cut is None)},
    )
    return agent


def _body_name(model: pin.Model, joint: int, fallback: str) -> str:
    for f in model.frames:
        if f.type == pin.FrameType.BODY and f.parentJoint == joint:
            return f.name
    return fallback


def split_model(model: pin.Model, cuts: list[str] | None = None) -> CoopSplit:
    """Split ``model`` at ``cuts`` (lumped joint names; default :func:`default_cuts`)."""
    cut_ids = _validate_cuts(model, default_cuts(model) if cuts is None else list(cuts))
    owner = np.zeros(model.njoints, int)  # agent index per lumped joint
    cut_of_agent: list[int | None] = [None] + list(cut_ids)
    for j in range(1, model.njoints):
        owner[j] = cut_of_agent.index(j) if j in cut_ids else owner[model.parents[j]]
    r = root_joint(model)
    names = [_body_name(model, r, "root")]
    names += [_body_name(model, c, model.names[c]) for c in cut_ids]
    for k, nm in enumerate(names):  # keep names unique
        if names.count(nm) > 1:
            names[k] = f"{nm}_{k}"
    agents = []
    for k, c in enumerate(cut_of_agent):
        owned = [j for j in range(1, model.njoints) if owner[j] == k]
        agents.append(_build_agent(model, names[k], owned, c))
    # graph nodes, agent by agent; node frames on the parent side
    infos: list[CutInfo] = []
    node = 0
    child_node: dict[int, int] = {}
    for k, a in enumerate(agents):
        if cut_of_agent[k] is not None:
            child_node[k] = node
            a.nodes.append(node)
            a.node_frames[node] = cast(int, a.interface_frame)  # set for every cut child
            node += 1
        for kc, c in enumerate(cut_of_agent):
            if c is None or owner[model.parents[c]] != k:
                continue
            pj = a.joint_map.get(model.parents[c], 0)
            fid = a.model.addFrame(
                pin.Frame(f"{agents[kc].name}_node", pj, 0, model.jointPlacements[c],
                       pin.FrameType.OP_FRAME), False)
            a.data = a.model.createData()
            a.nodes.append(node)
            a.node_frames[node] = fid
            agents[kc].parent_agent = k
            infos.append(CutInfo(model.names[c], c, k, kc, node, -1, fid,
                                 cast(int, agents[kc].interface_frame)))
            node += 1
    edges = []
    for info in infos:
        info.child_node = child_node[info.child_agent]
        edges += [GraphEdge(info.child_node, info.parent_node), GraphEdge(info.parent_node,
                                                                          info.child_node)]
    infos.sort(key=lambda i: i.parent_node)
    graph = CoopGraph([GraphAgent(a.name, list(a.nodes)) for a in agents], edges)
    return CoopSplit(model=model, data=model.createData(), agents=agents, cuts=infos, graph=graph)
