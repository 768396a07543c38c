"""Real-time-iteration NMPC against IPOPT on recorded closed-loop problems; the compiled LMPC QP
against the numpy algebra of (63), (68)-(70); the known external force; non-finite inputs."""

from __future__ import annotations

import numpy as np
import pytest

from uav_ugv.control import rti
from uav_ugv.control.lmpc import Lmpc, LmpcConfig, discretise, heading_transform, prediction
from uav_ugv.control.lmpc_qp import tilt_rows
from uav_ugv.control.nmpc import Nmpc, NmpcConfig
from uav_ugv.control.nmpc_problem import tilt_limit
from uav_ugv.control.priority import docking_edge_weight
from uav_ugv.sim import simulate
from uav_ugv.vehicles import models
from uav_ugv.vehicles.params import QuadParams
from uav_ugv.world.scenarios import make_scenario

QP = QuadParams.from_urdf()
A_IJ = docking_edge_weight()
Z_MAX = -0.15  # the governor's: platform surface z_dock = -0.1, minus 5 cm


@pytest.fixture(scope="module")
def recorded():
    """Trigger problems of a closed-loop long-range run with the default (RTI) NMPC: x_c,
    x_ref, the RTI's linearisation point, its plan and the known force it was given (the
    governor's disturbance estimate)."""
    rec = []
    orig = rti.RtiNmpc.solve

    def spy(self, x_c, x_ref, d=None):
        sol = orig(self, x_c, x_ref, d)
        u0 = self._u.copy()  # the linearisation point of this trigger
        rec.append((x_c.copy(), x_ref.copy(), u0, sol, self.d.copy()))
        return sol

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(rti.RtiNmpc, "solve", spy)
        simulate(make_scenario("long-range", duration=9.0))
    assert len(rec) >= 25
    return rec


def _ipopt():
    return Nmpc(QP, NmpcConfig(solver="ipopt"), None, A_IJ, z_max=Z_MAX)


def test_iterated_gauss_newton_reaches_ipopt_optimum(recorded):
    """The compiled condensed QP data are the IPOPT problem: Gauss-Newton iterated to
    convergence from the RTI's point gives IPOPT's plan (both to their tolerances)."""
    ip = _ipopt()
    gn = rti.RtiNmpc(QP, NmpcConfig(), None, A_IJ, Z_MAX, rti.RtiConfig(iterations=60))
    np.testing.assert_allclose(gn.w, ip.w)
    for k in (1, 4, 10, 20):
        x_c, x_ref, u0, _, _ = recorded[k]
        a = ip.solve(x_c, x_ref)
        gn.start_from(u0)
        b = gn.solve(x_c, x_ref)
        assert a.ok and b.ok, (a.status, b.status)
        np.testing.assert_allclose(b.u_plan, a.u_plan, atol=2e-4)
        np.testing.assert_allclose(b.x_plan, a.x_plan, atol=1e-4)
    x_c, x_ref, u0, _, _ = recorded[10]  # with a known force pushing down and sideways
    d = np.array([1.5, -1.0, 1.2])
    a = ip.solve(x_c, x_ref, d=d)
    gn.start_from(u0)
    b = gn.solve(x_c, x_ref, d=d)
    assert a.ok and b.ok
    np.testing.assert_allclose(b.u_plan, a.u_plan, atol=2e-4)
    assert np.max(np.abs(a.x_plan[:, 6:8])) <= tilt_limit(QP, d) + 1e-6 < QP.tilt_max


def test_real_time_iteration_first_control_close_to_ipopt(recorded):
    """One GN QP per trigger from the shifted plan.  Tolerance: 0.3 N on the thrust (2.5 % of
    its 0..12 N range) and 0.015 N m on the torques (2.5 % of 0.6 N m; the height errors,
    weighted 5x, make the residuals more curved: 0.012 N m measured).  Why not tighter: GN
    neglects the residual curvature, which is large while the quad is metres from the target,
    so the RTI iterates contract only linearly toward the optimum (measured ~0.87 per trigger
    on the thrust, torques much faster); the closed-loop outcomes are the same (docked,
    same final errors).  The first trigger starts from hover and is excluded."""
    ip = _ipopt()
    diffs = []
    for x_c, x_ref, _, sol, d in recorded:
        ref = ip.solve(x_c, x_ref, d=d)
        assert ref.ok and sol.ok
        diffs.append(np.abs(sol.u_plan[0] - ref.u_plan[0]))
    diffs = np.array(diffs[1:])
    assert np.all(diffs[:, 0] <= 0.3), diffs[:, 0].max()
    assert np.all(diffs[:, 1:] <= 0.015), diffs[:, 1:].max()
    assert diffs[-1, 0] < 0.5 * diffs[:8, 0].max()  # and it keeps converging


