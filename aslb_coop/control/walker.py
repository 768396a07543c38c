"""The online walking controller: a gait state machine, the step planner and the whole-body QP.

Every control tick it reads the measured state, (re)plans the current step from it (H-LIP
foothold, :mod:`.hlip`; swing curve, :mod:`.swing`; timing: T_S, early touchdown ends the
swing, a late one extends it), builds the weighted tasks and solves the cooperative QP
(:mod:`aslb_coop.wbc.qp`, on the robot's agents). Phases: an initial double support that
moves the CoM over the first stance foot, then single supports separated by short double
supports (the trailing foot's normal force is ramped to zero before it lifts; the attitude
yaw row weighs more there: two point feet are what lets a biped without a yaw joint turn its
body). The heading frame and CoM path: :mod:`.heading`; the foothold: :mod:`.foothold`; the
tasks: :mod:`.walk_tasks`; the phase events: :mod:`.gait_phase`.

The two feet it steps are virtual (:mod:`.stance_sets`): a biped's are its two contacts, a
trot's its diagonal pairs. The plan is the virtual feet's; the QP's stance flags, the force
ramp of the unloading foot and the swing tasks act on every contact of a virtual foot (each
real foothold is the virtual one plus the contact's offset in the heading frame).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aslb_coop.control.foothold import hlip_foothold, momentum_velocity
from aslb_coop.control.gait import GaitConfig
from aslb_coop.control.gait_phase import (
           PhaseState,
           adapted_swing_duration,
           foothold_rate,
           speed_bias,
           touchdown_imminent,
           trailing_slides,
)
from aslb_coop.control.heading import reference_path, rz, yaw_of
from aslb_coop.control.hlip import Hlip
from aslb_coop.control.impact import landing_inertia, normal_impulse_velocity
from aslb_coop.control.measure import Measured
from aslb_coop.control.paper_planner import PaperPlanner, StepReference
from aslb_coop.control.stance_sets import BIPED
from aslb_coop.control.swing import min_jerk, swing_reference
from aslb_coop.control.virtual_feet import virtual_solution
from aslb_coop.control.walk_tasks import (
           attitude_task,
           attitude_weights,
           base_linear_jacobian,
           com_shift_reference,
           height_task,
           horizontal_row_task,
           joint_damping_task,
           point_task,
)
from aslb_coop.simulate.model import SimModel
from aslb_coop.wbc.layout import WbcLayout
from aslb_coop.wbc.qp import CooperativeWbc, Task, WbcSettings, WbcSolution

OTHER = {"right": "left", "left": "right"}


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
        self.sets = cfg.stance or BIPED      # the contacts of each virtual foot
        self.lift_off: dict[str, np.ndarray] = {}  # lift-off point of each swing contact [m]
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
            vc = momentum_velocity(me.com, me.vcom, me.k_com, me.mass,
                                   self.stance_feet[stance], H)
        t_left = max(ps.T - (t - ps.t0), 0.0) + (cfg.T_D if ps.phase == "start" else 0.0)
        v_ref = H.T @ self.velocity_world(t + t_left0) + self.v_bias
        path = H.T @ (me.com[:2] - self.path_ref(t))
        side = 1 if ps.swing == "left" else -1
        plan = hlip_foothold(cfg, hl, hl_lat, H, ps_xy, r, vc, t_left, v_ref, path[1], side,
                             self.ground_z)
        self.prediction = (t + t_left, plan.xs, plan.ys)
        self.lateral_clamp = plan.lateral_clamp
        return plan.foothold

    # ------------------------------------------------------------------ state machine
    def advance_phase(self, t: float, me: Measured, contact: dict[str, bool]) -> None:
        ps, cfg = self.ps, self.cfg
        self._t = t
        el = t - ps.t0
        if ps.phase in ("start", "ds") and (
                el >= ps.T or trailing_slides(cfg, ps.phase, me.foot(ps.swing).vel)):
            stance = OTHER[ps.swing]
            self.stance_feet[stance] = me.foot(stance).p.copy()
            if ps.phase == "start":
                self.t_walk = t
                self.com0 = me.com.copy()
            ps.phase, ps.t0, ps.T = "ss", t, cfg.T_S
            ps.p0 = me.foot(ps.swing).p.copy()
            self.lift_off = {c: me.terms.contact(c).p.copy()
                             for c in self.sets.members[ps.swing]}
            ps.foothold = self.plan_foothold(t, me)
            self.foothold_rate = np.zeros(2)
            if cfg.paper_reference:
                self._paper_plan(me, stance)
        elif ps.phase == "ss":
            foot = me.foot(ps.swing)
            if (contact.get(ps.swing, False) or touchdown_imminent(
                    cfg, el, ps.T, foot.p, foot.vel, self.ground_z, self.dt)) and \
                    el > 0.5 * ps.T:
                ps.steps += 1
                ps.touchdowns.append(t)
                self._integrate_speed(t, me)
                self.stance_feet[ps.swing] = me.foot(ps.swing).p.copy()
                ps.phase, ps.t0, ps.T = "ds", t, cfg.T_D
                ps.swing = OTHER[ps.swing]
            elif el <= cfg.retarget_until * ps.T:
                new = self.plan_foothold(t, me)
                self.foothold_rate = foothold_rate(self.foothold_rate,
                                                   new[:2] - ps.foothold[:2], self.dt,
                                                   cfg.foothold_rate_tau)
                ps.foothold = new
                ps.T = adapted_swing_duration(cfg, ps.T, el, self.lateral_clamp)
            else:
                self.foothold_rate = np.zeros(2)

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
        """Log the touchdown; from the third step on, update the speed bias (:func:`.gait_phase.
        speed_bias`)."""
        self.td_log.append((t, me.com.copy()))
        if self.ps.steps >= 3 and len(self.td_log) >= 3:
            H = rz(self.heading(t))[:2, :2]
            self.v_bias = speed_bias(self.cfg, self.v_bias, H, H.T @ self.velocity_world(t), t,
                                     me.com[:2], self.td_log)

    # ------------------------------------------------------------------ tasks
    def tasks(self, t: float, me: Measured, stance: dict[str, bool]):
        """The weighted tasks of this tick, the swing reference [m] and the CoM reference."""
        cfg, g, ps = self.cfg, self.cfg.gains, self.ps
        lo = self.layout
        a0 = lo.agent[0].start
        R, w, vl = me.R, me.omega_local, me.v_local
        out: list[Task] = []
        # body attitude (LOCAL angular acceleration of the body agent)
        wy = g.w_yaw_ss if ps.phase == "ss" else g.w_yaw_ds
        wp = g.w_pitch_start if ps.phase == "start" else g.w_att
        w_axes = attitude_weights(self.base_rotation, g.w_att, wp, wy)
        out.append(attitude_task(lo.n, a0, R, self.R_ref(), w,
                                 0.0 if ps.phase == "start" else cfg.yaw_rate,
                                 g.kp_att, g.kd_att, w_axes))
        # base height and, in the start phase, horizontal base motion (world)
        acc_bias = R @ np.cross(w, vl)
        Jl = base_linear_jacobian(lo.n, a0, R)
        vb = me.v_base_world
        z_err = cfg.height + self.ground_z - me.p_base[2]
        out.append(height_task(Jl, z_err, vb[2], acc_bias[2], g.kp_height, g.kd_height,
                               g.w_height))
        com_ref = np.r_[me.com[:2], 0.0]
        if ps.phase == "start":
            stance_leg = OTHER[ps.swing]
            target = self.stance_feet[stance_leg][:2] + cfg.start_ratio * (
                self.start_com[:2] - self.stance_feet[stance_leg][:2])
            p_ref, v_ref, a_ref = com_shift_reference(t - ps.t0, ps.T, self.start_com[:2],
                                                      target)
            a_des = a_ref + g.kp_ds * (p_ref - me.com[:2]) + g.kd_ds * (v_ref - me.vcom[:2])
            Hr = rz(self.heading())
            out.append(horizontal_row_task(Jl, a_des - acc_bias[:2], Hr[:2, 1], g.w_ds))
            out.append(horizontal_row_task(Jl, a_des - acc_bias[:2], Hr[:2, 0],
                                           g.w_ds_sagittal))
            com_ref = np.r_[p_ref, 0.0]
        if g.w_velocity > 0 and ps.phase != "start":  # stance feet apart push the trunk
            v_des = self.velocity_world(t)
            a_des = (cfg.yaw_rate * np.array([-v_des[1], v_des[0]])  # d v_des / dt
                     + g.kd_velocity * (v_des - me.vcom[:2])
                     + g.kp_path * (self.path_ref(t) - me.com[:2]))
            Hr = rz(self.heading())
            for k in (0, 1):
                out.append(horizontal_row_task(Jl, a_des - acc_bias[:2], Hr[:2, k],
                                               g.w_velocity))
        # swing foot (world): every contact of the swinging virtual foot
        swing_ref = np.full(3, np.nan)
        if ps.phase == "ss":
            refs = []
            for leg in self.sets.members[ps.swing]:
                p, v, a = self._swing_reference(t, me, leg)
                foot = me.terms.contact(leg)
                out.append(point_task(lo.n, lo.agent[self.leg_agent[leg]], foot.J,
                                      foot.drift, foot.p, foot.vel, p, v, a, g.kp_swing,
                                      g.kd_swing, g.w_swing))
                refs.append(p)
            swing_ref = refs[0] if len(refs) == 1 else np.mean(refs, axis=0)
        # joint damping (posture regularisation) on every leg's active joints
        assert me.joint_rates is not None
        for leg in self.leg_agent:
            out.append(joint_damping_task(lo.n, lo.agent[self.leg_agent[leg]],
                                          me.joint_rates[leg], g.kd_joint, g.w_joint))
        return out, swing_ref, com_ref

    def _swing_reference(self, t: float, me: Measured, leg: str):
        """The swing contact ``leg``'s (p, v, a) reference (world) at t [s]: the swing curve
        from its lift-off point to the foothold plus its offset (impact-aware touchdown
        velocity if configured) plus the retargeted foothold's rate."""
        cfg, ps = self.cfg, self.ps
        pf = ps.foothold
        if leg in self.sets.offsets:  # heading frame at touchdown -> world
            pf = pf + rz(self.heading(ps.t0 + ps.T)) @ np.r_[self.sets.offset(leg), 0.0]
        v_xy = None
        if cfg.impact_aware and self.sim is not None and me.q is not None:
            lam = landing_inertia(self.sim, me.q, leg, (OTHER[leg],),
                                  OTHER[leg] if cfg.impact_on == 'stance' else None)
            v_xy = normal_impulse_velocity(lam, cfg.touchdown_speed, cfg.landing_xy_max)
        p, v, a = swing_reference(t - ps.t0, ps.T, self.lift_off.get(leg, ps.p0), pf,
                                  self.ground_z,
                                  cfg.swing_height, cfg.touchdown_speed, cfg.swing_land, v_xy)
        v[:2] += min_jerk((t - ps.t0) / (cfg.swing_land * ps.T))[0] * self.foothold_rate
        return p, v, a

    def __call__(self, t: float, me: Measured, contact: dict[str, bool]) -> TickInfo:
        if self.hlip is None:
            self.begin(me)
        if self.ground_from_stance:  # flat ground under the (next) stance foot [m]
            self.ground_z = float(me.foot(OTHER[self.ps.swing]).p[2])
        contact = self.sets.any_contact(contact)  # a virtual foot touches when a contact does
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
        fm = None if f_max is None else {c: f for v, f in f_max.items()
                                         for c in self.sets.members[v]}
        sol = virtual_solution(self.qp.solve(me.terms, self.sets.expand(stance), tasks, fm),
                               self.sets)
        if sol.ok:
            self.tau = sol.tau
        return TickInfo(sol, stance, ps.phase, swing_ref, ps.foothold.copy(), com_ref)


__all__ = ["PhaseState", "TickInfo", "WalkingController"]
