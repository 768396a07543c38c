"""A contact-aided invariant EKF for the floating base (Hartley et al., IJRR 2020).

State X in SE_{2+N}(3): orientation R (world <- base), base velocity v and position p
(world), and one stance-foot position d_i (world) per contact; plus the IMU biases
theta = (b_g, b_a). Right-invariant error eta = X_hat X^{-1} = exp(xi), zeta = theta_hat -
theta; error vector order [xi_R, xi_v, xi_p, xi_d1 .. xi_dN, zeta_g, zeta_a].

Propagation over one IMU sample (w_hat = gyro - b_g, a_hat = accel - b_a, g world):

    R+ = R Exp(w_hat dt),  v+ = v + (R a_hat + g) dt,  p+ = p + v dt + (R a_hat + g) dt^2 / 2,

and the error map :func:`transition` is the exact first-order Jacobian of this discrete step
(the IMU noise enters as the biases do, :func:`process_noise`). Measurement of contact i
(leg kinematics, h = R^T (d_i - p) + noise in the base frame): the innovation
z = R_hat h + p_hat - d_hat_i = xi_p - xi_di + R_hat n_h, H = [0, 0, I, -I_i, 0, 0]; the
correction is X_hat <- exp(-K z) X_hat, theta_hat <- theta_hat - K_theta z. A new contact is
added as d_i = p_hat + R_hat h with the covariance of xi_p plus the measurement's (exact for
the right-invariant error).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from aslb_coop.control.sensors import GRAVITY


def skew(x: np.ndarray) -> np.ndarray:
    return pin.skew(np.asarray(x, dtype=float))


def left_jacobian(phi: np.ndarray) -> np.ndarray:
    """SO(3) left Jacobian J_l(phi) = J_r(-phi)."""
    return pin.Jexp3(-np.asarray(phi, dtype=float))


@dataclass(frozen=True)
class InekfParams:
    """Filter noise: gyro [rad/s/sqrt(Hz)] and accelerometer [m/s^2/sqrt(Hz)] densities, bias
    random walks [per sqrt(s)], contact-point velocity density (slip, rolling) [m/s/sqrt(Hz)],
    leg-kinematics noise [m]; gate: a contact whose innovation's squared Mahalanobis norm
    exceeds it (chi^2, 3 dof: 16.3 is its 99.9 % quantile) is not used this tick (a foot
    that moves, or is not on the ground; 0: no gate); initial stds: tilt [rad], velocity
    [m/s], biases."""

    gyro_noise: float = 2.4e-4
    accel_noise: float = 1.7e-3
    gyro_walk: float = 1e-5
    accel_walk: float = 1e-4
    contact_noise: float = 2e-3
    kinematics_noise: float = 1e-3
    gate: float = 16.3
    tilt0: float = 0.01
    yaw0: float = 1e-4
    velocity0: float = 0.02
    position0: float = 1e-4
    gyro_bias0: float = 1.7e-3
    accel_bias0: float = 0.02


def transition(R0: np.ndarray, R1: np.ndarray, v1: np.ndarray, p1: np.ndarray, d: np.ndarray,
               w_dt: np.ndarray, dt: float) -> np.ndarray:
    """Phi of the discrete error dynamics over one step from R0 to (R1, v1, p1) (the
    propagated mean) with the foot positions d (N, 3) and the rotation increment w_dt [rad]."""
    n = len(d)
    dim = 15 + 3 * n
    F = np.eye(dim)
    g = skew(GRAVITY)
    F[3:6, 0:3] = g * dt
    F[6:9, 0:3] = 0.5 * g * dt**2
    F[6:9, 3:6] = np.eye(3) * dt
    B = R1 @ pin.Jexp3(w_dt) * dt          # effect of a gyro bias error on xi_R (negated)
    ig, ia = 9 + 3 * n, 12 + 3 * n
    F[0:3, ig:ig + 3] = -B
    F[3:6, ig:ig + 3] = -skew(v1) @ B
    F[6:9, ig:ig + 3] = -skew(p1) @ B
    for i in range(n):
        F[9 + 3 * i:12 + 3 * i, ig:ig + 3] = -skew(d[i]) @ B
    F[3:6, ia:ia + 3] = -R0 * dt
    F[6:9, ia:ia + 3] = -0.5 * R0 * dt**2
    return F


def process_noise(F: np.ndarray, n: int, p: InekfParams, dt: float,
                  contact: np.ndarray) -> np.ndarray:
    """Discrete process covariance: the IMU's white noise through the bias columns of Phi,
    the bias random walks, and each foot's velocity noise (large when not in contact)."""
    ig, ia = 9 + 3 * n, 12 + 3 * n
    Gg, Ga = F[:, ig:ig + 3].copy(), F[:, ia:ia + 3].copy()
    Gg[ig:], Ga[ig:] = 0.0, 0.0   # the white noise does not enter the biases themselves
    Q = (p.gyro_noise**2 / dt) * Gg @ Gg.T + (p.accel_noise**2 / dt) * Ga @ Ga.T
    for i in range(n):
        s = p.contact_noise if contact[i] else 1.0
        Q[9 + 3 * i:12 + 3 * i, 9 + 3 * i:12 + 3 * i] += s**2 * dt * np.eye(3)
    Q[ig:ig + 3, ig:ig + 3] += p.gyro_walk**2 * dt * np.eye(3)
    Q[ia:ia + 3, ia:ia + 3] += p.accel_walk**2 * dt * np.eye(3)
    return Q


