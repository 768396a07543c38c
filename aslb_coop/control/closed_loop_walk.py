"""The closed-loop walk: the online controller drives an :class:`~aslb_coop.engines.Engine`.

``walk_closed_loop(config, engine, robot) -> ClosedLoopResult`` for any biped with a
:class:`~aslb_coop.control.walk_robot.WalkRobot` hook (default: the ASLB). The robot starts
standing (the hook's start), the controller runs at ``rate`` [Hz] on what it perceives
(:mod:`.perception`: the engine's state, optionally noisy, or its sensors through the base
estimator) with its own model (optionally wrong, :mod:`.model_error`); its torques reach the
engine through the actuators (optionally late and with friction,
:mod:`aslb_coop.engines.actuators`); pushes are applied through
``engine.set_external_force``. The metrics (:mod:`.walk_result`) are measured on the
engine's own (true) state. The ground may be a terrain (the engine's ``terrain``,
:mod:`aslb_coop.engines.terrain`) that the controller is not told: it keeps estimating the
ground from its stance foot. Fall: a link other than a foot on the ground (the engine robot's
collision objects or link frames, :func:`~aslb_coop.control.link_clearance.
engine_link_clearance`, against the terrain), the base lower than ``fall_height_ratio`` of its
start height above the ground under it, or tilted over ``fall_tilt_deg``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from aslb_coop.control.base_estimator import EstimatorConfig
from aslb_coop.control.gait import GaitConfig
from aslb_coop.control.link_clearance import LinkClearance, engine_link_clearance
from aslb_coop.control.measure import Measured
from aslb_coop.control.model_error import ModelError
from aslb_coop.control.perception import Perception
from aslb_coop.control.push import Push, push_force
from aslb_coop.control.sensors import SensorParams
from aslb_coop.control.walk_result import ClosedLoopResult, duration_stats, walk_result
from aslb_coop.control.walk_robot import AslbWalkRobot, WalkRobot
from aslb_coop.control.walker import WalkingController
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
    fall bounds: base height (above the ground under it) below fall_height_ratio x start,
    tilt above fall_tilt_deg, a non-foot link less than link_tol [m] above the ground."""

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
    link_tol: float = 0.0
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


def standing_state(engine, gait: GaitConfig) -> tuple[np.ndarray, np.ndarray]:
    """The ASLB's standing start on ``engine``'s ground (:class:`AslbWalkRobot`)."""
    return AslbWalkRobot(float(getattr(engine, "ground_z", 0.0))).standing_state(engine, gait)


def tilt_deg(R: np.ndarray, base_rotation: np.ndarray) -> float:
    """Angle [deg] between the base's nominal up axis and the world's z."""
    up = base_rotation.T @ np.array([0.0, 0.0, 1.0])
    return float(np.degrees(np.arccos(np.clip((R @ up)[2], -1.0, 1.0))))


def ground_height(engine, x: float, y: float) -> float:
    """Height [m] of ``engine``'s ground (its ``ground_z`` plus its terrain) at (x, y)."""
    ground = float(getattr(engine, "ground_z", 0.0))
    terrain = getattr(engine, "terrain", None)
    return ground if terrain is None else ground + float(terrain.height(x, y))


def walk_links(engine) -> LinkClearance | None:
    """The non-foot links of ``engine``'s robot (None: an engine without an engine robot)."""
    er = getattr(engine, "robot", None)
    return engine_link_clearance(er) if er is not None and hasattr(er, "sim_model") else None


def fall_reason(cfg: ClosedLoopConfig, engine, links: LinkClearance | None, q: np.ndarray,
                h0: float, tilt: float) -> str:
    """Why the robot at q has fallen ('' when it has not): a non-foot link on the ground,
    the base too low above the ground under it (start height ``h0`` [m]) or tilted [deg]."""
    if links is not None:
        gap, name = links.clearance(q, float(getattr(engine, "ground_z", 0.0)),
                                    getattr(engine, "terrain", None))
        if gap < cfg.link_tol:
            return f"link '{name}' on the ground ({1e3 * gap:.1f} mm)"
    height = float(q[2] - ground_height(engine, q[0], q[1]))
    if height < cfg.fall_height_ratio * h0 or tilt > cfg.fall_tilt_deg:
        return f"base height {height:.3f} m (start {h0:.3f} m), tilt {tilt:.1f} deg"
    return ""


def walk_closed_loop(config: ClosedLoopConfig, engine, robot: WalkRobot | None = None,
                     progress: Callable[[int, float], None] | None = None) -> ClosedLoopResult:
    """Walk ``config.steps`` steps in ``engine`` under the online controller; ``progress``
    (optional) is called every control tick with the steps made and the time [s]."""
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
    # an estimated state, or a terrain it is not told: the ground from the stance foot
    ctrl.ground_from_stance = sense.mode == "estimated" or \
        getattr(engine, "terrain", None) is not None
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
    h0 = st.q[2] - ground_height(engine, st.q[0], st.q[1])
    links = walk_links(engine)
    anchor: dict[str, np.ndarray | None] = {leg: None for leg in LEGS}
    slip_max = 0.0
    sep_min = np.inf
    t_end_walk = None
    while st.t < t_max:
        if progress is not None:
            progress(ctrl.ps.steps, st.t)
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
        reason = fall_reason(cfg, engine, links, st.q, h0, tilt_deg(me_true.R,
                                                                     robot.base_rotation))
        if reason:
            fell, t_fall = True, st.t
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
    res = walk_result(engine, cfg, ctrl, log, qp_ms, fails, fell, reason, t_fall, slip_max,
                  sep_min, robot.name, robot.torque_limit)
    res.control_tick_ms, res.control_terms_ms = duration_stats(tick_ms), duration_stats(terms_ms)
    res.sensors, res.estimator = sense.mode, sense.errors()
    terrain = getattr(engine, "terrain", None)
    res.terrain = "flat" if terrain is None else terrain.spec()
    for k, val in sense.log.items():
        if sense.est is not None and k != "t":
            res.arrays[f"est_{k}"] = np.asarray(val)
    return res


__all__ = ["ClosedLoopConfig", "ClosedLoopResult", "fall_reason", "ground_height",
           "standing_state", "walk_closed_loop", "walk_links"]
