"""The docking NMPC problem of Sec. 8.1, eq. (64)-(65), shared by every NMPC solver.

Euler over M intervals of dt, control horizon Mu (u_k = u_{Mu-1} for k >= Mu).  Parameters
p = (x_c [12], vec(Xref) [12 M], d [3], tilt [1]): the current state, the reference, a known
constant external force d [N] on the quad (world NED, as eq. (60)) and the tilt bound [rad].
Least-squares cost (65): 0.5 |r|^2 with r_k = (L^T (X_k - Xref_k), sqrt(q) (X_k - x_c),
sqrt(r) (U_k - u_hover)), L L^T = W.  Bounds: 0 <= f <= f_max, |t| <= t_max, |v| <= v_max,
|roll|, |pitch| <= tilt, |w| <= w_max, z <= z_max (above the platform), vz <= vz_down_max
(a descent the thrust left can still brake).

Two forms of the same problem: ``transcription`` (multiple shooting, decision (X, U), equality
constraints g = 0; for IPOPT / sqpmethod) and ``condensed`` (single shooting, decision U, the
states a function of U; for the Gauss-Newton solvers).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from uav_ugv.vehicles.models import NUQ, NXQ, quad_casadi
from uav_ugv.vehicles.params import QuadParams

BOUNDED = (2, 3, 4, 5, 6, 7, 9, 10, 11)  #: state components with finite bounds: z, v, e_12, w


def altitude_weighted(w: np.ndarray, factor: float) -> np.ndarray:
    """D W D with D = diag(1, 1, sqrt(factor), 1, 1, sqrt(factor), 1, ...): the height and
    vertical-speed errors weighted ``factor`` times more (altitude before the horizontal
    chase when a wind leaves little thrust)."""
    d = np.ones(NXQ)
    d[[2, 5]] = math.sqrt(factor)
    return d[:, None] * w * d[None, :]


def tilt_limit_of(qp: QuadParams, dz):
    """Tilt bound [rad] for the vertical force component dz [N] (NED): tilt_max, lowered so that
    the thrust left at f_max still holds the weight and dz: f_max cos(tilt) >= m g + dz.  A
    float for a float ``dz``, an expression for a CasADi symbol (the LMPC's QP function)."""
    c = ca.fmin(1.0, ca.fmax(-1.0, (qp.hover_thrust + dz) / qp.f_max))
    return ca.fmin(qp.tilt_max, ca.acos(c))


def tilt_limit(qp: QuadParams, d: np.ndarray | None = None) -> float:
    """|roll|, |pitch| bound [rad] under a known force d [N] (NED), ``tilt_limit_of`` its d_z."""
    return float(tilt_limit_of(qp, 0.0 if d is None else float(d[2])))


@dataclass
class NmpcProblem:
    """Symbols and expressions of (64)-(65) for a horizon M, Mu, dt [s] and weights."""

    qp: QuadParams
    horizon: int
    control_horizon: int
    dt: float
    w: np.ndarray  # (12, 12) state error weight W (79)
    q: float
    r: float
    z_max: float
    vz_down_max: float = math.inf  # [m/s]
    u_hover: np.ndarray = field(init=False)
    p: ca.SX = field(init=False)

    def __post_init__(self) -> None:
        self.u_hover = np.array([self.qp.hover_thrust, 0.0, 0.0, 0.0])
        self.np = NXQ + NXQ * self.horizon + 3 + 1
        self.p = ca.SX.sym("p", self.np)
        self._f = quad_casadi(self.qp)
        self._lw = ca.DM(np.linalg.cholesky(self.w + 1e-12 * np.eye(NXQ)).T)  # |L^T e|^2

    # ---------------------------------------------------------------- parameters
    def x_c(self) -> ca.SX:
        return self.p[:NXQ]

    def xref(self) -> ca.SX:
        return ca.reshape(self.p[NXQ:NXQ * (self.horizon + 1)], NXQ, self.horizon)

    def force(self) -> ca.SX:
        return self.p[NXQ * (self.horizon + 1):NXQ * (self.horizon + 1) + 3]

    def tilt(self) -> ca.SX:
        return self.p[-1]

    def parameters(self, x_c: np.ndarray, x_ref: np.ndarray, d: np.ndarray,
                   out: np.ndarray | None = None) -> np.ndarray:
        """p for x_c (12), x_ref (M, 12), d (3) [N]; written into ``out`` if given."""
        p = np.empty(self.np) if out is None else out
        m = self.horizon
        p[:NXQ] = x_c
        p[NXQ:NXQ * (m + 1)] = x_ref.reshape(-1)  # column-major vec of (12, M) == row ravel
        p[NXQ * (m + 1):NXQ * (m + 1) + 3] = d
        p[-1] = tilt_limit(self.qp, d)
        return p

    # ---------------------------------------------------------------- expressions
    def step(self, x: ca.SX, u: ca.SX) -> ca.SX:
        """Euler step x + dt f(x, u, d) of (60)."""
        return x + self.dt * self._f(x, u, self.force())

    def stage_residual(self, x: ca.SX, xref_k: ca.SX, u: ca.SX) -> list[ca.SX]:
        return [ca.mtimes(self._lw, x - xref_k), np.sqrt(self.q) * (x - self.x_c()),
                np.sqrt(self.r) * (u - self.u_hover)]

    def input_at(self, u: ca.SX, k: int) -> ca.SX:
        return u[:, min(k, self.control_horizon - 1)]

    def transcription(self) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(z, r, g): z = (vec X_1..X_M, vec U_0..U_{Mu-1}), residuals, Euler defects."""
        m = self.horizon
        x = ca.SX.sym("X", NXQ, m)
        u = ca.SX.sym("U", NUQ, self.control_horizon)
        xref = self.xref()
        res, gs, prev = [], [], self.x_c()
        for k in range(m):
            uk = self.input_at(u, k)
            gs.append(x[:, k] - self.step(prev, uk))
            prev = x[:, k]
            res += self.stage_residual(x[:, k], xref[:, k], uk)
        return ca.vertcat(ca.vec(x), ca.vec(u)), ca.vertcat(*res), ca.vertcat(*gs)

    def condensed(self) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(uv, r, xs): uv = vec U, residuals and the stacked states X_1..X_M of U."""
        u = ca.SX.sym("U", NUQ, self.control_horizon)
        xref = self.xref()
        res, xs, x = [], [], self.x_c()
        for k in range(self.horizon):
            uk = self.input_at(u, k)
            x = self.step(x, uk)
            xs.append(x)
            res += self.stage_residual(x, xref[:, k], uk)
        return ca.vec(u), ca.vertcat(*res), ca.vertcat(*xs)

    # ---------------------------------------------------------------- bounds
    def state_bounds(self, tilt: float) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) of one state (12) for the tilt bound ``tilt`` [rad]."""
        qp, inf = self.qp, np.inf
        v, w = qp.v_max, qp.w_max
        lo = np.array([-inf, -inf, -inf, -v, -v, -v, -tilt, -tilt, -inf, -w, -w, -w])
        vz = min(v, self.vz_down_max)
        hi = np.array([inf, inf, self.z_max, v, v, vz, tilt, tilt, inf, w, w, w])
        return lo, hi

    def state_bounds_symbolic(self) -> tuple[ca.SX, ca.SX]:
        """(lower, upper) of X_1..X_M's BOUNDED components, with the tilt from p."""
        lo, hi = self.state_bounds(1.0)
        sel = list(BOUNDED)
        lo_s, hi_s = ca.SX(lo[sel]), ca.SX(hi[sel])
        tilt_rows = [sel.index(6), sel.index(7)]
        for i in tilt_rows:
            lo_s[i], hi_s[i] = -self.tilt(), self.tilt()
        return ca.repmat(lo_s, self.horizon, 1), ca.repmat(hi_s, self.horizon, 1)

    def input_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) of vec U (4 Mu)."""
        mu = self.control_horizon
        return np.tile(self.qp.u_min(), mu), np.tile(self.qp.u_max(), mu)

    def decision_bounds(self, tilt: float) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) of the transcription's z for the tilt bound ``tilt`` [rad]."""
        lo, hi = self.state_bounds(tilt)
        ul, uh = self.input_bounds()
        m = self.horizon
        return np.concatenate([np.tile(lo, m), ul]), np.concatenate([np.tile(hi, m), uh])
