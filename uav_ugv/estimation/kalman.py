"""State estimation for docking: Kalman filters on the quad, the rover and the platform.

* ``QuadForceKF``: per axis (x, y, z share one covariance) the extended state [p, v, d] with
  d the external force [N] (wind), from eq. (60): p+ = p + dt v + dt^2/2 (a + d/m),
  v+ = v + dt (a + d/m), d+ = d + random walk, with a = g u3 - (f/m) C(e) u3 from the applied
  thrust and the attitude estimate (mean of the period's two ends); measured p and v.  d is
  the disturbance estimate that the MPCs take as a known force (a force observer from the
  model's prediction error).
* ``RoverKF``: extended Kalman filter on the rover's constant-turn model (61) unforced,
  x = [px, py, psi, vx, wz] with white accelerations on vx and wz, fed by the time-stamped,
  delayed, lossy messages: it is kept at the stamp of the newest message and predicted forward
  to the query time (``estimate``), so a delay costs only prediction.
* ``PadKF``: the pad centre's offset from the rover's ground point (dx, dy, z) as per-axis
  constant-velocity states, carried by the same messages (heave and tilt of rough terrain).
* ``RelativeFixes``: the quad's raw position fixes relative to the pad centre, paired with the
  rover messages of the same stamp (a resting quad's offset is a constant, so they average
  down: ``uav_ugv.landing.resting``).
* ``DisturbanceObserver``: the governor's own force estimate from the velocity prediction error
  (used when no filter supplies one).
"""

from __future__ import annotations

import math

import numpy as np

from uav_ugv.vehicles.models import quad_dynamics, rk4, rot_zyx
from uav_ugv.vehicles.params import QuadParams
from uav_ugv.world.faults import predict_rover


def _cv_model(dt: float, q_acc: float) -> tuple[np.ndarray, np.ndarray]:
    """(A, Q) of a [position, velocity] pair under white acceleration of PSD q_acc^2."""
    a = np.array([[1.0, dt], [0.0, 1.0]])
    q = q_acc ** 2 * np.array([[dt ** 3 / 3, dt ** 2 / 2], [dt ** 2 / 2, dt]])
    return a, q


class QuadForceKF:
    """Linear KF on [p, v, d] per axis; ``x`` (3, 3) rows p, v, d (columns x, y, z).

    sigma_p [m], sigma_v [m/s]: measurement noise std; q_acc [m/s^2/sqrt(Hz)]: model error;
    q_force [N/sqrt(s)]: random walk of the disturbance; bound [N]: |d| clip per axis.
    """

    def __init__(self, qp: QuadParams, dt: float, sigma_p: float, sigma_v: float,
                 q_acc: float = 0.5, q_force: float = 3.0, bound: float = 8.0) -> None:
        self.qp, self.dt, self.bound = qp, dt, bound
        m = qp.mass
        self.a = np.array([[1.0, dt, dt * dt / (2 * m)], [0.0, 1.0, dt / m], [0.0, 0.0, 1.0]])
        _, qcv = _cv_model(dt, q_acc)
        self.q = np.zeros((3, 3))
        self.q[:2, :2] = qcv
        self.q[2, 2] = q_force ** 2 * dt
        self.h = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        self.r = np.diag([max(sigma_p, 1e-4) ** 2, max(sigma_v, 1e-4) ** 2])
        self.x: np.ndarray | None = None
        self.p = np.diag([self.r[0, 0], self.r[1, 1], 4.0])
        self.frozen = False
        self._e_prev = np.zeros(3)

    @property
    def force(self) -> np.ndarray:
        """Disturbance estimate d [N] (world)."""
        return np.zeros(3) if self.x is None else self.x[2].copy()

    @property
    def sigma_p(self) -> float:
        """Position std [m] (per axis)."""
        return math.sqrt(self.p[0, 0])

    def update(self, x_meas: np.ndarray, u_applied: np.ndarray) -> np.ndarray:
        """Predict with the input applied over the last period, correct with the measured p, v;
        return the filtered 12-state (angles and rates as measured)."""
        x_meas = np.asarray(x_meas, float)
        if self.x is None:
            self.x = np.vstack([x_meas[0:3], x_meas[3:6], np.zeros(3)])
        else:
            qp = self.qp
            # thrust direction over the period: mean of its two ends (the quad rotates)
            c3 = 0.5 * (rot_zyx(x_meas[6:9])[:, 2] + rot_zyx(self._e_prev)[:, 2])
            acc = np.array([0.0, 0.0, qp.g]) - (u_applied[0] / qp.mass) * c3
            b = np.array([self.dt ** 2 / 2, self.dt, 0.0])
            self.x = self.a @ self.x + np.outer(b, acc)
            self.p = self.a @ self.p @ self.a.T + self.q
            if self.frozen:  # the force state is held (e.g. the contact force would leak in)
                self.p[2, :2] = self.p[:2, 2] = 0.0
            s = self.h @ self.p @ self.h.T + self.r
            k = self.p @ self.h.T @ np.linalg.inv(s)
            if self.frozen:
                k[2] = 0.0
            innov = np.vstack([x_meas[0:3], x_meas[3:6]]) - self.h @ self.x
            self.x = self.x + k @ innov
            self.p = (np.eye(3) - k @ self.h) @ self.p
            self.x[2] = np.clip(self.x[2], -self.bound, self.bound)
        self._e_prev = x_meas[6:9].copy()
        out = x_meas.copy()
        out[0:3], out[3:6] = self.x[0], self.x[1]
        return out


