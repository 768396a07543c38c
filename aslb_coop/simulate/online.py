"""Closed loop with the planner: replan every step from the SIMULATED state (the paper's
planner is an online one, Sec. 5: each step starts from the measured state).

Per step: WalkState from the simulator (base pose, body twist [v; omega] in F_B = Pinocchio's
LOCAL base velocity, active angles), ``aslb_coop.walking.step.plan_step`` (the three QPs),
then the step's torques and its joint trajectory (the force QP's velocities integrated as in
``aslb_coop.walking.walk._execute``) are replayed for its Nn samples under ``control``; the next
step plans from where the simulation actually is. Stops at a fall or a failing QP.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aslb_coop.errors import CoopError
from aslb_coop.simulate.assist import BaseAssist
from aslb_coop.simulate.control import PlanController, PlanReference
from aslb_coop.simulate.plan import WalkPlan
from aslb_coop.simulate.result import SimResult
from aslb_coop.simulate.rollout import RolloutConfig, Runner, aslb_sim_model, check_step


def online_rollout(walk_cfg=None, steps: int = 10, control: str = "ff+pd",
                   config: RolloutConfig | None = None) -> tuple[SimResult, str]:
    """Walk ``steps`` steps replanning from the simulated state; (SimResult, stop message)."""
    from aslb_coop.robots.aslb import kinematics as kin
    from aslb_coop.robots.aslb.agents import AslbAgents
    from aslb_coop.robots.aslb.params import nominal_base_rotation
    from aslb_coop.walking.config import WalkConfig, check_vref
    from aslb_coop.walking.step import WalkState, plan_step
    from aslb_coop.walking.walk import initial_state

    wc = walk_cfg or WalkConfig()
    cfg = config or RolloutConfig()
    if cfg.mu is None:
        cfg = RolloutConfig(**{**cfg.__dict__, "mu": wc.mu})
    u_ref = np.asarray(wc.u_ref, float)
    check_vref(wc, u_ref)
    agents = AslbAgents.build()
    consensus = agents.graph.consensus_matrix(6).toarray()
    sim = aslb_sim_model()
    st = initial_state(wc)
    q0 = kin.tree_configuration(np.r_[st.base_pos, st.base_quat], st.theta[2], st.theta[3],
                                sim.model)
    run = Runner(sim, q0, cfg, wc.mu)
    rot0 = nominal_base_rotation()
    rows: dict[str, list] = {k: [] for k in ("t", "q_tree", "q_active", "torques", "u", "leg")}
    leg, message, ctrl = wc.first_contact_leg, "complete", None
    for s in range(steps):
        q, v = run.q, run.v
        th = {2: q[sim.act_q[:3]].copy(), 3: q[sim.act_q[3:]].copy()}
        state = WalkState(q[:3].copy(), q[3:7].copy(), v[:6].copy(), th, leg, run.t)
        uref = u_ref.copy()
        uref[2] = u_ref[2] - wc.drift_gain * ((rot0.T @ state.base_pos)[2] - u_ref[2] * run.t)
        try:
            sp = plan_step(wc, agents, state, uref, consensus)
        except CoopError as err:
            message = f"step {s + 1} (contact leg {leg}): {err}"
            break
        fs, n = sp.force, sp.problem.N
        t_seg = run.t + wc.dt * np.arange(n + 1)
        qa = np.empty((n + 1, 6))
        qa[0] = np.r_[th[2], th[3]]
        for k in range(n):
            qa[k + 1] = qa[k] + wc.dt * np.r_[fs.x[k][12:15], fs.x[k][21:24]]
        tau = np.vstack([fs.tau[:n], fs.tau[n - 1:n]])
        check_step(cfg.h, t_seg)
        ctrl = PlanController(PlanReference(t_seg, qa, tau), sim.act_q, sim.act_v, sim.nv,
                              control, cfg.kp, cfg.kd)
        for k in range(n):
            rows["t"].append(t_seg[k])
            rows["q_tree"].append(np.r_[q[:7], np.zeros(sim.nq - 7)])   # base: step start
            rows["q_active"].append(qa[k])
            rows["torques"].append(fs.tau[k])
            rows["u"].append(fs.x[k][0:3])
            rows["leg"].append(leg)
        helper = BaseAssist("none", t_seg, np.tile(q[:7], (n + 1, 1)), sim.nv)
        if not run.advance(ctrl, helper, lambda _k, c=leg: c, t_seg[-1]):
            message = f"fell during step {s + 1}: {run.reason}"
            break
        leg = 5 - leg
    if ctrl is None:
        raise CoopError(f"online rollout: the first step could not be planned ({message})")
    K = len(rows["t"])
    if K < 2:
        raise CoopError("online rollout: less than two planned samples")
    plan = WalkPlan(np.asarray(rows["t"]), np.asarray(rows["q_tree"]),
                    np.asarray(rows["q_active"]), np.asarray(rows["torques"]),
                    np.asarray(rows["u"]), np.asarray(rows["leg"], dtype=int), wc.mu)
    return run.finish(plan, ctrl), message


def replan_plan(src, control: str = "ff+pd", cfg=None):
    """:func:`online_rollout` with the WalkConfig and the number of steps of a plan (a walk.npz
    path or a WalkResult)."""
    from aslb_coop.simulate.plan import load_plan
    from aslb_coop.walking.config import WalkConfig

    if isinstance(src, str | Path):
        with np.load(Path(src), allow_pickle=False) as z:
            cfg_json = str(z["config_json"]) if "config_json" in z.files else None
    else:
        cfg_json = getattr(src, "config_json", None)
    wc = WalkConfig.from_json(cfg_json) if cfg_json else WalkConfig()
    steps = int(load_plan(src).phase_starts().size)
    return online_rollout(wc, steps, control, cfg)