def test_plan_respects_bounds_and_euler_model(recorded):
    """RTI plans: inputs in their box, tilt/speed/platform bounds (linearised: to 1e-3), and
    the states the exact Euler rollout of the inputs."""
    for x_c, _, _, sol, d in recorded[1:]:
        assert np.all(sol.u_plan >= QP.u_min() - 1e-7) and np.all(sol.u_plan <= QP.u_max() + 1e-7)
        xp = sol.x_plan
        assert np.all(np.abs(xp[1:, 6:8]) <= QP.tilt_max + 1e-3)
        assert np.all(xp[1:, 2] <= Z_MAX + 1e-3)
        roll = [x_c]
        for k in range(10):
            roll.append(roll[-1] + 0.1 * models.quad_dynamics(roll[-1], sol.u_plan[k], QP, d))
        np.testing.assert_allclose(np.array(roll), xp, atol=1e-9)


def test_compiled_and_interpreted_give_the_same_numbers(recorded):
    a = rti.RtiNmpc(QP, NmpcConfig(), None, A_IJ, Z_MAX)
    b = rti.RtiNmpc(QP, NmpcConfig(), None, A_IJ, Z_MAX, rti.RtiConfig(compile=False))
    assert not b.code.compiled
    if not a.code.compiled:
        pytest.skip(f"no compiled code here: {a.code.reason}")
    x_c, x_ref, u0, _, _ = recorded[5]
    p = a.problem.parameters(x_c, x_ref, np.array([0.3, -0.2, 0.1]))
    for oa, ob in zip(a.evaluate(u0, p), b.evaluate(u0, p), strict=True):
        np.testing.assert_allclose(oa, ob, rtol=1e-12, atol=1e-12)
    la, lb = Lmpc(QP), Lmpc(QP, compile=False)
    x = np.zeros(12)
    x[:3], x[5:9] = [0.1, -0.2, -0.5], [0.2, 0.05, -0.03, 0.4]
    ref = np.tile(x, (14, 1))
    ref[:, 2] = -0.3
    dock = np.tile([0.0, 0.0, -0.1], (14, 1))
    sa = la.solve(x, np.array([9.5, 0.01, 0, 0]), ref, dock, f_ext=np.array([1.0, 0, 0.5]))
    sb = lb.solve(x, np.array([9.5, 0.01, 0, 0]), ref, dock, f_ext=np.array([1.0, 0, 0.5]))
    np.testing.assert_allclose(sa.u, sb.u, rtol=1e-10, atol=1e-10)


def test_lmpc_qp_data_match_the_numpy_algebra(rng):
    """Compiled H, g, drift G, Hb against discretise/prediction/heading_transform (numpy)."""
    lm = Lmpc(QP)
    cfg, m = lm.cfg, lm.cfg.horizon
    x = rng.normal(scale=0.3, size=12)
    u = np.array([9.0, 0.05, -0.02, 0.01])
    ref = x + rng.normal(scale=0.2, size=(m, 12))
    d = np.array([0.7, -1.1, 0.4])
    lm.solve(x, u, ref, None, f_ext=d)
    hq, gq, rows, hi, lb, ub, g_c, hb_c = [o.copy() for o in lm._out]
    a, b, c = discretise(QP, x, u, cfg.dt)
    c[3:6] += cfg.dt * d / QP.mass  # the known force in the drift
    g, hb = prediction(a, b, c, m, cfg.control_horizon)
    np.testing.assert_allclose(g_c, g, atol=1e-12)
    np.testing.assert_allclose(hb_c, hb, atol=1e-12)
    wbar = np.kron(np.eye(m), lm.w)
    wbar[-12:, -12:] += lm.qs
    tr = np.kron(np.eye(m), heading_transform(x[8]))
    hr, gr, er = tr @ hb, tr @ g, tr @ ((ref - x).ravel() - g)
    h_ref = 2 * (hr.T @ (wbar + cfg.q * np.eye(12 * m)) @ hr + lm.rbar)
    g_ref = 2 * (-hr.T @ wbar @ er + cfg.q * hr.T @ gr)
    np.testing.assert_allclose(hq[:4, :4], h_ref, rtol=1e-10)
    np.testing.assert_allclose(gq[:4], g_ref, rtol=1e-10, atol=1e-9)
    assert hq[4, 4] == 2 * cfg.rho_quad and gq[4] == cfg.rho
    # per constrained step: 6 approach rows (no dock: off), then the tilt polygon, whose bound
    # is the tilt the thrust left by d allows (f_max cos T = m g + d_z)
    poly = tilt_rows()
    t_lim = min(QP.tilt_max, np.arccos((QP.hover_thrust + d[2]) / QP.f_max))
    per = 6 + poly.shape[0]
    for i, k in enumerate(lm._steps):
        blk = slice(i * per, (i + 1) * per)
        assert np.all(hi[blk][:6] >= 1e19)
        xk = x + g[12 * k:12 * (k + 1)]
        np.testing.assert_allclose(hi[blk][6:], t_lim * np.cos(np.pi / 8) - poly @ xk,
                                   atol=1e-12)
        np.testing.assert_allclose(rows[blk][6:, :4], poly @ hb[12 * k:12 * (k + 1)],
                                   atol=1e-12)
        assert np.all(rows[blk][:, 4] == -1.0)  # every row relaxed by the one slack
    np.testing.assert_allclose(lb[:4], QP.u_min() - u)
    np.testing.assert_allclose(ub[:4], QP.u_max() - u)


