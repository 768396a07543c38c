"""The walking loop: plan a step (three QPs), execute the force QP's trajectory, alternate legs.

Execution integrates the optimised velocities: base p+ = p + R v dt, R+ = R exp(omega dt), active
angles theta+ = theta + dt theta_dot. The next step starts from the last optimised state.
A failed QP stops the walk: the samples executed so far are kept and ``status`` says why.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from aslb_coop.errors import CoopError
from aslb_coop.robots.aslb import kinematics as kin
from aslb_coop.robots.aslb.params import NOMINAL_HEIGHT, nominal_base_rotation
from aslb_coop.walking.config import WalkConfig, check_vref
from aslb_coop.walking.lipm import rollout
from aslb_coop.walking.nominal import LEG_NAME
from aslb_coop.walking.results import StepRecord, WalkResult
from aslb_coop.walking.step import StepFailure, WalkState, plan_step


def initial_state(cfg: WalkConfig) -> WalkState:
    """Section 6: u_B(0) = 0, feet at r2(0), r3(0), standing base at the nominal height."""
    rot = nominal_base_rotation()
    quat = pin.Quaternion(rot).coeffs().copy()
    th = {2: kin.inverse_kinematics(cfg.r2_0, "right"), 3: kin.inverse_kinematics(cfg.r3_0, "left")}
    return WalkState(np.array([0.0, 0.0, NOMINAL_HEIGHT]), quat, np.zeros(6), th,
                     cfg.first_contact_leg)


class _Log:
    def __init__(self) -> None:
        self.rows: dict[str, list] = {}

    def add(self, **kw) -> None:
        for k, v in kw.items():
            self.rows.setdefault(k, []).append(np.asarray(v, float))

    def get(self, key: str, shape: tuple[int, ...]) -> np.ndarray:
        r = self.rows.get(key)
        return np.array(r) if r else np.zeros((0, *shape))


def walk(cfg: WalkConfig, steps: int = 10, agents=None, on_step=None) -> WalkResult:
    """Walk ``steps`` steps with u_B,ref = cfg.u_ref; never raises on a failing QP (see status)."""
    from aslb_coop.robots.aslb.agents import AslbAgents

    u_ref = np.asarray(cfg.u_ref, float)
    check_vref(cfg, u_ref)
    agents = agents or AslbAgents.build()
    consensus = agents.graph.consensus_matrix(6).toarray()
    tree = None
    from aslb_coop.robots.aslb.closed_loop import tree_model

    tree = tree_model()
    rot0 = nominal_base_rotation()
    state = initial_state(cfg)
    log = _Log()
    records: list[StepRecord] = []
    nn, footholds, plan_c, plan_s = [], [], [], []
    status, message = "complete", ""
    speed_int = 0.0
    anchor = (0.0, 0.0)
    anchor_x = (0.0, 0.0)
    for s in range(steps):
        uref = u_ref.copy()
        r_i = rot0.T @ state.base_pos
        # lateral path feedback (ours): r_B,z follows z0 + u_ref,z (t - t0); the anchor (z0, t0)
        # is the origin, or the state after the start-up steps (``drift_anchor = "startup"``)
        if s == cfg.speed_start and cfg.drift_anchor == "startup":
            anchor = (r_i[2], state.time)
        uref[2] = u_ref[2] - cfg.drift_gain * (r_i[2] - anchor[0] - u_ref[2] * (state.time
                                                                                 - anchor[1]))
        # forward speed: integral of the per-step mean speed error (ours)
        uref[0] = u_ref[0] + speed_int
        # forward path feedback (ours): r_B,x follows x0 + u_ref,x (t - t0) after the start-up
        if s == cfg.speed_start:
            anchor_x = (r_i[0], state.time)
        if s >= cfg.speed_start:
            err = r_i[0] - anchor_x[0] - u_ref[0] * (state.time - anchor_x[1])
            if cfg.path_predict:  # the error at the end of the (determined) current phase
                nn_p = cfg.nn_future
                err += nn_p * cfg.dt * (_phase_speed(cfg, state, nn_p) - u_ref[0])
            uref[0] -= cfg.path_gain * err
        uref[1] = cfg.height_gain * (NOMINAL_HEIGHT - state.base_pos[2])  # height feedback (ours)
        try:
            sp = plan_step(cfg, agents, state, uref, consensus)
        except (StepFailure, CoopError) as err:
            status = "stopped"
            message = f"step {s + 1} (contact leg {state.contact_leg}): {err}"
            break
        try:
            state, slip = _execute(cfg, state, sp, s, log, tree, rot0)
        except CoopError as err:
            status = "stopped"
            message = f"step {s + 1}: executing the plan left the workspace: {err}"
            break
        fs = sp.force
        records.append(StepRecord(
            contact_leg=int(sp.problem.contact), Nn=int(sp.contact.Nn),
            qp_status={"contact": sp.contact.qp.status, "swing": sp.swing.qp.status,
                       "force": fs.qp.status},
            solve_ms={k: round(float(v), 3) for k, v in sp.solve_ms.items()},
            dynamics_residual=fs.dynamics_residual, friction_violation=fs.friction_violation,
            force_correction_mean=(fs.F - sp.problem.F_nom).mean(axis=0).tolist(),
            stance_slip=slip))
        nn.append(sp.contact.Nn)
        if s >= cfg.speed_start:  # after the start-up steps (from rest): no wind-up
            speed_int += cfg.speed_gain * (u_ref[0] - float(fs.x[:-1, 0].mean()))
        footholds.append(log.rows["_foothold"][-1])
        ph = sp.contact.phases[0]
        plan_c.append(np.c_[ph[:, 0] + cfg.com[0], np.full(len(ph), np.nan), ph[:, 1] + cfg.com[2]])
        plan_s.append(sp.swing.positions)
        if on_step is not None:
            on_step(records[-1])
    nmax = max([cfg.Nn, *nn])
    pc = np.full((len(nn), nmax, 3), np.nan)
    ps = np.full((len(nn), nmax + 1, 3), np.nan)
    for i, (a, b) in enumerate(zip(plan_c, plan_s, strict=True)):
        pc[i, : len(a)] = a
        ps[i, : len(b)] = b
    nq = tree.nq
    return WalkResult(
        dt=cfg.dt, t=log.get("t", ()), body_velocity=log.get("u", (3,)),
        body_omega=log.get("w", (3,)), body_position=log.get("r_i", (3,)),
        base_pose=log.get("pose", (7,)), q_tree=log.get("q_tree", (nq,)),
        q_active=log.get("q_a", (6,)), v_active=log.get("v_a", (6,)),
        foot_right=log.get("foot_r", (3,)), foot_left=log.get("foot_l", (3,)),
        contact_leg=log.get("leg", ()).astype(int), contact_force=log.get("F", (3,)),
        contact_force_nominal=log.get("F0", (3,)), torques=log.get("tau", (6,)),
        wrenches=log.get("W", (2, 6)), step_index=log.get("step", ()).astype(int),
        step_Nn=np.array(nn, dtype=int), footholds=np.array(footholds).reshape(-1, 3),
        plan_contact=pc, plan_swing=ps, config_json=cfg.to_json(), status=status,
        message=message, steps=records)


def _phase_speed(cfg: WalkConfig, state: WalkState, nn: int) -> float:
    """Mean forward body speed [m/s] of the current stance over ``nn`` samples, from the LIPM
    (31) rolled out of the measured state (the phase the contact QP cannot change)."""
    leg = state.contact_leg
    r_c = kin.foot_position(state.theta[leg], LEG_NAME[leg]) - cfg.com
    x0 = np.r_[r_c[[0, 2]], -state.x_body[[0, 2]]]
    return float(-rollout(x0, cfg.omega0, cfg.dt, nn)[:, 2].mean())


def _execute(cfg: WalkConfig, state: WalkState, sp, s: int, log: _Log, tree, rot0):
    """Integrate the optimised step; log every sample; return (next state, stance slip [m])."""
    fs, prob = sp.force, sp.problem
    n = prob.N
    dt = cfg.dt
    pos = state.base_pos.copy()
    rot = pin.Quaternion(state.base_quat[3], *state.base_quat[:3]).toRotationMatrix()
    th = {2: state.theta[2].copy(), 3: state.theta[3].copy()}
    c_leg = prob.contact
    feet_w: Any = []  # list of (3,) foot positions, then an array
    foothold = None
    for k in range(n):
        x = fs.x[k]
        quat = pin.Quaternion(rot).coeffs().copy()
        pose = np.r_[pos, quat]
        f_r = kin.foot_position(th[2], "right")
        f_l = kin.foot_position(th[3], "left")
        fc = f_r if c_leg == 2 else f_l
        fw = pos + rot @ fc
        feet_w.append(fw)
        if k == 0:
            foothold = rot0.T @ fw
        log.add(t=state.time + k * dt, u=x[0:3], w=x[3:6], r_i=rot0.T @ pos, pose=pose,
                q_tree=kin.tree_configuration(pose, th[2], th[3]),
                q_a=np.r_[th[2], th[3]], v_a=np.r_[x[12:15], x[21:24]], foot_r=f_r, foot_l=f_l,
                leg=c_leg, F=fs.F[k], F0=prob.F_nom[k], tau=fs.tau[k],
                W=fs.W[k, 2:4], step=s)
        pos = pos + rot @ x[0:3] * dt
        rot = rot @ pin.exp3(x[3:6] * dt)
        th[2] = th[2] + dt * x[12:15]
        th[3] = th[3] + dt * x[21:24]
    log.rows.setdefault("_foothold", []).append(foothold)
    feet_w = np.array(feet_w)
    slip = float(np.linalg.norm(feet_w - feet_w[0], axis=1).max())
    quat = pin.Quaternion(rot).coeffs().copy()
    nxt = WalkState(pos, quat, fs.x[n, 0:6].copy(), th, 5 - c_leg, state.time + n * dt)
    return nxt, slip


__all__ = ["walk", "initial_state", "plan_step", "LEG_NAME"]
