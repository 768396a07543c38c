"""The outcome of one docking run: trajectories, touchdown and the JSON summary.

Frame NED (z down); times [s], positions [m], forces [N], solve times [ms].  The npz format is
in ``uav_ugv.results``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from uav_ugv.world.faults import FaultConfig
from uav_ugv.world.scenarios import Scenario

#: how a run ends (``DockResult.outcome``; resting-checking: it ended during the rest check)
OUTCOMES = ("docked", "resting-off-centre", "resting-checking", "go-around", "no-touchdown",
            "slid-off", "crashed")


def _none_if_nan(v: float) -> float | None:
    return None if not math.isfinite(v) else v


@dataclass
class DockResult:
    """Trajectories (K samples) and outcome of one docking run (npz: ``uav_ugv.results``)."""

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
    lmpc_moves: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int8))  # Mu per step
    gear_clearance: np.ndarray = field(default_factory=lambda: np.zeros(0))
    disturbance_estimate: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    touchdowns: list[dict] = field(default_factory=list)  # ``Touchdown.to_dict`` of each
    relaunches: int = 0  # lift-offs after a landing the rest check found off the centre
    outcome: str = ""  # one of OUTCOMES
    rest_checks: list[dict] = field(default_factory=list)  # ``OnPad.summary`` of each verdict
    resting_time_s: float = 0.0
    slid_off: bool = False
    go_arounds: int = 0
    penetration_max_m: float = 0.0
    final_error: np.ndarray | None = None
    approach_violation_max: float = 0.0
    crashed: bool = False  # went below the ground (off the platform)
    altitude_guard_steps: int = 0

    @property
    def touchdown(self) -> dict | None:
        """The first touchdown."""
        return self.touchdowns[0] if self.touchdowns else None

    @property
    def error(self) -> np.ndarray:
        """Quad position minus the docking point, (K, 3) [m]."""
        return self.quad_state[:, :3] - self.dock_point

    @property
    def clearance(self) -> np.ndarray:
        """Height of the lowest foot above the platform plane [m] (negative: the gear's
        compression in contact); without gear data the quad origin above the pad centre."""
        if self.gear_clearance.size == self.t.size and self.t.size:
            return self.gear_clearance
        return self.dock_point[:, 2] - self.quad_state[:, 2]

    def min_clearance(self) -> float:
        """Lowest height of the gear above the platform [m] before touchdown (approach)."""
        c = self.clearance
        if self.touchdown is not None:
            c = c[: max(1, int(np.searchsorted(self.t, self.touchdown["time_s"])))]
        return float(np.min(c))

    def disturbance_rms_error(self) -> float:
        """RMS [N] of the disturbance estimate minus the true wind force before touchdown."""
        d = self.disturbance_estimate
        if d.shape != self.wind_force.shape or not d.size:
            return float("nan")
        k = d.shape[0]
        if self.touchdown is not None:
            k = max(1, int(np.searchsorted(self.t, self.touchdown["time_s"])))
        return float(np.sqrt(np.mean(np.sum((d[:k] - self.wind_force[:k]) ** 2, axis=1))))

    def summary(self) -> dict:
        """The JSON summary of ``uav-ugv dock --json``."""
        nm, lm = self.nmpc_solve_ms, self.lmpc_solve_ms

        def stats(a, total=False):
            d = {"median": float(np.median(a)) if a.size else None,
                 "max": float(np.max(a)) if a.size else None, "count": int(a.size)}
            if total:
                d["total"] = float(np.sum(a))
            return d

        err = self.error[-1] if self.final_error is None else self.final_error
        td = self.touchdown
        return {
            "scenario": self.scenario.to_dict(),
            "docked": bool(self.docked),
            "dock_time_s": None if self.dock_time is None else round(self.dock_time, 6),
            "switch_time_s": None if self.switch_time is None else round(self.switch_time, 6),
            "final_position_error": [float(v) for v in err],
            "min_clearance_m": self.min_clearance(),
            "touchdown": td,
            "touchdown_vz_mps": None if td is None else max(
                d["vertical_speed_mps"] for d in self.touchdowns),
            "touchdowns": list(self.touchdowns),
            "relaunches": int(self.relaunches),
            "outcome": self.outcome,
            "rest_checks": list(self.rest_checks),
            "resting_time_s": round(float(self.resting_time_s), 6),
            "slid_off": bool(self.slid_off),
            "go_arounds": int(self.go_arounds),
            "penetration_max_m": float(self.penetration_max_m),
            "approach_violation_max_mps": float(self.approach_violation_max),
            "crashed": bool(self.crashed),
            "altitude_guard_steps": int(self.altitude_guard_steps),
            "disturbance_estimate_rms_error_n": _none_if_nan(self.disturbance_rms_error()),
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
            "nonfinite_inputs": int(self.solver_failures.get("nonfinite_input", 0)),
            "faults": {**self.faults.to_dict(), "packets_lost": int(self.packets_lost)},
            "duration_s": round(float(self.t[-1]), 6),
            "frame": "NED z-down",
        }
