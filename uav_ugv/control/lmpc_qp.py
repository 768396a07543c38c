"""The LMPC's condensed QP data (eq. (63), (66)-(70)) as one CasADi function, built once.

``lmpc_qp_function(...)(p) -> (H, g, C^T, hi, lb, ub, G, Hb^T)`` for the parameter vector
p = (x_c [12], u_c [4], vec Xref [12 M], dock [3 M], f_ext [3] [N], use_rows, use_cone):
linearisation of (60) at (x_c, clip(u_c)) with the known force f_ext in the drift, the
condensed prediction dx_{1..M} = G + Hb dU (control horizon Mu, held after), the cost of (67)
in the current heading frame, the approach-constraint rows C v <= hi on the steps ``steps``
(v = (dU, s), s the slack; rows 2..5 of each step are the cone, disabled by use_cone = 0, all
rows by use_rows = 0), the tilt rows (always on, same steps: (roll, pitch) inside the regular
octagon inscribed in the circle of radius ``nmpc_problem.tilt_limit_of``: the tilt the thrust
left by f_ext allows, f_max cos(tilt) >= m g + f_z) and the box of (dU, s).  The same algebra as
``lmpc.discretise``, ``lmpc.prediction`` and ``heading_transform``, checked against them in
tests/uav_ugv/test_rti.py.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from uav_ugv.control.nmpc_problem import tilt_limit_of
from uav_ugv.vehicles.models import NUQ, NXQ, quad_casadi
from uav_ugv.vehicles.params import QuadParams

BIG = 1e20  #: ProxSuite's "no bound"
TILT_FACES = 8  #: faces of the tilt polygon (regular octagon)


def tilt_rows(n_faces: int = TILT_FACES) -> np.ndarray:
    """(n, 12) coefficients a_j . (roll, pitch) of a regular polygon's faces: a_j x <= T cos(pi / n)
    keeps (roll, pitch) inside the circle of radius T."""
    phi = 2 * np.pi * np.arange(n_faces) / n_faces
    out = np.zeros((n_faces, NXQ))
    out[:, 6], out[:, 7] = np.cos(phi), np.sin(phi)
    return out


def parameter_size(horizon: int) -> int:
    """Length of p: x_c, u_c, Xref, dock, f_ext, two flags."""
    return NXQ + NUQ + NXQ * horizon + 3 * horizon + 3 + 2


def lmpc_qp_function(qp: QuadParams, dt: float, horizon: int, control_horizon: int,
                     w: np.ndarray, qs: np.ndarray, q: float, rbar: np.ndarray,
                     rho: float, rho_quad: float, coef_cone: np.ndarray, steps: np.ndarray,
                     approach) -> ca.Function:
    """The LMPC QP data function (see the module docstring); ``coef_cone`` (6, 12) the
    constraint coefficients (2 base rows, then 4 cone rows), ``approach`` the
    ``ApproachConstraint``."""
    m, mu = horizon, control_horizon
    nv = mu * NUQ
    p = ca.SX.sym("p", parameter_size(m))
    i = 0

    def take(n):
        nonlocal i
        out = p[i:i + n]
        i += n
        return out

    x_c, u_raw = take(NXQ), take(NUQ)
    xref = ca.reshape(take(NXQ * m), NXQ, m)
    dock = ca.reshape(take(3 * m), 3, m)
    f_ext, use_rows, use_cone = take(3), take(1), take(1)
    u_c = ca.fmin(ca.fmax(u_raw, ca.DM(qp.u_min())), ca.DM(qp.u_max()))
    f = quad_casadi(qp)
    xs, us = ca.SX.sym("x", NXQ), ca.SX.sym("u", NUQ)
    fx = f(xs, us, ca.DM.zeros(3))
    jac = ca.Function("quad_jac", [xs, us], [ca.jacobian(fx, xs), ca.jacobian(fx, us)])
    ja, jb = jac(x_c, u_c)
    a = ca.DM.eye(NXQ) + dt * ja
    b = dt * jb
    c = dt * f(x_c, u_c, f_ext)
    cy, sy = ca.cos(x_c[8]), ca.sin(x_c[8])
    rz_t = ca.vertcat(ca.horzcat(cy, sy, 0), ca.horzcat(-sy, cy, 0), ca.horzcat(0, 0, 1))
    tr = ca.diagcat(rz_t, rz_t, ca.DM.eye(6))
    hess = ca.SX.zeros(nv, nv)
    grad = ca.SX.zeros(nv, 1)
    g_all, hb_all = [], []
    prev_g, prev_h = ca.SX.zeros(NXQ, 1), ca.SX.zeros(NXQ, nv)
    for k in range(m):
        j = min(k, mu - 1)
        cur_h = ca.mtimes(a, prev_h)
        cur_h[:, j * NUQ:(j + 1) * NUQ] += b
        cur_g = ca.mtimes(a, prev_g) + c
        g_all.append(cur_g)
        hb_all.append(cur_h)
        prev_g, prev_h = cur_g, cur_h
        wk = w + (qs if k == m - 1 else 0.0)  # terminal state weighted by Qs (70)
        hr, gr = ca.mtimes(tr, cur_h), ca.mtimes(tr, cur_g)
        e0r = ca.mtimes(tr, xref[:, k] - x_c - cur_g)
        hess += ca.mtimes(hr.T, ca.mtimes(ca.DM(wk + q * np.eye(NXQ)), hr))
        grad += -ca.mtimes(hr.T, ca.mtimes(ca.DM(wk), e0r)) + q * ca.mtimes(hr.T, gr)
    hq = ca.SX.zeros(nv + 1, nv + 1)
    hq[:nv, :nv] = 2 * (hess + ca.DM(rbar))
    hq[nv, nv] = 2.0 * rho_quad
    gq = ca.vertcat(2 * grad, rho)
    rows, his = [], []
    coef = ca.DM(coef_cone)
    ap = approach
    coef_t = tilt_rows()
    tilt = tilt_limit_of(qp, f_ext[2]) * np.cos(np.pi / coef_t.shape[0])
    for k in steps:
        zd = dock[2, k]
        xk = x_c + g_all[k]
        bound = [zd - ap.clearance_min, ap.v_td + ap.alpha * zd]
        for kk in (0, 1):
            for sgn in (1.0, -1.0):  # kappa sgn (x_k - d_k) + z <= z_dock + b
                bound.append(zd + ap.b + ap.kappa * sgn * dock[kk, k])
        rhs = ca.vertcat(*bound) - ca.mtimes(coef, xk)
        on = ca.vertcat(use_rows, use_rows, *([use_rows * use_cone] * 4))
        his.append(ca.if_else(on > 0.5, rhs, BIG))
        rows.append(ca.horzcat(ca.mtimes(coef, hb_all[k]), -ca.DM.ones(coef.shape[0], 1)))
        his.append(tilt - ca.mtimes(ca.DM(coef_t), xk))
        rows.append(ca.horzcat(ca.mtimes(ca.DM(coef_t), hb_all[k]),
                               -ca.DM.ones(coef_t.shape[0], 1)))
    c_rows = ca.vertcat(*rows)
    lb = ca.vertcat(ca.repmat(ca.DM(qp.u_min()) - u_c, mu, 1), 0.0)
    ub = ca.vertcat(ca.repmat(ca.DM(qp.u_max()) - u_c, mu, 1), 1e3)
    outs = [ca.densify(hq), gq, ca.densify(c_rows.T), ca.vertcat(*his), lb, ub,
            ca.vertcat(*g_all), ca.densify(ca.vertcat(*hb_all).T)]
    return ca.Function("lmpc_qp", [p], outs, ["p"],
                       ["H", "g", "Ct", "hi", "lb", "ub", "G", "Hbt"])
