"""The robot-agnostic core: cooperation graph (eq. 1, 23-26), agents, split, coupled dynamics
(one QP, eq. 26 + 28; or exact divide and conquer over the tree of agents), certificate against
the lumped model, export (agent URDFs + graph.json).
"""

from __future__ import annotations

from coop_common.lazy import lazy_exports

_LAZY = {
    "CoopGraph": "graph", "GraphAgent": "graph", "GraphEdge": "graph", "expand": "graph",
    "AgentModel": "agents", "CoopSplit": "agents", "CutInfo": "agents",
    "split_model": "split", "default_cuts": "split",
    "CoupledSolver": "coupled", "CoupledDynamics": "coupled",
    "coupled_forward_dynamics": "coupled",
    "DistributedSolver": "distributed", "DistributedDynamics": "distributed",
    "distributed_forward_dynamics": "distributed", "CondensedSolver": "condense",
    "Certificate": "certificate", "certify": "certificate",
    "write_split": "export", "load_agent_model": "export",
}

__all__ = sorted(_LAZY)

__getattr__, __dir__ = lazy_exports(__name__, _LAZY, __all__)
