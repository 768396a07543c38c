"""Fast-slow governor of Sec. 8.4 (Fig. 16): NMPC + LMPC far away, LMPC alone close by.

e = |p_j - p_i|^2 with p_j the rover's docking point and p_i the quad position.  e > E_d: the NMPC
(triggered every Mu NMPC intervals) plans toward the rover flying ``approach_height`` above the
platform; its plan x_nmpc is turned into line segments sampled at the LMPC's horizon.  e <= E_d:
the LMPC tracks x_j(t-1), the latest rover state received, predicted along its horizon (a line /
arc), and the approach funnel is enforced.  Over the pad (feet within ``fine_height``, offset
within ``fine_radius``) a second LMPC with ``fine_control_horizon`` moves flies: the paper's
single held move (Mu = 1) is a soft horizontal loop against a force it does not know.
Leader-follower: the rover leads.

Safety: a non-finite input (state, rover, previous command, estimates) applies ``hover_brake`` at
once, before any solver is called; an NMPC failure keeps the last feasible plan (while it lasts),
else the LMPC tracks a point at most ``carrot_radius`` toward the rover; an LMPC failure (status
or NaN) applies ``hover_brake``.
Every failure is counted; the command returned is always finite and inside the input bounds. Landing
(``uav_ugv.landing.final_approach``): the near phase's final approach (noise margin, touchdown
permission, go-around); once the gear touches, the thrust is cut to idle
(``uav_ugv.landing.resting``), and a landing that the rest check finds off the pad centre lifts off
and hops: lifts off to the hover height and lands again (at most ``LandingConfig.max_relaunches``
times; after that it is kept).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import cast

import numpy as np

from uav_ugv.control.fallback import hover_brake
from uav_ugv.control.lmpc import Lmpc, LmpcConfig
from uav_ugv.control.nmpc import NmpcConfig
from uav_ugv.control.references import clip_norm, predict_rover_many, rover_to_quad_ref, wrap
from uav_ugv.control.rti import make_nmpc
from uav_ugv.estimation.kalman import DisturbanceObserver
from uav_ugv.landing.final_approach import FinalApproach, LandingAux, LandingConfig
from uav_ugv.landing.resting import OnPad
from uav_ugv.vehicles.models import rot_zyx
from uav_ugv.vehicles.params import QuadParams, RoverParams


@dataclass
class GovernorConfig:
    """E_d [m^2] (Fig. 18b), hysteresis factor, heights [m], NMPC trigger every Mu steps; the
    near-phase hover and touchdown heights are in ``landing``."""

    e_d: float = 2.0
    hysteresis: float = 1.5
    approach_height: float = 0.9
    far_min_height: float = 0.4  # [m] above the platform: floor of the far-phase plan
    descent_tau: float = 0.6
    align_tau: float = 0.4  # [s] horizontal reference shaping (0 = off)
    lmpc: LmpcConfig = field(default_factory=LmpcConfig)
    fine_control_horizon: int | None = 3  # LMPC moves Mu over the pad (None: lmpc's)
    fine_radius: float = 0.15  # [m] horizontal offset and ...
    fine_height: float = 0.3  # [m] ... height of the feet within which it is used (left at 2x)
    nmpc: NmpcConfig = field(default_factory=NmpcConfig)
    priorities: dict[str, int] | None = None
    disturbance_observer: bool = True
    landing: LandingConfig = field(default_factory=LandingConfig)
    idle_thrust: float = 0.0  # [N] after touchdown
    idle_ramp_s: float = 0.3  # [s] thrust ramp to idle after touchdown
    hold_tilt: float = 1.0  # fraction of the touchdown tilt held during the ramp (0: level)
    far_yaw_slew: float = 0.5  # [rad/s] yaw-reference rate toward the rover, far phase
    guard_height: float = 0.3  # [m] above the pad: below it and sinking away from the pad ...
    guard_radius: float = 1.0  # [m] ... (horizontally, outside the cone) the guard climbs
    carrot_radius: float = 1.0  # [m] far phase without a plan: the LMPC's reference this close


@dataclass
class StepInfo:
    """What the governor did at one sample."""

    mode: int  # 0 = NMPC + LMPC, 1 = LMPC only
    lmpc_ms: float
    nmpc_ms: float | None  # set when the NMPC was triggered
    failures: int
    fallback: str
    lmpc_cpu_ms: float = float("nan")
    nmpc_cpu_ms: float | None = None
    lmpc_moves: int = 0  # Mu of the LMPC solved at this sample (0: none)


class Governor:
    """Selector between NMPC+LMPC and LMPC-only tracking (Fig. 16)."""

    def __init__(self, qp: QuadParams, rp: RoverParams, cfg: GovernorConfig | None = None,
                 a_ij: float = 1.0) -> None:
        self.qp, self.rp, self.cfg = qp, rp, cfg or GovernorConfig()
        self.z_dock = -rp.dock_height
        self.lmpc = Lmpc(qp, self.cfg.lmpc, self.cfg.priorities, a_ij)
        mu_fine = self.cfg.fine_control_horizon
        self.lmpc_fine = (self.lmpc if mu_fine in (None, self.cfg.lmpc.control_horizon)
                          else Lmpc(qp, replace(self.cfg.lmpc, control_horizon=mu_fine),
                                    self.cfg.priorities, a_ij))
        self.fine = False  # the fine LMPC is flying
        self.nmpc = make_nmpc(qp, self.cfg.nmpc, self.cfg.priorities, a_ij,
                              z_max=self.z_dock - self.cfg.far_min_height)
        self.mode: int | None = None
        self.plan_t: np.ndarray | None = None  # times of the plan points
        self.plan_x: np.ndarray | None = None
        self.next_trigger = -np.inf
        self.failures = {"nmpc": 0, "lmpc": 0, "nonfinite_input": 0}
        ap = self.cfg.lmpc.approach
        self.approach = FinalApproach(replace(self.cfg.landing, kappa=ap.kappa, b=ap.b))
        self.on_pad: OnPad | None = None  # resting on the platform (uav_ugv.landing.resting)
        self.stays: list[OnPad] = []  # every stay on the platform, oldest first
        self._lifting = False  # lifting off: the gear still touches
        self.guard_steps = 0  # samples the altitude guard overrode the LMPC
        self._int_xy = np.zeros(2)  # [m] integral of the horizontal offset, times k_int
        self._last_good: np.ndarray | None = None
        self.observer = (DisturbanceObserver(qp, self.cfg.lmpc.dt)
                         if self.cfg.disturbance_observer else None)

    @property
    def landed(self) -> bool:
        """Resting on the platform (thrust at idle)."""
        return self.on_pad is not None

    @property
    def kept(self) -> bool:
        """Resting on the platform for good: the rest check kept the landing (or found it
        off the centre with no lift-off left)."""
        return self.on_pad is not None and self.on_pad.verdict is not None

    def _shape_descent(self, ref: np.ndarray, z_now: float, taus: np.ndarray,
                       xy_off: np.ndarray | None = None) -> None:
        """Vertical reference from the current height to the target, first order with time
        constant ``descent_tau`` [s] (consistent z and vz; the approach constraint bounds the
        speed), so that the position and velocity tracking terms do not fight."""
        tau = self.cfg.descent_tau
        z_t = ref[0, 2]
        dz = z_now - z_t
        dec = np.exp(-taus / tau)
        ref[:, 2] = z_t + dz * dec
        ref[:, 5] = -dz * dec / tau
        if self.cfg.align_tau > 0 and xy_off is not None:  # same for the horizontal offset
            dec = np.exp(-taus / self.cfg.align_tau)[:, None]
            ref[:, 0:2] += xy_off * dec
            ref[:, 3:5] -= xy_off * dec / self.cfg.align_tau

    def distance_sq(self, x_q: np.ndarray, x_r: np.ndarray) -> float:
        """e of Sec. 8.4 [m^2]."""
        d = np.array([x_r[0], x_r[1], self.z_dock]) - x_q[:3]
        return float(d @ d)

    def _slewed_yaw(self, yaw_now: float, psi: np.ndarray, dt: float) -> np.ndarray:
        """Yaw reference: toward the rover's heading at most ``far_yaw_slew`` [rad/s], in both
        phases (a quad translates in any heading; fast yawing while tilted against a wind
        upsets the linearised tracking)."""
        step = self.cfg.far_yaw_slew * dt * np.arange(1, psi.size + 1)
        return yaw_now + np.clip(wrap(psi - yaw_now), -step, step)

    def _fallback(self, x_q: np.ndarray, why: str) -> tuple[np.ndarray, StepInfo]:
        """Hover-brake on the last finite state estimate (no solver call)."""
        self.failures["nonfinite_input"] += 1
        x = x_q if np.all(np.isfinite(x_q)) else self._last_good
        x = np.zeros(12) if x is None else x
        u = hover_brake(x, self.qp)
        return u, StepInfo(self.mode or 0, 0.0, None, sum(self.failures.values()), why, 0.0)

    def step(self, t: float, x_q: np.ndarray, u_prev: np.ndarray,
             x_r: np.ndarray, aux: LandingAux | None = None) -> tuple[np.ndarray, StepInfo]:
        """Command u [N, N m] at time t [s] from the quad estimate and the rover estimate;
        ``aux``: disturbance, pad and contact information (``LandingAux``; None: flat pad at
        ``dock_height``, own disturbance observer)."""
        cfg, lc = self.cfg, self.cfg.lmpc
        aux = aux or LandingAux()
        try:
            vals = [np.asarray(v, float) for v in (x_q, u_prev, x_r, t)] + aux.arrays()
            finite = all(bool(np.all(np.isfinite(v))) for v in vals)
        except (TypeError, ValueError):
            finite = False
        if not finite:
            return self._fallback(np.asarray(x_q, float), "nonfinite-input")
        self._last_good = np.array(x_q, float)
        self._lifting = self._lifting and aux.contact
        if aux.contact and self.on_pad is None and not self._lifting:  # touchdown
            self.on_pad = OnPad(t, float(u_prev[0]), np.array(x_q[6:8], float) * cfg.hold_tilt,
                                self.qp, self.approach.cfg, cfg.idle_thrust, cfg.idle_ramp_s)
            self.stays.append(self.on_pad)
        if self.on_pad is not None:  # thrust down to idle; kept, or lifts off after the check
            if (self.on_pad.check(t, aux.rel_fixes, aux.camera_fixes) != "lift-off"
                    or self.approach.relaunches >= self.approach.cfg.max_relaunches):
                return (self.on_pad.command(t, x_q),
                        StepInfo(1, 0.0, None, sum(self.failures.values()), "idle", 0.0))
            self.on_pad, self._lifting = None, True
            self.approach.relaunch()
        if self._lifting:  # lift-off, the gear still touching: thrust up, no MPC
            return (self.stays[-1].lift_command(x_q),
                    StepInfo(1, 0.0, None, sum(self.failures.values()), "lift-off", 0.0))
        d_hat: np.ndarray | None
        if aux.d_hat is not None:
            d_hat = np.asarray(aux.d_hat, float)
        else:
            d_hat = self.observer.update(x_q, u_prev) if self.observer is not None else None
        dm = None if d_hat is None else d_hat / self.qp.mass
        pad = (np.array([0.0, 0.0, -self.rp.dock_height]) if aux.pad_offset is None
               else np.asarray(aux.pad_offset, float))
        self.z_dock = float(pad[2])
        x_r = np.array(x_r, float)
        x_r[:2] += pad[:2]  # the pad centre (tilted platform) rides with the rover
        e = self.distance_sq(x_q, x_r)
        if self.mode is None:
            self.mode = 0 if e > cfg.e_d else 1
        elif self.mode == 1 and e > cfg.e_d * cfg.hysteresis:
            self.mode = 0
        elif self.mode == 0 and e <= cfg.e_d:
            self.mode = 1
        taus = lc.dt * np.arange(1, lc.horizon + 1)
        xr_pred = predict_rover_many(x_r, taus)
        if aux.pad_rate is not None:  # the pad's own motion on the rover (terrain)
            xr_pred[:, :2] += np.outer(taus, np.asarray(aux.pad_rate, float)[:2])
        dock = np.column_stack([xr_pred[:, :2], np.full(lc.horizon, self.z_dock)])
        nmpc_ms, nmpc_cpu, fallback = None, None, ""
        if self.mode == 0:
            self.fine = False
            if t >= self.next_trigger - 1e-9:
                nc = cfg.nmpc
                xr_n = predict_rover_many(x_r, nc.dt * np.arange(1, nc.horizon + 1))
                # the NMPC's model takes the estimated force as known (its tilt bound is what
                # the thrust left by the force allows) and plans the tilt that holds it
                self.nmpc.set_disturbance(d_hat)
                ref_n = rover_to_quad_ref(xr_n, self.z_dock - cfg.approach_height, x_q[8], dm,
                                          self._slewed_yaw(x_q[8], xr_n[:, 2], nc.dt))
                sol = self.nmpc.solve(x_q, ref_n)
                nmpc_ms, nmpc_cpu = sol.solve_ms, sol.cpu_ms
                self.next_trigger = t + nc.control_horizon * nc.dt
                if sol.ok:
                    self.plan_t = t + nc.dt * np.arange(nc.horizon + 1)
                    self.plan_x = sol.x_plan
                else:
                    self.failures["nmpc"] += 1
                    fallback = "nmpc-failed"
            if self.plan_x is not None and t + taus[-1] <= cast(np.ndarray, self.plan_t)[-1]:
                plan_t = cast(np.ndarray, self.plan_t)  # set together with plan_x
                ref = np.column_stack([np.interp(t + taus, plan_t, self.plan_x[:, k])
                                       for k in range(12)])
            else:  # no feasible plan left: LMPC tracks the rover at the approach height,
                # at most ``carrot_radius`` ahead (a far rover would ask the linear model
                # for full tilt and thrust: it sinks)
                ref = rover_to_quad_ref(xr_pred, self.z_dock - cfg.approach_height, x_q[8],
                                        dm, self._slewed_yaw(x_q[8], xr_pred[:, 2], lc.dt))
                ref[:, :2] = x_q[:2] + clip_norm(ref[:, :2] - x_q[:2], cfg.carrot_radius)
                fallback = fallback or "no-plan"
            mpc = self.lmpc
            sol_l = mpc.solve(x_q, u_prev, ref, dock, cone=False, f_ext=d_hat)
        else:
            v_r = x_r[3] * np.array([np.cos(x_r[2]), np.sin(x_r[2])])
            # heights of the lowest foot: a tilted quad carries its gear lower; when the thrust
            # is cut it levels about its lowest feet, which moves its origin by r (1 - cos
            # tilt) toward where its z axis leans: aim that much short of the pad centre
            c3 = rot_zyx(x_q[6:9])[:, 2]
            cos_t = float(np.clip(c3[2], -1.0, 1.0))
            drop = cfg.landing.gear_radius * float(np.sqrt(max(0.0, 1.0 - cos_t ** 2)))
            lean = c3[:2] / max(float(np.linalg.norm(c3[:2])), 1e-9)
            aim = lean * cfg.landing.pivot_radius * (1.0 - cos_t)
            x_r[:2] -= aim
            xr_pred[:, :2] -= aim
            off = x_q[:2] - x_r[:2]
            h_feet, e_xy = self.z_dock - x_q[2] - drop, float(np.linalg.norm(off))
            h_target, floor = self.approach.update(
                t, h_feet, e_xy, float(np.linalg.norm(x_q[3:5] - v_r)), aux.sigma, aux.sigma_xy,
                aux.sigma_fix)
            h_target, floor = h_target + drop, floor + drop
            if self.approach.phase in ("go-around", "lift-off"):
                fallback = self.approach.phase
            # integral action on the horizontal offset close to the pad (removes the tracking
            # bias the LMPC keeps under a steady force)
            lc_l = cfg.landing
            if (self.z_dock - x_q[2] < lc_l.h_close and self.approach.phase != "go-around"
                    and e_xy <= lc_l.int_radius):
                self._int_xy = np.clip(self._int_xy + lc_l.k_int * lc.dt * off,
                                       -lc_l.int_max, lc_l.int_max)
            ref = rover_to_quad_ref(xr_pred, self.z_dock - h_target, x_q[8], dm,
                                    self._slewed_yaw(x_q[8], xr_pred[:, 2], lc.dt))
            ref[:, 0:2] -= self._int_xy
            self._shape_descent(ref, x_q[2], taus, off + self._int_xy)
            dock_c = dock.copy()
            dock_c[:, 2] -= floor - lc.approach.clearance_min  # floor above the surface
            # over the pad the LMPC plans more moves: a stiffer horizontal loop against gusts
            k = 1.0 if not self.fine else 2.0
            self.fine = (self.approach.phase != "go-around" and e_xy <= k * cfg.fine_radius
                         and h_feet <= k * cfg.fine_height)
            mpc = self.lmpc_fine if self.fine else self.lmpc
            sol_l = mpc.solve(x_q, u_prev, ref, dock_c, cone=True, f_ext=d_hat)
        u = sol_l.u
        if not sol_l.ok or not np.all(np.isfinite(u)):
            self.failures["lmpc"] += 1
            u = hover_brake(x_q, self.qp, d_hat)
            fallback = "hover-brake"
        elif (self.z_dock - x_q[2] < cfg.guard_height and x_q[5] > 0
              and float(np.linalg.norm(x_q[:2] - x_r[:2])) > cfg.guard_radius):
            # sinking low beside the rover (e.g. thrust saturated in wind): hold the wind's
            # tilt and stop the descent
            u = hover_brake(x_q, self.qp, d_hat, brake_xy=False)
            fallback = "altitude-guard"
            self.guard_steps += 1
        info = StepInfo(self.mode, sol_l.solve_ms, nmpc_ms,
                        self.failures["nmpc"] + self.failures["lmpc"], fallback,
                        sol_l.cpu_ms, nmpc_cpu, mpc.cfg.control_horizon)
        return u, info
