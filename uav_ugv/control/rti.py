"""Real-time-iteration NMPC: one Gauss-Newton QP per trigger on the condensed problem (64)-(65).

The problem is ``nmpc_problem.NmpcProblem`` (the one IPOPT solves), in its single-shooting form:
decision U (Mu x 4), states X_k(U) by Euler rollout from x_c.  At every trigger, from the
previous solution shifted by Mu intervals (the trigger period), ONE compiled CasADi call returns
the condensed Gauss-Newton QP

    min_dU  0.5 dU^T (J^T J + reg I) dU + (J^T r)^T dU
    s.t.    h_lb(p) - h(U) <= (dh/dU) dU <= h_ub(p) - h(U),   u_min - U <= dU <= u_max - U

(r the residuals of (65), J = dr/dU, h the bounded states X_1..X_M: z <= z_max (above the
platform), |v| <= v_max, |roll|, |pitch| <= tilt(d), |w| <= w_max), and the predicted states
X(U) with dX/dU, written into preallocated buffers.  The QP goes through the QP layer
(:class:`coop_common.qp.QpSolver`, values updated in place): DAQP warm-started from the previous
active set, or a persistent, warm-started dense ProxSuite QP; U + dU is the new plan, its
states the Euler rollout of U + dU (a second, small compiled call).

A linearisation point outside state bounds that no one step can restore (a tilt beyond the
bound that a new force estimate leaves, a descent faster than its bound) makes that QP
infeasible; the trigger then solves it once more with each violated bound relaxed to its value
at the linearisation point, lo <- min(lo, 0), hi <- max(hi, 0): those states may not get worse,
dU = 0 is feasible, and the tracking cost brings them back (``relaxed`` counts such solves).
"""

from __future__ import annotations

import importlib.util
import math
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from coop_common.codegen import CompiledFunctions, bind, compile_functions, say_once
from coop_common.qp import QpProblem, QpSettings, QpSolver
from uav_ugv.control.nmpc import Nmpc, NmpcConfig, NmpcSolution, nonfinite_solution
from uav_ugv.control.nmpc_problem import BOUNDED, NmpcProblem, altitude_weighted
from uav_ugv.control.priority import state_error_weight
from uav_ugv.vehicles.models import NUQ, NXQ
from uav_ugv.vehicles.params import QuadParams

BIG = 1e20  #: the QP layer's "no bound"


@dataclass
class RtiConfig:
    """QP settings: Levenberg regularisation, QP solver ("daqp": dual active set, warm-started
    from the previous active set, measured 4 us per QP here vs 38 us for ProxSuite warm-started
    in the same closed loop; "proxsuite": persistent dense ProxQP), tolerance, iteration bound."""

    reg: float = 1e-6
    qp_solver: str = "daqp"
    eps_abs: float = 1e-7
    max_iter: int = 200  # a few us per iteration here: far below the trigger period
    compile: bool = True
    iterations: int = 1  # Gauss-Newton iterations per trigger (1: real-time iteration)
    step_tol: float = 1e-9  # stop iterating when max |dU| is below this


def condensed_qp_function(prob: NmpcProblem, reg: float) -> ca.Function:
    """``rti_qp(U, p) -> (H, g, C^T, lo, hi, lb, ub, X, (dX/dU)^T)`` of the condensed GN QP.

    Matrices are returned transposed so that CasADi's column-major output, read row-major by
    numpy, is the matrix itself: C = dh/dU (nh, nv), dX/dU (12 M, nv); H is symmetric.
    """
    uv, r, xs = prob.condensed()
    m = prob.horizon
    h = ca.vertcat(*[xs[k * NXQ + i] for k in range(m) for i in BOUNDED])
    h_lb, h_ub = prob.state_bounds_symbolic()
    jr = ca.jacobian(r, uv)
    jh = ca.jacobian(h, uv)
    jx = ca.jacobian(xs, uv)
    n = uv.shape[0]
    hess = ca.mtimes(jr.T, jr) + reg * ca.DM.eye(n)
    grad = ca.mtimes(jr.T, r)
    u_lb, u_ub = prob.input_bounds()
    lo = ca.fmax(h_lb - h, -BIG)
    hi = ca.fmin(h_ub - h, BIG)
    outs = [ca.densify(hess), grad, ca.densify(jh.T), lo, hi, ca.DM(u_lb) - uv,
            ca.DM(u_ub) - uv, xs, ca.densify(jx.T)]
    names = ["H", "g", "Ct", "lo", "hi", "lb", "ub", "X", "dXt"]
    return ca.Function("rti_qp", [uv, prob.p], outs, ["U", "p"], names)