def test_known_force_term_closed_form_and_rollout(rng):
    """f(x, u, d) - f(x, u, 0) = (0, d / m, 0, 0) (eq. (60)); the NMPC's condensed states with
    d are the numpy Euler rollout of the plant with f_ext = d; IPOPT's plan with d obeys it."""
    f = models.quad_casadi(QP)
    x, u, d = rng.normal(scale=0.3, size=12), np.array([9.0, 0.1, 0, 0]), np.array([2., -1, .5])
    diff = np.array(f(x, u, d) - f(x, u, np.zeros(3))).ravel()
    np.testing.assert_allclose(diff, np.r_[0, 0, 0, d / QP.mass, np.zeros(6)], atol=1e-14)
    rt = rti.RtiNmpc(QP, NmpcConfig(), None, A_IJ, Z_MAX)
    x0 = np.zeros(12)
    x0[2] = -2.0
    ref = np.tile(x0, (10, 1))
    uv = np.tile([10.5, 0.01, -0.02, 0.0], 3)
    xs = rt.evaluate(uv, rt.problem.parameters(x0, ref, d))[7].reshape(10, 12)
    roll = [x0]
    for _ in range(10):
        roll.append(roll[-1] + 0.1 * models.quad_dynamics(roll[-1], uv[:4], QP, d))
    np.testing.assert_allclose(xs, np.array(roll[1:]), atol=1e-12)
    ip = _ipopt()
    sol = ip.solve(x0, ref, d=d)
    assert sol.ok
    for k in range(10):
        pred = sol.x_plan[k] + 0.1 * models.quad_dynamics(sol.x_plan[k], sol.u_plan[k], QP, d)
        np.testing.assert_allclose(sol.x_plan[k + 1], pred, atol=1e-6)
    # and the force changes the plan: it leans against d (thrust tilted toward -d_xy)
    calm = ip.solve(x0, ref, d=np.zeros(3))
    assert not np.allclose(calm.u_plan, sol.u_plan, atol=1e-3)


def test_tilt_limit_from_the_thrust_left():
    assert tilt_limit(QP, None) == QP.tilt_max  # acos(9.81 / 12) = 0.614 > 0.6
    lim = tilt_limit(QP, np.array([0.0, 0.0, 1.5]))  # pushed down: less thrust left to tilt
    assert lim == pytest.approx(np.arccos((QP.hover_thrust + 1.5) / QP.f_max))
    assert tilt_limit(QP, np.array([0, 0, -3.0])) == QP.tilt_max
    assert tilt_limit(QP, np.array([0, 0, 3.0])) == 0.0  # cannot hold altitude at all


BAD = [np.nan, np.inf, -np.inf]


