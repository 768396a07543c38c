"""Nonlinear MPC of the quadcopter, paper Sec. 8.1, eq. (64)-(65), Fig. 18b.

Direct transcription with explicit Euler over M = 10 intervals of t_f / M = 0.1 s; control
horizon Mu = 3 (u_k = u_{Mu-1} for k >= Mu).  Decision z = (X_1..X_M, U_0..U_{Mu-1}).
Cost (65): sum_{k=1}^{M} |X_k - Xref_k|^2_W + |X_k - x_c|^2_Q + |U_k - u_hover|^2_R, with
W = priority.state_error_weight(Qs) (79), Q = 5 I, R = I, Qs = 40 I.
Constraints: X_{k+1} = X_k + dt f(X_k, U_k) (X_0 = x_c), input bounds (0 <= f <= 12 N),
|roll|, |pitch| <= tilt_max, |v| <= v_max, |w| <= w_max, z <= z_max (above the platform).

The problem (cost, constraints, model, a known external force d) is ``nmpc_problem.NmpcProblem``.
Solvers (``NmpcConfig.solver``): "rti" (the default of the governor: ``rti.RtiNmpc``, compiled
real-time iterations), "ipopt" (warm-started primal-dual; the reference), "sqpmethod"
(CasADi SQP, QP plugin ``qpsol``, e.g. "qrqp", "osqp", "proxqp"), or "gn-proxqp": our condensed
(single-shooting, 12 decision variables) Gauss-Newton SQP -- the cost is a sum of squares --
with CasADi-generated residual and state-bound Jacobians and warm-started ProxSuite QPs, 2
iterations per trigger by default (real-time iteration style); it converges to IPOPT's optimum.
("fatrop" needs the interleaved x/u ordering of its structure detection: not offered.)
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from coop_common.qp import QpProblem, QpSettings, QpSolver
from uav_ugv.control.nmpc_problem import BOUNDED, NmpcProblem, altitude_weighted
from uav_ugv.control.priority import state_error_weight
from uav_ugv.vehicles.models import NUQ, NXQ
from uav_ugv.vehicles.params import QuadParams

SOLVERS = ("rti", "ipopt", "sqpmethod", "gn-proxqp")


@dataclass
class NmpcConfig:
    """Fig. 18b parameters plus solver choice."""

    horizon: int = 10
    control_horizon: int = 3
    t_f: float = 1.0
    q: float = 5.0
    r: float = 1.0
    qs: float = 40.0
    altitude_weight: float = 5.0  # z and vz error weight factor on W (Qs = 40 I otherwise)
    vz_down_max: float = 1.0  # [m/s] descent-speed bound of the plan (braking under the thrust
    # left by a wind takes ~0.5 m from 1 m/s at 5 N)
    solver: str = "rti"
    qpsol: str = "qrqp"
    max_iter: int = 50
    gn_iters: int = 2
    solver_options: dict | None = None  # extra nlpsol options, e.g. {"ipopt.tol": 1e-4}

    @property
    def dt(self) -> float:
        return self.t_f / self.horizon


@dataclass
class NmpcSolution:
    """x_plan (M+1, 12) including x_c, u_plan (M, 4), solve time [ms], success, status."""

    x_plan: np.ndarray
    u_plan: np.ndarray
    solve_ms: float
    ok: bool
    status: str
    cpu_ms: float = float("nan")  # thread CPU time of the solve (robust to a loaded machine)


class Nmpc:
    """NMPC producing x_nmpc toward the neighbour (Sec. 8.4)."""

    def __init__(self, qp: QuadParams, cfg: NmpcConfig | None = None,
                 priorities: dict[str, int] | None = None, a_ij: float = 1.0,
                 z_max: float = -0.15) -> None:
        self.qp, self.cfg = qp, cfg or NmpcConfig(solver="ipopt")
        if self.cfg.solver not in SOLVERS[1:]:
            from uav_ugv.errors import ScenarioError

            raise ScenarioError(f"NMPC solver '{self.cfg.solver}' is not one of {SOLVERS[1:]}"
                                " (rti: uav_ugv.control.rti.RtiNmpc)")
        self.w = altitude_weighted(
            state_error_weight(self.cfg.qs * np.eye(NXQ), a_ij, priorities),
            self.cfg.altitude_weight)
        self.u_hover = np.array([qp.hover_thrust, 0, 0, 0])
        self.z_max = z_max
        self.d = np.zeros(3)  # known external force [N] (world NED), see set_disturbance
        c = self.cfg
        self.problem = NmpcProblem(qp, c.horizon, c.control_horizon, c.dt, self.w, c.q, c.r,
                                   z_max, c.vz_down_max)
        self._build()
        self._warm: np.ndarray | None = None
        self._lam_x: np.ndarray | None = None
        self._lam_g: np.ndarray | None = None

    # ------------------------------------------------------------------ problem
    def _build(self) -> None:
        cfg, qp = self.cfg, self.qp
        prob = self.problem
        z, r, g = prob.transcription()
        p = prob.p
        self.nz, self.ng = z.shape[0], g.shape[0]
        self.lbz, self.ubz = prob.decision_bounds(qp.tilt_max)
        if cfg.solver == "gn-proxqp":
            self._build_condensed()
            return
        nlp = {"x": z, "p": p, "f": 0.5 * ca.dot(r, r), "g": g}
        opts: dict[str, Any]
        if cfg.solver == "ipopt":
            opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                    "ipopt.max_iter": cfg.max_iter, "ipopt.warm_start_init_point": "yes",
                    "ipopt.mu_init": 1e-3, "ipopt.tol": 1e-6, "ipopt.acceptable_tol": 1e-4,
                    # at most ~10 % faster per trigger (within noise), identical plans
                    "ipopt.nlp_scaling_method": "none", "ipopt.mu_strategy": "adaptive",
                    "ipopt.bound_mult_init_method": "mu-based",
                    "ipopt.fixed_variable_treatment": "make_parameter",
                    # a solve never outlasts the trigger period (Mu intervals)
                    "ipopt.max_wall_time": cfg.control_horizon * cfg.dt}
        else:  # sqpmethod
            opts = {"qpsol": cfg.qpsol, "print_time": False, "print_header": False,
                    "print_iteration": False, "print_status": False, "max_iter": cfg.max_iter,
                    "qpsol_options": {"print_iter": False, "print_header": False}
                    if cfg.qpsol == "qrqp" else {}, "error_on_fail": False}
        opts.update(cfg.solver_options or {})
        self._solver = ca.nlpsol("nmpc", cfg.solver, nlp, opts)

    # ------------------------------------------------------------------ solve
    def initial_guess(self, x_c: np.ndarray) -> np.ndarray:
        """Hover at x_c: X_k = x_c, U = u_hover."""
        m, mu = self.cfg.horizon, self.cfg.control_horizon
        return np.concatenate([np.tile(x_c, m), np.tile(self.u_hover, mu)])

    def set_disturbance(self, d: np.ndarray | None) -> None:
        """Known constant external force d [N] (world NED) for the next solves (None: zero)."""
        self.d = np.zeros(3) if d is None else np.array(d, float).reshape(3)

    def solve(self, x_c: np.ndarray, x_ref: np.ndarray,
              d: np.ndarray | None = None) -> NmpcSolution:
        """Plan from x_c tracking x_ref (M, 12) (the neighbour predicted at t + k dt); ``d`` [N]
        a known external force (default: the one of ``set_disturbance``).  Non-finite inputs
        return at once, before any solver call: ok False, status "nonfinite-input", a hover
        plan at x_c."""
        t0, c0 = time.perf_counter(), time.thread_time()
        m, mu = self.cfg.horizon, self.cfg.control_horizon
        if d is not None:
            self.set_disturbance(d)
        if not (np.all(np.isfinite(x_c)) and np.all(np.isfinite(x_ref))
                and np.all(np.isfinite(self.d))):
            return nonfinite_solution(x_c, self.u_hover, m, t0, c0)
        p = self.problem.parameters(x_c, x_ref, self.d)
        self.lbz, self.ubz = self.problem.decision_bounds(float(p[-1]))
        z0 = self._shifted_warm(x_c)
        status, ok = "ok", True
        try:
            if self.cfg.solver == "gn-proxqp":
                z, ok, status = self._gauss_newton(z0, p)
            else:
                kw: dict[str, Any] = {}
                if self._lam_x is not None and self.cfg.solver == "ipopt":
                    kw = {"lam_x0": self._lam_x, "lam_g0": self._lam_g}
                sol = self._solver(x0=z0, p=p, lbx=self.lbz, ubx=self.ubz, lbg=0, ubg=0, **kw)
                st = self._solver.stats()
                status = str(st.get("return_status", "unknown"))
                ok = bool(st.get("success", False))
                z = np.array(sol["x"]).ravel()
                if ok:
                    self._lam_x = np.array(sol["lam_x"]).ravel()
                    self._lam_g = np.array(sol["lam_g"]).ravel()
        except RuntimeError as err:  # CasADi raises on hard solver errors
            z, ok, status = z0, False, f"error: {err}".splitlines()[0][:120]
        if not np.all(np.isfinite(z)):
            z, ok, status = z0, False, "nan"
        if ok:
            self._warm = z
        else:
            self._warm = None
            self._lam_x = self._lam_g = None
        xs = z[: NXQ * m].reshape(m, NXQ)
        us = z[NXQ * m:].reshape(mu, NUQ)
        u_plan = np.vstack([us, np.repeat(us[-1:], m - mu, axis=0)])
        ms = 1e3 * (time.perf_counter() - t0)
        cpu = 1e3 * (time.thread_time() - c0)
        return NmpcSolution(np.vstack([x_c, xs]), u_plan, ms, ok, status, cpu)

    def _shifted_warm(self, x_c: np.ndarray) -> np.ndarray:
        """Previous solution shifted by Mu intervals (the trigger period), else hover."""
        m, mu = self.cfg.horizon, self.cfg.control_horizon
        if self._warm is None:
            return self.initial_guess(x_c)
        xs = self._warm[: NXQ * m].reshape(m, NXQ)
        us = self._warm[NXQ * m:].reshape(mu, NUQ)
        xs = np.vstack([xs[mu:], np.repeat(xs[-1:], mu, axis=0)])
        us = np.repeat(us[-1:], mu, axis=0)
        return np.concatenate([xs.ravel(), us.ravel()])

    def _build_condensed(self) -> None:
        """Single-shooting (condensed) residuals r(U), bounded states h(U) and Jacobians."""
        prob = self.problem
        uv, r, xs = prob.condensed()
        h = ca.vertcat(*[xs[k * NXQ + i] for k in range(self.cfg.horizon) for i in BOUNDED])
        self._cond = ca.Function("cond", [uv, prob.p], [r, ca.jacobian(r, uv), h,
                                                        ca.jacobian(h, uv), xs])
        self._gn_qp: QpSolver | None = None

    def _gauss_newton(self, z: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, bool, str]:
        """Condensed Gauss-Newton SQP on U (Mu x 4): QP min |r + J dU|^2 + reg |dU|^2 subject to
        the linearised state bounds and the input box, solved by ProxSuite (warm-started)."""
        m = self.cfg.horizon
        sel = list(BOUNDED)
        h_lb, h_ub = np.tile(self.lbz[sel], m), np.tile(self.ubz[sel], m)
        u_lb, u_ub = self.lbz[NXQ * m:], self.ubz[NXQ * m:]
        uv = z[NXQ * m:].copy()
        nu = uv.size
        status = "ok"
        for it in range(self.cfg.gn_iters):
            r, jr, h, jh, _ = (v.full() for v in self._cond.call([uv, p]))
            r, h = r.ravel(), h.ravel()
            hq = jr.T @ jr + 1e-6 * np.eye(nu)
            gq = jr.T @ r
            lo = np.maximum(h_lb - h, -1e20)
            hi = np.minimum(h_ub - h, 1e20)
            lb, ub = u_lb - uv, u_ub - uv
            if self._gn_qp is None:
                problem = QpProblem(hq, gq, C=jh, l=lo, u=hi, lb=lb, ub=ub,
                                    name="nmpc gauss-newton")
                # default eps_primal_inf 1e-4 misreports feasible QPs; bounded: a few ms at most
                settings = QpSettings(eps_abs=1e-6, eps_primal_inf=1e-9, eps_dual_inf=1e-9,
                                      max_iter=200)
                self._gn_qp = QpSolver(problem, "dense", settings)
                self._gn_qp.warm_start()  # from the second solve on
            else:
                self._gn_qp.update_values(H=hq, g=gq, C=jh, l=lo, u=hi, lb=lb, ub=ub)
            res = self._gn_qp.solve()
            du, status = res.x, res.status
            if not np.all(np.isfinite(du)) or not res.ok:
                return z, False, f"gn qp {status} at iteration {it}"
            uv = uv + du
            if np.linalg.norm(du) < 1e-5:
                break
        xs = self._cond.call([uv, p])[4].full().ravel()
        return np.concatenate([xs, uv]), True, status


def nonfinite_solution(x_c: np.ndarray, u_hover: np.ndarray, m: int, t0: float,
                       c0: float) -> NmpcSolution:
    """The documented answer to non-finite inputs: not ok, a hover plan at x_c (M + 1, 12)."""
    x_plan = np.tile(np.asarray(x_c, float), (m + 1, 1))
    return NmpcSolution(x_plan, np.tile(u_hover, (m, 1)), 1e3 * (time.perf_counter() - t0),
                        False, "nonfinite-input", 1e3 * (time.thread_time() - c0))
