"""The closed-loop walk: the online controller drives an :class:`~aslb_coop.engines.Engine`.

``walk_closed_loop(config, engine, robot) -> ClosedLoopResult`` for any biped with a
:class:`~aslb_coop.control.walk_robot.WalkRobot` hook (default: the ASLB). The robot starts
standing (the hook's start), the controller runs at ``rate`` [Hz] on the engine's state
(optionally noisy), pushes are applied through ``engine.set_external_force``. Metrics are
measured on the engine's own (true) state over steps 3..end (from the touchdown that ends step
2 to the last touchdown); velocities in the heading frame (x forward, y left) follow the
commanded yaw rate.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from aslb_coop.control.base_estimator import EstimatorConfig
from aslb_coop.control.gait import GaitConfig
from aslb_coop.control.measure import Measured
from aslb_coop.control.model_error import ModelError
from aslb_coop.control.perception import Perception
from aslb_coop.control.push import Push, push_force
from aslb_coop.control.sensors import SensorParams
from aslb_coop.control.walk_robot import AslbWalkRobot, WalkRobot
from aslb_coop.control.walker import WalkingController, reference_path, yaw_of
from aslb_coop.engines.actuators import ActuatorParams, Actuators, joint_friction
from aslb_coop.errors import CoopError, InputError
from aslb_coop.wbc.qp import WbcSettings

LEGS = ("right", "left")

PHASE_CODE = {"start": 0, "ds": 1, "ss": 2}


@dataclass
class ClosedLoopConfig:
    """steps: touchdowns to walk; rate [Hz] control rate; noise [m, rad] std of the measured
    positions/angles, noise_angle [rad] of the angles (None: noise), noise_rate [m/s, rad/s]
    of their rates (None: the same number as noise); filter_tau [s]: time constant of the
    complementary filter on the measured configuration (:mod:`.estimator`; None: 0.05 s when
    the state is noisy, else off; 0: off); seed;
    pushes; qp: settings of the whole-body QP (its mu defaults to the engine's);
    sensors: the robot's sensors and base estimator (:mod:`.perception`; None or ``ideal``:
    the engine's state, with the noise above); estimator: its filter and detector settings;
    model_error: the controller's model's masses and CoMs perturbed (None: the engine's);
    actuators: motor delay and joint friction between controller and engine (None: ideal);
    controller_mu: the friction coefficient the controller assumes (None: the engine's);
    friction_compensation [-]: the fraction of the actuators' joint friction model that the
    controller adds to its torques at its measured joint rates (an identified model);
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
    sensors: SensorParams | None = None
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    model_error: ModelError | None = None
    actuators: ActuatorParams | None = None
    controller_mu: float | None = None
    friction_compensation: float = 0.0

    def __post_init__(self) -> None:
        if self.steps < 1 or not (self.rate >= 50.0) or self.noise < 0 or not (
                self.noise_angle is None or self.noise_angle >= 0):
            raise InputError("closed-loop walk needs steps >= 1, rate >= 50 Hz, noise >= 0")
        if self.controller_mu is not None and not (np.isfinite(self.controller_mu)
                                                   and self.controller_mu > 0):
            raise InputError(f"the controller's mu must be > 0, got {self.controller_mu}")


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
    velocity_error_rms: float = float("nan")
    robot: str = "aslb"
    yaw_rate_ref: float = 0.0
    simulated_mean_velocity_heading: list[float] = field(default_factory=lambda: [0.0, 0.0])
    simulated_mean_yaw_rate: float = 0.0
    torque_limit_nm: list[float] = field(default_factory=list)
    control_tick_ms: dict[str, float] = field(default_factory=dict)
    control_terms_ms: dict[str, float] = field(default_factory=dict)
    sensors: str = "ideal"
    estimator: dict[str, float] = field(default_factory=dict)
    arrays: dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    def metrics(self) -> dict:
        d = {k: v for k, v in self.__dict__.items() if k != "arrays"}
        d["u_ref"] = list(self.u_ref)
        return d

    def to_json(self) -> str:
        return json.dumps(self.metrics(), indent=2)


def standing_state(engine, gait: GaitConfig) -> tuple[np.ndarray, np.ndarray]:
    """The ASLB's standing start on ``engine``'s ground (:class:`AslbWalkRobot`)."""
    return AslbWalkRobot(float(getattr(engine, "ground_z", 0.0))).standing_state(engine, gait)


def tilt_deg(R: np.ndarray, base_rotation: np.ndarray) -> float:
    """Angle [deg] between the base's nominal up axis and the world's z."""
    up = base_rotation.T @ np.array([0.0, 0.0, 1.0])
    return float(np.degrees(np.arccos(np.clip((R @ up)[2], -1.0, 1.0))))


def walk_closed_loop(config: ClosedLoopConfig, engine,
                     robot: WalkRobot | None = None) -> ClosedLoopResult:
    """Walk ``config.steps`` steps in ``engine`` under the online controller."""
    cfg, gait = config, config.gait
    ground = float(getattr(engine, "ground_z", 0.0))
    robot = robot or AslbWalkRobot(ground)      # the truth (metrics)
    model = robot if cfg.model_error is None else robot.with_model_error(cfg.model_error)
    q0, v0 = robot.standing_state(engine, gait)
    engine.reset(q0, v0)
    st = engine.state()
    mu = cfg.controller_mu if cfg.controller_mu is not None else getattr(engine, "mu", 0.7)
    qps = cfg.qp or WbcSettings(mu=float(mu), tau_max=robot.torque_limit)
    n_sub = max(1, int(round(1.0 / (cfg.rate * engine.h))))
    ctrl = WalkingController(gait, ground, qps, model.sim, n_sub * engine.h,
                             layout=model.layout, base_rotation=model.base_rotation)
    motors = Actuators(cfg.actuators) if cfg.actuators is not None else None
    sig_rate = cfg.noise if cfg.noise_rate is None else cfg.noise_rate
    tau_f = (0.05 if cfg.noise > 0 else 0.0) if cfg.filter_tau is None else cfg.filter_tau
    sense = Perception(model, n_sub * engine.h, q0, cfg.seed, cfg.sensors, cfg.estimator,
                       (cfg.noise, sig_rate, cfg.noise_angle), tau_f)
    ctrl.ground_from_stance = sense.mode == "estimated"
    truth_seen = sense.mode == "ideal" and model is robot
    t_max = gait.T_start + cfg.steps * (gait.T_S + gait.T_D) * cfg.timeout_per_step
    log: dict[str, list] = {k: [] for k in ("t", "q", "v", "tau", "force", "feet", "com",
                                             "swing_ref", "foothold", "com_ref", "phase",
                                             "contact", "qp_force", "paper_foothold",
                                             "paper_duration")}
    qp_ms, fails = [], 0
    tick_ms: list[float] = []   # the controller's whole tick: model terms, plan, tasks, QP
    terms_ms: list[float] = []  # its model terms alone (the measurement)
    fell, reason, t_fall = False, "", None
    h0 = st.q[2] - ground
    anchor: dict[str, np.ndarray | None] = {leg: None for leg in LEGS}
    slip_max = 0.0
    sep_min = np.inf
    t_end_walk = None
    while st.t < t_max:
        try:
            t_tick = time.perf_counter()
            me, contact = sense(st, ctrl)
            terms_ms.append(1e3 * (time.perf_counter() - t_tick))
            info = ctrl(st.t, me, contact)
            tick_ms.append(1e3 * (time.perf_counter() - t_tick))
            # the truth, for the metrics (the controller's own view when that is the truth)
            me_true: Measured = me if truth_seen else robot.measure(st.q, st.v)
        except CoopError as err:        # e.g. a leg stretched beyond its 5R closure
            fell, t_fall, reason = True, st.t, f"controller: {err}"
            break
        qp_ms.append(info.sol.solve_ms)
        if not info.sol.ok:
            fails += 1
        tau = ctrl.tau
        # logging and metrics on the true state
        feet = {leg: me_true.foot(leg).p for leg in LEGS}
        psi = ctrl.heading(st.t)
        H = np.array([[np.cos(psi), np.sin(psi)], [-np.sin(psi), np.cos(psi)]])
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
        height, tilt = st.q[2] - ground, tilt_deg(me_true.R, robot.base_rotation)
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
        if motors is not None:
            if cfg.friction_compensation > 0:  # the controller's identified friction model
                tau = np.clip(tau - cfg.friction_compensation * joint_friction(
                    me.v_a[6:], motors.p), -robot.torque_limit, robot.torque_limit)
            tau = motors(tau, robot.joint_state(st.q, st.v)[1])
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
    res = _result(engine, cfg, ctrl, log, qp_ms, fails, fell, reason, t_fall, slip_max,
                  sep_min, robot.name, robot.torque_limit)
    res.control_tick_ms, res.control_terms_ms = _stats(tick_ms), _stats(terms_ms)
    res.sensors, res.estimator = sense.mode, sense.errors()
    for k, val in sense.log.items():
        if sense.est is not None and k != "t":
            res.arrays[f"est_{k}"] = np.asarray(val)
    return res


def _stats(ms: list[float]) -> dict[str, float]:
    """Median, p99, max [ms] and count of a list of durations."""
    a = np.asarray(ms, dtype=float)
    if not a.size:
        return {"median": float("nan"), "p99": float("nan"), "max": float("nan"), "count": 0}
    return {"median": float(np.median(a)), "p99": float(np.percentile(a, 99)),
            "max": float(a.max()), "count": int(a.size)}


def _cycle_velocity_rms(t, com, q, td, u) -> float:
    """RMS [m/s] over gait cycles (two steps: the sway cancels) of the CoM velocity error
    against the command u (forward, left) in the heading frame at each cycle's start."""
    idx = [int(np.searchsorted(t, x)) for x in td]
    errs = []
    for i, j in zip(idx[:-2:2], idx[2::2], strict=False):
        if j >= len(t) or t[j] <= t[i]:
            continue
        R = pin.Quaternion(q[i][6], q[i][3], q[i][4], q[i][5]).toRotationMatrix()
        c, s_ = np.cos(yaw_of(R)), np.sin(yaw_of(R))
        d = (com[j, :2] - com[i, :2]) / (t[j] - t[i])
        errs.append(np.array([c * d[0] + s_ * d[1], -s_ * d[0] + c * d[1]]) - u)
    return float(np.sqrt(np.mean(np.sum(np.square(errs), axis=1)))) if errs else float("nan")


def _result(engine, cfg, ctrl, log, qp_ms, fails, fell, reason, t_fall, slip_max, sep_min,
            robot_name, torque_limit):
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
    gait = cfg.gait
    W = float(gait.yaw_rate)
    yaw_all = np.unwrap([yaw_of(pin.Quaternion(x[6], x[3], x[4], x[5]).toRotationMatrix())
                         for x in q]) if t.size else np.zeros(1)
    yaws = yaw_all[ia:ib + 1] if ib > ia else np.zeros(1)
    psi = ctrl.yaw0 + W * np.maximum(t[ia:ib + 1] - ctrl.t_walk, 0.0) if ib > ia else \
        np.full(1, ctrl.yaw0)
    heading = float(np.degrees(np.max(np.abs(np.angle(np.exp(1j * (yaws - psi)))))))
    v_head, yaw_rate = [0.0, 0.0], 0.0
    if ib > ia:  # CoM displacement in the measured heading frame, and the mean yaw rate
        dp = np.diff(com[ia:ib + 1, :2], axis=0)
        c, s_ = np.cos(yaws[:-1]), np.sin(yaws[:-1])
        fwd = c * dp[:, 0] + s_ * dp[:, 1]
        left = -s_ * dp[:, 0] + c * dp[:, 1]
        v_head = [float(fwd.sum() / (t[ib] - t[ia])), float(left.sum() / (t[ib] - t[ia]))]
        yaw_rate = float((yaws[-1] - yaws[0]) / (t[ib] - t[ia]))
    i0 = int(np.searchsorted(t, ctrl.t_walk))
    ref_end = reference_path(com[i0, :2], ctrl.yaw0, np.array([gait.u_ref[0], -gait.u_ref[2]]),
                             W, float(t[-1] - t[i0]))
    psi_end = ctrl.yaw0 + W * float(t[-1] - t[i0])
    lateral = float(np.array([-np.sin(psi_end), np.cos(psi_end)]) @ (com[-1, :2] - ref_end))
    u_ref = np.asarray(cfg.gait.u_ref, dtype=float)
    ms = np.asarray(qp_ms)
    rms = _cycle_velocity_rms(t, com, q, [x for x in td if t_a <= x <= t_b],
                              np.array([u_ref[0], -u_ref[2]]))
    return ClosedLoopResult(
        engine=str(engine.name), u_ref=tuple(float(x) for x in u_ref),
        steps_completed=int(ctrl.ps.steps), fell=bool(fell), fall_reason=reason,
        fall_time=t_fall, simulated_mean_velocity_world=v_fi,
        heading_drift_deg=heading, lateral_drift_m=abs(lateral),
        max_foot_slip_m=float(slip_max),
        min_foot_separation_m=float(sep_min) if np.isfinite(sep_min) else float("nan"),
        max_torque_nm=float(np.abs(arr["tau"]).max()) if arr["tau"].size else 0.0,
        qp_failures=int(fails), planner_slack_max=float(getattr(ctrl, "slack_max", 0.0)),
        control_qp_ms=_stats(list(ms)),
        duration_s=float(t[-1]),
        velocity_error_m_s=float(np.linalg.norm(np.asarray(v_fi) - u_ref)),
        velocity_error_rms=rms,
        robot=robot_name, yaw_rate_ref=W, simulated_mean_velocity_heading=v_head,
        simulated_mean_yaw_rate=yaw_rate, torque_limit_nm=[float(x) for x in torque_limit],
        arrays=arr)


__all__ = ["ClosedLoopConfig", "ClosedLoopResult", "walk_closed_loop", "standing_state"]