@pytest.mark.parametrize("bad", BAD)
@pytest.mark.parametrize("where", ["x_c", "u_c", "x_ref", "dock", "f_ext"])
def test_lmpc_nonfinite_input_falls_back_before_the_solver(where, bad):
    lm = Lmpc(QP)
    m = lm.cfg.horizon
    args = {"x_c": np.r_[0, 0, -1.0, np.zeros(9)], "u_c": np.array([QP.hover_thrust, 0, 0, 0]),
            "x_ref": np.zeros((m, 12)), "dock": np.tile([0, 0, -0.1], (m, 1)),
            "f_ext": np.zeros(3)}
    args[where] = np.array(args[where], float)
    args[where].flat[args[where].size // 2] = bad
    calls = []
    lm._eval = lambda: calls.append(1)  # spy on the QP data call, made before any QP solve
    sol = lm.solve(args["x_c"], args["u_c"], args["x_ref"], args["dock"], True, args["f_ext"])
    assert not sol.ok and sol.status == "nonfinite-input"
    assert not calls and lm.qp_calls == 0
    np.testing.assert_allclose(sol.u, [QP.hover_thrust, 0, 0, 0])


@pytest.mark.parametrize("solver", ["rti", "ipopt"])
@pytest.mark.parametrize("where", ["x_c", "x_ref", "d"])
def test_nmpc_nonfinite_input_falls_back_before_the_solver(solver, where):
    nm = rti.make_nmpc(QP, NmpcConfig(solver=solver), None, A_IJ, Z_MAX)
    args = {"x_c": np.r_[0, 0, -1.0, np.zeros(9)], "x_ref": np.zeros((10, 12)),
            "d": np.zeros(3)}
    for bad in BAD:
        a = {k: np.array(v, float) for k, v in args.items()}
        a[where].flat[0] = bad

        def boom(*_a, **_k):
            raise AssertionError("solver called")

        if solver == "rti":
            nm._eval = boom
        else:
            nm._solver = boom
        sol = nm.solve(a["x_c"], a["x_ref"], a["d"])
        assert not sol.ok and sol.status == "nonfinite-input"
        assert np.all(np.isfinite(sol.u_plan))


def test_iteration_bound_reports_failure_exactly():
    """A QP stopped by its iteration bound is a failure (exact status match), with a finite,
    bounded command."""
    lm = Lmpc(QP, LmpcConfig(max_iter=1))
    x = np.zeros(12)
    x[2], x[5] = -0.12, 0.8
    dock = np.tile([0, 0, -0.1], (14, 1))
    sol = lm.solve(x, np.array([QP.hover_thrust, 0, 0, 0]), np.zeros((14, 12)), dock)
    assert not sol.ok and "MAX_ITER" in sol.status
    assert np.all(np.isfinite(sol.u))
    assert np.all(sol.u >= QP.u_min()) and np.all(sol.u <= QP.u_max())


@pytest.mark.parametrize("qp_solver", ["daqp", "proxsuite"])
def test_failed_qp_is_reported_and_the_warm_start_dropped(qp_solver):
    """A QP that does not end optimal (here: its iteration bound) is a failed trigger; the next
    trigger restarts from hover."""
    pytest.importorskip(qp_solver)
    rt = rti.RtiNmpc(QP, NmpcConfig(), None, A_IJ, Z_MAX,
                     rti.RtiConfig(qp_solver=qp_solver, max_iter=1))
    x = np.r_[0, 0, -1.0, np.zeros(9)]
    ref = np.tile(x, (10, 1))
    ref[:, 0], ref[:, 2] = 8.0, -3.0  # far: several constraints become active
    sol = rt.solve(x, ref)
    assert not sol.ok and sol.status in ("qp DAQP_MAX_ITER_REACHED", "qp PROXQP_MAX_ITER_REACHED")
    assert np.all(np.isfinite(sol.u_plan))
    rt.rti.max_iter = 200
    if rt._qp is not None:
        rt._qp.configure(max_iter=200, max_iter_in=200)
    assert rt.solve(x, ref).ok
    np.testing.assert_allclose(rt._u, np.tile(rt.u_hover, 3))  # linearised at hover again


def test_daqp_and_proxsuite_take_the_same_step(recorded):
    pytest.importorskip("daqp")
    a = rti.RtiNmpc(QP, NmpcConfig(), None, A_IJ, Z_MAX, rti.RtiConfig(qp_solver="daqp"))
    b = rti.RtiNmpc(QP, NmpcConfig(), None, A_IJ, Z_MAX, rti.RtiConfig(qp_solver="proxsuite"))
    for x_c, x_ref, u0, _, _ in recorded[::4]:
        a.start_from(u0)
        b.start_from(u0)
        sa, sb = a.solve(x_c, x_ref), b.solve(x_c, x_ref)
        assert sa.ok and sb.ok
        np.testing.assert_allclose(sa.u_plan, sb.u_plan, atol=1e-5)


@pytest.mark.parametrize("vz_down", [1.0, float("inf")])
def test_plan_descends_no_faster_than_its_bound(vz_down):
    """A 7.5 m drop to the reference: the RTI plans (closed loop on the Euler model) keep
    vz <= vz_down_max, a descent the thrust left can brake; unbounded, they dive faster."""
    cfg = NmpcConfig(vz_down_max=vz_down)
    ctrl = rti.RtiNmpc(QP, cfg, None, A_IJ, Z_MAX)
    x = np.zeros(12)
    x[2] = -8.0
    ref = np.zeros((cfg.horizon, 12))
    ref[:, 2] = -0.5
    vz = []
    for _ in range(15):
        sol = ctrl.solve(x, ref)
        assert sol.ok
        vz.append(sol.x_plan[1:, 5].max())
        for k in range(cfg.control_horizon):  # apply the plan's moves (Euler, as planned)
            x = x + cfg.dt * models.quad_dynamics(x, sol.u_plan[k], QP, np.zeros(3))
    if np.isfinite(vz_down):
        assert max(vz) <= vz_down + 0.02
    else:
        assert max(vz) > 2.0


def test_altitude_weight_scales_the_height_errors_only():
    """D W D: |L^T e|^2 of a height / vertical-speed error grows by the factor, other errors
    keep their cost, and the cross terms scale by sqrt(factor)."""
    from uav_ugv.control.nmpc_problem import altitude_weighted

    rng = np.random.default_rng(3)
    a = rng.normal(size=(12, 12))
    w = a @ a.T
    wa = altitude_weighted(w, 5.0)
    for i in range(12):
        e = np.zeros(12)
        e[i] = 1.0
        assert e @ wa @ e == pytest.approx((5.0 if i in (2, 5) else 1.0) * (e @ w @ e))
    assert wa[2, 0] == pytest.approx(np.sqrt(5.0) * w[2, 0])
    np.testing.assert_allclose(wa, wa.T)
    assert np.linalg.eigvalsh(wa).min() > 0


@pytest.mark.parametrize("qp_solver", ["daqp", "proxsuite"])
def test_bounds_no_step_can_restore_are_relaxed_not_failed(qp_solver):
    """A tilt beyond the bound that a known force leaves (roll 0.4 rad, bound 0.23 rad): the
    hard QP is infeasible (no one-step input levels it); the trigger still returns a plan in
    which every bounded state is no further outside its bound than at the linearisation point
    (linearised: to 1e-3), the inputs in their box."""
    pytest.importorskip(qp_solver)
    rt = rti.RtiNmpc(QP, NmpcConfig(), None, A_IJ, Z_MAX, rti.RtiConfig(qp_solver=qp_solver))
    f_max = float(QP.u_max()[0])
    d = np.array([0.0, 0.0, f_max * np.cos(0.23) - QP.mass * QP.g])  # [N] down
    bound = tilt_limit(QP, d)  # f_max cos(tilt) >= m g + d_z
    assert bound == pytest.approx(0.23, abs=1e-9)
    x = np.zeros(12)
    x[2], x[6], x[5] = -3.0, -0.4, 0.7
    ref = np.tile(x, (10, 1))
    ref[:, 0], ref[:, 6], ref[:, 5] = 15.0, 0.0, 0.0
    rt.set_disturbance(d)
    rt.problem.parameters(x, ref, d, out=rt._p)
    lo = rt.evaluate(np.tile(rt.u_hover, 3), rt._p)[3]
    assert np.any(lo > 1e-3)  # dU = 0 violates the linearised bounds: infeasible as posed
    u0 = np.tile(rt.u_hover, 3)
    x_lin = rt.evaluate(u0, rt._p)[7].reshape(10, 12)  # the states at the linearisation point
    sol = rt.solve(x, ref)
    assert sol.ok and rt.relaxed == 1
    assert np.all(sol.u_plan >= QP.u_min() - 1e-7) and np.all(sol.u_plan <= QP.u_max() + 1e-7)
    over_plan = np.maximum(np.abs(sol.x_plan[1:, 6]) - bound, 0.0)
    over_lin = np.maximum(np.abs(x_lin[:, 6]) - bound, 0.0)
    assert np.all(over_plan <= over_lin + 1e-3)
    assert over_plan[-1] < over_lin[-1]  # and the tracking cost levels it over the horizon
