"""Swing-foot reference: a lift-off-to-foothold curve in the world frame, re-targeted online.

Horizontal: p(tau) = p0 + s(tau / land) (p_f - p0) with the minimum-jerk phase
s = 10 x^3 - 15 x^4 + 6 x^5 (zero velocity and acceleration at both ends), tau = t / T; the
foot is above its foothold, at rest horizontally, from tau = ``land`` on (a point foot that
lands moving sideways kicks the stance foot into slipping).
Vertical: from the lift-off height down to the ground along (1 - s(tau)), plus the clearance
bump h 64 tau^3 (1 - tau)^3 (apex ``h`` [m] at tau = 1/2), plus v_td T (tau^3 - tau^4): the
foot reaches the ground at tau = 1 descending at ``v_td`` [m/s], and keeps descending at that
speed beyond (a late touchdown still comes). An optional horizontal touchdown velocity
(:mod:`.impact`) is added the same way.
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
                    height: float, v_td: float, land: float = 1.0,
                    v_td_xy: np.ndarray | None = None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(position, velocity, acceleration) [m, m/s, m/s^2] of the swing foot at t [s] of T [s].
    ``v_td_xy`` [m/s]: horizontal velocity at touchdown (the curve still ends at ``pf``:
    added as -v T (tau^3 - tau^4), continued at that velocity beyond tau = 1)."""
    tau = t / T
    Th = land * T
    sh, dsh, ddsh = min_jerk(t / Th)
    p = np.empty(3)
    v = np.zeros(3)
    a = np.zeros(3)
    p[:2] = p0[:2] + sh * (pf[:2] - p0[:2])
    v[:2] = dsh / Th * (pf[:2] - p0[:2])
    a[:2] = ddsh / Th**2 * (pf[:2] - p0[:2])
    s, ds, dds = min_jerk(tau)
    z0 = p0[2] - ground_z
    if tau <= 1.0:
        x = max(tau, 0.0)
        bump = 64 * x**3 * (1 - x) ** 3
        dbump = 64 * (3 * x**2 * (1 - x) ** 3 - 3 * x**3 * (1 - x) ** 2)
        ddbump = 64 * (6 * x * (1 - x) ** 3 - 18 * x**2 * (1 - x) ** 2 + 6 * x**3 * (1 - x))
        # touchdown term: zero at both ends, d/dtau = -1 at tau = 1 (times v_td T)
        td, dtd, ddtd = x**3 - x**4, 3 * x**2 - 4 * x**3, 6 * x - 12 * x**2
        c = v_td * T
        p[2] = ground_z + z0 * (1 - s) + height * bump + c * td
        v[2] = (-z0 * ds + height * dbump + c * dtd) / T
        a[2] = (-z0 * dds + height * ddbump + c * ddtd) / T**2
    else:
        p[2] = ground_z - v_td * (t - T)
        v[2] = -v_td
    if v_td_xy is not None:
        vh = np.asarray(v_td_xy, dtype=float)[:2]
        x = float(np.clip(tau, 0.0, 1.0))
        p[:2] += -vh * T * (x**3 - x**4) + vh * max(t - T, 0.0)
        v[:2] += -vh * (3 * x**2 - 4 * x**3) if tau <= 1.0 else vh
        a[:2] += -vh / T * (6 * x - 12 * x**2) if tau <= 1.0 else 0.0
    return p, v, a


__all__ = ["min_jerk", "swing_reference"]
