"""Swing-foot reference: a lift-off-to-foothold curve in the world frame, re-targeted online.

Horizontal: p(tau) = p0 + s(tau) (p_f - p0) with the minimum-jerk phase
s = 10 tau^3 - 15 tau^4 + 6 tau^5 (zero velocity and acceleration at both ends), tau = t / T
in [0, 1]. Vertical: ground + h 64 tau^3 (1 - tau)^3 - depth tau^3 (apex ``h`` [m] at
tau = 1/2; the curve ends ``depth`` [m] below the ground with a downward velocity, so the foot
lands by the end of the phase); beyond tau = 1 it keeps descending at the end velocity.
"""

from __future__ import annotations

import numpy as np


def min_jerk(tau: float) -> tuple[float, float, float]:
    """s, ds/dtau, d2s/dtau2 of the minimum-jerk phase (tau clipped to [0, 1])."""
    x = float(np.clip(tau, 0.0, 1.0))
    s = 10 * x**3 - 15 * x**4 + 6 * x**5
    ds = 30 * x**2 - 60 * x**3 + 30 * x**4
    dds = 60 * x - 180 * x**2 + 120 * x**3
    return s, ds, dds


def swing_reference(t: float, T: float, p0: np.ndarray, pf: np.ndarray, ground_z: float,
                    height: float, depth: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(position, velocity, acceleration) [m, m/s, m/s^2] of the swing foot at t [s] of T [s]."""
    tau = t / T
    s, ds, dds = min_jerk(tau)
    p = np.empty(3)
    v = np.zeros(3)
    a = np.zeros(3)
    p[:2] = p0[:2] + s * (pf[:2] - p0[:2])
    v[:2] = ds / T * (pf[:2] - p0[:2])
    a[:2] = dds / T**2 * (pf[:2] - p0[:2])
    z0 = p0[2] - ground_z
    if tau <= 1.0:
        x = max(tau, 0.0)
        bump = 64 * x**3 * (1 - x) ** 3
        dbump = 64 * (3 * x**2 * (1 - x) ** 3 - 3 * x**3 * (1 - x) ** 2)
        ddbump = 64 * (6 * x * (1 - x) ** 3 - 18 * x**2 * (1 - x) ** 2 + 6 * x**3 * (1 - x))
        lift = z0 * (1 - s)
        p[2] = ground_z + lift + height * bump - depth * x**3
        v[2] = (-z0 * ds + height * dbump - 3 * depth * x**2) / T
        a[2] = (-z0 * dds + height * ddbump - 6 * depth * x) / T**2
    else:
        vz = -3 * depth / T
        p[2] = ground_z - depth + vz * (t - T)
        v[2] = vz
    return p, v, a


__all__ = ["min_jerk", "swing_reference"]
