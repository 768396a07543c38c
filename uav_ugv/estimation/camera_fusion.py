"""Fusion of the downward camera's marker corners into the relative pad estimate.

``CameraFusion`` is a Kalman filter on the relative state x = [r (3) [m], r' (3) [m/s]],
r = pad centre - quad origin (world NED).  While no frame has been fused for ``stale_s`` it is
the broadcast estimate r_b = (pad centre from the rover and pad filters) - (quad filter), with
the broadcast covariance: far away the broadcast rover state serves alone.  Once frames come it
runs on its own: predicted with the relative acceleration the quad knows (its thrust along its
attitude estimate plus its force estimate, the rover's turn at constant speed; zero on the
pad) and white accelerations beyond it, and corrected by each frame at its capture time (the
attitude and platform estimates of that time are kept for ``buffer_s``; r(t_c) = r(t) - tau r'
over the latency tau).  (Correcting r_b with an error-state filter instead does not work at
5 cm fixes: r_b moves at every 50 Hz fix, faster than 30 Hz frames can follow.)

Two measurement models (``CameraConfig.fusion``):

* ``"reprojection"`` (default): the detected corners' pixels themselves, through the pinhole
  projection linearised at the prior (an EKF update).  It uses any subset of corners (at rest
  and in the last centimetres part of the marker leaves the image or hides behind the gear),
  and its noise is the pixel noise plus the common shift an attitude error gives every corner.
* ``"pnp"``: a position per frame from all 4 corners (Gauss-Newton on the reprojection error,
  the attitude from the quad's estimate), with covariance (J^T R^-1 J)^-1, then a linear
  update; frames with fewer than 4 corners are skipped, as a PnP front end would.

Both share the projection; to first order they are the same update when all 4 corners are
seen.  Each frame also gives a single-frame relative fix (Gauss-Newton, >= 2 corners) for the
rest check (``uav_ugv.landing.resting``), in the platform plane and the rover's heading frame.

The broadcast estimate (std ``sigma_b``, at least ``sigma_rel``: the broadcast filters' own
std is below their error at 5 cm fixes) bounds the aided one.  Between frames (the marker at
the image's edge or beyond ``max_range``, dropouts, one corner in view) the aided state is
dead-reckoned on the quad's own force estimate, whose error at 5 cm fixes is ~1 m/s^2: left
alone for the ``stale_s`` it may run before the broadcast takes over, it drifts by tens of
centimetres while its covariance grows past the broadcast's, and the first frame after the
gap, linearised at that prior, can lock onto a wrong solution (a crash, seen at seed 1 of the
5 cm + camera sweep).  So once an axis' std exceeds the broadcast's, r_b's component on that
axis enters as a measurement (variance sigma_b^2; on that axis alone, as r_b's errors are
correlated over seconds): the estimate cannot get worse than the broadcast one.
And when the aided estimate and r_b disagree beyond the gate ``consistency_gate`` on their
Mahalanobis distance (covariance P + diag sigma_b^2), the aided phase ends: the broadcast
takes over until the next frame.
"""

from __future__ import annotations

import math

import numpy as np

from uav_ugv.estimation.vision import (
    MARKER_CORNERS,
    CameraConfig,
    Detection,
    project,
    projection_jacobian,
)
from uav_ugv.vehicles.models import rot_zyx


def pad_rotation(pad_offset: np.ndarray, psi: float, dock_height: float) -> np.ndarray:
    """Platform -> world rotation from the pad offset (dx, dy) [m] (its tilt: the pad sits
    ``dock_height`` [m] along the platform normal above the rover's ground point) and the
    rover heading ``psi`` [rad]."""
    col = -np.asarray(pad_offset[:2], float) / dock_height  # world xy of the platform z axis
    c, s = math.cos(psi), math.sin(psi)
    a, b = c * col[0] + s * col[1], -s * col[0] + c * col[1]  # = sin(pitch) cos(roll), -sin(roll)
    roll = -math.asin(float(np.clip(b, -1.0, 1.0)))
    pitch = math.asin(float(np.clip(a / max(math.cos(roll), 1e-9), -1.0, 1.0)))
    return rot_zyx(np.array([roll, pitch, psi]))


