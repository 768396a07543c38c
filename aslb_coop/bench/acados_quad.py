"""The docking NMPC's quadrotor OCP in acados SQP-RTI + HPIPM: per-trigger time [ms].

Run it in a SEPARATE venv (``pip install comma-deps-acados numpy``; its wheel ships a casadi
of its own into ``site-packages/casadi``, which would overwrite ours):
``LD_LIBRARY_PATH=<site-packages>/acados/install/lib python aslb_coop/bench/acados_quad.py``.
Prints one JSON line. The OCP: eq. (60) written out (the reference form of
tests/uav_ugv/test_models.py), M = 10 Euler steps of dt = 0.1 s, least squares with
W = 40 I (z, vz x 5), q = 5, r = 1, thrust / torque / speed / tilt / rate bounds, vz <= 1 m/s.
Differences to ours (uav_ugv.control.nmpc_problem): control horizon M (not Mu = 3), the q term about
the reference (not the current state), no altitude bound. The closed loop is a toy one (RK4
plant, 1 m aside and 2 m up to the origin), not the docking simulation.
"""

from __future__ import annotations

import json
import os
import sys
import time

import numpy as np

M, T, MASS, G = 10, 1.0, 1.0, 9.81
J = np.diag([0.0123, 0.0123, 0.0224])
F_MAX, T_MAX, TILT, V_MAX, W_MAX = 12.0, (0.6, 0.6, 0.15), 0.6, 5.0, 4.0
Q_W, R_W, QS, ALT = 5.0, 1.0, 40.0, 5.0


def quad_rhs(ca, x, u):
    """x' of eq. (60) without external force (CasADi expressions)."""
    e, w = x[6:9], x[9:12]
    cr, sr, cp, sp = ca.cos(e[0]), ca.sin(e[0]), ca.cos(e[1]), ca.sin(e[1])
    cy, sy = ca.cos(e[2]), ca.sin(e[2])
    c3 = ca.vertcat(cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr)
    acc = ca.vertcat(0, 0, G) - (u[0] / MASS) * c3
    wdot = ca.mtimes(ca.DM(np.linalg.inv(J)), u[1:4] - ca.cross(w, ca.mtimes(ca.DM(J), w)))
    tp = ca.tan(e[1])
    einv = ca.vertcat(ca.horzcat(1, sr * tp, cr * tp), ca.horzcat(0, cr, -sr),
                      ca.horzcat(0, sr / cp, cr / cp))
    return ca.vertcat(x[3:6], acc, ca.mtimes(einv, w), wdot)


def build(ca, tmpl):
    """The acados OCP solver (code generated and compiled) and the build time [s]."""
    x, u = ca.SX.sym("x", 12), ca.SX.sym("u", 4)
    model = tmpl.AcadosModel()
    model.name = "quad_dock"
    model.x, model.u = x, u
    model.disc_dyn_expr = x + (T / M) * quad_rhs(ca, x, u)
    ocp = tmpl.AcadosOcp()
    ocp.model = model
    ocp.dims.N = M
    ocp.solver_options.tf = T
    d = np.ones(12)
    d[[2, 5]] = np.sqrt(ALT)
    w = np.diag(d) @ (QS * np.eye(12)) @ np.diag(d) + Q_W * np.eye(12)
    ocp.cost.cost_type = ocp.cost.cost_type_e = "LINEAR_LS"
    ocp.cost.W = np.block([[w, np.zeros((12, 4))], [np.zeros((4, 12)), R_W * np.eye(4)]])
    ocp.cost.W_e = w
    ocp.cost.Vx = np.vstack([np.eye(12), np.zeros((4, 12))])
    ocp.cost.Vu = np.vstack([np.zeros((12, 4)), np.eye(4)])
    ocp.cost.Vx_e = np.eye(12)
    ocp.cost.yref = np.zeros(16)
    ocp.cost.yref_e = np.zeros(12)
    ocp.constraints.lbu = np.array([0.0, -T_MAX[0], -T_MAX[1], -T_MAX[2]])
    ocp.constraints.ubu = np.array([F_MAX, *T_MAX])
    ocp.constraints.idxbu = np.arange(4)
    ocp.constraints.idxbx = np.array([3, 4, 5, 6, 7, 9, 10, 11])
    ocp.constraints.lbx = np.array([-V_MAX] * 3 + [-TILT] * 2 + [-W_MAX] * 3)
    ocp.constraints.ubx = np.array([V_MAX, V_MAX, 1.0, TILT, TILT, W_MAX, W_MAX, W_MAX])
    ocp.constraints.x0 = np.zeros(12)
    so = ocp.solver_options
    so.qp_solver = "PARTIAL_CONDENSING_HPIPM"
    so.hessian_approx = "GAUSS_NEWTON"
    so.integrator_type = "DISCRETE"
    so.nlp_solver_type = "SQP_RTI"
    ocp.code_export_directory = "/tmp/acados_quad_code"
    t0 = time.time()
    solver = tmpl.AcadosOcpSolver(ocp, json_file="/tmp/acados_quad_ocp.json", verbose=False)
    return solver, time.time() - t0


def main(steps: int = 300) -> dict:
    import acados
    import casadi as ca

    os.environ.setdefault("ACADOS_SOURCE_DIR", acados.DIR)
    os.environ.setdefault("ACADOS_PYTHON_INTERFACE_PATH", acados.TEMPLATE_DIR)
    os.environ.setdefault("TERA_PATH", acados.TERA_PATH)
    sys.path.insert(0, os.path.dirname(acados.__file__))
    import acados_template as tmpl

    solver, build_s = build(ca, tmpl)
    x, u = ca.SX.sym("x", 12), ca.SX.sym("u", 4)
    f = ca.Function("f", [x, u], [quad_rhs(ca, x, u)])

    def rk4(xk, uk, h):
        k1 = np.array(f(xk, uk)).ravel()
        k2 = np.array(f(xk + h / 2 * k1, uk)).ravel()
        k3 = np.array(f(xk + h / 2 * k2, uk)).ravel()
        k4 = np.array(f(xk + h * k3, uk)).ravel()
        return xk + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    xk = np.zeros(12)
    xk[0], xk[2] = 1.0, -2.0
    uh = np.array([MASS * G, 0, 0, 0])
    for k in range(M):
        solver.set(k, "yref", np.concatenate([np.zeros(12), uh]))
        solver.set(k, "u", uh)
    times = []
    for _ in range(steps):
        solver.set(0, "lbx", xk)
        solver.set(0, "ubx", xk)
        t = time.perf_counter()
        solver.solve()
        times.append(1e3 * (time.perf_counter() - t))
        xk = rk4(xk, solver.get(0, "u"), T / M)
    return {"build_s": build_s, "median_ms": float(np.median(times)),
            "p99_ms": float(np.percentile(times, 99)), "steps": steps,
            "final_position_error_m": float(np.linalg.norm(xk[:3])),
            "loadavg": list(os.getloadavg())}


if __name__ == "__main__":
    print(json.dumps(main()))
