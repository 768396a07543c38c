"""Heading frame and the commanded CoM path, as pure functions on arrays.

Frames: world z up; heading frame H = Rz(psi) (x forward, y left). The commanded heading
psi(t) = yaw_0 + W (t - t_walk) turns at the gait's yaw rate W [rad/s]; the reference CoM path
is the integral of the heading-frame velocity command along psi(t).
"""

from __future__ import annotations

import numpy as np


def yaw_of(R: np.ndarray) -> float:
    """Heading [rad] of the body x axis in the world x-y plane."""
    return float(np.arctan2(R[1, 0], R[0, 0]))


def rz(a: float) -> np.ndarray:
    """Rotation about the world z axis by a [rad] (3, 3)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def reference_path(p0: np.ndarray, yaw0: float, u: np.ndarray, yaw_rate: float,
                   s: float) -> np.ndarray:
    """p0 [m] plus the integral over s [s] of the heading-frame velocity u (forward, left)
    [m/s] along the heading yaw0 + yaw_rate tau [rad]: the commanded CoM path (x, y)."""
    p1 = yaw0 + yaw_rate * s
    if abs(yaw_rate * s) < 1e-9:
        integral = s * rz(yaw0)[:2, :2]
    else:
        dsn, dcs = np.sin(p1) - np.sin(yaw0), np.cos(p1) - np.cos(yaw0)
        integral = np.array([[dsn, dcs], [-dcs, dsn]]) / yaw_rate
    return np.asarray(p0, dtype=float)[:2] + integral @ np.asarray(u, dtype=float)


__all__ = ["reference_path", "rz", "yaw_of"]