def reprojection(r: np.ndarray, ids: np.ndarray, euler: np.ndarray, rot_pad: np.ndarray,
                 cfg: CameraConfig) -> tuple[np.ndarray, np.ndarray]:
    """Predicted pixels (2k,) of the corners ``ids`` and their Jacobian (2k, 3) with respect to
    the relative position r = pad centre - quad origin [m] (world)."""
    rot = rot_zyx(np.asarray(euler, float))
    corners = (cfg.marker_size * MARKER_CORNERS[ids]) @ np.asarray(rot_pad).T
    pc = (np.asarray(r, float) + corners - rot @ np.asarray(cfg.mount)) @ rot
    pc[:, 2] = np.maximum(pc[:, 2], 1e-3)
    jac = projection_jacobian(pc, cfg) @ rot.T  # d pix / d r = d pix / d pc  R^T
    return project(pc, cfg).ravel(), jac.reshape(-1, 3)


def pixel_covariance(k: int, cfg: CameraConfig, sigma_att: float) -> np.ndarray:
    """(2k, 2k) [px^2]: pixel noise plus the common shift f sigma_att of an attitude error."""
    cov = cfg.pixel_noise ** 2 * np.eye(2 * k) + 1e-6 * np.eye(2 * k)
    common = (cfg.fx * sigma_att) ** 2
    for axis in (0, 1):
        idx = np.arange(axis, 2 * k, 2)
        cov[np.ix_(idx, idx)] += common
    return cov


def frame_position(det: Detection, r0: np.ndarray, euler: np.ndarray, rot_pad: np.ndarray,
                   cfg: CameraConfig, sigma_att: float, iters: int = 6
                   ) -> tuple[np.ndarray, np.ndarray] | None:
    """Relative position r [m] and covariance from one frame by Gauss-Newton from ``r0``;
    None with fewer than 2 corners or a singular fit."""
    if det.ids.size < 2:
        return None
    z = det.pixels.ravel()
    w = np.linalg.inv(pixel_covariance(det.ids.size, cfg, sigma_att))
    r = np.array(r0, float)
    for _ in range(iters):
        pred, h = reprojection(r, det.ids, euler, rot_pad, cfg)
        info = h.T @ w @ h
        if np.linalg.cond(info) > 1e12:
            return None
        step = np.linalg.solve(info, h.T @ w @ (z - pred))
        r = r + step
        if float(np.abs(step).max()) < 1e-7:
            break
    _, h = reprojection(r, det.ids, euler, rot_pad, cfg)
    return r, np.linalg.inv(h.T @ w @ h)


