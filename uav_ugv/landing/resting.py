"""The quad on the platform: thrust to idle, then the rest check that keeps the landing or
lifts off to go around.

* Idle: from touchdown the thrust ramps from its touchdown value to idle over ``ramp_s`` [s] while
  the touchdown tilt (times ``hold_tilt``) is held by a PD on roll and pitch (friction then carries
  the wind the tilted thrust held), then idle with no torque. * Rest check (sequential): a resting
  quad's offset from the pad centre is a constant, so its relative position fixes
  (``uav_ugv.estimation.kalman.RelativeFixes``: white noise, not the filtered estimates, whose
  errors are correlated in time) average down.  From ``rest_settle`` s after touchdown, with m the
  mean of the fixes stamped since and s the std of that mean (sample std / sqrt(n), the larger
  axis), the check looks at every step once it has ``rest_min_fixes`` fixes: it keeps the landing as
  soon as |m| + k_rest s <= dock_tol (confident of resting inside the docking tolerance), lifts off
  as soon as |m| - k_lift s > dock_tol (confident of resting outside), and waits while neither
  holds, at most ``rest_check`` s; then it keeps only a landing confidently inside.  Clear cases are
  decided in ~0.5 s, close ones get up to ``rest_check`` s of fixes (s shrinks as 1 / sqrt(time)).
  With fewer than ``rest_min_fixes`` fixes at the end (none paired) the landing is kept; without
  fixes (the estimates are not filtered) at once.
* Lift-off: until the gear leaves the plate the thrust is ``lift_factor`` times the touchdown
  thrust (weight plus wind) at the touchdown tilt, with no MPC: linearised at idle thrust, the
  LMPC sees no lever from the tilt to the horizontal force and tilts freely.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_ugv.landing.final_approach import LandingConfig
from uav_ugv.vehicles.params import QuadParams


@dataclass(frozen=True)
class RestEstimate:
    """Mean offset [m] (forward, left of the rover's heading), std of the mean [m], count."""

    mean: np.ndarray
    sem: float
    n: int


def rest_estimate(rows: np.ndarray, t_from: float, t_to: float) -> RestEstimate:
    """Mean of the relative fixes ``rows`` ([stamp, e_fwd, e_left]) stamped in
    [t_from, t_to] [s] and its std (sample std / sqrt(n), the larger axis)."""
    rows = np.asarray(rows, float).reshape(-1, 3)
    sel = rows[(rows[:, 0] >= t_from - 1e-9) & (rows[:, 0] <= t_to + 1e-9), 1:]
    n = sel.shape[0]
    if n < 2:
        return RestEstimate(sel.mean(axis=0) if n else np.zeros(2), float("inf"), n)
    sem = float(np.max(sel.std(axis=0, ddof=1))) / float(np.sqrt(n))
    return RestEstimate(sel.mean(axis=0), sem, n)


def rest_verdict(est: RestEstimate, cfg: LandingConfig, final: bool,
                 camera: bool = False) -> str | None:
    """The sequential rest check on the fixes so far: "keep" once |m| + k_rest s <= dock_tol,
    "lift-off" once |m| - k_lift s > dock_tol, else None (wait); ``final`` (the window is
    over): "keep" only when confidently inside, or with too few fixes to judge (too few of the
    camera's: "lift-off", the marker was hardly in view); ``camera``:
    the fixes are the camera's (``camera_rest_tol`` and ``camera_rest_min_fixes`` instead of
    dock_tol and rest_min_fixes)."""
    tol = cfg.camera_rest_tol if camera else cfg.dock_tol
    if est.n < (cfg.camera_rest_min_fixes if camera else cfg.rest_min_fixes):
        if not final:
            return None
        # no fixes to judge: kept; too few of the camera's (the marker hardly in view): a hop
        return "lift-off" if camera else "keep"
    dist = float(np.linalg.norm(est.mean))
    if dist + cfg.k_rest * est.sem <= tol:
        return "keep"
    if final or dist - cfg.k_lift * est.sem > tol:
        return "lift-off"
    return None


class OnPad:
    """One stay on the platform from the touchdown at ``t0`` [s] with thrust ``f0`` [N] and
    roll, pitch ``tilt`` [rad] (already scaled by ``hold_tilt``)."""

    def __init__(self, t0: float, f0: float, tilt: np.ndarray, qp: QuadParams,
                 cfg: LandingConfig, idle_thrust: float = 0.0, ramp_s: float = 0.3) -> None:
        self.t0, self.f0, self.tilt = t0, f0, np.asarray(tilt, float)
        self.qp, self.cfg, self.idle, self.ramp = qp, cfg, idle_thrust, ramp_s
        self.verdict: str | None = None  # None: checking; "keep" or "lift-off"
        self.estimate: RestEstimate | None = None

    def _at_tilt(self, f: float, x_q: np.ndarray) -> np.ndarray:
        """Thrust f [N] with a PD on roll and pitch toward the touchdown tilt."""
        kp, kd = 4.0, 1.0
        err = np.array([x_q[6] - self.tilt[0], x_q[7] - self.tilt[1], 0.0])
        tau = np.diag(self.qp.inertia) * (-kp * kp * err - 2 * kp * kd * x_q[9:12])
        return np.clip(np.array([f, *tau]), self.qp.u_min(), self.qp.u_max())

    def command(self, t: float, x_q: np.ndarray) -> np.ndarray:
        """Thrust ramped to idle with the tilt held, then idle (u = [f, tau] [N, N m])."""
        if self.ramp <= 0 or t - self.t0 >= self.ramp:
            return np.array([self.idle, 0.0, 0.0, 0.0])
        s = (t - self.t0) / self.ramp
        return self._at_tilt(self.idle + (1.0 - s) * (self.f0 - self.idle), x_q)

    def lift_command(self, x_q: np.ndarray) -> np.ndarray:
        """While the gear still touches after a lift-off verdict: ``lift_factor`` times the
        touchdown thrust (at least the weight) at the touchdown tilt."""
        f0 = max(self.f0, self.qp.mass * self.qp.g)
        return self._at_tilt(self.cfg.lift_factor * f0, x_q)

    def summary(self) -> dict:
        """JSON record: touchdown time [s], verdict, mean offset and its std [m], fixes."""
        e = self.estimate
        return {"touchdown_s": float(self.t0), "verdict": self.verdict,
                "offset_m": None if e is None else float(np.linalg.norm(e.mean)),
                "offset_std_m": None if e is None or not np.isfinite(e.sem) else float(e.sem),
                "fixes": 0 if e is None else int(e.n)}

    def check(self, t: float, rows: np.ndarray | None, camera: bool = False) -> str | None:
        """The verdict, once given fixed: "keep" or "lift-off"; None while checking (from
        ``rest_settle`` to at most ``rest_settle + rest_check`` s after touchdown)."""
        c = self.cfg
        t_from, t_to = self.t0 + c.rest_settle, self.t0 + c.rest_settle + c.rest_check
        if self.verdict is not None or t < t_from - 1e-9:
            return self.verdict
        if rows is None:  # no fixes to judge (the estimates are not filtered)
            self.verdict = "keep"
            return self.verdict
        final = t >= t_to - 1e-9
        self.estimate = rest_estimate(rows, t_from, min(t, t_to))
        self.verdict = rest_verdict(self.estimate, c, final, camera)
        return self.verdict
