"""H-LIP step-to-step dynamics and foot placement (Xiong & Ames 2022), sagittal and lateral.

Per horizontal axis, the pre-impact state x = [p, v] (CoM relative to the stance foot [m],
CoM velocity [m/s]) at the end of a single-support phase of duration T_S, followed by a double
support of duration T_D (velocity held), obeys

    x_{k+1} = A x_k + B u_k,   A = E D,  B = -E e_1,
    E = [[c, s / lam], [lam s, c]],  D = [[1, T_D], [0, 1]],  c, s = cosh, sinh(lam T_S),

with u_k the step (new stance foot minus old, [m]) and lam = sqrt(g / z0) [1/s]. The placement
law is u = u* + K (x - x*) about a period-1 orbit (sagittal: u* = v_d (T_S + T_D)) or the
period-2 orbit of the lateral axis (steps alternating v_d T +/- w), with K placing the
closed-loop eigenvalues of A + B K at ``poles`` (0, 0: deadbeat,
K = [1, T_D + coth(lam T_S) / lam]).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GRAVITY = 9.81  # [m/s^2]


@dataclass(frozen=True)
class Hlip:
    """z0 [m] LIP height, T_S, T_D [s]; poles (2,) of A - B K."""

    z0: float
    T_S: float
    T_D: float
    poles: tuple[float, float] = (0.0, 0.0)  # eigenvalues of A + B K

    @property
    def lam(self) -> float:
        return float(np.sqrt(GRAVITY / self.z0))

    def ssp(self, t: float) -> np.ndarray:
        """LIP flow over t [s]: x(t) = E(t) x(0)."""
        lam = self.lam
        c, s = np.cosh(lam * t), np.sinh(lam * t)
        return np.array([[c, s / lam], [lam * s, c]])

    @property
    def A(self) -> np.ndarray:
        return self.ssp(self.T_S) @ np.array([[1.0, self.T_D], [0.0, 1.0]])

    @property
    def B(self) -> np.ndarray:
        return -self.ssp(self.T_S)[:, 0]

    @property
    def K(self) -> np.ndarray:
        """Gain with eig(A + B K) = poles: trace and determinant conditions (linear in K)."""
        A, B = self.A, -self.B
        p1, p2 = self.poles
        # with B' = -B: trace(A - B' K) = p1 + p2; det(A - B' K) = det(A)(1 - K A^-1 B') = p1 p2
        Ainv_B = np.linalg.solve(A, B)
        lhs = np.vstack([B, Ainv_B])
        rhs = np.array([np.trace(A) - (p1 + p2), 1.0 - p1 * p2 / np.linalg.det(A)])
        return np.linalg.solve(lhs, rhs)

    def orbit1(self, v_d: float) -> tuple[np.ndarray, float]:
        """Period-1 orbit (x*, u*) of mean velocity v_d [m/s]."""
        u = v_d * (self.T_S + self.T_D)
        x = np.linalg.solve(np.eye(2) - self.A, self.B * u)
        return x, u

    def orbit2(self, v_d: float, width: float) -> dict[int, tuple[np.ndarray, float]]:
        """Period-2 lateral orbit: {+1: (x* before a step of +width side, u*), -1: ...}.

        Steps alternate u_+ = v_d T + width and u_- = v_d T - width (T = T_S + T_D)."""
        T = self.T_S + self.T_D
        up, um = v_d * T + width, v_d * T - width
        A, B = self.A, self.B
        # x_+ is followed by u_+, giving x_- = A x_+ + B u_+, then x_+ = A x_- + B u_-
        xp = np.linalg.solve(np.eye(2) - A @ A, A @ B * up + B * um)
        xm = A @ xp + B * up
        return {1: (xp, up), -1: (xm, um)}

    def step(self, x_pre: np.ndarray, x_star: np.ndarray, u_star: float) -> float:
        """Placement u = u* + K (x_pre - x*) [m]."""
        return float(u_star + self.K @ (np.asarray(x_pre) - x_star))

    def predict(self, x_now: np.ndarray, t_left: float) -> np.ndarray:
        """Pre-impact state t_left [s] ahead under the LIP flow."""
        return self.ssp(max(t_left, 0.0)) @ np.asarray(x_now, dtype=float)


__all__ = ["Hlip", "GRAVITY"]
