"""Wind on the quadcopter: steady plus Dryden-like gusts, and the check that it can be held.

Forces [N] in the inertial frame, z down (eq. (60)); seeded by ``faults.fault_rngs``.
"""

from __future__ import annotations

import math

import numpy as np

from uav_ugv.errors import ScenarioError
from uav_ugv.world.faults import FaultConfig


def check_wind_holdable(faults: FaultConfig, mass: float, g: float, f_max: float,
                        tilt_max: float) -> None:
    """ScenarioError unless hovering against the worst wind (steady plus the gust bound in the
    worst direction) needs at most ``f_max`` [N] of thrust and ``tilt_max`` [rad] of tilt:
    thrust vector T = m g u3 + F (eq. (60) at rest)."""
    t = np.array([0.0, 0.0, mass * g]) + np.array(faults.wind_steady)
    need = float(np.linalg.norm(t)) + faults.wind_n
    tilt = math.atan2(math.hypot(t[0], t[1]) + faults.wind_n, t[2] - faults.wind_n)
    if need > f_max or not 0 <= tilt <= tilt_max:
        raise ScenarioError(
            f"wind too strong: holding it needs {need:.2f} N of thrust (max {f_max:g}) and "
            f"{tilt:.2f} rad of tilt (max {tilt_max:g})")


class WindGust:
    """Inertial force [N] on the quad (z down): a mean wind plus a Dryden-like gust, |F| <= wind_n,
    plus the steady wind ``wind_steady`` [N].

    Mean: 0.5 wind_n horizontal, random azimuth.  Gust: per axis a sum of ``n_modes`` sines with
    log-spaced frequencies in [0.1, 3] rad/s, random phases, and amplitudes following the Dryden
    longitudinal spectrum Phi(w) ~ 1 / (1 + (L w / V)^2) (L / V = 2 s), scaled so that the
    horizontal axes' amplitudes sum to 0.5 wind_n and the vertical to 0.15 wind_n.  The norm is
    then clipped to ``wind_n``.  ``force(t)`` is a pure function of ``t`` (any call order).
    """

    def __init__(self, faults: FaultConfig, rng: np.random.Generator, n_modes: int = 8) -> None:
        self.bound = faults.wind_n
        w = np.geomspace(0.1, 3.0, n_modes)
        dw = np.gradient(w)
        amp = np.sqrt(dw / (1.0 + (2.0 * w) ** 2))
        amp /= amp.sum()
        self.omega = w
        self.amp = np.outer(np.array([0.5, 0.5, 0.15]), amp) * self.bound  # (3, n_modes)
        self.phase = rng.uniform(0.0, 2 * np.pi, size=(3, n_modes))
        az = rng.uniform(0.0, 2 * np.pi)
        self.mean = 0.5 * self.bound * np.array([math.cos(az), math.sin(az), 0.0])
        self.steady = np.array(faults.wind_steady, float)  # steady wind, added unclipped

    def force(self, t: float) -> np.ndarray:
        """Wind force at time ``t`` [s], shape (3,), [N]."""
        if self.bound == 0:
            return self.steady.copy()
        f = self.mean + np.sum(self.amp * np.sin(self.omega * float(t) + self.phase), axis=1)
        n = float(np.linalg.norm(f))
        return self.steady + (f * (self.bound / n) if n > self.bound else f)
