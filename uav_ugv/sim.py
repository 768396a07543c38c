"""Closed-loop docking simulation: rover (leader) + quad (follower) under the governor.

Period dt = LMPC dt (0.02 s); plants integrated with RK4 (zero-order hold); within
``ContactParams.near`` of the platform and after touchdown the quad is integrated with the contact
model (``uav_ugv.vehicles.contact``) at ``ContactParams.substep``.  The platform rides on the rover
over the terrain (``uav_ugv.world.terrain``).  Fault hooks from ``uav_ugv.world.faults``: the rover
-> quad messages (rover state and pad pose; delay, loss), state-estimate noise on both agents,
steady wind plus gusts on the quad, rover manoeuvres.  Estimation (``uav_ugv.estimation.kalman``):
the controllers see Kalman-filtered estimates and the disturbance estimate (``estimation=False``:
the raw estimates, the channel's forward prediction and the governor's own observer). Opt-in
(``SimConfig``): a downward camera on the pad marker fused into the relative estimate
(``uav_ugv.estimation.vision``, ``uav_ugv.estimation.camera_fusion``), the ground effect on the
thrust in the plant (``uav_ugv.world.ground_effect``), a rover that cooperates in the final approach
(``uav_ugv.control.cooperation``). Docked (true states, ``uav_ugv.landing.touchdown``): resting on
the platform (>= 3 feet pressing, relative speed < rest_speed) within tol_xy of the pad centre for
hold_s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from uav_ugv.control.cooperation import CooperativeRover
from uav_ugv.control.governor import Governor, GovernorConfig
from uav_ugv.control.priority import docking_edge_weight
from uav_ugv.control.references import disturbance_tilt
from uav_ugv.dock_result import DockResult
from uav_ugv.estimation.camera_fusion import CameraFusion, fuse_step, quad_acceleration
from uav_ugv.estimation.kalman import PadKF, QuadForceKF, RelativeFixes, RoverKF
from uav_ugv.estimation.vision import Camera, CameraConfig
from uav_ugv.landing.final_approach import LandingAux
from uav_ugv.landing.touchdown import TouchdownMonitor
from uav_ugv.vehicles import models
from uav_ugv.vehicles.contact import feet_kinematics, foot_contacts, step_contact
from uav_ugv.vehicles.params import ContactParams, QuadParams, RoverParams
from uav_ugv.world.faults import (
    ROVER_NOISE_SCALE,
    FaultConfig,
    NeighbourChannel,
    fault_rngs,
    state_noise,
)
from uav_ugv.world.ground_effect import GroundEffect, thrust_gain
from uav_ugv.world.manoeuvre import RoverManoeuvre
from uav_ugv.world.scenarios import Scenario
from uav_ugv.world.terrain import parse_terrain, platform_state, track_points
from uav_ugv.world.wind import WindGust


@dataclass
class SimConfig:
    """Simulation settings: docking test tol_xy [m], rest_speed [m/s], hold_s [s]; after docking
    the run goes on for post_dock_s [s] (the rover keeps moving) unless stop_on_dock is False
    (then it runs to the scenario's end)."""

    governor: GovernorConfig = field(default_factory=GovernorConfig)
    contact: ContactParams | None = None
    tol_xy: float = 0.02
    rest_speed: float = 0.05
    hold_s: float = 1.0
    post_dock_s: float = 2.0
    settle_s: float = 5.0  # [s] after touchdown without docking the run ends (thrust is idle)
    stop_on_dock: bool = True
    estimation: bool = True
    force_walk: float = 10.0  # [N/sqrt(s)] random walk of the disturbance in the force KF
    # (gusts up to 3 rad/s: a slower estimate lets the soft position loop wander centimetres)
    start_in_flight: bool = True  # the quad starts holding the initial wind (else level)
    #: downward camera on the pad marker (uav_ugv.estimation.vision)
    camera: CameraConfig | None = None
    ground_effect: bool = False  # thrust gain near surfaces, unknown to the controllers
    cooperative_rover: bool = False  # the rover holds its heading in the final approach

    @property
    def dt(self) -> float:
        return self.governor.lmpc.dt


class _Messages:
    """Rover -> quad messages: the rover state and the pad offset measured at the same stamp
    travel together through one ``NeighbourChannel`` (same delay, same losses)."""

    def __init__(self, dt: float, faults: FaultConfig, rngs: dict, x_r0: np.ndarray,
                 pad0: np.ndarray) -> None:
        self.dt, self.faults, self.rngs = dt, faults, rngs
        self.chan = NeighbourChannel(dt, replace(faults, predict=False), rngs["channel"])
        self.pad_rng = np.random.default_rng([faults.seed, 99])
        self.pads: dict[int, np.ndarray] = {}
        sig = faults.noise_sigma
        self.rover_kf = RoverKF(sig * ROVER_NOISE_SCALE)
        self.pad_kf = PadKF(sig * PAD_NOISE_SCALE)
        self._stamp = -math.inf

    def exchange(self, t: float, x_r: np.ndarray, pad: np.ndarray
                 ) -> tuple[float, np.ndarray, np.ndarray] | None:
        """Send the state at ``t`` [s]; the newest message received (stamp, rover state, pad
        offset) when it is new, else None."""
        sig = self.faults.noise_sigma
        self.chan.send(t, state_noise(x_r, self.rngs["noise"], sig, "rover"))
        self.pads[int(round(t / self.dt))] = pad + (
            sig * PAD_NOISE_SCALE * self.pad_rng.standard_normal(3) if sig > 0 else 0.0)
        x_msg = self.chan.receive(t)
        stamp = t - self.chan.age
        new = None
        if stamp > self._stamp + 1e-9:
            self._stamp = stamp
            new = (stamp, x_msg, self.pads[int(round(stamp / self.dt))])
            self.rover_kf.update(stamp, x_msg)
            self.pad_kf.update(stamp, new[2])
        # messages older than the newest are never used again
        for k in [k for k in self.pads if k * self.dt < stamp - 1e-9]:
            del self.pads[k]
        return new


#: noise of the pad offset (dx, dy, z) per noise_sigma: dx, dy come from the rover's attitude
#: (0.1 rad per m, times the 0.1 m platform height), z like a position
PAD_NOISE_SCALE = np.array([0.01, 0.01, 1.0])


def _pad_offset(plat, x_r: np.ndarray) -> np.ndarray:
    return np.array([plat.p[0] - x_r[0], plat.p[1] - x_r[1], plat.p[2]])


def _finished(t: float, mon: TouchdownMonitor, cfg: SimConfig, kept: bool) -> bool:
    """Docked and held on for ``post_dock_s``, slid off 0.5 s ago, or touched down without
    docking ``settle_s`` ago; ``kept``: the governor keeps the quad on the pad (not while its
    rest check is still out, nor while it lifts off)."""
    if mon.slid_off and mon.slid_time is not None:
        return t - mon.slid_time >= 0.5
    if not kept:
        return False
    if mon.docked and mon.dock_time is not None:
        return t - mon.dock_time >= cfg.hold_s + cfg.post_dock_s - 1e-9
    return not mon.airborne and t - mon.touchdowns[-1].time_s >= cfg.settle_s


def _outcome(mon: TouchdownMonitor, gov: Governor, crashed: bool) -> str:
    """How the run ended (``DockResult.outcome``)."""
    if (mon.docked and gov.kept) or crashed or mon.slid_off:
        return "crashed" if crashed else "slid-off" if mon.slid_off else "docked"
    if gov.on_pad is not None:
        return "resting-off-centre" if gov.on_pad.verdict else "resting-checking"
    if not mon.airborne or gov.approach.go_arounds:  # lifting off, or flying a retry
        return "go-around"
    return "no-touchdown"


def simulate(scenario: Scenario, config: SimConfig | None = None,
             faults: FaultConfig | None = None, qp: QuadParams | None = None,
             rp: RoverParams | None = None) -> DockResult:
    """Run the closed loop until ``scenario.duration``, or ``post_dock_s`` after docking, or
    once the quad slid off the platform (``stop_on_dock``)."""
    cfg = config or SimConfig()
    faults = faults or FaultConfig()
    qp = qp or QuadParams.from_urdf()
    rp = rp or RoverParams.from_urdf()
    cp = cfg.contact or ContactParams.from_urdf()
    terrain = parse_terrain(faults.terrain, faults.seed)
    tracks = track_points()
    dt = cfg.dt
    n_sub = max(1, int(round(dt / cp.substep)))
    h_sub = dt / n_sub
    gov = Governor(qp, rp, cfg.governor, a_ij=docking_edge_weight())
    rngs = fault_rngs(faults.seed)
    x_q, x_r = scenario.quad_x0(), scenario.rover_x0()
    plat = platform_state(terrain, x_r, tracks, rp.dock_height)
    msgs = _Messages(dt, faults, rngs, x_r, _pad_offset(plat, x_r))
    chan_raw = NeighbourChannel(dt, faults, rngs["channel"]) if not cfg.estimation else None
    sig = faults.noise_sigma
    quad_kf = QuadForceKF(qp, dt, sig, sig, q_force=cfg.force_walk)
    lc = cfg.governor.landing
    fixes = RelativeFixes(dt, rp.dock_height, keep_s=lc.rest_settle + lc.rest_check + 1.0)
    wind = WindGust(faults, rngs["wind"])
    man = RoverManoeuvre(faults, rngs["rover"], v0=x_r[3], yaw_rate0=x_r[4])
    mon = TouchdownMonitor(cp, cfg.tol_xy, cfg.rest_speed, cfg.hold_s)
    cam = fusion = None
    if cfg.camera is not None and cfg.estimation:
        cam = Camera(cfg.camera, np.random.default_rng([faults.seed, 55]))
        fusion = CameraFusion(cfg.camera, dt, max(0.3 * sig, 2e-3), max(0.6 * sig, 5e-3),
                              max(0.1 * sig, 1e-4))
    ge = GroundEffect() if cfg.ground_effect else None
    coop = CooperativeRover(man, faults) if cfg.cooperative_rover else None
    ap = cfg.governor.lmpc.approach
    delta = np.zeros((4, 3))
    u_q = np.array([qp.hover_thrust, 0.0, 0.0, 0.0])  # u_c(t=0) = [9.81 m_q, 0, 0, 0]
    f_w0 = wind.force(0.0)
    if np.any(f_w0) and cfg.start_in_flight:  # hovering against the wind, estimate converged
        x_q[6:8] = disturbance_tilt(x_q[8], f_w0 / qp.mass)[0]
        u_q[0] = float(np.linalg.norm(np.array([0.0, 0.0, qp.mass * qp.g]) + f_w0))
        quad_kf.x = np.vstack([x_q[0:3], x_q[3:6], f_w0])
    n = int(round(scenario.duration / dt))
    rec: dict[str, list[Any]] = {k: [] for k in ("t", "xq", "uq", "xr", "ur", "dock", "mode",
                                                 "lm", "moves", "wind", "gear", "dhat")}
    trig_t, trig_ms, trig_cpu, lm_cpu = [], [], [], []
    switch_time = None
    nonfinite = 0
    viol = 0.0
    crashed = False
    for k in range(n + 1):
        t = k * dt
        plat = platform_state(terrain, x_r, tracks, rp.dock_height)
        x_q_meas = state_noise(x_q, rngs["noise"], sig, "quad")
        if cfg.estimation:
            fixes.add_fix(t, x_q_meas)
            new = msgs.exchange(t, x_r, _pad_offset(plat, x_r))
            if new is not None:
                fixes.add_message(*new)
            x_r_est, p_r = msgs.rover_kf.estimate(t if faults.predict else msgs.rover_kf.stamp)
            pad_off, pad_rate, pad_sig = msgs.pad_kf.estimate(t)
            quad_kf.frozen = not mon.airborne  # on the pad: the contact force would leak in
            x_q_est = quad_kf.update(x_q_meas, u_q)
            sigma = math.hypot(quad_kf.sigma_p, pad_sig)
            sigma_xy = math.sqrt(quad_kf.sigma_p ** 2 + float(np.linalg.eigvalsh(p_r[:2, :2])[-1]))
            rows, cam_rows = (fixes.rows() if gov.landed else None), False
            if cam is not None and fusion is not None:  # the fused relative estimate
                cam.capture(t, x_q[:3], x_q[6:9], plat.p, plat.rot)
                acc_q = (quad_acceleration(u_q, x_q_est[6:9], quad_kf.force, qp.mass, qp.g)
                         if mon.airborne else None)
                x_q_est = fuse_step(fusion, cam.deliver(t), t, x_q_est, acc_q, x_r_est,
                                    pad_off, pad_rate, rp.dock_height,
                                    np.array([sigma_xy, sigma_xy, sigma]))
                if fusion.fresh(t):
                    std = fusion.std
                    sigma, sigma_xy = min(sigma, std[2]), min(sigma_xy, max(std[:2]))
                    rows = fusion.rest_rows() if gov.landed else None
                    cam_rows = True
            aux = LandingAux(d_hat=quad_kf.force, pad_offset=pad_off, pad_rate=pad_rate,
                             sigma=sigma, sigma_xy=sigma_xy, sigma_fix=sig,
                             contact=not mon.airborne, rel_fixes=rows, camera_fixes=cam_rows)
            d_hat = quad_kf.force
        else:
            assert chan_raw is not None
            chan_raw.send(t, state_noise(x_r, rngs["noise"], sig, "rover"))
            x_r_est, x_q_est = chan_raw.receive(t), x_q_meas
            aux = LandingAux(pad_offset=_pad_offset(plat, x_r), contact=not mon.airborne)
            obs = gov.observer
            d_hat = obs.d if obs is not None else np.zeros(3)
        u_new, info = gov.step(t, x_q_est, u_q, x_r_est, aux)
        if not np.all(np.isfinite(u_new)):  # never a NaN command (governor already guards)
            u_new = np.array([qp.hover_thrust, 0.0, 0.0, 0.0])
            nonfinite += 1
        u_q = u_new
        if info.mode == 1 and switch_time is None and k > 0 and rec["mode"] and \
                rec["mode"][-1] == 0:
            switch_time = t
        if info.nmpc_ms is not None:
            trig_t.append(t)
            trig_ms.append(info.nmpc_ms)
            trig_cpu.append(info.nmpc_cpu_ms)
        lm_cpu.append(info.lmpc_cpu_ms)
        u_r = (man.traction(t, x_r, rp.mass, rp.j_z, rp.track_width, yaw_sign=-1.0)
               if coop is None else
               coop.traction(t, dt, x_r, x_q, plat.p, rp.mass, rp.j_z, rp.track_width))
        f_w = wind.force(t)
        fc = foot_contacts(x_q, plat, cp, delta)
        p_feet, v_feet = feet_kinematics(x_q, cp)
        gear = (-float(np.max(fc.depth[fc.inside])) if fc.inside.any()
                else float(plat.p[2] - np.max(p_feet[:, 2])))  # off the plate: vertical
        for key, val in (("t", t), ("xq", x_q), ("uq", u_q), ("xr", x_r), ("ur", u_r),
                         ("dock", plat.p), ("mode", info.mode), ("lm", info.lmpc_ms),
                         ("moves", info.lmpc_moves),
                         ("wind", f_w), ("gear", gear), ("dhat", d_hat)):
            rec[key].append(np.copy(val))
        if mon.airborne and fc.inside.any():  # the approach funnel before contact
            v_rel = x_q[3:6] - plat.v - models.cross(plat.w, x_q[:3] - plat.p)
            hgt = max(gear, 0.0)
            if hgt < 1.0:
                viol = max(viol, float(v_rel @ plat.normal) - (ap.v_td + ap.alpha * hgt))
        if x_q[2] > -float(terrain.height(x_q[:2])):  # below the ground: a crash
            crashed = True
            break
        if cfg.stop_on_dock and _finished(t, mon, cfg, gov.kept):
            break
        if k == n:
            break
        near = not mon.airborne or gear < cp.near + dt * max(
            0.0, float(np.max(v_feet @ plat.normal - plat.v @ plat.normal)))
        u_pl = u_q if ge is None else u_q * np.array(  # the rotors' thrust near a surface
            [thrust_gain(x_q, plat, cp.half_size, terrain, ge), 1.0, 1.0, 1.0])
        if not near:
            x_q = models.rk4(models.quad_dynamics, x_q, u_pl, dt, qp, f_w)
            x_r = models.rk4(models.rover_dynamics, x_r, u_r, dt, rp)
            continue
        for i in range(n_sub):
            x_q, delta = step_contact(x_q, delta, u_pl, qp, f_w, plat, cp, h_sub)
            x_r = models.rk4(models.rover_dynamics, x_r, u_r, h_sub, rp)
            plat = platform_state(terrain, x_r, tracks, rp.dock_height)
            mon.record(t + (i + 1) * h_sub, h_sub, x_q, plat, foot_contacts(x_q, plat, cp, delta))
    arr = {k: np.array(v) for k, v in rec.items()}
    return DockResult(
        scenario=scenario, faults=faults, t=arr["t"], quad_state=arr["xq"],
        quad_input=arr["uq"], rover_state=arr["xr"], rover_input=arr["ur"],
        dock_point=arr["dock"], mode=arr["mode"].astype(np.int8),
        nmpc_trigger_t=np.array(trig_t), nmpc_solve_ms=np.array(trig_ms),
        lmpc_solve_ms=arr["lm"], lmpc_moves=arr["moves"].astype(np.int8),
        docked=mon.docked and gov.kept,
        dock_time=mon.dock_time, switch_time=switch_time,
        solver_failures={**gov.failures, "nonfinite_commands": nonfinite},
        wind_force=arr["wind"], packets_lost=(msgs.chan if chan_raw is None else chan_raw).lost,
        nmpc_cpu_ms=np.array(trig_cpu), lmpc_cpu_ms=np.array(lm_cpu),
        gear_clearance=arr["gear"], disturbance_estimate=arr["dhat"],
        touchdowns=[td.to_dict() for td in mon.touchdowns], relaunches=gov.approach.relaunches,
        outcome=_outcome(mon, gov, crashed),
        rest_checks=[p.summary() for p in gov.stays if p.verdict],
        resting_time_s=mon.resting_time, slid_off=mon.slid_off,
        go_arounds=gov.approach.go_arounds, penetration_max_m=mon.penetration_max,
        final_error=mon.dock_error, approach_violation_max=max(viol, 0.0), crashed=crashed,
        altitude_guard_steps=gov.guard_steps)
