"""The ASLB biped (Sec. 4): parameters, generated URDF, 5R-leg kinematics, the closed-loop lumped
model, the paper's three agents with the passive joints reduced (eq. 4, 28), their coupled
dynamics, certificate and export.
"""

from __future__ import annotations

from coop_common.lazy import lazy_exports

_LAZY = {
    "PARAMS": "params", "AslbParams": "params", "Branch": "params",
    "nominal_base_placement": "params",
    "tree_model": "urdf",
    "passive_angles": "kinematics", "passive_jacobian": "kinematics",
    "foot_position": "kinematics", "foot_jacobian": "kinematics",
    "inverse_kinematics": "kinematics", "tree_configuration": "kinematics",
    "loop_constraint_models": "closed_loop", "lumped_dynamics": "closed_loop",
    "lumped_forward_dynamics": "closed_loop", "constraint_forward_dynamics": "closed_loop",
    "AslbAgents": "agents", "AgentDynamics": "agents",
    "aslb_coupled_forward_dynamics": "reduced", "ReducedSplit": "reduced",
    "certify_aslb": "certificate",
    "write_aslb_split": "export",
}

__all__ = sorted(_LAZY)

__getattr__, __dir__ = lazy_exports(__name__, _LAZY, __all__)
