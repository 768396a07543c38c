"""The online walking controller: a gait state machine, the step planner and the whole-body QP.

Every control tick it reads the measured state, (re)plans the current step from it (H-LIP
foothold, :mod:`.hlip`; swing curve, :mod:`.swing`; timing: T_S, early touchdown ends the
swing, a late one extends it), builds the weighted tasks and solves the cooperative QP
(:mod:`aslb_coop.wbc.qp`, on the robot's agents). Phases: an initial double support that
moves the CoM over the first stance foot, then single supports separated by short double
supports (the trailing foot's normal force is ramped to zero before it lifts; the attitude
yaw row weighs more there: two point feet are what lets a biped without a yaw joint turn its
body). Frames: world z up; heading frame H = Rz(psi) (x forward, y left), the commanded
heading psi(t) = yaw_0 + W (t - t_walk) turning at the gait's yaw rate W [rad/s]; the
reference CoM path is the integral of the heading-frame velocity command along psi(t).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from aslb_coop.control.gait import GaitConfig
from aslb_coop.control.hlip import Hlip
from aslb_coop.control.impact import landing_inertia, normal_impulse_velocity
from aslb_coop.control.measure import Measured
from aslb_coop.control.paper_planner import PaperPlanner, StepReference
from aslb_coop.control.swing import min_jerk, swing_reference
from aslb_coop.simulate.model import SimModel
from aslb_coop.wbc.layout import WbcLayout
from aslb_coop.wbc.qp import CooperativeWbc, Task, WbcSettings, WbcSolution

OTHER = {"right": "left", "left": "right"}


def yaw_of(R: np.ndarray) -> float:
    """Heading [rad] of the body x axis in the world x-y plane."""
    return float(np.arctan2(R[1, 0], R[0, 0]))


def rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def reference_path(p0: np.ndarray, yaw0: float, u: np.ndarray, yaw_rate: float,
                   s: float) -> np.ndarray:
    """p0 [m] plus the integral over s [s] of the heading-frame velocity u (forward, left)
    [m/s] along the heading yaw0 + yaw_rate tau [rad]: the commanded CoM path (x, y)."""
    p1 = yaw0 + yaw_rate * s
    if abs(yaw_rate * s) < 1e-9:
        integral = s * rz(yaw0)[:2, :2]
    else:
        dsn, dcs = np.sin(p1) - np.sin(yaw0), np.cos(p1) - np.cos(yaw0)
        integral = np.array([[dsn, dcs], [-dcs, dsn]]) / yaw_rate
    return np.asarray(p0, dtype=float)[:2] + integral @ np.asarray(u, dtype=float)


@dataclass
class PhaseState:
    """Where the gait is: phase 'start' | 'ds' | 'ss', its start time [s] and duration [s],
    the swing leg (or the next one in double support), lift-off point and foothold [m]."""

    phase: str = "start"
    t0: float = 0.0
    T: float = 0.0
    swing: str = "left"
    p0: np.ndarray = field(default_factory=lambda: np.zeros(3))
    foothold: np.ndarray = field(default_factory=lambda: np.zeros(3))
    steps: int = 0
    touchdowns: list[float] = field(default_factory=list)


@dataclass
class TickInfo:
    """Diagnostics of one tick: the QP solution, stance flags, swing reference and plan."""

    sol: WbcSolution
    stance: dict[str, bool]
    phase: str
    swing_ref: np.ndarray
    foothold: np.ndarray
    com_ref: np.ndarray


class WalkingController:
    """tau = controller(t, measured, contact) with the gait of ``cfg`` on the robot whose
    whole-body QP has ``layout`` (contacts 'right' and 'left'); ``base_rotation``: the base
    frame's nominal orientation (world <- base) at zero heading."""

    def __init__(self, cfg: GaitConfig, ground_z: float, settings: WbcSettings | None = None,
                 sim: SimModel | None = None, dt: float = 0.002, *, layout: WbcLayout,
                 base_rotation: np.ndarray | None = None):
        self.cfg = cfg
        self.dt = float(dt)                  # control period [s]
        self._t = 0.0
        self.sim = sim                       # tree model for the impact-aware touchdown
        self.ground_z = ground_z
        self.layout = layout
        self.qp = CooperativeWbc(layout, settings)
        self.base_rotation = np.eye(3) if base_rotation is None else np.asarray(base_rotation)
        self.leg_agent = {c.name: k for c, k in zip(layout.contacts, layout.contact_agent,
                                                     strict=True)}
        self.ps = PhaseState(swing=cfg.first_swing)
        self.yaw0 = 0.0
        self.com0 = np.zeros(3)
        self.t_walk = 0.0
        self.hlip: Hlip | None = None
        self.hlip_lat: Hlip | None = None
        self.tau = np.zeros(layout.n_tau)
        self.stance_feet: dict[str, np.ndarray] = {}
        self.start_com = np.zeros(3)
        self.v_bias = np.zeros(2)
        self.prediction: tuple = (0.0, np.zeros(2), np.zeros(2))
        self.td_log: list[tuple[float, np.ndarray]] = []
        self.paper: PaperPlanner | None = None
        self.reference: StepReference | None = None
        self.slack_max = 0.0
        self.foothold_rate = np.zeros(2)     # horizontal foothold velocity [m/s] (retargeting)
        self.lateral_clamp = 0.0             # lateral step cut by the no-crossing bound [m]
        # ground height from the stance foot (estimated states: the base height drifts)
        self.ground_from_stance = False

    # ------------------------------------------------------------------ references
    def heading(self, t: float | None = None) -> float:
        """Commanded heading psi(t) [rad] (yaw_0 until the walk starts)."""
        t = self._t if t is None else t
        if self.ps.phase == "start":
            return self.yaw0
        return self.yaw0 + self.cfg.yaw_rate * max(t - self.t_walk, 0.0)

    def velocity_world(self, t: float | None = None) -> np.ndarray:
        """u_ref in the heading frame as world-horizontal (x forward, y left) [m/s]."""
        ux, _, uz = self.cfg.u_ref
        return (rz(self.heading(t)) @ np.array([ux, -uz, 0.0]))[:2]

    def path_ref(self, t: float) -> np.ndarray:
        """Reference CoM position (world x, y) [m] at time t."""
        ux, _, uz = self.cfg.u_ref
        return reference_path(self.com0[:2], self.yaw0, np.array([ux, -uz]),
                              self.cfg.yaw_rate, max(t - self.t_walk, 0.0))

    def R_ref(self) -> np.ndarray:
        return rz(self.heading()) @ self.base_rotation

    def begin(self, me: Measured) -> None:
        """Latch the initial heading, CoM and feet; the LIP height from the measured CoM."""
        self.yaw0 = yaw_of(me.R)
        self.com0 = me.com.copy()
        self.start_com = me.com.copy()
        # the short double support unloads the trailing foot: the CoM then already pivots
        # about the new stance foot, so the step-to-step model is the LIP over T_S + T_D
        z0 = float(me.com[2] - self.ground_z)
        self.hlip = Hlip(z0, self.cfg.T_S + self.cfg.T_D, 0.0, self.cfg.poles)
        self.hlip_lat = Hlip(z0, self.cfg.T_S + self.cfg.T_D, 0.0,
                             self.cfg.lateral_poles or self.cfg.poles)
        self.stance_feet = {leg: me.foot(leg).p.copy() for leg in OTHER}
        self.ps = PhaseState("start", 0.0, self.cfg.T_start, self.cfg.first_swing)

    # ------------------------------------------------------------------ planner
    def plan_foothold(self, t: float, me: Measured) -> np.ndarray:
        """H-LIP foothold (world) of the current swing from the measured CoM state."""
        cfg, ps, hl, hl_lat = self.cfg, self.ps, self.hlip, self.hlip_lat
        assert hl is not None and hl_lat is not None
        stance = OTHER[ps.swing]
        ps_xy = self.stance_feet[stance][:2]
        t_left0 = max(ps.T - (t - ps.t0), 0.0)
        H = rz(self.heading(t + t_left0))[:2, :2]
        r = H.T @ (me.com[:2] - ps_xy)
        vc = H.T @ me.vcom[:2]
        if cfg.momentum_state and me.k_com is not None and me.mass > 0:
            vc = self._momentum_velocity(me, self.stance_feet[stance], H)
        t_left = max(ps.T - (t - ps.t0), 0.0) + (cfg.T_D if ps.phase == "start" else 0.0)
        xs = hl.predict(np.array([r[0], vc[0]]), t_left)
        ys = hl.predict(np.array([r[1], vc[1]]), t_left)
        self.prediction = (t + t_left, xs, ys)
        v_ref = H.T @ self.velocity_world(t + t_left0) + self.v_bias
        path = H.T @ (me.com[:2] - self.path_ref(t))
        vy_d = v_ref[1] - cfg.lateral_gain * path[1]
        x_star, u_star = hl.orbit1(float(v_ref[0]))
        ux = hl.step(xs, x_star, u_star)
        side = 1 if ps.swing == "left" else -1
        xo, uo = hl_lat.orbit2(vy_d, cfg.width)[side]
        orbit = hl_lat.orbit2(vy_d, cfg.width)
        uy = hl_lat.step(ys, xo, uo)
        if cfg.lateral_lookahead:
            uy = self._widen_for_clamped_next(ys, uy, side, orbit)
        wanted = uy
        uy = max(uy, cfg.min_width) if side > 0 else min(uy, -cfg.min_width)
        self.lateral_clamp = abs(uy - wanted)  # the feet may not cross: how much was cut [m]
        uy = float(np.clip(uy, -0.30, 0.30))
        # kinematic reach of the foothold relative to the predicted CoM at touchdown
        com_td = np.array([xs[0], ys[0]])
        step = np.array([ux, uy])
        rel = step - com_td
        rel[0] = np.clip(rel[0], -cfg.max_reach, cfg.max_reach)
        step[0] = com_td[0] + rel[0]
        out = np.empty(3)
        out[:2] = ps_xy + H @ step
        out[2] = self.ground_z
        return out

    @staticmethod
    def _momentum_velocity(me: Measured, p_stance: np.ndarray, H: np.ndarray) -> np.ndarray:
        """The LIP velocity equivalent of the angular momentum about the stance contact,
        ``L = k_G + m (c - p) x v_c`` (ALIP state): (L_y, -L_x) / (m z) in the heading frame
        H [m/s]; it counts the legs' own momentum, which the CoM velocity alone misses."""
        r = me.com - p_stance
        assert me.k_com is not None
        L = me.k_com + me.mass * np.cross(r, me.vcom)
        Lh = H.T @ L[:2]
        return np.array([Lh[1], -Lh[0]]) / (me.mass * max(float(r[2]), 1e-3))

    def _widen_for_clamped_next(self, ys: np.ndarray, uy: float, side: int,
                                orbit: dict) -> float:
        """Lateral step uy [m] widened (never narrowed) when the next step, by the other leg,
        would hit the minimum width (the feet may not cross): this step is then chosen so that
        the state after both, the next one clamped, is nearest (position, velocity / lam) to
        the orbit; H-LIP step-to-step map x+ = A x + B u."""
        hl, mw = self.hlip_lat, self.cfg.min_width
        assert hl is not None
        A, B = hl.A, hl.B
        x1 = A @ ys + B * uy
        xo1, uo1 = orbit[-side]
        u1 = hl.step(x1, xo1, uo1)
        u1c = max(u1, mw) if -side > 0 else min(u1, -mw)
        if u1c == u1:
            return uy
        W = np.diag([1.0, 1.0 / hl.lam])
        g = W @ (A @ B)
        r = W @ (orbit[side][0] - A @ A @ ys - B * u1c)
        u_ls = float(g @ r / (g @ g))
        return max(uy, u_ls) if side > 0 else min(uy, u_ls)

    # ------------------------------------------------------------------ state machine
    def advance_phase(self, t: float, me: Measured, contact: dict[str, bool]) -> None:
        ps, cfg = self.ps, self.cfg
        self._t = t
        el = t - ps.t0
        if ps.phase in ("start", "ds") and (el >= ps.T or self._trailing_slides(me)):
            stance = OTHER[ps.swing]
            self.stance_feet[stance] = me.foot(stance).p.copy()
            if ps.phase == "start":
                self.t_walk = t
                self.com0 = me.com.copy()
            ps.phase, ps.t0, ps.T = "ss", t, cfg.T_S
            ps.p0 = me.foot(ps.swing).p.copy()
            ps.foothold = self.plan_foothold(t, me)
            self.foothold_rate = np.zeros(2)
            self._paper_plan(me, stance)
        elif ps.phase == "ss":
            if (contact.get(ps.swing, False) or self._touchdown_imminent(me)) and \
                    el > 0.5 * ps.T:
                ps.steps += 1
                ps.touchdowns.append(t)
                self._integrate_speed(t, me)
                self.stance_feet[ps.swing] = me.foot(ps.swing).p.copy()
                ps.phase, ps.t0, ps.T = "ds", t, cfg.T_D
                ps.swing = OTHER[ps.swing]
            elif el <= cfg.retarget_until * ps.T:
                new = self.plan_foothold(t, me)
                self._foothold_moved(new[:2] - ps.foothold[:2])
                ps.foothold = new
                self._adapt_timing(el)
            else:
                self.foothold_rate = np.zeros(2)

    def _adapt_timing(self, el: float) -> None:
        """Step timing adaptation: when the lateral step the H-LIP asks for would cross the
        feet (cut by more than ``cfg.timing_clamp`` [m]), land this swing early, at
        ``cfg.min_swing_ratio`` of T_S at the soonest: the next step, by the other leg, can
        then go where this one could not, one divergence period sooner."""
        cfg, ps = self.cfg, self.ps
        if cfg.timing_clamp <= 0.0 or self.lateral_clamp <= cfg.timing_clamp:
            return
        ps.T = max(min(ps.T, el + cfg.timing_remaining), cfg.min_swing_ratio * cfg.T_S)

    def _foothold_moved(self, d: np.ndarray) -> None:
        """Low-passed rate of the retargeted foothold [m/s] (time constant
        ``cfg.foothold_rate_tau`` [s]): the swing velocity reference carries it, so the swing
        foot follows a foothold that moves instead of lagging it by kd / kp times its speed."""
        if self.cfg.foothold_rate_tau < 0.0:
            return
        a = self.dt / (self.dt + self.cfg.foothold_rate_tau)
        self.foothold_rate = (1.0 - a) * self.foothold_rate + a * d / self.dt

    def _trailing_slides(self, me: Measured) -> bool:
        """In double support, the foot about to lift slides (horizontal speed above
        ``cfg.slip_lift`` [m/s]): lift it now rather than drag it through the phase (not
        while turning: the unloading foot then carries the yaw couple to the end)."""
        if self.ps.phase != "ds" or self.cfg.slip_lift <= 0.0 or self.cfg.yaw_rate != 0.0:
            return False  # turning: the double support is where the yaw is made, keep it all
        return float(np.hypot(*me.foot(self.ps.swing).vel[:2])) > self.cfg.slip_lift

    def _touchdown_imminent(self, me: Measured) -> bool:
        """Late in the swing (from ``predict_from`` of it), the swing foot, descending, reaches
        the ground before the next tick: switch to
        double support now, so that the torques acting at the contact are the ones that
        hold both feet inside the friction pyramid (not the swing's)."""
        ps = self.ps
        if self.cfg.predict_touchdown <= 0.0 or self._t - ps.t0 < self.cfg.predict_from * ps.T:
            return False
        leg = self.ps.swing
        vz = float(me.foot(leg).vel[2])
        gap = float(me.foot(leg).p[2] - self.ground_z)
        return vz < -0.02 and gap < -vz * self.cfg.predict_touchdown * self.dt

    def _paper_plan(self, me: Measured, stance: str) -> None:
        """The paper's contact and swing QPs from the measured state (soft bounds)."""
        if self.paper is None:
            com_b = me.R.T @ (me.com - me.p_base)
            self.paper = PaperPlanner(self.cfg.T_S + self.cfg.T_D, self.cfg.T_S,
                                      self.cfg.width, self.cfg.height, com_b, self.qp.s.mu,
                                      self.cfg.u_ref)
        ps = self.ps
        ux, _, uz = self.cfg.u_ref
        self.reference = self.paper.plan(me.R, me.p_base, me.com, me.vcom, stance,
                                         self.stance_feet[stance], ps.swing,
                                         me.foot(ps.swing).p, ps.foothold,
                                         np.array([ux, uz]))
        self.slack_max = self.paper.slack_max

    def _integrate_speed(self, t: float, me: Measured) -> None:
        """Per-step integral action on the velocity target of the placement law (clamped):
        the sagittal error of the last step, the lateral one over the last two steps (one
        period of the lateral sway), both heading frame."""
        self.td_log.append((t, me.com.copy()))
        if self.ps.steps >= 3 and len(self.td_log) >= 3:
            H = rz(self.heading(t))[:2, :2]
            v_ref = H.T @ self.velocity_world(t)
            (t1, c1), (t2, c2) = self.td_log[-2], self.td_log[-3]
            vx = (H.T @ (me.com[:2] - c1[:2]))[0] / max(t - t1, 1e-6)
            vy = (H.T @ (me.com[:2] - c2[:2]))[1] / max(t - t2, 1e-6)
            err = v_ref - np.array([vx, vy])
            err[1] *= self.cfg.lateral_speed_gain / max(self.cfg.speed_gain, 1e-12)
            self.v_bias = np.clip(self.v_bias + self.cfg.speed_gain * err, -0.15, 0.15)

    # ------------------------------------------------------------------ tasks
    def tasks(self, t: float, me: Measured, stance: dict[str, bool]):
        cfg, g, ps = self.cfg, self.cfg.gains, self.ps
        lo = self.layout
        a0 = lo.agent[0].start
        R, w, vl = me.R, me.omega_local, me.v_local
        out: list[Task] = []
        # body attitude (LOCAL angular acceleration of the body agent)
        e = pin.log3(R.T @ self.R_ref())
        J = np.zeros((3, lo.n))
        J[:, a0 + 3:a0 + 6] = np.eye(3)
        wy = g.w_yaw_ss if ps.phase == "ss" else g.w_yaw_ds
        wp = g.w_pitch_start if ps.phase == "start" else g.w_att
        w_axes = np.abs(self.base_rotation.T) @ np.array([g.w_att, wp, wy])  # roll, pitch, yaw
        w_ref = R.T @ np.array([0.0, 0.0, 0.0 if ps.phase == "start" else cfg.yaw_rate])
        out.append(Task(J, g.kp_att * e + g.kd_att * (w_ref - w), w_axes))
        # base height and, in double support, horizontal base motion (world)
        acc_bias = R @ np.cross(w, vl)
        Jl = np.zeros((3, lo.n))
        Jl[:, a0:a0 + 3] = R
        vb = me.v_base_world
        z_err = cfg.height + self.ground_z - me.p_base[2]
        out.append(Task(Jl[2:3], np.array([g.kp_height * z_err - g.kd_height * vb[2]
                                           - acc_bias[2]]), g.w_height))
        com_ref = np.r_[me.com[:2], 0.0]
        if ps.phase == "start":
            stance_leg = OTHER[ps.swing]
            target = self.stance_feet[stance_leg][:2] + cfg.start_ratio * (
                self.start_com[:2] - self.stance_feet[stance_leg][:2])
            s, ds, dds = min_jerk((t - ps.t0) / (0.8 * ps.T))
            T = 0.8 * ps.T
            p_ref = self.start_com[:2] + s * (target - self.start_com[:2])
            v_ref = ds / T * (target - self.start_com[:2])
            a_ref = dds / T**2 * (target - self.start_com[:2])
            a_des = a_ref + g.kp_ds * (p_ref - me.com[:2]) + g.kd_ds * (v_ref - me.vcom[:2])
            out.append(self._lateral_task(Jl, a_des - acc_bias[:2], g.w_ds))
            out.append(self._lateral_task(Jl, a_des - acc_bias[:2], g.w_ds_sagittal, 0))
            com_ref = np.r_[p_ref, 0.0]
        # swing foot (world)
        swing_ref = np.full(3, np.nan)
        if ps.phase == "ss":
            leg = ps.swing
            v_xy = None
            if cfg.impact_aware and self.sim is not None and me.q is not None:
                lam = landing_inertia(self.sim, me.q, leg, (OTHER[leg],),
                                      OTHER[leg] if cfg.impact_on == 'stance' else None)
                v_xy = normal_impulse_velocity(lam, cfg.touchdown_speed, cfg.landing_xy_max)
            p, v, a = swing_reference(t - ps.t0, ps.T, ps.p0, ps.foothold, self.ground_z,
                                      cfg.swing_height, cfg.touchdown_speed, cfg.swing_land,
                                      v_xy)
            v[:2] += min_jerk((t - ps.t0) / (cfg.swing_land * ps.T))[0] * self.foothold_rate
            foot = me.foot(leg)
            Js = np.zeros((3, lo.n))
            Js[:, lo.agent[self.leg_agent[leg]]] = foot.J
            rhs = (a + g.kp_swing * (p - foot.p) + g.kd_swing * (v - foot.vel) - foot.drift)
            out.append(Task(Js, rhs, g.w_swing))
            swing_ref = p
        # joint damping (posture regularisation) on both legs' active joints
        assert me.joint_rates is not None
        for leg in ("right", "left"):
            sl = lo.agent[self.leg_agent[leg]]
            Jj = np.zeros((sl.stop - sl.start - 6, lo.n))
            Jj[:, sl.start + 6:sl.stop] = np.eye(sl.stop - sl.start - 6)
            out.append(Task(Jj, -g.kd_joint * me.joint_rates[leg], g.w_joint))
        return out, swing_ref, com_ref

    def _lateral_task(self, Jl: np.ndarray, a_xy: np.ndarray, w: float, axis: int = 1) -> Task:
        """One heading-frame row (axis 1: lateral, 0: sagittal) of a horizontal
        base-acceleration task (two point feet side by side leave the sagittal CoM motion
        underactuated: it is only reached through the body pitch, with a low weight)."""
        n = rz(self.heading())[:2, axis]
        return Task((n @ Jl[0:2])[None, :], np.array([n @ a_xy]), w)

    def __call__(self, t: float, me: Measured, contact: dict[str, bool]) -> TickInfo:
        if self.hlip is None:
            self.begin(me)
        if self.ground_from_stance:  # flat ground under the (next) stance foot [m]
            self.ground_z = float(me.foot(OTHER[self.ps.swing]).p[2])
        self.advance_phase(t, me, contact)
        ps = self.ps
        stance = {leg: True for leg in ("right", "left")}
        f_max = None
        if ps.phase == "ss":
            stance[ps.swing] = False
        else:
            ramp = float(np.clip((ps.t0 + ps.T - t) / self.cfg.T_D, 0.0, 1.0))
            f_max = {ps.swing: max(self.qp.s.f_max * ramp**2, 2.0 * self.qp.s.f_min)}
        tasks, swing_ref, com_ref = self.tasks(t, me, stance)
        sol = self.qp.solve(me.terms, stance, tasks, f_max)
        if sol.ok:
            self.tau = sol.tau
        return TickInfo(sol, stance, ps.phase, swing_ref, ps.foothold.copy(), com_ref)


__all__ = ["PhaseState", "TickInfo", "WalkingController", "reference_path", "rz", "yaw_of"]
