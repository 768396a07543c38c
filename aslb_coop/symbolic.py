"""Per-agent symbolic dynamics of a split, from the toolkit's CasADi-typed Pinocchio.

For every agent of :func:`aslb_coop.core.split.split_model`: ``M(q) [nv x nv]``,
``Cv(q, v) [nv]`` and ``G(q) [nv]`` of eq. (28) in the agent's own coordinates (a child agent's
free-flyer root duplicates its interface frame: see :mod:`aslb_coop.core.split`), and the
LOCAL Jacobian ``J(q) [6 x nv]`` of each of its graph nodes' frames (its interface, and the
node of every cut below it), ready for an agent-level NMPC. All are SX ``casadi.Function``s
built by Pinocchio's algorithms on ``casadi::SX`` (:mod:`coop_common.pinocchio_casadi`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca

from coop_common.pinocchio_casadi import frame_functions, model_functions

__all__ = ["AgentDynamics", "agent_dynamics", "eom_functions"]


@dataclass(frozen=True)
class AgentDynamics:
    """One agent's EoM terms and interface Jacobians (SX functions of its ``q``, ``v``)."""

    name: str
    nq: int
    nv: int
    M: ca.Function
    Cv: ca.Function
    G: ca.Function
    interfaces: dict[int, ca.Function] = field(default_factory=dict)  # graph node -> J(q)

    def instructions(self) -> dict[str, int]:
        """SX instruction counts of M, C v and G."""
        return {k: int(getattr(self, k).n_instructions()) for k in ("M", "Cv", "G")}


def _empty(name: str, nq: int) -> dict[str, ca.Function]:
    q, v = ca.SX.sym("q", nq), ca.SX.sym("v", 0)
    z = ca.SX(0, 1)
    return {"M": ca.Function(f"{name}_M", [q], [ca.SX(0, 0)], ["q"], ["M"]),
            "Cv": ca.Function(f"{name}_Cv", [q, v], [z], ["q", "v"], ["Cv"]),
            "G": ca.Function(f"{name}_G", [q], [z], ["q"], ["G"])}


def eom_functions(model: Any) -> dict[str, ca.Function]:
    """``M(q)``, ``Cv(q, v)``, ``G(q)`` of one Pinocchio model (empty ones when nv = 0)."""
    if model.nv == 0:
        return _empty(model.name, model.nq)
    fs = model_functions(model)
    return {"M": fs.crba, "Cv": fs.cv(), "G": fs.gravity}


def _jacobians(model: Any, node_frames: dict[int, int]) -> dict[int, ca.Function]:
    if model.nv == 0 or not node_frames:
        return {}
    nodes = sorted(node_frames)
    fs = frame_functions(model, [node_frames[n] for n in nodes], "local")
    out = {}
    for n in nodes:
        f = fs[model.frames[node_frames[n]].name]
        q = ca.SX.sym("q", model.nq)
        out[n] = ca.Function(f"J_node{n}", [q], [f(q)[2]], ["q"], ["J"], {"cse": True})
    return out


def agent_dynamics(split: Any) -> list[AgentDynamics]:
    """:class:`AgentDynamics` of every agent of ``split`` (a :class:`CoopSplit`), in order."""
    out = []
    for a in split.agents:
        f = eom_functions(a.model)
        out.append(AgentDynamics(a.name, int(a.nq), int(a.nv), f["M"], f["Cv"], f["G"],
                                 _jacobians(a.model, dict(a.node_frames))))
    return out
