"""External-force observer of the quadcopter, for offset-free docking under wind (issue 8).

The LMPC of Sec. 8.2 plans with the nominal model (60); a constant external force F (wind)
then leaves a steady position offset (measured: about 0.5 m per newton with our weights).  This
observer estimates F from the quad's own state estimates and the commands it applied, so that
the MPC can plan with it (offset-free MPC: add F / m to the predicted acceleration, i.e. to the
drift ``c[3:6] += dt F / m`` of the Euler discretisation (63)).

Translational part of (60), NED z down, ZOH input over [t_{k-1}, t_k]:
    m v' = m g u3 - f C(e) u3 + F
    r_k = m (v_k - v_{k-1}) / dt - m g u3 + f_{k-1} C(e_mid) u3,   e_mid = (e_{k-1} + e_k) / 2
    F_k = F_{k-1} + (dt / tau) (r_k - F_{k-1}),   |F_k| <= f_max   (first-order low-pass)
A non-finite residual (e.g. a NaN estimate) is skipped, so the estimate is always finite.

Usage in the sim loop (before the controller at each sample)::

    obs = ForceObserver(qp, dt)
    ...
    f_hat = obs.update(x_q_est, u_q)      # u_q: the command applied over the last period
    u_q, info = gov.step(t, x_q_est, u_q, x_r_est, f_ext=f_hat)
"""

from __future__ import annotations

import math

import numpy as np

from .exceptions import ScenarioError
from .models import rot_zyx
from .params import QuadParams


class ForceObserver:
    """Low-pass estimate [N] of the external inertial force on the quad (time constant tau [s])."""

    def __init__(self, qp: QuadParams, dt: float, tau: float = 0.5, f_max: float = 5.0) -> None:
        if not (math.isfinite(dt) and dt > 0 and math.isfinite(tau) and tau >= dt):
            raise ScenarioError(f"observer needs dt > 0 and tau >= dt, got dt={dt}, tau={tau}")
        self.qp, self.dt, self.tau, self.f_max = qp, float(dt), float(tau), float(f_max)
        self.estimate = np.zeros(3)
        self._prev: np.ndarray | None = None
        self.skipped = 0

    def residual(self, x_prev: np.ndarray, x: np.ndarray, u_prev: np.ndarray) -> np.ndarray:
        """Force [N] that explains the velocity change x_prev -> x under input u_prev."""
        qp = self.qp
        e_mid = 0.5 * (x_prev[6:9] + x[6:9])
        thrust = u_prev[0] * rot_zyx(e_mid)[:, 2]
        return qp.mass * (x[3:6] - x_prev[3:6]) / self.dt - qp.mass * qp.g * np.array(
            [0.0, 0.0, 1.0]) + thrust

    def update(self, x_q: np.ndarray, u_prev: np.ndarray) -> np.ndarray:
        """Feed the quad state estimate at this sample and the input applied since the last one."""
        x_q = np.asarray(x_q, float)
        if self._prev is not None:
            r = self.residual(self._prev, x_q, np.asarray(u_prev, float))
            if np.all(np.isfinite(r)):
                self.estimate = self.estimate + (self.dt / self.tau) * (r - self.estimate)
                n = float(np.linalg.norm(self.estimate))
                if n > self.f_max:
                    self.estimate *= self.f_max / n
            else:
                self.skipped += 1
        if np.all(np.isfinite(x_q)):
            self._prev = x_q.copy()
        return self.estimate.copy()
