"""The governor's fallback law: hover-brake without a solver (non-finite input, LMPC failure)."""

from __future__ import annotations

import numpy as np

from uav_ugv.control.references import disturbance_tilt
from uav_ugv.vehicles.params import QuadParams


def hover_brake(x: np.ndarray, qp: QuadParams, d: np.ndarray | None = None,
                brake_xy: bool = True) -> np.ndarray:
    """Fallback law: level the attitude (or hold the tilt against a known force d [N], world
    NED), brake the velocity (only the vertical one if not ``brake_xy``: all the thrust for
    the altitude), hold altitude; clipped to bounds.  Thrust vector wanted:
    f C u3 = m (g u3 - a) + d with a = -kv v (eq. (60) solved for the input)."""
    v, e, w = x[3:6], x[6:9], x[9:12]
    kv, kp, kd = 1.5, 4.0, 1.0
    acc = -kv * v  # desired inertial acceleration (z down)
    if not brake_xy:
        acc[:2] = 0.0
    dd = np.zeros(3) if d is None else np.asarray(d, float)
    f = (qp.mass * (qp.g - acc[2]) + dd[2]) / max(np.cos(e[0]) * np.cos(e[1]), 0.5)
    # desired roll/pitch (yaw-rotated): small-angle braking plus the tilt holding d
    cy, sy = np.cos(e[2]), np.sin(e[2])
    ax, ay = cy * acc[0] + sy * acc[1], -sy * acc[0] + cy * acc[1]
    pitch_d = np.clip(-ax / qp.g, -0.3, 0.3)
    roll_d = np.clip(ay / qp.g, -0.3, 0.3)
    if d is not None:
        hold = disturbance_tilt(np.array([e[2]]), dd / qp.mass)[0]
        roll_d = np.clip(roll_d + hold[0], -qp.tilt_max, qp.tilt_max)
        pitch_d = np.clip(pitch_d + hold[1], -qp.tilt_max, qp.tilt_max)
    err = np.array([e[0] - roll_d, e[1] - pitch_d, 0.0])
    t = np.diag(qp.inertia) * (-kp * kp * err - 2 * kp * kd * w)
    u = np.array([f, *t])
    u = np.where(np.isfinite(u), u, [qp.hover_thrust, 0, 0, 0])
    return np.clip(u, qp.u_min(), qp.u_max())
