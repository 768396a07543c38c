"""Closed-loop walking: cooperative whole-body QP, H-LIP placement, runner (both engines)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.control import ClosedLoopConfig, GaitConfig, parse_push, walk_closed_loop
from aslb_coop.control.hlip import Hlip
from aslb_coop.control.measure import WbcModel
from aslb_coop.control.swing import swing_reference
from aslb_coop.engines.pinocchio_engine import PinocchioEngine
from aslb_coop.errors import InputError
from aslb_coop.robots.aslb import kinematics as kin
from aslb_coop.robots.aslb.closed_loop import lumped_forward_dynamics
from aslb_coop.robots.aslb.params import nominal_base_placement
from aslb_coop.robots.aslb.wbc_terms import aslb_layout
from aslb_coop.wbc.qp import CooperativeWbc, WbcSettings

U = (0.10, 0.0, 0.0)


def _walk(engine, steps=4, **kw):
    return walk_closed_loop(ClosedLoopConfig(steps=steps, gait=GaitConfig(u_ref=U), **kw),
                            engine)


@pytest.fixture(scope="module")
def pin_walk():
    eng = PinocchioEngine()
    return _walk(eng), eng


def test_agent_dynamics_match_lumped_model():
    """Rows (28) + (26) of the QP, solved for accelerations at fixed tau and foot forces,
    give the lumped closed-loop accelerations of eq. (22)."""
    eng = PinocchioEngine()
    thr = kin.inverse_kinematics([0.02, -0.30, 0.08], "right")
    thl = kin.inverse_kinematics([-0.01, -0.29, -0.08], "left")
    q = kin.tree_configuration(pin.SE3ToXYZQUAT(nominal_base_placement(0.30)), thr, thl,
                               eng.sim.model)
    eng.reset(q, np.zeros(eng.sim.nv))
    rng = np.random.default_rng(3)
    eng.step(rng.normal(size=6), 20)      # a moving state
    st = eng.state()
    me = WbcModel(eng.sim).measure(st.q, st.v)
    A, b = CooperativeWbc(aslb_layout()).dynamics_equalities(me.terms)
    tau, fr, fl = rng.normal(size=6), rng.normal(size=3), rng.normal(size=3)
    rhs = b - A[:, 36:] @ np.r_[fr, fl, tau]
    x = np.linalg.lstsq(A[:, :36], rhs, rcond=None)[0]
    assert np.abs(A[:, :36] @ x - rhs).max() < 1e-9
    a = np.r_[x[0:6], x[12:15], x[21:24]]
    ref = lumped_forward_dynamics(me.q_a, me.v_a, tau, {"right": fr, "left": fl})
    assert np.allclose(a, ref, atol=1e-8 * max(1.0, np.abs(ref).max()))
    assert np.allclose(x[6:12], x[0:6]) and np.allclose(x[15:21], x[0:6])  # consensus


def test_hlip_deadbeat_and_orbits():
    h = Hlip(0.27, 0.23, 0.0)
    cl = h.A + np.outer(h.B, h.K)
    assert np.abs(np.linalg.eigvals(cl)).max() < 1e-6
    lam = h.lam
    assert np.isclose(h.K[1], 1.0 / (lam * np.tanh(lam * 0.23)))
    x, u = h.orbit1(0.1)
    assert np.allclose(h.A @ x + h.B * u, x)
    o = h.orbit2(0.0, 0.08)
    assert np.allclose(h.A @ o[1][0] + h.B * o[1][1], o[-1][0])
    assert np.allclose(h.A @ o[-1][0] + h.B * o[-1][1], o[1][0])


def test_swing_reference_derivatives():
    p0, pf = np.array([0.0, 0.04, 0.0]), np.array([0.05, 0.06, 0.0])
    T, dt = 0.2, 1e-6
    for t in (0.03, 0.1, 0.17):
        p, v, a = swing_reference(t, T, p0, pf, 0.0, 0.035, 0.01)
        p2, v2, _ = swing_reference(t + dt, T, p0, pf, 0.0, 0.035, 0.01)
        assert np.allclose((p2 - p) / dt, v, atol=1e-4)
        assert np.allclose((v2 - v) / dt, a, atol=1e-2)
    p, v, _ = swing_reference(T, T, p0, pf, 0.0, 0.035, 0.01, 0.85)
    assert np.allclose(p, pf) and np.allclose(v, [0.0, 0.0, -0.01])


@pytest.mark.slow
def test_four_step_walk_pinocchio(pin_walk):
    """Measured on the simulator's own state, not on the plan."""
    res, eng = pin_walk
    assert not res.fell and res.steps_completed == 4
    q = res.arrays["q"]
    t = res.arrays["t"]
    walking = t >= 0.7
    dx = q[walking][-1, 0] - q[walking][0, 0]
    v = dx / (t[walking][-1] - t[walking][0])
    assert 0.3 * U[0] < v < 2.0 * U[0]
    feet = res.arrays["feet"]
    assert np.all(feet[walking][:, 1, 1] - feet[walking][:, 0, 1] >= 0.04)  # left is left
    assert np.abs(res.arrays["tau"]).max() <= 12.0 + 1e-6
    assert res.qp_failures == 0
    assert abs(res.heading_drift_deg) < 5.0
    assert eng.closure_residual() < 1e-6
    height = q[:, 2] - eng.ground_z
    assert height.min() > 0.27


