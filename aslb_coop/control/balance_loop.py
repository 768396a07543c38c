"""Balance in closed loop: the cooperative whole-body QP keeps a robot standing on all its
contacts in an :class:`~aslb_coop.engines.Engine`.

``balance(config, engine, robot) -> BalanceResult``. The robot starts at the engines'
standing state (:func:`~aslb_coop.engines.standing.standing_state`); every control tick
(``rate`` [Hz]) measures the true state, builds the tasks of
:meth:`~aslb_coop.control.balance_robot.BalanceRobot.tasks` to the pose's references
(:mod:`.balance_pose`), solves the QP with every contact in stance (torque limits from the
profile / URDF, friction pyramid or sole wrench cone, no base assist) and holds its torques.
Pushes are world forces at the base origin. Fall: a non-contact link lower than
``link_tol`` above the ground (:class:`~aslb_coop.control.link_clearance.LinkClearance`), the
base below ``fall_height_ratio`` of its start height, or a tilt over ``fall_tilt_deg``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from aslb_coop.control.balance_metrics import BalanceLog, BalanceResult, summarise
from aslb_coop.control.balance_pose import PoseSpec, pose_reference
from aslb_coop.control.balance_robot import BalanceGains, BalanceRobot
from aslb_coop.control.closed_loop_walk import tilt_deg
from aslb_coop.control.link_clearance import LinkClearance
from aslb_coop.control.push import Push, push_force
from aslb_coop.engines.standing import standing_state
from aslb_coop.errors import CoopError, InputError
from aslb_coop.robots.loading import load_robot
from aslb_coop.wbc.qp import CooperativeWbc, WbcSettings


@dataclass
class BalanceConfig:
    """duration [s]; rate [Hz] control rate; pushes; pose; gains; fall bounds (base height
    ratio [-], tilt [deg], link clearance [m]); recovery: the CoM back within ``recover_tol``
    [m] of its target within ``recover_time`` [s] of a push's end."""

    duration: float = 10.0
    rate: float = 500.0
    pushes: tuple[Push, ...] = ()
    pose: PoseSpec = field(default_factory=PoseSpec)
    gains: BalanceGains = field(default_factory=BalanceGains)
    fall_height_ratio: float = 0.6
    fall_tilt_deg: float = 45.0
    link_tol: float = 0.0
    recover_tol: float = 0.01
    recover_time: float = 2.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.duration) and self.duration > 0):
            raise InputError(f"balance: --duration must be > 0 s, got {self.duration}")
        if not (np.isfinite(self.rate) and self.rate >= 50.0):
            raise InputError(f"balance: the control rate must be >= 50 Hz, got {self.rate}")


def fall_check(robot: BalanceRobot, links: LinkClearance, q: np.ndarray, ground: float,
               h0: float, cfg: BalanceConfig) -> str:
    """The reason of a fall at q ('' when standing)."""
    z, name = links.lowest(q)
    if z - ground < cfg.link_tol:
        return f"link '{name}' on the ground ({1e3 * (z - ground):.1f} mm)"
    height = float(q[2] - ground)
    if height < cfg.fall_height_ratio * h0:
        return f"base height {height:.3f} m below {cfg.fall_height_ratio:.0%} of {h0:.3f} m"
    R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    base0 = np.asarray(robot.engine_robot.q_standing, dtype=float)
    R0 = pin.Quaternion(base0[6], base0[3], base0[4], base0[5]).toRotationMatrix()
    tilt = tilt_deg(R, R0)
    if tilt > cfg.fall_tilt_deg:
        return f"tilt {tilt:.1f} deg over {cfg.fall_tilt_deg:g} deg"
    return ""


def link_clearance(robot: BalanceRobot) -> LinkClearance:
    """The fall check's links: every collision object but those of the contacts' links."""
    m = robot.model
    skip = {int(m.frames[m.getFrameId(c.frame)].parentJoint) for c in robot.profile.contacts}
    return LinkClearance(m, load_robot(robot.profile.robot).path, skip)


def balance(config: BalanceConfig, engine, robot: BalanceRobot,
            progress: Callable[[float], None] | None = None) -> BalanceResult:
    """Balance ``robot`` in ``engine`` for ``config.duration`` (see the module docstring);
    ``progress`` (optional) is called every control tick with the time [s]."""
    cfg = config
    ground = float(getattr(engine, "ground_z", 0.0))
    q0, v0 = standing_state(robot.profile, engine)
    engine.reset(q0, v0)
    st = engine.state()
    n_sub = max(1, int(round(1.0 / (cfg.rate * engine.h))))
    weight = robot.mass * 9.81
    qp = CooperativeWbc(robot.layout, WbcSettings(
        mu=float(getattr(engine, "mu", 0.7)), tau_max=robot.torque_limit,
        f_max=2.0 * weight))
    stance = {c.name: True for c in robot.contacts}
    links = link_clearance(robot)
    robot.measure(q0, v0)
    com0, _ = robot.com()
    R0, _ = robot.chest_pose()
    h0 = float(q0[2] - ground)
    log = BalanceLog.start(robot, q0)
    reason, t_fall = "", None
    tau = np.zeros(robot.engine_robot.nu)
    while st.t < cfg.duration - 1e-9:
        if progress is not None:
            progress(st.t)
        t0 = time.perf_counter()
        try:
            terms = robot.measure(st.q, st.v)
            ref = pose_reference(cfg.pose, st.t, com0, R0, q0, robot.model)
            sol = qp.solve(terms, stance, robot.tasks(st.q, st.v, ref, cfg.gains))
        except CoopError as err:
            reason, t_fall = f"controller: {err}", st.t
            break
        tick_ms = 1e3 * (time.perf_counter() - t0)
        if sol.ok:
            tau = sol.tau
        log.add(st, robot, ref, tau, sol, tick_ms, engine)
        reason = fall_check(robot, links, st.q, ground, h0, cfg)
        if reason:
            t_fall = st.t
            break
        engine.set_external_force(push_force(cfg.pushes, st.t))
        try:
            engine.step(tau, n_sub)
        except CoopError as err:
            reason, t_fall = f"engine: {err}", st.t
            break
        st = engine.state()
    return summarise(log, cfg, robot, engine, reason, t_fall)


__all__ = ["BalanceConfig", "balance", "fall_check", "link_clearance"]
