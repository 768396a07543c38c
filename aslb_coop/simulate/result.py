"""Plan-vs-simulation metrics of a rollout (the ``SimResult``).

Definitions (all body velocities are u_B: the F_B origin's velocity expressed in F_B [m/s]):
* ``simulated_mean_body_velocity``: time average of the simulated u_B over the plan's averaging
  window (the steps after the first two), next to ``plan_mean_body_velocity`` on the same window;
* ``velocity_error_rms``: sqrt(mean_k |ubar_sim,k - u_plan,k|^2), ubar_sim,k the simulated u_B
  averaged over the plan interval [t_k, t_k+1) (the plan is Euler, piecewise constant);
* ``max_foot_slip_m``: the largest horizontal displacement of a foot from its touchdown point
  during one stance, over all stances;
* ``min_normal_force_n``: minimum over time of the total ground normal force (0 = airborne);
  ``min_stance_normal_force_n``: minimum of the normal force on the plan's stance foot over the
  middle 80 % of each planned stance (0 there = the planned stance foot lost contact);
* ``loop_closure_residual_max``: largest |v1 - v2| [m] of the loop closures over the rollout;
* ``torque_saturation_fraction``: share of steps with an active torque clamped at its limit;
* ``assist_*``: rms/max of the diagnostic base wrench [N, N m] (0 without an assist).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class SimResult:
    """Scalars of a rollout plus its recorded trajectories (``arrays``, keys ``sim_*``)."""

    control: str
    kp: list[float]
    kd: list[float]
    h: float
    mu: float
    duration_s: float
    planned_duration_s: float
    fell: bool
    fall_reason: str
    steps_planned: int
    steps_completed: int
    touchdowns: int
    simulated_mean_body_velocity: list[float]
    plan_mean_body_velocity: list[float]
    forward_speed_ratio: float
    velocity_error_rms: float
    max_foot_slip_m: float
    stance_slips_m: list[float]
    min_normal_force_n: float
    min_stance_normal_force_n: float
    loop_closure_residual_max: float
    assist: str = "none"
    assist_force_rms_n: float = 0.0
    assist_moment_rms_nm: float = 0.0
    assist_force_max_n: float = 0.0
    assist_moment_max_nm: float = 0.0
    torque_saturation_fraction: float = 0.0
    arrays: dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    def summary(self) -> dict:
        """JSON-ready scalars (no arrays; NaN -> None)."""
        def clean(v):
            if isinstance(v, list):
                return [clean(x) for x in v]
            if isinstance(v, float | np.floating):
                return float(v) if np.isfinite(v) else None
            return v

        return {k: clean(v) for k, v in self.__dict__.items() if k != "arrays"}

    def npz_arrays(self) -> dict[str, np.ndarray]:
        """The simulated trajectories, for ``walk.npz`` (keys ``sim_*``)."""
        return dict(self.arrays)


def _nanmin(x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    return float(x.min()) if x.size else float("nan")


def summarise(plan, ctrl, h, mu, u_all, fn_total, fn_stance, slips, touchdowns, res_max, fell,
              reason, arrays, legs) -> SimResult:
    """Build the SimResult from the per-step logs (``u_all``: (N, 3) u_B at every step)."""
    n_done = u_all.shape[0]
    t_end = n_done * h
    per = max(1, int(round((plan.t[1] - plan.t[0]) / h)))
    K_sim = min(plan.K, n_done // per)
    ubar = u_all[: K_sim * per].reshape(K_sim, per, 3).mean(axis=1) if K_sim else np.zeros((0, 3))
    err = ubar - plan.body_velocity[:K_sim]
    rmse = float(np.sqrt(np.mean(np.sum(err**2, axis=1)))) if K_sim else float("nan")
    win = plan.averaging_window()
    k0, k1 = win.start, min(win.stop, K_sim)
    u_sim_mean = ubar[k0:k1].mean(axis=0) if k1 > k0 else np.full(3, np.nan)
    u_plan_mean = plan.body_velocity[win].mean(axis=0)
    ratio = float(u_sim_mean[0] / u_plan_mean[0]) if abs(u_plan_mean[0]) > 1e-9 else float("nan")
    starts = list(plan.phase_starts()) + [plan.K]
    mask = np.zeros(n_done, dtype=bool)
    for a, b in zip(starts[:-1], starts[1:], strict=True):
        ta, tb = plan.t[a], plan.t[min(b, plan.K - 1)]
        lo, hi = ta + 0.1 * (tb - ta), tb - 0.1 * (tb - ta)
        mask[int(np.ceil(lo / h)): int(min(n_done, np.floor(hi / h)))] = True
    steps_done = int(sum(1 for a in starts[1:] if plan.t[min(a, plan.K - 1)] <= t_end + 1e-9))
    return SimResult(
        control=ctrl.mode, kp=[float(x) for x in ctrl.kp], kd=[float(x) for x in ctrl.kd],
        h=float(h), mu=float(mu), duration_s=float(t_end), planned_duration_s=float(plan.t[-1]),
        fell=bool(fell), fall_reason=reason, steps_planned=len(starts) - 1,
        steps_completed=steps_done,
        touchdowns=int(touchdowns),
        simulated_mean_body_velocity=[float(x) for x in u_sim_mean],
        plan_mean_body_velocity=[float(x) for x in u_plan_mean],
        forward_speed_ratio=ratio, velocity_error_rms=rmse,
        max_foot_slip_m=float(max(slips)) if slips else 0.0,
        stance_slips_m=[float(x) for x in slips],
        min_normal_force_n=_nanmin(fn_total),
        min_stance_normal_force_n=_nanmin(np.where(mask, fn_stance, np.nan)),
        loop_closure_residual_max=float(res_max), arrays=arrays,
    )