def test_result_json_keys(pin_walk):
    import json

    res, _ = pin_walk
    d = json.loads(res.to_json())
    for k in ("engine", "steps_completed", "fell", "fall_reason",
              "simulated_mean_velocity_world", "heading_drift_deg", "lateral_drift_m",
              "max_foot_slip_m", "min_foot_separation_m", "max_torque_nm", "qp_failures",
              "planner_slack_max", "control_qp_ms"):
        assert k in d
    assert set(d["control_qp_ms"]) == {"median", "p99", "max", "count"}
    assert d["engine"] == "pinocchio"


@pytest.mark.slow
def test_qp_tolerance_robustness(pin_walk):
    """The 4-step result moves by < 5 % between QP tolerances 1e-8 and 1e-10."""
    res8, _ = pin_walk
    res10 = _walk(PinocchioEngine(), qp=WbcSettings(eps=1e-10))
    x8 = res8.arrays["q"][-1, 0] - res8.arrays["q"][0, 0]
    x10 = res10.arrays["q"][-1, 0] - res10.arrays["q"][0, 0]
    assert not res10.fell
    assert abs(x10 - x8) < 0.05 * abs(x8)


@pytest.mark.slow
def test_lateral_push_recovered():
    """8 N sideways for 0.1 s at mid-stance of step 7 (MuJoCo: the referee engine)."""
    pytest.importorskip("mujoco")
    from aslb_coop.engines.mujoco_engine import MujocoEngine

    push = parse_push("0,8,0@2.18+0.1")
    res = _walk(MujocoEngine(), steps=10, pushes=(push,))
    assert not res.fell and res.steps_completed == 10
    # the push acted: the lateral CoM after it differs from the same walk unpushed
    ref = _walk(MujocoEngine(), steps=10)
    t, com = res.arrays["t"], res.arrays["com"]
    i = np.searchsorted(t, 2.4)
    j = np.searchsorted(ref.arrays["t"], 2.4)
    assert abs(com[i, 1] - ref.arrays["com"][j, 1]) > 0.005


@pytest.mark.parametrize("spec", ["", "1,2@0+1", "1,2,3@x+1", "1,2,3@1", "1,2,3@-1+0.1",
                                  "1,2,3@1+0", "a,b,c@1+1"])
def test_bad_push_specs(spec):
    with pytest.raises(InputError, match="--push"):
        parse_push(spec)


def test_push_spec_parsed():
    p = parse_push("0,-8.5,0@2+0.1")
    assert p.force == (0.0, -8.5, 0.0) and p.t0 == 2.0 and p.duration == 0.1
    assert p.active(2.05) and not p.active(2.1 + 1e-9)


@pytest.mark.slow
def test_four_step_walk_mujoco():
    pytest.importorskip("mujoco")
    from aslb_coop.engines.mujoco_engine import MujocoEngine

    eng = MujocoEngine()
    res = _walk(eng)
    assert not res.fell and res.steps_completed == 4
    q, t = res.arrays["q"], res.arrays["t"]
    walking = t >= 0.7
    v = (q[walking][-1, 0] - q[walking][0, 0]) / (t[walking][-1] - t[walking][0])
    assert 0.3 * U[0] < v < 2.0 * U[0]
    assert res.min_foot_separation_m >= 0.04
    assert res.max_torque_nm <= 12.0 + 1e-6 and res.qp_failures == 0
    assert eng.closure_residual() < 1e-3


@pytest.mark.slow
def test_state_noise_is_seeded():
    """Same seed: the same walk; another seed: a different one; both stay up."""
    pytest.importorskip("mujoco")
    from aslb_coop.engines.mujoco_engine import MujocoEngine

    runs = [_walk(MujocoEngine(), steps=3, noise=0.001, seed=s) for s in (1, 1, 2)]
    assert all(not r.fell for r in runs)
    q = [r.arrays["q"] for r in runs]
    assert q[0].shape == q[1].shape and np.array_equal(q[0], q[1])
    n = min(q[0].shape[0], q[2].shape[0])
    assert np.abs(q[0][:n] - q[2][:n]).max() > 1e-6
