"""Forward-dynamics rollout of ASLB walking plans: is the planned gait realisable?

``rollout(walk_npz_or_result, control="ff+pd") -> SimResult``; building blocks in
:mod:`.model` (tree + loop closures + feet), :mod:`.contact` (unilateral Coulomb contact),
:mod:`.integrator` (constraint dynamics, impacts, drift stabilisation, semi-implicit Euler),
:mod:`.control` (``ff`` and ``ff+pd``); the ``aslb-coop walk --simulate`` hook is
:mod:`aslb_coop.cli.walk_simulate`.
"""

from __future__ import annotations

from coop_common.lazy import lazy_exports

_LAZY = {
    "DEFAULT_KD": "control", "DEFAULT_KP": "control", "MODES": "control",
    "PlanController": "control", "PlanReference": "control",
    "PlanConsistency": "diagnose", "plan_consistency": "diagnose",
    "SimSettings": "integrator", "initial_contacts": "integrator", "step": "integrator",
    "SimModel": "model", "build_sim_model": "model",
    "online_rollout": "online", "replan_plan": "online",
    "WalkPlan": "plan", "load_plan": "plan",
    "SimResult": "result",
    "RolloutConfig": "rollout", "aslb_sim_model": "rollout", "rollout": "rollout",
}

__all__ = sorted(_LAZY)

__getattr__, __dir__ = lazy_exports(__name__, _LAZY, __all__)
