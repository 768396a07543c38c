"""Closed-loop docking simulation: rover (leader) + quad (follower) under the governor.

Period dt = LMPC dt (0.02 s); plants integrated with RK4 (zero-order hold).  Fault hooks from
``uav_ugv.faults``: the rover -> quad neighbour channel (delay, loss, forward
prediction), state-estimate noise on both agents, a wind force on the quad, rover manoeuvres.
Docked: |ex|, |ey| <= tol_xy, |ez| <= tol_z and relative speed <= tol_v held for hold_s
(true states; e = quad minus the rover's docking point, NED).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uav_ugv import models
from uav_ugv.faults import (
    FaultConfig,
    NeighbourChannel,
    RoverManoeuvre,
    WindGust,
    fault_rngs,
    state_noise,
)
from uav_ugv.governor import Governor, GovernorConfig
from uav_ugv.params import QuadParams, RoverParams
from uav_ugv.priority import docking_edge_weight
from uav_ugv.scenarios import Scenario


@dataclass
class SimConfig:
    """Simulation settings (tolerances [m], [m/s]; hold [s])."""

    governor: GovernorConfig = field(default_factory=GovernorConfig)
    tol_xy: float = 0.02
    tol_z: float = 0.01
    tol_v: float = 0.1
    hold_s: float = 0.5
    stop_on_dock: bool = True

    @property
    def dt(self) -> float:
        return self.governor.lmpc.dt


@dataclass
class DockResult:
    """Trajectories (K samples) and outcome of one docking run (see results.py for the npz)."""

    scenario: Scenario
    faults: FaultConfig
    t: np.ndarray
    quad_state: np.ndarray
    quad_input: np.ndarray
    rover_state: np.ndarray
    rover_input: np.ndarray
    dock_point: np.ndarray
    mode: np.ndarray
    nmpc_trigger_t: np.ndarray
    nmpc_solve_ms: np.ndarray
    lmpc_solve_ms: np.ndarray
    docked: bool
    dock_time: float | None
    switch_time: float | None
    solver_failures: dict[str, int]
    wind_force: np.ndarray
    packets_lost: int = 0
    nmpc_cpu_ms: np.ndarray = field(default_factory=lambda: np.zeros(0))
    lmpc_cpu_ms: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def error(self) -> np.ndarray:
        """Quad position minus the docking point, (K, 3) [m]."""
        return self.quad_state[:, :3] - self.dock_point

    @property
    def clearance(self) -> np.ndarray:
        """Height of the quad above the platform surface [m] (negative = penetration)."""
        return self.dock_point[:, 2] - self.quad_state[:, 2]

    def summary(self) -> dict:
        """The JSON summary of ``uav-ugv dock --json``."""
        nm, lm = self.nmpc_solve_ms, self.lmpc_solve_ms

        def stats(a, total=False):
            d = {"median": float(np.median(a)) if a.size else None,
                 "max": float(np.max(a)) if a.size else None, "count": int(a.size)}
            if total:
                d["total"] = float(np.sum(a))
            return d

        err = self.error[-1]
        rel_vz = self.quad_state[-1, 5]
        return {
            "scenario": self.scenario.to_dict(),
            "docked": bool(self.docked),
            "dock_time_s": None if self.dock_time is None else round(self.dock_time, 6),
            "switch_time_s": None if self.switch_time is None else round(self.switch_time, 6),
            "final_position_error": [float(v) for v in err],
            "min_clearance_m": float(np.min(self.clearance)),
            "touchdown_vz_mps": float(rel_vz),
            "nmpc_solve_ms": stats(nm, total=True),
            "lmpc_solve_ms": stats(lm),
            "nmpc_cpu_ms": stats(self.nmpc_cpu_ms, total=True),
            "lmpc_cpu_ms": stats(self.lmpc_cpu_ms),
            "max_thrust_n": float(np.max(self.quad_input[:, 0])),
            "solver_failures": int(self.solver_failures.get("nmpc", 0)
                                   + self.solver_failures.get("lmpc", 0)),
            "solver_failures_by_kind": dict(self.solver_failures),
            "nmpc_failures": int(self.solver_failures.get("nmpc", 0)),
            "lmpc_failures": int(self.solver_failures.get("lmpc", 0)),
            "nonfinite_commands": int(self.solver_failures.get("nonfinite_commands", 0)),
            "faults": {**self.faults.to_dict(), "packets_lost": int(self.packets_lost)},
            "duration_s": round(float(self.t[-1]), 6),
            "frame": "NED z-down",
        }


def simulate(scenario: Scenario, config: SimConfig | None = None,
             faults: FaultConfig | None = None, qp: QuadParams | None = None,
             rp: RoverParams | None = None) -> DockResult:
    """Run the closed loop until ``scenario.duration`` or (``stop_on_dock``) docking."""
    cfg = config or SimConfig()
    faults = faults or FaultConfig()
    qp = qp or QuadParams.from_urdf()
    rp = rp or RoverParams.from_urdf()
    dt = cfg.dt
    gov = Governor(qp, rp, cfg.governor, a_ij=docking_edge_weight())
    rngs = fault_rngs(faults.seed)
    x_q, x_r = scenario.quad_x0(), scenario.rover_x0()
    chan = NeighbourChannel(dt, faults, rngs["channel"])
    wind = WindGust(faults, rngs["wind"])
    man = RoverManoeuvre(faults, rngs["rover"], v0=x_r[3], yaw_rate0=x_r[4])
    u_q = np.array([qp.hover_thrust, 0.0, 0.0, 0.0])  # u_c(t=0) = [9.81 m_q, 0, 0, 0]
    n = int(round(scenario.duration / dt))
    rec: dict[str, list[Any]] = {k: [] for k in ("t", "xq", "uq", "xr", "ur", "dock", "mode",
                                                 "lm", "wind")}
    trig_t, trig_ms, trig_cpu, lm_cpu = [], [], [], []
    switch_time = dock_time = None
    hold_start = None
    nonfinite = 0
    for k in range(n + 1):
        t = k * dt
        chan.send(t, state_noise(x_r, rngs["noise"], faults.noise_sigma, "rover"))
        x_r_est = chan.receive(t)
        x_q_est = state_noise(x_q, rngs["noise"], faults.noise_sigma, "quad")
        u_new, info = gov.step(t, x_q_est, u_q, x_r_est)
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
        u_r = man.traction(t, x_r, rp.mass, rp.j_z, rp.track_width, yaw_sign=-1.0)
        f_w = wind.force(t)
        dock = np.array([x_r[0], x_r[1], -rp.dock_height])
        for key, val in (("t", t), ("xq", x_q), ("uq", u_q), ("xr", x_r), ("ur", u_r),
                         ("dock", dock), ("mode", info.mode), ("lm", info.lmpc_ms),
                         ("wind", f_w)):
            rec[key].append(np.copy(val))
        # docking test on the true states
        err = x_q[:3] - dock
        v_r = np.array([x_r[3] * np.cos(x_r[2]), x_r[3] * np.sin(x_r[2]), 0.0])
        inside = (abs(err[0]) <= cfg.tol_xy and abs(err[1]) <= cfg.tol_xy
                  and abs(err[2]) <= cfg.tol_z and np.linalg.norm(x_q[3:6] - v_r) <= cfg.tol_v)
        if inside:
            hold_start = t if hold_start is None else hold_start
            if dock_time is None and t - hold_start >= cfg.hold_s - 1e-9:
                dock_time = hold_start
                if cfg.stop_on_dock:
                    break
        else:
            hold_start = None
            dock_time = None
        if k == n:
            break
        x_q = models.rk4(models.quad_dynamics, x_q, u_q, dt, qp, f_w)
        x_r = models.rk4(models.rover_dynamics, x_r, u_r, dt, rp)
    arr = {k: np.array(v) for k, v in rec.items()}
    return DockResult(
        scenario=scenario, faults=faults, t=arr["t"], quad_state=arr["xq"],
        quad_input=arr["uq"], rover_state=arr["xr"], rover_input=arr["ur"],
        dock_point=arr["dock"], mode=arr["mode"].astype(np.int8),
        nmpc_trigger_t=np.array(trig_t), nmpc_solve_ms=np.array(trig_ms),
        lmpc_solve_ms=arr["lm"], docked=dock_time is not None, dock_time=dock_time,
        switch_time=switch_time,
        solver_failures={**gov.failures, "nonfinite_commands": nonfinite},
        wind_force=arr["wind"], packets_lost=chan.lost, nmpc_cpu_ms=np.array(trig_cpu),
        lmpc_cpu_ms=np.array(lm_cpu))
