"""The paper's own case: the closed-loop ASLB, lumped eq. (21) (nv 12) vs its three agents eq. (28)
(nv 6, 9, 9, passive joints reduced), both from :mod:`aslb_coop.robots.aslb.closed_loop` /
:mod:`aslb_coop.robots.aslb.agents`.

Both sides are the toolkit's Python functions (Pinocchio's CRBA, Coriolis matrix, gravity, then
the projection through the passive Jacobian T and the contact Jacobians), so they are compared
like for like [us, medians over ``calls`` calls]. Coupled forward dynamics (the three agents'
QP) vs ``lumped_forward_dynamics`` (eq. 22): time and ``max |a_coop - a_lumped|``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from aslb_coop.bench.timing import time_calls


def _state(rng: np.random.Generator):
    """A base pose, feet near the paper's initial positions (IK), random rates and torques."""
    import pinocchio as pin

    from aslb_coop.robots.aslb import kinematics as kin
    from aslb_coop.robots.aslb.params import INITIAL_FEET, LEGS

    q = [pin.SE3ToXYZQUAT(pin.SE3.Random())]
    for leg in LEGS:
        q.append(kin.inverse_kinematics(INITIAL_FEET[leg] + rng.uniform(-0.03, 0.03, 3), leg))
    return np.concatenate(q), rng.normal(size=12), rng.normal(size=6)


def run(cfg) -> dict[str, Any]:
    """Lumped closed-loop vs agents: EoM time, coupled forward dynamics time and accuracy."""
    from aslb_coop.robots.aslb.agents import AslbAgents
    from aslb_coop.robots.aslb.closed_loop import (
        lumped_dynamics,
        lumped_forward_dynamics,
        tree_model,
    )
    from aslb_coop.robots.aslb.reduced import aslb_coupled_forward_dynamics

    rng = np.random.default_rng(cfg.seed)
    model = tree_model()
    agents = AslbAgents.build()
    q_a, v_a, tau = _state(rng)
    n = cfg.calls
    lumped = time_calls(lumped_dynamics, (q_a, v_a, model), n=n).median_us
    states = agents.split_state(q_a, v_a)
    per_agent = [time_calls(agents.agent_dynamics, (i + 1, qi, vi), n=n).median_us
                 for i, (qi, vi) in enumerate(states)]
    out: dict[str, Any] = {
        "lumped_nv": 12,
        "agents_nv": [int(x) for x in agents.sizes],
        "calls": n,
        "lumped_us": lumped,
        "agents_us": per_agent,
        "agents_sum_us": float(sum(per_agent)),
        "agents_max_us": float(max(per_agent)),
    }
    reps = max(5, cfg.qp_repeats)
    err, t_coop, t_lump = 0.0, [], []
    for _ in range(reps):
        q_a, v_a, tau = _state(rng)
        ref = lumped_forward_dynamics(q_a, v_a, tau, None, model)
        t_lump.append(time_calls(lumped_forward_dynamics, (q_a, v_a, tau, None, model), n=3,
                                 warmup=0).median_us)
        res = aslb_coupled_forward_dynamics(agents, q_a, v_a, tau)
        t_coop.append(time_calls(aslb_coupled_forward_dynamics, (agents, q_a, v_a, tau), n=3,
                                 warmup=0).median_us)
        a = getattr(res, "a", getattr(res, "ddq", None))
        if a is not None:
            err = max(err, float(np.max(np.abs(np.asarray(a).ravel()[:12] - ref))))
    out["forward_dynamics"] = {"states": reps, "lumped_us": float(np.median(t_lump)),
                               "coupled_us": float(np.median(t_coop)),
                               "max_accel_error": err}
    out["table"] = [
        "ASLB closed loop (paper's case): lumped eq. (21) vs agents eq. (28) [us]",
        f"  EoM: lumped (nv 12) {lumped:.1f}; agents (nv {out['agents_nv']}) "
        + ", ".join(f"{x:.1f}" for x in per_agent)
        + f" -> sum {out['agents_sum_us']:.1f}, max {out['agents_max_us']:.1f}",
        f"  forward dynamics: lumped eq. (22) {out['forward_dynamics']['lumped_us']:.1f}, "
        f"coupled agents QP {out['forward_dynamics']['coupled_us']:.1f}, "
        f"max |a_coop - a_lumped| {err:.1e}",
    ]
    return out
