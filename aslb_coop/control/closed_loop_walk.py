"""The closed-loop walk: the online controller drives an :class:`~aslb_coop.engines.Engine`.

``walk_closed_loop(config, engine) -> ClosedLoopResult``. The robot starts standing (feet at
``gait.width / 2`` either side, base ``gait.height`` above the ground), the controller runs at
``rate`` [Hz] on the engine's state (optionally noisy), pushes are applied through
``engine.set_external_force``. Metrics are measured on the engine's own (true) state over steps
3..end (from the touchdown that ends step 2 to the last touchdown).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from aslb_coop.control.estimator import ConfigurationFilter
from aslb_coop.control.gait import GaitConfig
from aslb_coop.control.measure import Measured, WbcModel
from aslb_coop.control.push import Push, push_force
from aslb_coop.control.walker import WalkingController, yaw_of
from aslb_coop.errors import CoopError, InputError
from aslb_coop.robots.aslb import kinematics as kin
from aslb_coop.robots.aslb.closed_loop import active_to_tree, velocity_map
from aslb_coop.robots.aslb.params import LEGS, nominal_base_placement, nominal_base_rotation
from aslb_coop.simulate.rollout import aslb_sim_model
from aslb_coop.wbc.qp import WbcSettings

PHASE_CODE = {"start": 0, "ds": 1, "ss": 2}


@dataclass
class ClosedLoopConfig:
    """steps: touchdowns to walk; rate [Hz] control rate; noise [m, rad] std of the measured
    positions/angles, noise_angle [rad] of the angles (None: noise), noise_rate [m/s, rad/s]
    of their rates (None: the same number as noise); filter_tau [s]: time constant of the
    complementary filter on the measured configuration (:mod:`.estimator`; None: 0.05 s when
    the state is noisy, else off; 0: off); seed;
    pushes; qp: settings of the whole-body QP (its mu defaults to the engine's);
    fall bounds: base height below fall_height_ratio x start, tilt above fall_tilt_deg."""

    steps: int = 20
    gait: GaitConfig = field(default_factory=GaitConfig)
    rate: float = 500.0
    noise: float = 0.0
    noise_rate: float | None = None
    noise_angle: float | None = None
    filter_tau: float | None = None
    seed: int = 0
    pushes: tuple[Push, ...] = ()
    qp: WbcSettings | None = None
    fall_height_ratio: float = 0.7
    fall_tilt_deg: float = 30.0
    timeout_per_step: float = 2.0

    def __post_init__(self) -> None:
        if self.steps < 1 or not (self.rate >= 50.0) or self.noise < 0 or not (
                self.noise_angle is None or self.noise_angle >= 0):
            raise InputError("closed-loop walk needs steps >= 1, rate >= 50 Hz, noise >= 0")


@dataclass
class ClosedLoopResult:
    """Outcome of one closed-loop walk (see :meth:`to_json` for the metrics)."""

    engine: str
    u_ref: tuple[float, float, float]
    steps_completed: int
    fell: bool
    fall_reason: str
    fall_time: float | None
    simulated_mean_velocity_world: list[float]
    heading_drift_deg: float
    lateral_drift_m: float
    max_foot_slip_m: float
    min_foot_separation_m: float
    max_torque_nm: float
    qp_failures: int
    planner_slack_max: float
    control_qp_ms: dict[str, float]
    duration_s: float
    velocity_error_m_s: float
    arrays: dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    def metrics(self) -> dict:
        d = {k: v for k, v in self.__dict__.items() if k != "arrays"}
        d["u_ref"] = list(self.u_ref)
        return d

    def to_json(self) -> str:
        return json.dumps(self.metrics(), indent=2)


def standing_state(engine, gait: GaitConfig) -> tuple[np.ndarray, np.ndarray]:
    """Tree (q, v) of the robot standing still with both feet on the engine's ground, the
    CoM above the line of the feet (two point feet: the pitch about that line is free)."""
    from aslb_coop.robots.aslb.closed_loop import tree_model

    model = tree_model()
    ground = float(getattr(engine, "ground_z", 0.0))
    base = pin.SE3ToXYZQUAT(nominal_base_placement(gait.height))
    base[2] += ground
    x_foot = 0.0
    for _ in range(8):
        feet = {leg: np.array([x_foot, -gait.height, s * 0.5 * gait.width])
                for leg, s in (("right", 1.0), ("left", -1.0))}
        th = {leg: kin.inverse_kinematics(feet[leg], leg) for leg in LEGS}
        q = kin.tree_configuration(base, th["right"], th["left"], model)
        com = pin.centerOfMass(model, model.createData(), q)
        x_foot = float(com[0] - base[0])
    return q, np.zeros(model.nv)


def _noisy(q, v, sig: float, sig_rate: float, rng, model, sig_ang: float | None = None,
           filt: ConfigurationFilter | None = None, dt: float = 0.0
           ) -> tuple[np.ndarray, np.ndarray]:
    """Noise on the active coordinates, passive ones rebuilt (closures consistent); the
    optional filter runs on the noisy active state."""
    from aslb_coop.robots.aslb.closed_loop import tree_to_active

    q_a = tree_to_active(q, model)
    q_a[:3] += rng.normal(0.0, sig, 3)
    quat = pin.Quaternion(q_a[6], q_a[3], q_a[4], q_a[5])
    sa = sig if sig_ang is None else sig_ang
    R = quat.toRotationMatrix() @ pin.exp3(rng.normal(0.0, sa, 3))
    q_a[3:7] = pin.Quaternion(R).coeffs()
    q_a[7:] += rng.normal(0.0, sa, 6)
    act_v = np.r_[np.arange(6), [model.joints[model.getJointId(f"{leg}_theta{k}")].idx_v
                                 for leg in LEGS for k in (0, 1, 3)]]
    v_a = v[act_v] + rng.normal(0.0, sig_rate, 12)
    if filt is not None:
        q_a = filt(q_a, v_a, dt)
    return active_to_tree(q_a, model), velocity_map(q_a, model) @ v_a


def _tilt_deg(R: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(R[2, 1], -1.0, 1.0))))


def walk_closed_loop(config: ClosedLoopConfig, engine) -> ClosedLoopResult:
    """Walk ``config.steps`` steps in ``engine`` under the online controller."""
    cfg, gait = config, config.gait
    q0, v0 = standing_state(engine, gait)
    engine.reset(q0, v0)
    st = engine.state()
    ground = float(getattr(engine, "ground_z", 0.0))
    wm = WbcModel(aslb_sim_model(ground))
    qps = cfg.qp or WbcSettings(mu=float(getattr(engine, "mu", 0.7)))
    n_sub = max(1, int(round(1.0 / (cfg.rate * engine.h))))
    ctrl = WalkingController(gait, ground, qps, wm.sim, n_sub * engine.h, layout=wm.layout,
                             base_rotation=nominal_base_rotation())
    rng = np.random.default_rng(cfg.seed)
    sig_rate = cfg.noise if cfg.noise_rate is None else cfg.noise_rate
    tau_f = (0.05 if cfg.noise > 0 else 0.0) if cfg.filter_tau is None else cfg.filter_tau
    filt = ConfigurationFilter(tau_f) if tau_f > 0 else None
    t_max = gait.T_start + cfg.steps * (gait.T_S + gait.T_D) * cfg.timeout_per_step
    log: dict[str, list] = {k: [] for k in ("t", "q", "v", "tau", "force", "feet", "com",
                                             "swing_ref", "foothold", "com_ref", "phase",
                                             "contact", "qp_force", "paper_foothold",
                                             "paper_duration")}
    qp_ms, fails = [], 0
    fell, reason, t_fall = False, "", None
    h0 = st.q[2] - ground
    anchor: dict[str, np.ndarray | None] = {leg: None for leg in LEGS}
    slip_max = 0.0
    sep_min = np.inf
    t_end_walk = None
    while st.t < t_max:
        try:
            me_true: Measured = wm.measure(st.q, st.v)
            if cfg.noise > 0:
                qn, vn = _noisy(st.q, st.v, cfg.noise, sig_rate, rng, wm.model,
                                cfg.noise_angle, filt, n_sub * engine.h)
                me = wm.measure(qn, vn)
            else:
                me = me_true
            info = ctrl(st.t, me, st.contact)
        except CoopError as err:        # e.g. a leg stretched beyond its 5R closure
            fell, t_fall, reason = True, st.t, f"controller: {err}"
            break
        qp_ms.append(info.sol.solve_ms)
        if not info.sol.ok:
            fails += 1
        tau = ctrl.tau
        # logging and metrics on the true state
        feet = {leg: me_true.foot(leg).p for leg in LEGS}
        H = np.array([[np.cos(ctrl.yaw0), np.sin(ctrl.yaw0)],
                      [-np.sin(ctrl.yaw0), np.cos(ctrl.yaw0)]])
        lat = {leg: float((H @ feet[leg][:2])[1]) for leg in LEGS}
        if ctrl.ps.phase != "start":
            sep_min = min(sep_min, lat["left"] - lat["right"])
        for leg in LEGS:
            if st.contact.get(leg, False):
                if anchor[leg] is None:
                    anchor[leg] = feet[leg][:2].copy()
                slip_max = max(slip_max, float(np.linalg.norm(feet[leg][:2] - anchor[leg])))
            else:
                anchor[leg] = None
        log["t"].append(st.t)
        log["q"].append(st.q)
        log["v"].append(st.v)
        log["tau"].append(tau.copy())
        log["force"].append([st.foot_force[leg] for leg in LEGS])
        log["feet"].append([feet[leg] for leg in LEGS])
        log["com"].append(me_true.com)
        log["swing_ref"].append(info.swing_ref)
        log["foothold"].append(info.foothold)
        log["com_ref"].append(info.com_ref)
        log["phase"].append(PHASE_CODE[info.phase])
        log["qp_force"].append([info.sol.force(leg) for leg in LEGS])
        ref = ctrl.reference
        log["paper_foothold"].append(ref.foothold if ref is not None else np.full(3, np.nan))
        log["paper_duration"].append(ref.duration if ref is not None else np.nan)
        log["contact"].append([bool(st.contact.get(leg, False)) for leg in LEGS])
        height, tilt = st.q[2] - ground, _tilt_deg(me_true.R)
        if height < cfg.fall_height_ratio * h0 or tilt > cfg.fall_tilt_deg:
            fell, t_fall = True, st.t
            reason = f"base height {height:.3f} m (start {h0:.3f} m), tilt {tilt:.1f} deg"
            break
        if ctrl.ps.steps >= cfg.steps:
            if t_end_walk is None:
                t_end_walk = st.t
            if st.t >= t_end_walk + gait.T_D:
                break
        engine.set_external_force(push_force(cfg.pushes, st.t))
        try:
            engine.step(tau, n_sub)
        except CoopError as err:
            fell, t_fall, reason = True, st.t, f"engine: {err}"
            break
        st = engine.state()
    else:
        if ctrl.ps.steps < cfg.steps:
            fell, t_fall = True, st.t
            reason = f"no touchdown: {ctrl.ps.steps} of {cfg.steps} steps in {t_max:.1f} s"
    return _result(engine, cfg, ctrl, log, qp_ms, fails, fell, reason, t_fall, slip_max,
                   sep_min)


def _result(engine, cfg, ctrl, log, qp_ms, fails, fell, reason, t_fall, slip_max, sep_min):
    arr = {k: np.asarray(v) for k, v in log.items()}
    t, com, q = arr["t"], arr["com"], arr["q"]
    td = ctrl.ps.touchdowns
    t_a = td[1] if len(td) >= 3 else ctrl.t_walk
    t_b = td[-1] if td and td[-1] > t_a else float(t[-1])
    ia, ib = int(np.searchsorted(t, t_a)), min(int(np.searchsorted(t, t_b)), t.size - 1)
    H = np.array([[np.cos(ctrl.yaw0), np.sin(ctrl.yaw0)],
                  [-np.sin(ctrl.yaw0), np.cos(ctrl.yaw0)]])
    if ib > ia:
        d = H @ (com[ib, :2] - com[ia, :2]) / (t[ib] - t[ia])
        dz = (com[ib, 2] - com[ia, 2]) / (t[ib] - t[ia])
        v_fi = [float(d[0]), float(dz), float(-d[1])]
    else:
        v_fi = [0.0, 0.0, 0.0]
    yaws = np.array([yaw_of(pin.Quaternion(x[6], x[3], x[4], x[5]).toRotationMatrix())
                     for x in q[ia:ib + 1]]) if ib > ia else np.zeros(1)
    heading = float(np.degrees(np.max(np.abs(np.angle(np.exp(1j * (yaws - ctrl.yaw0)))))))
    i0 = int(np.searchsorted(t, ctrl.t_walk))
    lat_path = H @ (com[-1, :2] - com[i0, :2])
    lat_ref = -cfg.gait.u_ref[2] * (t[-1] - t[i0])
    u_ref = np.asarray(cfg.gait.u_ref, dtype=float)
    ms = np.asarray(qp_ms)
    return ClosedLoopResult(
        engine=str(engine.name), u_ref=tuple(float(x) for x in u_ref),
        steps_completed=int(ctrl.ps.steps), fell=bool(fell), fall_reason=reason,
        fall_time=t_fall, simulated_mean_velocity_world=v_fi,
        heading_drift_deg=heading, lateral_drift_m=float(abs(lat_path[1] - lat_ref)),
        max_foot_slip_m=float(slip_max),
        min_foot_separation_m=float(sep_min) if np.isfinite(sep_min) else float("nan"),
        max_torque_nm=float(np.abs(arr["tau"]).max()) if arr["tau"].size else 0.0,
        qp_failures=int(fails), planner_slack_max=float(getattr(ctrl, "slack_max", 0.0)),
        control_qp_ms={"median": float(np.median(ms)), "p99": float(np.percentile(ms, 99)),
                       "max": float(ms.max()), "count": int(ms.size)},
        duration_s=float(t[-1]),
        velocity_error_m_s=float(np.linalg.norm(np.asarray(v_fi) - u_ref)),
        arrays=arr)


__all__ = ["ClosedLoopConfig", "ClosedLoopResult", "walk_closed_loop", "standing_state"]
