"""Forward-dynamics rollout of ASLB walking plans (issue 9): is the planned gait realisable?

``rollout(walk_npz_or_result, control="ff+pd") -> SimResult``; building blocks in
:mod:`.model` (tree + loop closures + feet), :mod:`.contact` (unilateral Coulomb contact),
:mod:`.integrator` (constraint dynamics, impacts, drift stabilisation, semi-implicit Euler),
:mod:`.control` (``ff`` and ``ff+pd``), :mod:`.cli_hook` (``aslb-coop walk --simulate``).
"""

from .control import DEFAULT_KD, DEFAULT_KP, MODES, PlanController, PlanReference
from .diagnose import PlanConsistency, plan_consistency
from .integrator import SimSettings, initial_contacts, step
from .model import SimModel, build_sim_model
from .online import online_rollout
from .plan import WalkPlan, load_plan
from .result import SimResult
from .rollout import RolloutConfig, aslb_sim_model, rollout

__all__ = [
    "DEFAULT_KD", "DEFAULT_KP", "MODES", "PlanConsistency", "PlanController", "PlanReference",
    "RolloutConfig", "SimModel", "SimResult", "SimSettings", "WalkPlan", "aslb_sim_model",
    "build_sim_model", "initial_contacts", "load_plan", "online_rollout", "plan_consistency",
    "rollout", "step",
]
