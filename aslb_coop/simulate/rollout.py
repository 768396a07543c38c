"""Roll a walking plan out on the closed-loop ASLB in forward dynamics: ``rollout -> SimResult``.

Start: the plan's first tree configuration ``q_tree[0]`` at rest (the plan starts from
u_B(0) = 0); the ground plane passes through the lowest foot; feet within 0.1 mm of it start
sticking. The rollout stops early when the robot falls: base height below
``fall_height_ratio`` x its initial height or body tilt (angle between the body y axis and the
world vertical) above ``fall_tilt_deg``, or when the contact solver fails.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from aslb_coop.exceptions import CoopError, InputError
from aslb_coop.simulate.assist import BaseAssist
from aslb_coop.simulate.contact import FREE, SLIDE, STICK
from aslb_coop.simulate.control import PlanController, PlanReference
from aslb_coop.simulate.integrator import SimSettings, initial_contacts, step
from aslb_coop.simulate.model import SimModel, build_sim_model, evaluate_positions
from aslb_coop.simulate.plan import WalkPlan, load_plan
from aslb_coop.simulate.result import SimResult, summarise

MODE_CODE = {FREE: 0, STICK: 1, SLIDE: 2}


@dataclass
class RolloutConfig:
    """Rollout options. h [s] (<= plan dt / 10), record_dt [s], fall bounds, PD gains;
    ``assist`` ("none", "rotation", "pose"): diagnostic base constraint, see :mod:`.assist`;
    ``torque_limit`` [N m]: clamp of the active torques (-1: the URDF effort limits, None: off)."""

    h: float = 1e-3
    mu: float | None = None
    kp: np.ndarray | float | None = None
    kd: np.ndarray | float | None = None
    fall_height_ratio: float = 0.6
    fall_tilt_deg: float = 30.0
    record_dt: float = 0.01
    duration: float | None = None
    assist: str = "none"
    torque_limit: float | None = -1.0
    settings: SimSettings = field(default_factory=SimSettings)


def aslb_sim_model(ground_z: float = 0.0) -> SimModel:
    """The ASLB tree (urdf/aslb.urdf, free-flyer) with its two loop closures, feet, actuators."""
    from aslb_coop.aslb_params import ACTIVE_INDICES, LEGS, foot_frame, joint_names
    from aslb_coop.closed_loop import loop_constraint_models, tree_model

    m = tree_model()
    act = [joint_names(leg)[i] for leg in LEGS for i in ACTIVE_INDICES]
    return build_sim_model(m, loop_constraint_models(m), {leg: foot_frame(leg) for leg in LEGS},
                           act, ground_z)


def _tilt_deg(q: np.ndarray) -> float:
    R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    return float(np.degrees(np.arccos(np.clip(R[2, 1], -1.0, 1.0))))


def rollout(plan_src, control: str = "ff+pd", *, config: RolloutConfig | None = None,
            sim: SimModel | None = None) -> SimResult:
    """Simulate ``plan_src`` (walk.npz path, mapping or result object) under ``control``."""
    cfg = config or RolloutConfig()
    plan: WalkPlan = load_plan(plan_src)
    sim = sim or aslb_sim_model()
    if plan.q_tree.shape[1] != sim.nq:
        raise InputError(f"plan q_tree has nq {plan.q_tree.shape[1]}, the model {sim.nq}")
    dt_plan = float(np.min(np.diff(plan.t)))
    if not (0 < cfg.h <= dt_plan / 10 + 1e-12):
        raise InputError(f"time step h = {cfg.h} s must be in (0, dt/10 = {dt_plan / 10} s]")
    s = SimSettings(**{**cfg.settings.__dict__, "h": cfg.h})
    s.mu = float(cfg.mu if cfg.mu is not None else (plan.mu if plan.mu is not None else s.mu))
    ctrl = PlanController(PlanReference(plan.t, plan.q_active, plan.torques), sim.act_q,
                          sim.act_v, sim.nv, control, cfg.kp, cfg.kd)
    q = plan.q_tree[0].copy()
    q[3:7] /= np.linalg.norm(q[3:7])
    p_foot = evaluate_positions(sim, q)[4]
    sim.ground_z = min(p[2] for p in p_foot.values())
    contacts = initial_contacts(sim, q, tol=1e-4)
    v = np.zeros(sim.nv)
    h0 = q[2] - sim.ground_z
    T = float(plan.t[-1] if cfg.duration is None else min(cfg.duration, plan.t[-1]))
    n_steps = int(round(T / cfg.h))
    every = max(1, int(round(cfg.record_dt / cfg.h)))
    legs = list(sim.feet)
    log = {"t": [], "q": [], "u": [], "f": [], "mode": []}
    u_all = np.zeros((n_steps, 3))
    fn_total = np.full(n_steps, np.nan)
    fn_stance = np.full(n_steps, np.nan)
    slips: list[float] = []
    res_max, fell, reason, n_done = 0.0, False, "", 0
    initial_stances = sum(int(c.in_stance) for c in contacts.values())
    leg_of = {2: "right", 3: "left"}
    gains = ctrl.pd_gains()
    if cfg.torque_limit is None:
        limit = np.full(sim.nv, np.inf)
    elif cfg.torque_limit < 0:
        limit = np.where(sim.model.effortLimit > 0, sim.model.effortLimit, np.inf)
    else:
        limit = np.full(sim.nv, float(cfg.torque_limit))
    saturated = 0
    helper = BaseAssist(cfg.assist, plan.t, plan.q_tree[:, :7], sim.nv)
    assist_log: list[np.ndarray] = []
    for n in range(n_steps):
        t = n * cfg.h
        tau = ctrl(t, q, v)
        if np.any(np.abs(tau) > limit):
            saturated += 1
            tau = np.clip(tau, -limit, limit)
        try:
            q_next, v_next, qs, vs, info = step(sim, q, v, tau, contacts, s, gains,
                                                helper.rows(t))
        except CoopError as err:
            fell, reason = True, f"solver: {err}"
            break
        res_max = max(res_max, info.closure_residual)
        if info.assist is not None:
            assist_log.append(info.assist if info.assist.size == 6 else np.r_[0, 0, 0, info.assist])
        u_all[n] = vs[:3]
        fz = {leg: float(info.forces[leg][2]) if leg in info.forces else 0.0 for leg in legs}
        fn_total[n] = sum(fz.values())
        k = ctrl.plan.index(t)
        fn_stance[n] = fz.get(leg_of.get(int(plan.contact_leg[k]), ""), np.nan)
        if n % every == 0:
            R = pin.Quaternion(qs[6], qs[3], qs[4], qs[5]).toRotationMatrix()
            log["t"].append(t)
            log["q"].append(qs.copy())
            log["u"].append(vs[:3].copy())
            log["f"].append([R.T @ info.forces.get(leg, np.zeros(3)) for leg in legs])
            log["mode"].append([MODE_CODE[contacts[leg].mode] for leg in legs])
        n_done = n + 1
        if qs[2] - sim.ground_z < cfg.fall_height_ratio * h0 or _tilt_deg(qs) > cfg.fall_tilt_deg:
            fell = True
            reason = (f"base height {qs[2] - sim.ground_z:.3f} m (start {h0:.3f} m), "
                      f"tilt {_tilt_deg(qs):.1f} deg at t = {t:.3f} s")
            break
        q, v = q_next, v_next
    for c in contacts.values():
        slips.extend(c.slips())
    touchdowns = len(slips) - initial_stances
    arrays = _arrays(log, sim.nq, legs)
    res = summarise(plan, ctrl, cfg.h, s.mu, u_all[:n_done], fn_total[:n_done],
                    fn_stance[:n_done], slips, touchdowns, res_max, fell, reason, arrays, legs)
    res.assist = cfg.assist
    res.torque_saturation_fraction = saturated / max(n_done, 1)
    if assist_log:
        W = np.asarray(assist_log)
        fnorm, mnorm = np.linalg.norm(W[:, :3], axis=1), np.linalg.norm(W[:, 3:], axis=1)
        res.assist_force_rms_n = float(np.sqrt(np.mean(fnorm**2)))
        res.assist_moment_rms_nm = float(np.sqrt(np.mean(mnorm**2)))
        res.assist_force_max_n, res.assist_moment_max_nm = float(fnorm.max()), float(mnorm.max())
        res.arrays["sim_assist_wrench"] = W[::every].copy()
    return res


def _arrays(log: dict, nq: int, legs: list[str]) -> dict[str, np.ndarray]:
    """The recorded trajectories, keys ``sim_*`` (see :mod:`aslb_coop.simulate.cli_hook`)."""
    forces = np.asarray(log["f"]).reshape(-1, len(legs), 3)
    q = np.asarray(log["q"]).reshape(-1, nq)
    main = np.argmax(forces[:, :, 1], axis=1) if forces.size else np.zeros(0, dtype=int)
    airborne = forces[:, :, 1].max(axis=1) <= 0.0 if forces.size else np.zeros(0, dtype=bool)
    code = {"right": 2, "left": 3}
    leg_code = np.array([code.get(legs[i], -1) for i in main], dtype=int)
    leg_code[airborne] = -1
    return {
        "sim_t": np.asarray(log["t"]),
        "sim_q": q,
        "sim_q_tree": q.copy(),
        "sim_base_pose": q[:, :7].copy(),
        "sim_body_velocity": np.asarray(log["u"]).reshape(-1, 3),
        "sim_contact_force": forces[np.arange(forces.shape[0]), main] if forces.size
        else np.zeros((0, 3)),
        "sim_contact_leg": leg_code,
        "sim_contact_forces": forces,
        "sim_contact_mode": np.asarray(log["mode"], dtype=int).reshape(-1, len(legs)),
    }
