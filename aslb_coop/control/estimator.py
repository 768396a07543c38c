"""A complementary filter on the measured configuration (noisy positions, clean-ish rates).

Active coordinates q_a = [p (3), quat xyzw (4), theta (6)], rates v_a = [v (3, F_B),
omega (3, F_B), theta_dot (6)]. Every tick the estimate is propagated with the measured rates
and pulled towards the measured configuration with gain k = dt / tau [-]:

    p  <- p + dt R v + k (p_m - p);   R <- R exp(dt omega) exp(k log(R^T R_m));
    theta <- theta + dt theta_dot + k (theta_m - theta).

Position noise of std sigma is reduced about sqrt(k / 2) times; a bias in the rates gives a
steady offset tau x bias.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


class ConfigurationFilter:
    """``q_a_est = filter(q_a_measured, v_a_measured, dt)``; tau [s] time constant."""

    def __init__(self, tau: float) -> None:
        if not tau > 0:
            raise ValueError("filter time constant must be > 0")
        self.tau = float(tau)
        self.q: np.ndarray | None = None

    def __call__(self, q_m: np.ndarray, v_m: np.ndarray, dt: float) -> np.ndarray:
        q_m = np.asarray(q_m, dtype=float)
        if self.q is None:
            self.q = q_m.copy()
            return self.q.copy()
        k = min(dt / self.tau, 1.0)
        q = self.q
        R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
        Rm = pin.Quaternion(q_m[6], q_m[3], q_m[4], q_m[5]).toRotationMatrix()
        p = q[:3] + dt * R @ v_m[:3]
        p = p + k * (q_m[:3] - p)
        R = R @ pin.exp3(dt * v_m[3:6])
        R = R @ pin.exp3(k * pin.log3(R.T @ Rm))
        th = q[7:] + dt * v_m[6:]
        th = th + k * (q_m[7:] - th)
        out = np.r_[p, pin.Quaternion(R).coeffs(), th]
        self.q = out
        return out.copy()


__all__ = ["ConfigurationFilter"]
