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

from aslb_coop.errors import CoopError, InputError
from aslb_coop.simulate.assist import BaseAssist
from aslb_coop.simulate.attitude import ATT_MODE, AttitudeController, AttitudeGains
from aslb_coop.simulate.contact import FREE, SLIDE, STICK
from aslb_coop.simulate.control import ALL_MODES, PlanController, PlanReference
from aslb_coop.simulate.integrator import SimSettings, initial_contacts, step
from aslb_coop.simulate.model import SimModel, build_sim_model, evaluate_positions
from aslb_coop.simulate.plan import WalkPlan, load_plan
from aslb_coop.simulate.result import SimResult, summarise

MODE_CODE = {FREE: 0, STICK: 1, SLIDE: 2}


@dataclass
class RolloutConfig:
    """Rollout options. h [s] (<= plan dt / 10), record_dt [s], fall bounds, PD gains;
    ``assist`` ("none", "rotation", "pose"): diagnostic base constraint, see :mod:`.assist`;
    ``torque_limit`` [N m]: clamp of the active torques (-1: the URDF effort limits, None: off);
    ``attitude``: gains of the ``ff+pd+att`` body-attitude servo (:mod:`.attitude`)."""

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
    attitude: AttitudeGains | None = None


def aslb_sim_model(ground_z: float = 0.0) -> SimModel:
    """The ASLB tree (urdf/aslb.urdf, free-flyer) with its two loop closures, feet, actuators."""
    from aslb_coop.robots.aslb.closed_loop import loop_constraint_models, tree_model
    from aslb_coop.robots.aslb.params import ACTIVE_INDICES, LEGS, foot_frame, joint_names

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
    check_step(cfg.h, plan.t)
    if control not in ALL_MODES:
        raise InputError(f"unknown control mode '{control}' (choose {', '.join(ALL_MODES)})")
    att = control == ATT_MODE
    ctrl: PlanController | AttitudeController
    ctrl = PlanController(PlanReference(plan.t, plan.q_active, plan.torques), sim.act_q,
                          sim.act_v, sim.nv, "ff+pd" if att else control, cfg.kp, cfg.kd)
    run = Runner(sim, plan.q_tree[0], cfg, plan.mu)
    T = float(plan.t[-1] if cfg.duration is None else min(cfg.duration, plan.t[-1]))
    helper = BaseAssist(cfg.assist, plan.t, plan.q_tree[:, :7], sim.nv)
    if att:
        ctrl = AttitudeController(ctrl, sim, run.s, run.contacts, helper.reference, run.limit,
                                  cfg.attitude or AttitudeGains(), plan.contact_leg)
    run.advance(ctrl, helper, lambda k: int(plan.contact_leg[k]), T)
    return run.finish(plan, ctrl)


def check_step(h: float, t: np.ndarray) -> None:
    """InputError unless 0 < h <= dt / 10 for the plan times ``t``."""
    dt_plan = float(np.min(np.diff(t)))
    if not (0 < h <= dt_plan / 10 + 1e-12):
        raise InputError(f"time step h = {h} s must be in (0, dt/10 = {dt_plan / 10} s]")


