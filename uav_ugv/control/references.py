"""Quad reference states over the rover's predicted motion (the governor's references).

World NED, z down; rover states (px, py, psi, vx, wz); quad states of eq. (60)
(p, v, roll-pitch-yaw, body rates).
"""

from __future__ import annotations

import numpy as np


def wrap(a):
    """Angle(s) wrapped to [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def predict_rover_many(x_r: np.ndarray, taus: np.ndarray) -> np.ndarray:
    """Rover states (n, 5) at times ``taus`` ahead (constant vx, wz: unicycle arcs)."""
    px, py, psi, vx, wz = x_r
    taus = np.asarray(taus, float)
    if abs(wz) < 1e-9:
        dx, dy = vx * taus * np.cos(psi), vx * taus * np.sin(psi)
    else:
        dx = vx / wz * (np.sin(psi + wz * taus) - np.sin(psi))
        dy = -vx / wz * (np.cos(psi + wz * taus) - np.cos(psi))
    n = taus.size
    return np.column_stack([px + dx, py + dy, psi + wz * taus, np.full(n, vx), np.full(n, wz)])


def rover_to_quad_ref(xr: np.ndarray, z: float, yaw_now: float,
                      d_over_m: np.ndarray | None = None,
                      yaw: np.ndarray | None = None) -> np.ndarray:
    """Quad reference states (n, 12) over rover states (n, 5): same p_xy, v, yaw, yaw rate, at
    height z (NED); yaw unwrapped near ``yaw_now``; roll/pitch the feed-forward tilt that gives
    the rover's centripetal acceleration against the estimated external acceleration
    ``d_over_m`` [m/s^2] (world): (f / m) C u3 = g u3 + d / m - a_ref."""
    n = xr.shape[0]
    ref = np.zeros((n, 12))
    ref[:, 0], ref[:, 1], ref[:, 2] = xr[:, 0], xr[:, 1], z
    ref[:, 3], ref[:, 4] = xr[:, 3] * np.cos(xr[:, 2]), xr[:, 3] * np.sin(xr[:, 2])
    ref[:, 8] = yaw_now + wrap(xr[:, 2] - yaw_now) if yaw is None else yaw
    ref[:, 11] = xr[:, 4]
    # feed-forward tilt of the rover's centripetal acceleration (a = vx wz n, n left normal):
    # thrust direction C u3 ~ g u3 - a; in the heading frame Ry(pitch) Rx(roll) u3
    a_lat = xr[:, 3] * xr[:, 4]  # [m/s^2] along the body y (right) axis of the rover
    d = np.column_stack([np.zeros(n), -a_lat, np.full(n, 9.81)])
    if d_over_m is not None:  # external acceleration, rotated into each heading frame
        c, s_ = np.cos(ref[:, 8]), np.sin(ref[:, 8])
        d[:, 0] += c * d_over_m[0] + s_ * d_over_m[1]
        d[:, 1] += -s_ * d_over_m[0] + c * d_over_m[1]
        d[:, 2] += d_over_m[2]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    ref[:, 6] = np.arcsin(-d[:, 1])
    ref[:, 7] = np.arctan2(d[:, 0], d[:, 2])
    return ref


def clip_norm(v: np.ndarray, r: float) -> np.ndarray:
    """Rows of v (n, k) scaled down to a norm of at most r."""
    n = np.linalg.norm(v, axis=1, keepdims=True)
    return v * np.minimum(1.0, r / np.maximum(n, 1e-12))


def disturbance_tilt(yaw: np.ndarray, d_over_m: np.ndarray) -> np.ndarray:
    """(roll, pitch) (n, 2) [rad] that hold the external acceleration ``d_over_m`` [m/s^2]
    (world) in hover at the headings ``yaw``: (f / m) C u3 = g u3 + d / m."""
    xr = np.zeros((np.size(yaw), 5))
    xr[:, 2] = yaw
    return rover_to_quad_ref(xr, 0.0, 0.0, d_over_m)[:, 6:8]