class CameraFusion:
    """Relative-state KF of the pad seen from the quad, aided by the camera (module docstring).

    x = [r (3) [m], r' (3) [m/s]], r = pad centre - quad origin (world NED).  dt [s] the
    control period; sigma_rel [m], sigma_rel_v [m/s]: std of the broadcast relative estimate
    (the prior of a new aided phase); sigma_att [rad]: std of the quad's attitude estimate;
    q_xy, q_z [m/s^2/sqrt(Hz)]: white relative acceleration beyond the known one (rover speed
    changes, thrust and ground-effect model errors); stale_s [s]: without a fused frame for this
    long the broadcast estimate takes over again; gate: NIS above which a frame is rejected;
    consistency_gate: squared Mahalanobis distance of the aided estimate from the broadcast one
    beyond which the broadcast takes over (module docstring; chi^2 of 3 dof, 1e-6 tail).
    """

    def __init__(self, cfg: CameraConfig, dt: float, sigma_rel: float, sigma_rel_v: float,
                 sigma_att: float, q_xy: float = 0.2, q_z: float = 0.5, stale_s: float = 1.0,
                 gate: float = 200.0, buffer_s: float = 1.0,
                 consistency_gate: float = 30.7) -> None:
        self.cfg, self.dt, self.sigma_att, self.gate = cfg, dt, sigma_att, gate
        self.consistency_gate = consistency_gate
        self.p0 = np.diag([sigma_rel ** 2] * 3 + [sigma_rel_v ** 2] * 3)
        self.f = np.block([[np.eye(3), dt * np.eye(3)], [np.zeros((3, 3)), np.eye(3)]])
        q = np.array([q_xy, q_xy, q_z]) ** 2
        self.q = np.block([[np.diag(q) * dt ** 3 / 3, np.diag(q) * dt ** 2 / 2],
                           [np.diag(q) * dt ** 2 / 2, np.diag(q) * dt]])
        self.stale_s, self.buffer_s = stale_s, buffer_s
        self.x = np.zeros(6)
        self.p = self.p0.copy()
        self.aided = False  # the state is the camera-aided estimate (else the broadcast one)
        self._hist: dict[int, tuple[np.ndarray, np.ndarray, float]] = {}
        self.updates = self.rejected = 0
        self.bounded = self.resets = 0  # broadcast updates (std bound) and consistency resets
        self.last_update = -math.inf
        self.rows: list[tuple[float, float, float]] = []  # single-frame fixes for the rest check

    def step(self, t: float, r_b: np.ndarray, v_b: np.ndarray, acc: np.ndarray,
             euler: np.ndarray, rot_pad: np.ndarray, psi: float,
             detections: list[Detection], sigma_b: np.ndarray | None = None) -> None:
        """One control period at ``t`` [s]: predict with the relative acceleration ``acc``
        [m/s^2] over the last period (or take the broadcast estimate r_b [m], v_b [m/s] while
        not aided), bound it by r_b (std ``sigma_b`` (3,) [m], at least ``sigma_rel``; module
        docstring), keep the attitude estimate [rad], platform rotation and rover heading
        [rad] of ``t``, and fuse the ``detections`` delivered now."""
        k = int(round(t / self.dt))
        self._hist[k] = (np.array(euler, float), np.array(rot_pad), psi)
        for j in [j for j in self._hist if (k - j) * self.dt > self.buffer_s]:
            del self._hist[j]
        if self.aided and t - self.last_update > self.stale_s:
            self.aided = False
        if self.aided:
            a = np.asarray(acc, float)
            self.x = self.f @ self.x + np.concatenate([0.5 * self.dt ** 2 * a, self.dt * a])
            self.p = self.f @ self.p @ self.f.T + self.q
            std_b = np.sqrt(np.diag(self.p0)[:3])  # its filters' own std can be lower
            if sigma_b is not None:
                std_b = np.maximum(std_b, np.asarray(sigma_b, float))
            self.aided = self._bound(np.asarray(r_b, float), std_b)
        if not self.aided:
            self.x = np.concatenate([np.asarray(r_b, float), np.asarray(v_b, float)])
            self.p = self.p0.copy()
        for det in detections:
            self._update(t, det)
        if not (np.all(np.isfinite(self.x)) and np.all(np.isfinite(self.p))):
            self.aided, self.last_update = False, -math.inf  # never happens; be safe
            self.x = np.concatenate([np.asarray(r_b, float), np.asarray(v_b, float)])
            self.p = self.p0.copy()

    def _bound(self, r_b: np.ndarray, std_b: np.ndarray) -> bool:
        """Bound the aided estimate by the broadcast one r_b [m] of std ``std_b`` [m]: False
        (the aided phase ends) when they disagree beyond ``consistency_gate``, else True, after
        an update with r_b when an axis' std exceeds ``std_b`` (module docstring)."""
        innov = r_b - self.x[:3]
        if float(innov @ np.linalg.solve(self.p[:3, :3] + np.diag(std_b ** 2), innov)) \
                > self.consistency_gate:
            self.resets += 1
            return False
        ax = np.flatnonzero(self.std > std_b)  # only these: r_b's errors are correlated
        if ax.size == 0:
            return True
        h = np.eye(6)[ax]
        r_cov = np.diag(std_b[ax] ** 2)
        gain = self.p @ h.T @ np.linalg.inv(h @ self.p @ h.T + r_cov)
        self.x = self.x + gain @ innov[ax]
        ikh = np.eye(6) - gain @ h
        self.p = ikh @ self.p @ ikh.T + gain @ r_cov @ gain.T  # Joseph form
        self.bounded += 1
        return True

    def _update(self, t: float, det: Detection) -> bool:
        got = self._hist.get(int(round(det.t / self.dt)))
        if got is None:
            return False
        euler, rot_pad, psi = got
        tau = t - det.t  # latency: r(t_capture) = r(t) - tau r'
        r_prior = self.x[:3] - tau * self.x[3:]
        fix = frame_position(det, r_prior, euler, rot_pad, self.cfg, self.sigma_att)
        if fix is not None:
            self._add_row(det.t, fix[0], rot_pad, psi)
        if self.cfg.fusion == "pnp":
            if fix is None or det.ids.size < 4:
                return False
            innov, r_cov, h = fix[0] - r_prior, fix[1], np.eye(3)
        else:
            pred, h = reprojection(r_prior, det.ids, euler, rot_pad, self.cfg)
            innov = det.pixels.ravel() - pred
            r_cov = pixel_covariance(det.ids.size, self.cfg, self.sigma_att)
        hx = np.hstack([h, -tau * h])
        s_inv = np.linalg.inv(hx @ self.p @ hx.T + r_cov)
        if float(innov @ s_inv @ innov) > self.gate:
            self.rejected += 1
            return False
        gain = self.p @ hx.T @ s_inv
        self.x = self.x + gain @ innov
        ikh = np.eye(6) - gain @ hx
        self.p = ikh @ self.p @ ikh.T + gain @ r_cov @ gain.T  # Joseph form
        self.updates += 1
        self.last_update = t
        self.aided = True
        return True

    def _add_row(self, t: float, r: np.ndarray, rot_pad: np.ndarray, psi: float) -> None:
        n = -rot_pad[:, 2]  # platform normal, up
        d = -np.asarray(r, float)  # quad minus pad centre
        d = d - (d @ n) * n
        c, s = math.cos(psi), math.sin(psi)
        self.rows.append((t, c * d[0] + s * d[1], -s * d[0] + c * d[1]))
        while self.rows and self.rows[0][0] < t - 12.0:
            self.rows.pop(0)

    def fresh(self, t: float, within: float = 0.5) -> bool:
        """A detection was fused within ``within`` [s] before ``t``."""
        return self.aided and t - self.last_update <= within

    def rest_rows(self) -> np.ndarray:
        """(n, 3) rows [stamp [s], e_fwd [m], e_left [m]] of the single-frame fixes."""
        return np.array(self.rows, float).reshape(-1, 3)

    @property
    def std(self) -> np.ndarray:
        """Std of the relative position estimate per axis [m]."""
        return np.sqrt(np.diag(self.p)[:3])