class RoverKF:
    """EKF on the rover's constant-turn model fed by time-stamped messages.

    sigma [per component of ``ROVER_NOISE_SCALE`` times noise_sigma]: measurement noise std;
    q_acc [m/s^2], q_yaw [rad/s^2]: white accelerations (the rover's speed and turn changes).
    """

    def __init__(self, sigma: np.ndarray, q_acc: float = 0.6, q_yaw: float = 0.6) -> None:
        self.r = np.diag(np.maximum(np.asarray(sigma, float), 1e-4) ** 2)
        self.q_acc, self.q_yaw = q_acc, q_yaw
        self.x: np.ndarray | None = None
        self.p = self.r.copy()
        self.stamp = -math.inf

    def _jacobian(self, x: np.ndarray, tau: float) -> np.ndarray:
        """d predict_rover / d x by central differences (exact arc, smooth in wz)."""
        j = np.zeros((5, 5))
        for i in range(5):
            e = np.zeros(5)
            e[i] = 1e-6
            j[:, i] = (predict_rover(x + e, tau) - predict_rover(x - e, tau)) / 2e-6
        return j

    def _predict(self, x: np.ndarray, p: np.ndarray, tau: float):
        if tau <= 0:
            return x.copy(), p.copy()
        f = self._jacobian(x, tau)
        q = np.zeros((5, 5))
        psi, tq, hq = x[2], tau, 0.5 * tau * tau
        # white acceleration on vx (through the heading) and on wz (through psi)
        g_v = np.array([hq * math.cos(psi), hq * math.sin(psi), 0.0, tq, 0.0])
        g_w = np.array([0.0, 0.0, hq, 0.0, tq])
        q += (self.q_acc ** 2 / tq) * np.outer(g_v, g_v)
        q += (self.q_yaw ** 2 / tq) * np.outer(g_w, g_w)
        return predict_rover(x, tau), f @ p @ f.T + q

    def update(self, stamp: float, z: np.ndarray) -> None:
        """Fuse the message measured at ``stamp`` [s] (ignored when not newer than the last)."""
        if stamp <= self.stamp:
            return
        z = np.asarray(z, float)
        if self.x is None:
            self.x, self.stamp = z.copy(), stamp
            return
        x, p = self._predict(self.x, self.p, stamp - self.stamp)
        innov = z - x
        innov[2] = (innov[2] + math.pi) % (2 * math.pi) - math.pi
        k = p @ np.linalg.inv(p + self.r)
        self.x = x + k @ innov
        self.p = (np.eye(5) - k) @ p
        self.stamp = stamp

    def estimate(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(state, covariance) predicted to time ``t`` [s]."""
        assert self.x is not None, "RoverKF.estimate before any message"
        return self._predict(self.x, self.p, t - self.stamp)


class PadKF:
    """Per-axis [q, q'] KF of the pad offset (dx, dy, z) [m] from time-stamped messages;
    ``sigma`` [m] the measurement std (scalar or per axis); covariances (2, 2) per axis."""

    def __init__(self, sigma: float | np.ndarray, q_acc: float = 0.1) -> None:
        # q_acc [m/s^2/sqrt(Hz)] small: the estimate is predicted over the message delay, and a
        # noisy rate times 0.2 s moved the pad height by centimetres
        self.r = np.maximum(np.broadcast_to(np.asarray(sigma, float), (3,)), 1e-4) ** 2
        self.q_acc = q_acc
        self.x: np.ndarray | None = None  # (2, 3)
        self.p = np.stack([np.diag([r, 0.25]) for r in self.r])  # (3, 2, 2)
        self.stamp = -math.inf

    def update(self, stamp: float, z: np.ndarray) -> None:
        if stamp <= self.stamp:
            return
        z = np.asarray(z, float)
        if self.x is None:
            self.x = np.vstack([z, np.zeros(3)])
            self.stamp = stamp
            return
        a, q = _cv_model(stamp - self.stamp, self.q_acc)
        x, p = a @ self.x, a @ self.p @ a.T + q
        k = p[:, :, 0] / (p[:, 0, 0] + self.r)[:, None]  # (3, 2)
        self.x = x + k.T * (z - x[0])
        self.p = p - k[:, :, None] * p[:, None, 0, :]
        self.stamp = stamp

    def estimate(self, t: float) -> tuple[np.ndarray, np.ndarray, float]:
        """(offset (3), rate (3), std of the pad's z [m]) predicted to ``t`` [s]."""
        assert self.x is not None, "PadKF.estimate before any message"
        a, q = _cv_model(max(t - self.stamp, 0.0), self.q_acc)
        x, p = a @ self.x, a @ self.p[2] @ a.T + q
        return x[0], x[1], math.sqrt(p[0, 0])


class RelativeFixes:
    """Position fixes of the quad minus the pad centre, in the platform plane and the rover's
    heading frame (forward, left) [m], each quad fix paired with the rover message (state and
    pad offset) measured at the same stamp; rows [stamp, e_fwd, e_left] of the last ``keep_s``
    [s].  The platform normal comes from the pad offset: the pad sits ``dock_height`` [m] along
    it above the rover's ground point (``uav_ugv.world.terrain.platform_pose``)."""

    def __init__(self, dt: float, dock_height: float, keep_s: float = 4.0) -> None:
        self.dt, self.dock_height, self.keep_s = dt, dock_height, keep_s
        self._fixes: dict[int, np.ndarray] = {}
        self._rows: list[tuple[float, float, float]] = []

    def add_fix(self, t: float, p_quad: np.ndarray) -> None:
        """The quad's position fix [m] (NED) taken at ``t`` [s]."""
        k = int(round(t / self.dt))
        self._fixes[k] = np.array(p_quad[:3], float)
        for j in [j for j in self._fixes if (k - j) * self.dt > self.keep_s]:
            del self._fixes[j]

    def add_message(self, stamp: float, x_r: np.ndarray, pad: np.ndarray) -> None:
        """The rover state and pad offset (dx, dy, z) measured at ``stamp`` [s]; messages come
        in stamp order (older fixes are dropped)."""
        k = int(round(stamp / self.dt))
        for j in [j for j in self._fixes if j < k]:
            del self._fixes[j]
        p_q = self._fixes.get(k)
        if p_q is None:
            return
        n_xy = -np.asarray(pad[:2], float) / self.dock_height
        n = np.array([n_xy[0], n_xy[1], math.sqrt(max(0.0, 1.0 - float(n_xy @ n_xy)))])
        d = p_q - np.array([x_r[0] + pad[0], x_r[1] + pad[1], pad[2]])
        d = d - (d @ n) * n  # in the platform plane
        c, s = math.cos(x_r[2]), math.sin(x_r[2])
        self._rows.append((stamp, c * d[0] + s * d[1], -s * d[0] + c * d[1]))
        while self._rows and self._rows[0][0] < stamp - self.keep_s - 1e-9:
            self._rows.pop(0)

    def rows(self) -> np.ndarray:
        """(n, 3) rows [stamp [s], e_fwd [m], e_left [m]], oldest first."""
        return np.array(self._rows, float).reshape(-1, 3)


class DisturbanceObserver:
    """External-force estimate [N] (inertial) from the velocity prediction error of eq. (60):
    d <- d + gain (m (v_meas - v_pred) / dt), clipped to ``bound``; v_pred from the previous
    estimate, input and d.  Gives both MPCs an integral-like action against wind."""

    def __init__(self, qp: QuadParams, dt: float, gain: float = 0.25,
                 bound: float = 6.0) -> None:
        self.qp, self.dt, self.gain, self.bound = qp, dt, gain, bound
        self.d = np.zeros(3)
        self._prev: tuple[np.ndarray, np.ndarray] | None = None

    def update(self, x: np.ndarray, u_applied: np.ndarray) -> np.ndarray:
        """Feed the new state estimate and the input applied since the previous call."""
        if self._prev is not None:
            x0, _ = self._prev
            pred = rk4(quad_dynamics, x0, u_applied, self.dt, self.qp, self.d)
            r = self.qp.mass * (x[3:6] - pred[3:6]) / self.dt
            if np.all(np.isfinite(r)):
                self.d = np.clip(self.d + self.gain * r, -self.bound, self.bound)
        self._prev = (np.array(x, float), np.array(u_applied, float))
        return self.d