class Runner:
    """The simulation state and its logs; ``advance`` it segment by segment, then ``finish``."""

    def __init__(self, sim: SimModel, q0: np.ndarray, cfg: RolloutConfig, plan_mu=None):
        self.sim, self.cfg = sim, cfg
        s = SimSettings(**{**cfg.settings.__dict__, "h": cfg.h})
        s.mu = float(cfg.mu if cfg.mu is not None else (plan_mu if plan_mu is not None else s.mu))
        self.s = s
        q = np.array(q0, dtype=float)
        q[3:7] /= np.linalg.norm(q[3:7])
        sim.ground_z = min(p[2] for p in evaluate_positions(sim, q)[4].values())
        self.contacts = initial_contacts(sim, q, tol=1e-4)
        self.q, self.v = q, np.zeros(sim.nv)
        self.h0 = q[2] - sim.ground_z
        self.every = max(1, int(round(cfg.record_dt / cfg.h)))
        self.legs = list(sim.feet)
        self.log: dict[str, list] = {"t": [], "q": [], "u": [], "f": [], "mode": [], "tau": [],
                                     "slip": []}
        self.u_all: list[np.ndarray] = []
        self.fn_total: list[float] = []
        self.fn_stance: list[float] = []
        self.assist_log: list[np.ndarray] = []
        self.res_max, self.fell, self.reason, self.n, self.saturated = 0.0, False, "", 0, 0
        self.initial_stances = sum(int(c.in_stance) for c in self.contacts.values())
        eff = sim.model.effortLimit
        if cfg.torque_limit is None:
            self.limit = np.full(sim.nv, np.inf)
        elif cfg.torque_limit < 0:
            self.limit = np.where(eff > 0, eff, np.inf)
        else:
            self.limit = np.full(sim.nv, float(cfg.torque_limit))

    @property
    def t(self) -> float:
        return self.n * self.cfg.h

    def advance(self, ctrl: PlanController | AttitudeController, helper: BaseAssist, stance_leg,
                t_end: float) -> bool:
        """Simulate up to ``t_end`` [s] (or a fall); ``stance_leg(k)`` is the plan's contact leg
        of plan sample k (2/3). Returns False once the robot has fallen."""
        sim, s, cfg, legs = self.sim, self.s, self.cfg, self.legs
        gains = ctrl.pd_gains()
        leg_of = {2: "right", 3: "left"}
        n_end = int(round(t_end / cfg.h))
        while not self.fell and self.n < n_end:
            t, q, v = self.t, self.q, self.v
            tau = ctrl(t, q, v)
            if np.any(np.abs(tau) > self.limit):
                self.saturated += 1
                tau = np.clip(tau, -self.limit, self.limit)
            try:
                q_next, v_next, qs, vs, info = step(sim, q, v, tau, self.contacts, s, gains,
                                                    helper.rows(t))
            except CoopError as err:
                self.fell, self.reason = True, f"solver: {err}"
                break
            self.res_max = max(self.res_max, info.closure_residual)
            if info.assist is not None:
                a = info.assist
                self.assist_log.append(a if a.size == 6 else np.r_[0.0, 0.0, 0.0, a])
            self.u_all.append(vs[:3].copy())
            fz = {leg: float(info.forces[leg][2]) if leg in info.forces else 0.0 for leg in legs}
            self.fn_total.append(sum(fz.values()))
            self.fn_stance.append(fz.get(leg_of.get(stance_leg(ctrl.plan.index(t)), ""),
                                         np.nan))
            if self.n % self.every == 0:
                R = pin.Quaternion(qs[6], qs[3], qs[4], qs[5]).toRotationMatrix()
                self.log["t"].append(t)
                self.log["q"].append(qs.copy())
                self.log["u"].append(vs[:3].copy())
                self.log["f"].append([R.T @ info.forces.get(leg, np.zeros(3)) for leg in legs])
                self.log["mode"].append([MODE_CODE[self.contacts[leg].mode] for leg in legs])
                self.log["tau"].append(np.asarray(tau, float)[sim.act_v].copy())
                self.log["slip"].append([self.contacts[leg].stance_slip
                                         if self.contacts[leg].in_stance else np.nan
                                         for leg in legs])
            self.n += 1
            height, tilt = qs[2] - sim.ground_z, _tilt_deg(qs)
            if height < cfg.fall_height_ratio * self.h0 or tilt > cfg.fall_tilt_deg:
                self.fell = True
                self.reason = (f"base height {height:.3f} m (start {self.h0:.3f} m), "
                               f"tilt {tilt:.1f} deg at t = {t:.3f} s")
                self.q, self.v = qs, vs
                break
            self.q, self.v = q_next, v_next
        return not self.fell

    def finish(self, plan: WalkPlan, ctrl: PlanController | AttitudeController) -> SimResult:
        """Metrics against ``plan`` (the executed plan) and the recorded arrays."""
        slips: list[float] = []
        for c in self.contacts.values():
            slips.extend(c.slips())
        touchdowns = len(slips) - self.initial_stances
        u_all = np.asarray(self.u_all).reshape(-1, 3)
        res = summarise(plan, ctrl, self.cfg.h, self.s.mu, u_all, np.asarray(self.fn_total),
                        np.asarray(self.fn_stance), slips, touchdowns, self.res_max, self.fell,
                        self.reason, _arrays(self.log, self.sim.nq, self.legs), self.legs)
        res.assist = self.cfg.assist
        res.torque_saturation_fraction = self.saturated / max(self.n, 1)
        if self.assist_log:
            W = np.asarray(self.assist_log)
            fnorm, mnorm = np.linalg.norm(W[:, :3], axis=1), np.linalg.norm(W[:, 3:], axis=1)
            res.assist_force_rms_n = float(np.sqrt(np.mean(fnorm**2)))
            res.assist_moment_rms_nm = float(np.sqrt(np.mean(mnorm**2)))
            res.assist_force_max_n = float(fnorm.max())
            res.assist_moment_max_nm = float(mnorm.max())
            res.arrays["sim_assist_wrench"] = W[:: self.every].copy()
        return res


def _arrays(log: dict, nq: int, legs: list[str]) -> dict[str, np.ndarray]:
    """The recorded trajectories, keys ``sim_*`` (see :mod:`aslb_coop.cli.walk_simulate`)."""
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
        **({"sim_torques": np.asarray(log["tau"], float).reshape(len(log["tau"]), -1),
            "sim_foot_slip": np.asarray(log["slip"], float).reshape(-1, len(legs))}
           if log.get("tau") else {}),
    }
