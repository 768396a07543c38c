"""Linear inverted pendulum in the x-z plane of F_B, eq. (30)-(31).

State x_c = [dr_x, dr_z, d/dt dr_x, d/dt dr_z] with dr = r_c - r_CoM the contact point relative
to the CoM [m, m/s]. With the foot fixed in F_I, d^2/dt^2 dr = -a_CoM = omega0^2 dr.
"""

from __future__ import annotations

import numpy as np


def a_lipm(omega0: float) -> np.ndarray:
    """Continuous LIPM matrix A_lipm (4x4) of eq. (30) [1/s, 1/s^2]."""
    a = np.zeros((4, 4))
    a[0:2, 2:4] = np.eye(2)
    a[2:4, 0:2] = omega0**2 * np.eye(2)
    return a


def a_discrete(omega0: float, dt: float) -> np.ndarray:
    """Euler transition I + dt A_lipm of eq. (31)."""
    return np.eye(4) + dt * a_lipm(omega0)


def propagators(omega0: float, dt: float, n: int) -> np.ndarray:
    """Stack [Ad^0, Ad^1, ..., Ad^n] (n+1, 4, 4): sample k of a phase is Ad^(k-1) x_1."""
    ad = a_discrete(omega0, dt)
    out = np.empty((n + 1, 4, 4))
    out[0] = np.eye(4)
    for k in range(1, n + 1):
        out[k] = ad @ out[k - 1]
    return out


def rollout(x1: np.ndarray, omega0: float, dt: float, n: int) -> np.ndarray:
    """States x_1..x_n (n, 4) of one phase from its initial state, eq. (31)."""
    return np.einsum("kij,j->ki", propagators(omega0, dt, n - 1), x1)


def orbit(omega0: float, dt: float, nn: int, offset: float, u_mean: float) -> np.ndarray:
    """Samples (nn, 2) [dr, d/dt dr] of the periodic LIPM orbit of one phase along one axis
    (ours, H-LIP style): ``dr(t) = c cosh(w s) + e sinh(w s)``, ``s = t - T/2``, ``T = nn dt``,
    with ``c = offset / cosh(w T/2)`` (the foot ``offset`` [m] from the CoM at the switches, the
    sign of the leg's side) and ``e = -u_mean T / (2 sinh(w T/2))`` (the body moves on average
    at ``u_mean`` [m/s], since u_B = -d/dt dr). Symmetric in time: the lateral velocity turns
    sign inside each phase and alternates with the stance leg around the mean."""
    w = omega0
    T = nn * dt
    s = np.arange(nn) * dt - 0.5 * T
    c = offset / np.cosh(0.5 * w * T)
    e = -u_mean * T / (2.0 * np.sinh(0.5 * w * T))
    ch, sh = np.cosh(w * s), np.sinh(w * s)
    return np.stack([c * ch + e * sh, w * (c * sh + e * ch)], axis=1)
