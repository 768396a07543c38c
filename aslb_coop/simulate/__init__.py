"""Forward-dynamics rollout of ASLB walking plans: is the planned gait realisable?

``rollout(walk_npz_or_result, control="ff+pd") -> SimResult``; building blocks in
:mod:`.model` (tree + loop closures + feet), :mod:`.contact` (unilateral Coulomb contact),
:mod:`.integrator` (constraint dynamics, impacts, drift stabilisation, semi-implicit Euler),
:mod:`.control` (``ff`` and ``ff+pd``); the ``aslb-coop walk --simulate`` hook is
:mod:`aslb_coop.cli.walk_simulate`.
"""

from aslb_coop.simulate.control import DEFAULT_KD, DEFAULT_KP, MODES, PlanController, PlanReference
from aslb_coop.simulate.diagnose import PlanConsistency, plan_consistency
from aslb_coop.simulate.integrator import SimSettings, initial_contacts, step
from aslb_coop.simulate.model import SimModel, build_sim_model
from aslb_coop.simulate.online import online_rollout, replan_plan
from aslb_coop.simulate.plan import WalkPlan, load_plan
from aslb_coop.simulate.result import SimResult
from aslb_coop.simulate.rollout import RolloutConfig, aslb_sim_model, rollout

__all__ = [
    "DEFAULT_KD", "DEFAULT_KP", "MODES", "PlanConsistency", "PlanController", "PlanReference",
    "RolloutConfig", "SimModel", "SimResult", "SimSettings", "WalkPlan", "aslb_sim_model",
    "build_sim_model", "initial_contacts", "load_plan", "online_rollout", "plan_consistency",
    "replan_plan", "rollout", "step",
]
