"""Cooperative multibody modelling on Pinocchio: URDF robots split into agents coupled by a graph.

The public API is re-exported here and imported lazily (``import aslb_coop`` stays light; the
CLI pays for Pinocchio only in the subcommands that need it).
"""

from __future__ import annotations

from .exceptions import (
    CoopError,
    CutError,
    InputError,
    RobotNotFoundError,
    SolverError,
    UnreachableTargetError,
    UrdfError,
)
from .lazy import lazy_exports
from .robots import available_robots, resolve_urdf

__version__ = "0.1.0"

#: public name -> submodule that defines it
_LAZY: dict[str, str] = {
    # graph and split core (paper Sec. 3, 4.3-4.5)
    "CoopGraph": "graph", "GraphAgent": "graph", "GraphEdge": "graph", "aslb_graph": "graph",
    "expand": "graph",
    "load_robot": "model_loading", "load_model": "model_loading",
    "split_model": "split", "CoopSplit": "agent_model", "AgentModel": "agent_model",
    "coupled_forward_dynamics": "coupled", "CoupledSolver": "coupled",
    "CoupledDynamics": "coupled",
    "write_split": "agent_urdf", "load_agent_model": "agent_urdf",
    "certify": "certificate", "Certificate": "certificate",
    # the ASLB biped (Sec. 4)
    "PARAMS": "aslb_params", "nominal_base_placement": "aslb_params",
    "passive_angles": "kinematics", "passive_jacobian": "kinematics",
    "foot_position": "kinematics", "foot_jacobian": "kinematics",
    "inverse_kinematics": "kinematics", "tree_configuration": "kinematics",
    "Branch": "kinematics",
    "tree_model": "closed_loop", "loop_constraint_models": "closed_loop",
    "lumped_dynamics": "closed_loop", "lumped_forward_dynamics": "closed_loop",
    "constraint_forward_dynamics": "closed_loop",
    "AslbAgents": "aslb_agents", "AgentDynamics": "aslb_agents",
    "certify_aslb": "aslb_agents", "write_aslb_split": "aslb_agents",
    # walking (Sec. 5-6)
    "WalkConfig": "walking.config", "walk": "walking.walk", "initial_state": "walking.walk",
    "plan_step": "walking.step", "WalkState": "walking.step",
    "WalkResult": "walking.results",
    # forward-dynamics roll-out of a plan
    "rollout": "simulate.rollout", "RolloutConfig": "simulate.rollout",
    "SimResult": "simulate.result",
    # meshcat views
    "build_agents_view": "viz.agents_view", "export_walk_html": "viz.walk_view",
}

__all__ = [
    "AgentDynamics",
    "AgentModel",
    "AslbAgents",
    "Branch",
    "Certificate",
    "CoopError",
    "CoopGraph",
    "CoopSplit",
    "CoupledDynamics",
    "CoupledSolver",
    "CutError",
    "GraphAgent",
    "GraphEdge",
    "InputError",
    "PARAMS",
    "RobotNotFoundError",
    "RolloutConfig",
    "SimResult",
    "SolverError",
    "UnreachableTargetError",
    "UrdfError",
    "WalkConfig",
    "WalkResult",
    "WalkState",
    "aslb_graph",
    "available_robots",
    "build_agents_view",
    "certify",
    "certify_aslb",
    "constraint_forward_dynamics",
    "coupled_forward_dynamics",
    "expand",
    "export_walk_html",
    "foot_jacobian",
    "foot_position",
    "initial_state",
    "inverse_kinematics",
    "load_agent_model",
    "load_model",
    "load_robot",
    "loop_constraint_models",
    "lumped_dynamics",
    "lumped_forward_dynamics",
    "nominal_base_placement",
    "passive_angles",
    "passive_jacobian",
    "plan_step",
    "resolve_urdf",
    "rollout",
    "split_model",
    "tree_configuration",
    "tree_model",
    "walk",
    "write_aslb_split",
    "write_split",
]


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, __all__)
