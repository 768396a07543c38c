"""Forward-dynamics simulator of the ASLB: real properties, short rollouts."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pinocchio as pin
import pytest
from scipy.linalg import cho_factor

from aslb_coop.errors import InputError
from aslb_coop.robots.aslb import kinematics as K
from aslb_coop.robots.aslb.params import nominal_base_placement
from aslb_coop.simulate import RolloutConfig, SimSettings, aslb_sim_model, rollout, step
from aslb_coop.simulate.contact import FREE, STICK, FootContact, contact_block
from aslb_coop.simulate.integrator import (
    closure_blocks,
    initial_contacts,
    project_state,
    solve_rows,
)
from aslb_coop.simulate.model import evaluate
from tests.conftest import aslb_stance


def _free_contacts(sim):
    return {leg: FootContact() for leg in sim.feet}


def _constrained_velocity(sim, q, rng, contacts):
    v = rng.normal(size=sim.nv)
    return project_state(sim, q, v, contacts, SimSettings())[1]


def test_accelerations_match_pinocchio_constraint_dynamics(sim, balanced, rng):
    """Our KKT solve == pinocchio.constraintDynamics (loop closures + both feet anchored)."""
    q = balanced[0]
    contacts = initial_contacts(sim, q)
    v = _constrained_velocity(sim, q, rng, contacts)
    tau = np.zeros(sim.nv)
    tau[sim.act_v] = rng.normal(size=6)
    s = SimSettings(baumgarte_kp=0.0, baumgarte_kd=0.0)
    kin = evaluate(sim, q, v)
    blocks = closure_blocks(kin.J_cl, kin.drift_cl, kin.err_cl, v, s, "acc") + [
        contact_block(leg, c, kin.J_foot[leg], kin.drift_foot[leg], kin.p_foot[leg],
                      kin.v_foot[leg], s.mu, 0.0, 0.0, sim.ground_z, "acc")
        for leg, c in contacts.items()]
    a, _ = solve_rows(cho_factor(kin.M), tau - kin.b, blocks)
    from aslb_coop.robots.aslb.closed_loop import loop_constraint_models

    m = sim.model
    cms = loop_constraint_models(m)
    for leg in ("right", "left"):
        f = m.frames[sim.feet[leg]]
        pin.framesForwardKinematics(m, sim.data, q)
        cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, m, f.parentJoint, f.placement,
                                      0, sim.data.oMf[sim.feet[leg]], pin.LOCAL_WORLD_ALIGNED)
        cms.append(cm)
    cmods = pin.StdVec_RigidConstraintModel()
    for cm in cms:
        cmods.append(cm)
    cdatas = pin.StdVec_RigidConstraintData()
    for cm in cms:
        cdatas.append(cm.createData())
    data = m.createData()
    pin.initConstraintDynamics(m, data, cmods, cdatas)
    prox = pin.ProximalSettings(1e-13, 1e-9, 200)
    a_pin = pin.constraintDynamics(m, data, q, v, tau, cmods, cdatas, prox)
    assert np.abs(a - a_pin).max() < 1e-8 * max(1.0, np.abs(a_pin).max())


def test_passive_energy_conservation_without_contact(sim, rng):
    """Zero gravity, no contact, no torque: kinetic energy conserved; first-order drift."""
    m = pin.Model(sim.model)
    m.gravity.linear[:] = 0.0
    sim0 = aslb_sim_model(ground_z=-10.0)    # no ground within reach
    sim0.model, sim0.data = m, m.createData()
    q0 = aslb_stance(0.0)
    contacts = _free_contacts(sim0)
    v0 = _constrained_velocity(sim0, q0, rng, contacts)
    drift = {}
    for h in (1e-3, 5e-4):
        s = SimSettings(h=h)
        q, v = q0.copy(), v0.copy()
        E0 = pin.computeKineticEnergy(m, sim0.data, q, v)
        for _ in range(int(round(0.3 / h))):
            q, v, qs, vs, _ = step(sim0, q, v, np.zeros(sim0.nv), contacts, s)
        drift[h] = abs(pin.computeKineticEnergy(m, sim0.data, qs, vs) - E0) / E0
    # measured over 1 s at h = 1 ms: 3e-4 .. 5e-3 relative (0.8 .. 3 J of random motion),
    # halving with h: semi-implicit Euler + projection drifts at first order in h
    assert drift[1e-3] < 5e-3
    assert 1.5 < drift[1e-3] / drift[5e-4] < 2.6


def test_standing_with_gravity_compensation_stays_still(sim, balanced):
    q0, tau, _ = balanced
    contacts = initial_contacts(sim, q0)
    assert all(c.mode == STICK for c in contacts.values())
    q, v = q0.copy(), np.zeros(sim.nv)
    s = SimSettings()
    for _ in range(300):
        q, v, qs, vs, info = step(sim, q, v, tau, contacts, s)
    # point feet: the double stance is an unstable equilibrium (rigid tipping about the foot
    # line), so round-off grows; over 0.3 s it stays far below these bounds
    assert np.abs(pin.difference(sim.model, q0, q)).max() < 1e-8
    assert np.abs(v).max() < 1e-7
    total = sum(f[2] for f in info.forces.values())
    mass = sum(Y.mass for Y in sim.model.inertias)
    assert total == pytest.approx(mass * 9.81, rel=1e-9)


def test_contact_released_when_normal_force_would_turn_negative(sim, balanced):
    """Lift the base with a ramp force (joints held by a stiff PD): the feet hold while N > 0,
    slide on the Coulomb cone as N shrinks, and release where N reaches 0, i.e. at lift = m g."""
    q0, tau_static, _ = balanced
    mass = sum(Y.mass for Y in sim.model.inertias)
    contacts = initial_contacts(sim, q0)
    q, v = q0.copy(), np.zeros(sim.nv)
    s = SimSettings()
    kp, kd = np.zeros(sim.nv), np.zeros(sim.nv)
    kp[sim.act_v], kd[sim.act_v] = 300.0, 15.0
    rate = 2.0 * mass * 9.81       # [N/s]: reaches m g at t = 0.5 s
    normal, lift = [], []
    released_at = None
    for n in range(520):
        t = n * s.h
        tau = tau_static + kp * np.r_[np.zeros(6), pin.difference(sim.model, q, q0)[6:]] - kd * v
        # body y (local) is world up at the nominal orientation; Pinocchio base force is LOCAL
        tau[1] += rate * t
        q, v, qs, vs, info = step(sim, q, v, tau, contacts, s, (kp, kd))
        for leg, f in info.forces.items():
            assert f[2] >= -1e-9                 # a unilateral contact never pulls
            if contacts[leg].mode == "slide":    # sliding: on the cone
                assert np.hypot(f[0], f[1]) == pytest.approx(s.mu * f[2], rel=1e-9)
        normal.append(sum(f[2] for f in info.forces.values()))
        lift.append(rate * t)
        if released_at is None and all(c.mode == FREE for c in contacts.values()):
            released_at = n
    assert released_at is not None
    k = released_at
    assert normal[k] == 0.0 and normal[k - 1] > 0.0
    assert lift[k] == pytest.approx(mass * 9.81, rel=0.02)
    assert q[2] > q0[2] + 1e-4          # the robot then rises


def test_loop_closure_residual_over_a_dynamic_rollout(sim):
    """A falling, stumbling rollout (paper's initial feet held by a joint PD): closures exact."""
    thr = K.inverse_kinematics(np.array([0.01, -0.344, 0.063]), "right")
    thl = K.inverse_kinematics(np.array([0.045, -0.344, -0.239]), "left")
    q = K.tree_configuration(nominal_base_placement(), thr, thl)
    Kn = 13
    plan = dict(t=np.arange(Kn) * 0.05, q_tree=np.tile(q, (Kn, 1)),
                q_active=np.tile(np.r_[thr, thl], (Kn, 1)), torques=np.zeros((Kn, 6)),
                body_velocity=np.zeros((Kn, 3)), contact_leg=np.full(Kn, 2))
    res = rollout(plan, "ff+pd", config=RolloutConfig(fall_tilt_deg=60.0))
    assert res.loop_closure_residual_max < 1e-8
    m, d = sim.model, sim.data
    worst = 0.0
    for qk in res.arrays["sim_q"]:
        pin.framesForwardKinematics(m, d, qk)
        for f1, f2 in sim.closures:
            worst = max(worst, np.linalg.norm(d.oMf[f1].translation - d.oMf[f2].translation))
    assert worst < 1e-8
    assert np.abs(res.arrays["sim_q"][-1, :3] - q[:3]).max() > 1e-3   # it really moved


def test_rollout_refuses_too_large_step():
    plan = dict(t=np.arange(3) * 0.05, q_tree=np.zeros((3, 17)), q_active=np.zeros((3, 6)),
                torques=np.zeros((3, 6)), body_velocity=np.zeros((3, 3)),
                contact_leg=np.full(3, 2))
    plan["q_tree"][:, 6] = 1.0
    with pytest.raises(InputError, match="dt/10"):
        rollout(plan, config=RolloutConfig(h=0.01))
    with pytest.raises(InputError, match="control mode"):
        rollout(plan, "pd")


def test_cli_hook_is_inert_without_flag():
    from aslb_coop.cli.walk_simulate import add_simulate_arguments, simulate_walk

    p = argparse.ArgumentParser()
    add_simulate_arguments(p)
    args = p.parse_args([])
    assert simulate_walk(args, "does-not-matter.npz") == {}
    args = p.parse_args(["--simulate", "--control", "ff"])
    assert args.simulate and args.control == "ff"


def test_plan_consistency_is_zero_for_a_static_stance(sim, balanced):
    """The full-model residual of a plan vanishes for a consistent (static) plan and sees a
    missing body force when the contact force is wrong."""
    from aslb_coop.simulate.diagnose import plan_consistency

    q, tau, lam = balanced
    Kn = 5
    plan = dict(t=np.arange(Kn) * 0.05, q_tree=np.tile(q, (Kn, 1)),
                q_active=np.tile(q[sim.act_q], (Kn, 1)), torques=np.tile(tau[sim.act_v], (Kn, 1)),
                body_velocity=np.zeros((Kn, 3)), contact_leg=np.full(Kn, 2))
    forces = np.tile(lam.reshape(2, 3), (Kn, 1, 1))
    ok = plan_consistency(plan, sim, forces_world=forces)
    assert ok.base_force_max_n < 1e-9 and ok.base_moment_max_nm < 1e-9
    assert ok.torque_mismatch_rms_nm < 1e-9
    assert ok.stance_foot_height_max_m < 1e-12
    bad = plan_consistency(plan, sim, forces_world=0.9 * forces)
    assert bad.base_force_max_n == pytest.approx(0.1 * ok.weight_n, rel=1e-6)


def test_touchdown_is_a_plastic_impact(sim, balanced):
    """Dropped from 1 cm: at touchdown the feet stop dead (no bounce, no slip), the impulse is
    compressive, kinetic energy drops, and the closures still hold."""
    q0, tau, _ = balanced
    q = q0.copy()
    q[2] += 0.01
    contacts = initial_contacts(sim, q)
    assert all(c.mode == FREE for c in contacts.values())
    v = np.zeros(sim.nv)
    s = SimSettings()
    m, d = sim.model, sim.data
    for _ in range(80):
        v_before = v.copy()
        q, v, qs, vs, info = step(sim, q, v, tau, contacts, s)
        if info.impulses:
            break
    assert info.impulses, "no touchdown within 80 ms"
    for leg, P in info.impulses.items():
        assert P[2] > 0.0
        assert np.hypot(P[0], P[1]) <= s.mu * P[2] + 1e-12
        vf = evaluate(sim, qs, vs).v_foot[leg]
        assert np.abs(vf).max() < 1e-9
    E_before = pin.computeKineticEnergy(m, d, qs, v_before)
    assert pin.computeKineticEnergy(m, d, qs, vs) < E_before
    assert info.closure_residual < 1e-10


def test_cli_hook_writes_sim_arrays_next_to_the_plan(tmp_path, balanced, sim):
    from aslb_coop.cli.walk_simulate import add_simulate_arguments, simulate_walk

    q, tau, _ = balanced
    Kn = 5
    plan = dict(format=np.array("aslb-walk/1"), t=np.arange(Kn) * 0.05,
                q_tree=np.tile(q, (Kn, 1)), q_active=np.tile(q[sim.act_q], (Kn, 1)),
                torques=np.tile(tau[sim.act_v], (Kn, 1)), body_velocity=np.zeros((Kn, 3)),
                contact_leg=np.full(Kn, 2))
    path = tmp_path / "walk.npz"
    np.savez(path, **plan)
    p = argparse.ArgumentParser()
    add_simulate_arguments(p)
    out = simulate_walk(p.parse_args(["--simulate"]), path)
    for key in ("simulated_mean_body_velocity", "velocity_error_rms", "max_foot_slip_m", "fell",
                "min_normal_force_n"):
        assert key in out
    assert out["fell"] is False and len(out["simulated_mean_body_velocity"]) == 3
    json.dumps(out, allow_nan=False)     # valid JSON: no NaN leaks into the summary
    with np.load(path) as z:
        assert str(z["format"]) == "aslb-walk/1"
        assert np.array_equal(z["q_tree"], plan["q_tree"])
        assert z["sim_q"].shape[1] == q.shape[0] and z["sim_t"].shape[0] == z["sim_q"].shape[0]
        assert z["sim_contact_force"].shape == (z["sim_t"].shape[0], 3)
        # a standing plan with its static torques: the base stays put over 0.2 s
        assert np.abs(z["sim_base_pose"][-1, :3] - q[:3]).max() < 1e-6


def test_base_assist_is_idle_on_a_consistent_plan_and_holds_an_inconsistent_one(sim, balanced):
    q, tau, _ = balanced
    Kn = 5
    plan = dict(t=np.arange(Kn) * 0.05, q_tree=np.tile(q, (Kn, 1)),
                q_active=np.tile(q[sim.act_q], (Kn, 1)), torques=np.tile(tau[sim.act_v], (Kn, 1)),
                body_velocity=np.zeros((Kn, 3)), contact_leg=np.full(Kn, 2))
    ok = rollout(plan, "ff+pd", config=RolloutConfig(assist="pose"))
    assert ok.assist_force_max_n < 1e-6 and ok.assist_moment_max_nm < 1e-6
    limp = dict(plan, torques=np.zeros((Kn, 6)))
    held = rollout(limp, "ff", config=RolloutConfig(assist="pose"))
    assert not held.fell and held.velocity_error_rms < 1e-9
    weight = sum(Y.mass for Y in sim.model.inertias) * 9.81
    assert 0.05 * weight < held.assist_force_max_n < 2.0 * weight   # it carries the limp robot


def test_closed_loop_first_step_equals_open_loop_replay():
    """Replanning from the simulated state starts from the same state as the open-loop plan:
    over the first step both simulations are the same trajectory."""
    from aslb_coop.simulate.online import online_rollout
    from aslb_coop.walking.config import WalkConfig
    from aslb_coop.walking.walk import walk

    wc = WalkConfig()
    plan = walk(wc, steps=1)
    T = float(plan.t[-1])
    cfg = RolloutConfig(duration=T)
    offline = rollout(plan, "ff+pd", config=cfg)
    online, _ = online_rollout(wc, steps=1, control="ff+pd", config=RolloutConfig())
    n = min(offline.arrays["sim_q"].shape[0], online.arrays["sim_q"].shape[0])
    assert n >= int(T / 0.01) - 1
    assert np.abs(offline.arrays["sim_q"][:n] - online.arrays["sim_q"][:n]).max() < 1e-9


def test_bad_plans_are_refused_with_a_clear_message(tmp_path):
    from aslb_coop.simulate.plan import load_plan

    with pytest.raises(InputError, match="not found"):
        load_plan(tmp_path / "missing.npz")
    one = dict(t=np.zeros(1), q_tree=np.zeros((1, 17)), q_active=np.zeros((1, 6)),
               torques=np.zeros((1, 6)), body_velocity=np.zeros((1, 3)), contact_leg=np.ones(1))
    with pytest.raises(InputError, match="nothing to simulate"):
        load_plan(one)
    nan = {k: np.repeat(v, 3, axis=0) for k, v in one.items()}
    nan["t"] = np.arange(3) * 0.05
    nan["torques"][1, 2] = np.nan
    with pytest.raises(InputError, match="NaN"):
        load_plan(nan)
    with pytest.raises(InputError, match="lacks"):
        load_plan({"t": np.arange(3.0)})