def quad_acceleration(u: np.ndarray, euler: np.ndarray, d_hat: np.ndarray, mass: float,
                      g: float) -> np.ndarray:
    """World acceleration [m/s^2] of eq. (60) for thrust u[0] [N] at attitude ``euler`` with
    the force estimate ``d_hat`` [N]."""
    return np.array([0.0, 0.0, g]) - (u[0] / mass) * rot_zyx(euler)[:, 2] + d_hat / mass


def fuse_step(fusion: CameraFusion, detections: list[Detection], t: float,
              x_q_est: np.ndarray, acc_q: np.ndarray | None, x_r_est: np.ndarray,
              pad_off: np.ndarray, pad_rate: np.ndarray, dock_height: float,
              sigma_b: np.ndarray | None = None) -> np.ndarray:
    """One control period of the fusion from the sim's estimates (quad state, its
    acceleration ``acc_q`` [m/s^2] over the last period (None: resting on the pad, which carries
    it), rover state, pad offset and rate, the std (3,) [m] of the broadcast relative position);
    returns the quad state estimate that puts the quad at the fused relative position and
    rate from the broadcast pad (unchanged while the camera does not aid)."""
    psi, vx, wz = float(x_r_est[2]), float(x_r_est[3]), float(x_r_est[4])
    c, s = math.cos(psi), math.sin(psi)
    v_pad = np.array([vx * c + pad_rate[0], vx * s + pad_rate[1], pad_rate[2]])
    a_pad = np.array([-vx * wz * s, vx * wz * c, 0.0])  # turning at constant speed
    q = np.array(x_q_est, float)
    p_pad = np.array([x_r_est[0] + pad_off[0], x_r_est[1] + pad_off[1], pad_off[2]])
    a_rel = np.zeros(3) if acc_q is None else a_pad - np.asarray(acc_q, float)
    fusion.step(t, p_pad - q[:3], v_pad - q[3:6], a_rel, q[6:9],
                pad_rotation(pad_off, psi, dock_height), psi, detections, sigma_b)
    if fusion.aided:
        q[:3], q[3:6] = p_pad - fusion.x[:3], v_pad - fusion.x[3:]
    return q
