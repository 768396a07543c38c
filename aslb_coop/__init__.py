"""Cooperative multibody modelling on Pinocchio: URDF robots split into agents coupled by a graph.

Sub-packages: :mod:`.core` (graph, agents, split, coupled dynamics, certificate, export),
:mod:`.robots` (catalog, loading, the ASLB biped), :mod:`.walking`, :mod:`.simulate`,
:mod:`.bench`, :mod:`.views`, :mod:`.cli`.

The public API is re-exported here and imported lazily (``import aslb_coop`` stays light; the
CLI pays for Pinocchio only in the subcommands that need it).
"""

from __future__ import annotations

from aslb_coop.errors import (
    CoopError,
    CutError,
    InputError,
    RobotNotFoundError,
    SolverError,
    UnreachableTargetError,
    UrdfError,
)
from aslb_coop.robots.catalog import available_robots, resolve_urdf
from coop_common.lazy import lazy_exports

__version__ = "0.1.0"

#: public name -> submodule that defines it
_LAZY: dict[str, str] = {
    # robots: names -> URDF -> Pinocchio model
    "load_robot": "robots.loading", "load_model": "robots.loading",
    # the generic core (paper Sec. 3, 4.3-4.5)
    "CoopGraph": "core.graph", "GraphAgent": "core.graph", "GraphEdge": "core.graph",
    "expand": "core.graph",
    "split_model": "core.split", "CoopSplit": "core.agents", "AgentModel": "core.agents",
    "coupled_forward_dynamics": "core.coupled", "CoupledSolver": "core.coupled",
    "CoupledDynamics": "core.coupled",
    "write_split": "core.export", "load_agent_model": "core.export",
    "certify": "core.certificate", "Certificate": "core.certificate",
    # walking (Sec. 5-6) and the forward-dynamics roll-out of a plan
    "WalkConfig": "walking.config", "walk": "walking.walk", "WalkResult": "walking.results",
    "rollout": "simulate.rollout", "RolloutConfig": "simulate.rollout",
    "SimResult": "simulate.result",
    # the closed-loop walking controller and the physics engines it drives
    "ClosedLoopConfig": "control.closed_loop_walk", "ClosedLoopResult": "control.closed_loop_walk",
    "walk_closed_loop": "control.closed_loop_walk", "GaitConfig": "control.gait",
    "parse_push": "control.push", "make_engine": "engines.factory",
    # any profiled point-foot biped: its profile, split walking robot, gait and command
    "get_profile": "wbc.profile", "SplitWalkRobot": "control.split_walk_robot",
    "biped_gait": "control.split_walk_robot", "Command": "control.commands",
    # the walk's record (walk.npz) and its 3D page
    "robot_walk_arrays": "control.walk_record", "write_walk_npz": "control.walk_record",
    "export_walk_html": "views.walk_view",
}

__all__ = [
    "AgentModel", "Certificate", "ClosedLoopConfig", "ClosedLoopResult", "Command", "CoopError",
    "CoopGraph", "CoopSplit", "CoupledDynamics",
    "CoupledSolver", "CutError", "GraphAgent", "GraphEdge", "InputError", "RobotNotFoundError",
    "RolloutConfig", "SimResult", "SolverError", "UnreachableTargetError", "UrdfError",
    "WalkConfig", "WalkResult", "available_robots", "certify", "coupled_forward_dynamics",
    "GaitConfig", "expand", "load_agent_model", "load_model", "load_robot", "make_engine",
    "parse_push", "resolve_urdf", "rollout", "split_model", "walk", "walk_closed_loop",
    "write_split", "SplitWalkRobot", "biped_gait", "get_profile", "robot_walk_arrays",
    "write_walk_npz", "export_walk_html",
]


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, __all__)
