"""Write the three ASLB agents: one URDF per agent + ``graph.json`` (``aslb-coop split aslb``).

The agent URDFs are the agents' Pinocchio TREE models (written with
:func:`aslb_coop.core.export.agent_robot`; legs re-rooted at F_B, hip housing on the root link),
so a leg URDF holds its 5 joints; ``graph.json`` declares, per leg, the loop closure and the
reduction to the paper's coordinates (active joints theta0, theta1, theta3: nq 10, nv 9).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from aslb_coop.robots.aslb.agents import AslbAgents
from aslb_coop.robots.aslb.params import LOOP_CLOSURES


def _agent_models(agents: AslbAgents):
    """split-core AgentModels carrying the ASLB agents' (re-rooted) models, paper order."""
    by_name = {a.name: a for a in agents.split.agents}
    src = [agents.split.agents[0], by_name["right_shoulder"], by_name["left_shoulder"]]
    out = []
    for k, (s, ag) in enumerate(zip(src, agents.agents, strict=True)):
        nodes = agents.graph.agents[k].nodes
        out.append(dataclasses.replace(s, name=ag.name, model=ag.model,
                                       data=ag.model.createData(), nodes=list(nodes)))
    return out


def graph_json(agents: AslbAgents, urdfs: list[str]) -> dict[str, Any]:
    """``graph.json`` content in the schema of :func:`aslb_coop.core.export.graph_dict` (graph of
    eq. 23, agents, cuts, lumped sizes), each agent also giving its tree sizes, its active and
    passive joints and its loop closures; ``nq``/``nv`` are the reduced sizes."""
    from aslb_coop.core.agents import CoopSplit
    from aslb_coop.core.export import graph_dict
    from aslb_coop.robots.aslb.reduced import ReducedSplit

    view = CoopSplit(model=agents.split.model, data=agents.split.data,
                     agents=_agent_models(agents), cuts=ReducedSplit(agents).cuts,
                     graph=agents.graph)
    g = graph_dict(view, urdfs)
    for k, (row, ag) in enumerate(zip(g["agents"], agents.agents, strict=True)):
        leg = ag.leg
        row.update({
            "paper_agent": k + 1, "nq": ag.nq, "nv": ag.nv,
            "tree_nq": ag.model.nq, "tree_nv": ag.model.nv,
            "joints": [] if leg is None else [f"{leg}_theta{i}" for i in range(5)],
            "active_joints": [] if leg is None else [f"{leg}_theta{i}" for i in (0, 1, 3)],
            "passive_joints": [] if leg is None else [f"{leg}_theta2", f"{leg}_theta4"],
            "loop_closures": [dataclasses.asdict(lc) for lc in LOOP_CLOSURES if lc.leg == leg],
            "root_placement": np.eye(4).tolist(),  # every agent is rooted at F_B
        })
    g["lumped"] = {"name": "aslb", "nq": 13, "nv": 12, "tree_nq": 17, "tree_nv": 16}
    g["wrench_convention"] = "[force N, torque N m] applied by the body on the leg at F_B, F_B axes"
    g["conventions"] = {
        "nodes": "all four nodes at the origin of F_B (nodes 1 and 2 coincide), LOCAL [v; w]",
        "leg_state": "q = [root xyz, quat xyzw (= base), theta0, theta1, theta3]; "
                     "v = [root v, w in F_B (= base), active rates]",
        "reduction": "passive joints eliminated by the closed form (5)-(9) and J_pa of (4)",
    }
    return g


def write_aslb_split(out: str | Path, agents: AslbAgents | None = None,
                     mesh_uris: str = "package", force: bool = False) -> Path:
    """Write ``body.urdf``, ``right_leg.urdf``, ``left_leg.urdf`` and ``graph.json`` (atomic)."""
    from aslb_coop.core.export import write_agents
    from aslb_coop.robots.catalog import resolve_urdf

    agents = agents or AslbAgents.build()
    return write_agents(_agent_models(agents), out, lambda names: graph_json(agents, names),
                        resolve_urdf("aslb"), mesh_uris, force)
