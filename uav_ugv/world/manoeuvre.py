"""The leader rover's seeded speed and turn profile, and the traction forces that track it.

Rover state (5): [px, py [m], psi [rad], vx [m/s], wz [rad/s]] (eq. (61)).
"""

from __future__ import annotations

import math

import numpy as np

from uav_ugv.world.faults import NR, FaultConfig, check_state


class RoverManoeuvre:
    """Seeded speed and turn profile of the leader rover, and the traction forces that track it.

    Segments of random length in [3, 8] s: each picks a target speed in [0.2, v_max] (ramped at
    ``rover_accel`` [m/s^2]) and a yaw rate in {-w, 0, +w} with w = ``rover_yaw_rate`` [rad/s].
    With both zero the profile holds ``v0`` and ``yaw_rate0``.  The first ``hold_s`` seconds keep
    the initial motion.  Profiles are precomputed up to ``horizon_s`` and then held.
    """

    def __init__(self, faults: FaultConfig, rng: np.random.Generator, v0: float = 0.0,
                 yaw_rate0: float = 0.0, v_max: float = 1.0, horizon_s: float = 600.0,
                 hold_s: float = 2.0, k_v: float = 2.0, k_w: float = 5.0) -> None:
        self.a = faults.rover_accel
        self.w = faults.rover_yaw_rate
        self.v0, self.w0, self.k_v, self.k_w = float(v0), float(yaw_rate0), k_v, k_w
        starts, vt, wt = [0.0, hold_s], [self.v0, self.v0], [self.w0, self.w0]
        t = hold_s
        while t < horizon_s and (self.a > 0 or self.w > 0):
            t += rng.uniform(3.0, 8.0)
            starts.append(t)
            vt.append(rng.uniform(0.2, v_max) if self.a > 0 else self.v0)
            wt.append(self.w * rng.choice([-1.0, 0.0, 1.0]) if self.w > 0 else self.w0)
        self._t = np.array(starts)
        self._vt = np.array(vt)
        self._wt = np.array(wt)
        # speed at each segment start, ramping at rate a toward the segment's target
        v = [self.v0]
        for i in range(1, len(starts)):
            dur = starts[i] - starts[i - 1]
            v.append(self._ramp(v[-1], vt[i - 1], dur))
        self._v_start = np.array(v)

    def _ramp(self, v: float, target: float, tau: float) -> float:
        if self.a == 0:
            return target
        step = self.a * tau
        return target if abs(target - v) <= step else v + math.copysign(step, target - v)

    def reference(self, t: float) -> tuple[float, float, float]:
        """(speed [m/s], acceleration [m/s^2], yaw rate [rad/s]) references at time ``t`` [s]."""
        i = int(np.searchsorted(self._t, t, side="right")) - 1
        i = min(max(i, 0), len(self._t) - 1)
        v_s, target = self._v_start[i], self._vt[i]
        v = self._ramp(v_s, target, t - self._t[i])
        acc = 0.0 if v == target else math.copysign(self.a, target - v)
        return v, acc, float(self._wt[i])

    def traction(self, t: float, x_rover: np.ndarray, m_r: float, j_r: float,
                 track_width: float, yaw_sign: float = 1.0,
                 f_max: float | None = None) -> np.ndarray:
        """Traction forces (f_right, f_left) [N] that track ``reference(t)``, eq. (61) inverted.

        Assumes vx' = (f_r + f_l) / m_r and wz' = yaw_sign (track_width / 2) (f_r - f_l) / j_r.
        yaw_sign = +1: right wheels at -track_width/2 on a y-left body axis, yaw about +z up;
        yaw_sign = -1: y-right / z-down body frame (right wheels at +track_width/2), as
        ``models.rover_dynamics``.  ``f_max`` [N]: clip each force to [-f_max, f_max].
        """
        acc, wdot = self.rates(t, x_rover)
        return rover_forces(acc, wdot, m_r, j_r, track_width, yaw_sign, f_max)

    def rates(self, t: float, x_rover: np.ndarray) -> tuple[float, float]:
        """(vx' [m/s^2], wz' [rad/s^2]) that track ``reference(t)`` from the state ``x_rover``."""
        x = check_state(x_rover, NR, "rover")
        v_ref, a_ref, w_ref = self.reference(t)
        return a_ref + self.k_v * (v_ref - x[3]), self.k_w * (w_ref - x[4])


def rover_forces(acc: float, wdot: float, m_r: float, j_r: float, track_width: float,
                 yaw_sign: float = 1.0, f_max: float | None = None) -> np.ndarray:
    """Traction forces (f_right, f_left) [N] giving vx' = ``acc``, wz' = ``wdot`` (eq. (61)
    inverted; ``RoverManoeuvre.traction``)."""
    fsum = m_r * acc
    fdiff = yaw_sign * j_r * wdot / (0.5 * track_width)
    f = np.array([0.5 * (fsum + fdiff), 0.5 * (fsum - fdiff)])
    return f if f_max is None else np.clip(f, -f_max, f_max)