def rollout_function(prob: NmpcProblem) -> ca.Function:
    """``rti_rollout(U, p) -> X`` (12 M): the Euler states of the inputs U (the plan)."""
    uv, _, xs = prob.condensed()
    return ca.Function("rti_rollout", [uv, prob.p], [xs], ["U", "p"], ["X"])


class RtiNmpc:
    """NMPC by real-time iterations (same interface as ``nmpc.Nmpc``)."""

    def __init__(self, qp: QuadParams, cfg: NmpcConfig | None = None,
                 priorities: dict[str, int] | None = None, a_ij: float = 1.0,
                 z_max: float = -0.15, rti: RtiConfig | None = None) -> None:
        self.qp, self.cfg = qp, cfg or NmpcConfig()
        self.rti = rti or RtiConfig()
        c = self.cfg
        self.w = altitude_weighted(state_error_weight(c.qs * np.eye(NXQ), a_ij, priorities),
                                   c.altitude_weight)
        self.z_max = z_max
        self.problem = NmpcProblem(qp, c.horizon, c.control_horizon, c.dt, self.w, c.q, c.r,
                                   z_max, c.vz_down_max)
        self.u_hover = self.problem.u_hover
        self.d = np.zeros(3)
        fns = [condensed_qp_function(self.problem, self.rti.reg),
               rollout_function(self.problem)]
        if self.rti.compile:
            self.code: CompiledFunctions = compile_functions(fns, "uav_ugv_rti")
        else:
            self.code = CompiledFunctions({f.name(): f for f in fns}, False,
                                          reason="compile off")
        self.function = self.code["rti_qp"]
        m, mu = c.horizon, c.control_horizon
        self.nv, self.nh = NUQ * mu, len(BOUNDED) * m
        # preallocated buffers (CasADi writes into them in place)
        self._u = np.zeros(self.nv)
        self._p = np.zeros(self.problem.np)
        nv, nh = self.nv, self.nh
        self._out = [np.zeros((nv, nv)), np.zeros(nv), np.zeros((nh, nv)), np.zeros(nh),
                     np.zeros(nh), np.zeros(nv), np.zeros(nv), np.zeros(NXQ * m),
                     np.zeros((NXQ * m, nv))]
        # the buffers keep CasADi's pointers alive
        self._buf, self._eval = bind(self.function, [self._u, self._p], self._out)
        self._u_new, self._x_new = np.zeros(self.nv), np.zeros(NXQ * m)
        self._rbuf, self._rollout = bind(self.code["rti_rollout"], [self._u_new, self._p],
                                         [self._x_new])
        self._qp: QpSolver | None = None
        self.qp_solver = self.rti.qp_solver
        if self.qp_solver not in ("daqp", "proxsuite"):
            raise ValueError(f"unknown RTI QP solver '{self.qp_solver}' (daqp or proxsuite)")
        if self.qp_solver == "daqp" and importlib.util.find_spec("daqp") is None:
            say_once("daqp is not installed: the RTI NMPC uses ProxSuite")
            self.qp_solver = "proxsuite"
        r = self.rti
        self._settings = (  # ProxSuite: default eps_primal_inf 1e-4 misreports feasible QPs,
            # stale warm-start multipliers pass without the duality-gap check
            QpSettings(eps_abs=r.eps_abs, max_iter=r.max_iter) if self.qp_solver == "daqp" else
            QpSettings(eps_abs=r.eps_abs, eps_primal_inf=1e-9, eps_dual_inf=1e-9,
                       max_iter=r.max_iter, max_iter_in=r.max_iter, check_duality_gap=True))
        self._warm_u: np.ndarray | None = None
        self._start: np.ndarray | None = None
        self.qp_calls = 0
        self.relaxed = 0  # solves whose violated state bounds were relaxed

    # ------------------------------------------------------------------ interface
    def set_disturbance(self, d: np.ndarray | None) -> None:
        """Known constant external force d [N] (world NED) for the next solves (None: zero)."""
        self.d = np.zeros(3) if d is None else np.array(d, float).reshape(3)

    def reset(self) -> None:
        """Forget the warm start (next trigger starts from hover)."""
        self._warm_u = self._start = None
        self._qp = None  # a new solver: no active set, no previous result

    def start_from(self, u: np.ndarray) -> None:
        """Use U (Mu, 4) unshifted as the linearisation point of the next solve."""
        self._start = np.array(u, float).reshape(-1)

    def evaluate(self, u: np.ndarray, p: np.ndarray) -> list[np.ndarray]:
        """The QP data at (U, p), copied out of the buffers (one call)."""
        self._u[:] = u
        self._p[:] = p
        self._eval()
        return [a.copy() for a in self._out]

    def _qp_step(self):
        """Solve the QP of the buffers' data (warm-started): (dU, ok, status)."""
        hq, gq, rows, lo, hi, lb, ub = self._out[:7]  # rows = dh/dU (nh, nv)
        qp = self._qp
        if qp is None:
            problem = QpProblem(hq, gq, C=rows, l=lo, u=hi, lb=lb, ub=ub, name="rti nmpc")
            qp = self._qp = QpSolver(problem, "daqp" if self.qp_solver == "daqp" else "dense",
                                     self._settings)
            qp.warm_start()
        else:
            qp.update_values(H=hq, g=gq, C=rows, l=lo, u=hi, lb=lb, ub=ub)
        res = qp.solve()
        self.qp_calls += 1
        if not res.ok and (np.any(lo > 0.0) or np.any(hi < 0.0)):
            # the linearisation point violates state bounds that no step can restore at
            # once (e.g. a tilt bound lowered by the force estimate below the current tilt):
            # the violated bounds may not get worse, which keeps dU = 0 feasible
            qp.update_values(l=np.minimum(lo, 0.0), u=np.maximum(hi, 0.0))
            res = qp.solve()
            self.qp_calls += 1
            self.relaxed += 1
        return res.x, res.ok, res.status

    def solve(self, x_c: np.ndarray, x_ref: np.ndarray,
              d: np.ndarray | None = None) -> NmpcSolution:
        """One real-time iteration from x_c tracking x_ref (M, 12); ``d`` [N] a known external
        force (default: the one of ``set_disturbance``).  Non-finite inputs return at once,
        before any solver call: ok False, status "nonfinite-input", a hover plan at x_c."""
        t0, c0 = time.perf_counter(), time.thread_time()
        m, mu = self.cfg.horizon, self.cfg.control_horizon
        if d is not None:
            self.set_disturbance(d)
        self.problem.parameters(x_c, x_ref, self.d, out=self._p)
        if not math.isfinite(self._p.sum()):  # NaN / inf in x_c, x_ref or d
            return nonfinite_solution(x_c, self.u_hover, m, t0, c0)
        if self._start is not None:
            self._u[:] = self._start
            self._start = None
        elif self._warm_u is None:
            self._u[:] = np.tile(self.u_hover, mu)
        else:  # shifted by Mu intervals: every move becomes the held last one
            self._u[:] = np.tile(self._warm_u[-NUQ:], mu)
        du = np.zeros(self.nv)
        status = None
        for _ in range(self.rti.iterations):
            if status is not None:  # further Gauss-Newton iterations (not real-time)
                self._u += du
            self._eval()
            du, ok, status = self._qp_step()
            if not ok or not np.all(np.isfinite(du)):
                self._warm_u = None
                sol = nonfinite_solution(x_c, self.u_hover, m, t0, c0)
                sol.status = f"qp {status}"
                return sol
            if np.max(np.abs(du)) < self.rti.step_tol:
                break
        u = self._u_new
        np.add(self._u, du, out=u)
        self._rollout()  # the plan: Euler states of the new inputs
        x_plan = np.empty((m + 1, NXQ))
        x_plan[0] = x_c
        x_plan[1:] = self._x_new.reshape(m, NXQ)
        us = u.reshape(mu, NUQ)
        u_plan = np.vstack([us, np.repeat(us[-1:], m - mu, axis=0)])
        self._warm_u = u.copy()
        return NmpcSolution(x_plan, u_plan, 1e3 * (time.perf_counter() - t0), True, "ok",
                            1e3 * (time.thread_time() - c0))


def make_nmpc(qp: QuadParams, cfg: NmpcConfig | None = None,
              priorities: dict[str, int] | None = None, a_ij: float = 1.0,
              z_max: float = -0.15):
    """The NMPC of ``cfg.solver``: ``RtiNmpc`` for "rti", else ``nmpc.Nmpc``."""
    cfg = cfg or NmpcConfig()
    if cfg.solver == "rti":
        return RtiNmpc(qp, cfg, priorities, a_ij, z_max)
    return Nmpc(qp, cfg, priorities, a_ij, z_max)