class ContactInekf:
    """``filt.propagate(gyro, accel, dt)`` then ``filt.correct({i: (h, cov_h)})`` per tick;
    ``contacts`` the foot names (fixed order)."""

    def __init__(self, params: InekfParams, contacts: tuple[str, ...], R: np.ndarray,
                 v: np.ndarray, p: np.ndarray) -> None:
        self.params = params
        self.names = tuple(contacts)
        self.n = len(self.names)
        self.R, self.v, self.p = np.array(R, float), np.array(v, float), np.array(p, float)
        self.d = np.zeros((self.n, 3))
        self.bg, self.ba = np.zeros(3), np.zeros(3)
        self.in_contact = np.zeros(self.n, dtype=bool)
        self.rejected: list[str] = []
        s = params
        diag = np.r_[s.tilt0, s.tilt0, s.yaw0, np.full(3, s.velocity0), np.full(3, s.position0),
                     np.full(3 * self.n, 1.0), np.full(3, s.gyro_bias0),
                     np.full(3, s.accel_bias0)]
        # the stds are of the plain errors (R_hat R^T, v_hat - v, p_hat - p); in the
        # right-invariant coordinates xi_v = dv + v_hat x phi, xi_p = dp + p_hat x phi
        T = np.eye(self.dim)
        T[3:6, 0:3], T[6:9, 0:3] = skew(self.v), skew(self.p)
        self.P = T @ np.diag(diag**2) @ T.T

    @property
    def dim(self) -> int:
        return 15 + 3 * self.n

    def propagate(self, gyro: np.ndarray, accel: np.ndarray, dt: float) -> None:
        w_dt = (np.asarray(gyro, float) - self.bg) * dt
        a = self.R @ (np.asarray(accel, float) - self.ba) + GRAVITY
        R0 = self.R
        R1 = R0 @ pin.exp3(w_dt)
        p1 = self.p + self.v * dt + 0.5 * a * dt**2
        v1 = self.v + a * dt
        F = transition(R0, R1, v1, p1, self.d, w_dt, dt)
        Q = process_noise(F, self.n, self.params, dt, self.in_contact)
        self.P = F @ self.P @ F.T + Q
        self.R, self.v, self.p = R1, v1, p1

    def set_contacts(self, contact: dict[str, bool], h: dict[str, tuple]) -> None:
        """Contacts now on: a new one is added at p + R h (``h[name] = (h, cov_h)``)."""
        for i, name in enumerate(self.names):
            on = bool(contact.get(name, False))
            if on and not self.in_contact[i]:
                hi, cov = h[name]
                self._augment(i, np.asarray(hi, float), np.asarray(cov, float))
            self.in_contact[i] = on

    def _augment(self, i: int, h: np.ndarray, cov: np.ndarray) -> None:
        self.d[i] = self.p + self.R @ h
        k, ip = 9 + 3 * i, slice(6, 9)
        P = self.P
        P[k:k + 3, :] = P[ip, :]
        P[:, k:k + 3] = P[:, ip]
        P[k:k + 3, k:k + 3] = P[ip, ip] + self.R @ cov @ self.R.T

    def correct(self, h: dict[str, tuple]) -> None:
        """Update with the leg kinematics of every foot in contact."""
        rows = [i for i, name in enumerate(self.names) if self.in_contact[i] and name in h]
        if self.params.gate > 0:
            rows = [i for i in rows if self._mahalanobis(i, h[self.names[i]]) <= self.params.gate]
        self.rejected = [self.names[i] for i in range(self.n) if self.in_contact[i]
                         and i not in rows]
        if not rows:
            return
        m = 3 * len(rows)
        H = np.zeros((m, self.dim))
        z = np.zeros(m)
        N = np.zeros((m, m))
        for r, i in enumerate(rows):
            hi, cov = h[self.names[i]]
            sl = slice(3 * r, 3 * r + 3)
            H[sl, 6:9] = np.eye(3)
            H[sl, 9 + 3 * i:12 + 3 * i] = -np.eye(3)
            z[sl] = self.R @ np.asarray(hi, float) + self.p - self.d[i]
            N[sl, sl] = self.R @ (np.asarray(cov, float) +
                                  self.params.kinematics_noise**2 * np.eye(3)) @ self.R.T
        S = H @ self.P @ H.T + N
        K = np.linalg.solve(S, H @ self.P).T
        delta = K @ z
        IKH = np.eye(self.dim) - K @ H
        self.P = IKH @ self.P @ IKH.T + K @ N @ K.T
        self.P = 0.5 * (self.P + self.P.T)
        self.apply(-delta)

    def _mahalanobis(self, i: int, hc: tuple) -> float:
        """z' S^-1 z of contact i's innovation alone."""
        hi, cov = hc
        z = self.R @ np.asarray(hi, float) + self.p - self.d[i]
        k = 9 + 3 * i
        P = self.P
        S = (P[6:9, 6:9] - P[6:9, k:k + 3] - P[k:k + 3, 6:9] + P[k:k + 3, k:k + 3]
             + self.R @ (np.asarray(cov, float) + self.params.kinematics_noise**2 * np.eye(3))
             @ self.R.T)
        return float(z @ np.linalg.solve(S, z))

    def apply(self, xi: np.ndarray) -> None:
        """X <- exp(xi) X, theta <- theta + xi_theta (the correction is ``apply(-K z)``)."""
        n = self.n
        E = pin.exp3(xi[0:3])
        Jl = left_jacobian(xi[0:3])
        self.R = E @ self.R
        self.v = E @ self.v + Jl @ xi[3:6]
        self.p = E @ self.p + Jl @ xi[6:9]
        for i in range(n):
            self.d[i] = E @ self.d[i] + Jl @ xi[9 + 3 * i:12 + 3 * i]
        self.bg = self.bg + xi[9 + 3 * n:12 + 3 * n]
        self.ba = self.ba + xi[12 + 3 * n:15 + 3 * n]


def invariant_error(est: ContactInekf, R: np.ndarray, v: np.ndarray, p: np.ndarray,
                    d: np.ndarray, bg: np.ndarray, ba: np.ndarray) -> np.ndarray:
    """[xi; zeta] = [log(X_hat X^{-1}); theta_hat - theta] of the estimate against a truth."""
    eta_R = est.R @ R.T
    phi = pin.log3(eta_R)
    Jinv = np.linalg.inv(left_jacobian(phi))
    parts = [phi, Jinv @ (est.v - eta_R @ v), Jinv @ (est.p - eta_R @ p)]
    parts += [Jinv @ (est.d[i] - eta_R @ d[i]) for i in range(est.n)]
    return np.concatenate(parts + [est.bg - bg, est.ba - ba])


__all__ = ["ContactInekf", "InekfParams", "invariant_error", "left_jacobian", "process_noise",
           "skew", "transition"]
