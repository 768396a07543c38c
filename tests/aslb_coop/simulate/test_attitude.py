"""Body-attitude servo ``ff+pd+att`` (aslb_coop.simulate.attitude): real properties on the sim."""

from __future__ import annotations

import copy
import json

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.errors import InputError
from aslb_coop.robots.aslb import kinematics as K
from aslb_coop.simulate import RolloutConfig, SimSettings
from aslb_coop.simulate.assist import BaseAssist
from aslb_coop.simulate.attitude import AttitudeController, AttitudeGains, leg_joint_indices
from aslb_coop.simulate.contact import FREE
from aslb_coop.simulate.control import PlanController, PlanReference
from aslb_coop.simulate.integrator import initial_contacts, step
from aslb_coop.simulate.rollout import Runner
from tests.conftest import assert_one_line_error


def _static_plan(sim, q, tau, T=1.0, dt=0.05):
    t = np.arange(0.0, T + 1e-9, dt)
    K_ = t.size
    return (PlanReference(t, np.tile(q[sim.act_q], (K_, 1)), np.tile(tau[sim.act_v], (K_, 1))),
            BaseAssist("none", t, np.tile(q[:7], (K_, 1)), sim.nv))


def _controller(sim, run, ref, helper, att: bool, gains=None):
    base = PlanController(ref, sim.act_q, sim.act_v, sim.nv, "ff+pd")
    if not att:
        return base
    return AttitudeController(base, sim, run.s, run.contacts, helper.reference, run.limit,
                              gains or AttitudeGains(foot_gain=0.0))


def _rot_error_deg(q, q_ref) -> float:
    R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    Rr = pin.Quaternion(q_ref[6], q_ref[3], q_ref[4], q_ref[5]).toRotationMatrix()
    return float(np.degrees(np.linalg.norm(pin.log3(R.T @ Rr))))


def _disturbed_run(sim, balanced, att: bool, T=0.5):
    """Double stance, a body-rate kick of 0.5 rad/s (roll + pitch); returns (run, errors,
    max |commanded torque| before the clamp)."""
    q0, tau, _ = balanced
    ref, helper = _static_plan(sim, q0, tau)
    run = Runner(sim, q0, RolloutConfig(fall_tilt_deg=60.0))
    run.v = np.zeros(sim.nv)
    run.v[3:6] = [0.5, 0.0, 0.5]            # LOCAL F_B: about x (forward) and z (right)
    ctrl = _controller(sim, run, ref, helper, att)
    peak = [0.0]

    def wrapped(t, q, v, _c=ctrl):
        out = _c(t, q, v)
        peak[0] = max(peak[0], float(np.abs(out).max()))
        return out

    class Shim:                               # Runner wants .plan, .pd_gains, __call__
        plan = ctrl.plan
        pd_gains = staticmethod(ctrl.pd_gains)
        __call__ = staticmethod(wrapped)

    errs = []
    for k in range(1, int(T / 0.05) + 1):
        run.advance(Shim(), helper, lambda _k: 2, k * 0.05)
        errs.append(_rot_error_deg(run.q, q0))
        if run.fell:
            break
    return run, np.array(errs), peak[0]


def test_tilt_disturbance_decays_under_the_servo_not_under_plain_pd(sim, balanced):
    """A body-rate kick on the standing robot: under ff+pd the body attitude error keeps
    growing (the robot tips about the foot line, an unstable equilibrium of point feet),
    under ff+pd+att it decays within 0.5 s. (The CoM still tips about the foot line -- that
    hinge is unactuated -- so a standing point-foot robot eventually has to step.)"""
    run_pd, e_pd, _ = _disturbed_run(sim, balanced, att=False)
    run_att, e_att, peak = _disturbed_run(sim, balanced, att=True)
    assert e_pd[-1] > 5.0 * e_pd[1]                       # grows without attitude feedback
    assert np.all(np.diff(e_pd[1:]) > 0)
    assert not run_att.fell
    assert e_att.max() < 3.0                               # the kick alone is ~1.6 deg
    assert e_att[-1] < 0.1 * e_att.max()                   # decays
    assert e_att[-1] < 0.1 * e_pd[-1]
    # the servo's own commands stay inside the actuator limits (the clamp never bites)
    assert peak <= 12.0 + 1e-9 and run_att.saturated == 0


def _single_stance_state(sim, balanced):
    """Right foot sticking, left foot 2 cm up, CoM shifted: a generic single-stance state."""
    q0, tau, _ = balanced
    q = q0.copy()
    i0 = list(sim.feet).index("left") * 3
    th = q[sim.act_q[i0:i0 + 3]]
    foot = K.foot_position(th, "left")
    th_up = K.inverse_kinematics(foot + np.array([0.02, 0.02, 0.0]), "left")
    q = K.tree_configuration(q0[:7], q[sim.act_q[:3]], th_up, sim.model)
    contacts = initial_contacts(sim, q, tol=1e-4)
    assert contacts["right"].mode != FREE and contacts["left"].mode == FREE
    return q, tau, contacts


def test_desired_attitude_acceleration_is_produced_to_first_order(sim, balanced, rng):
    """The correction S^+ (alpha_des - alpha_pred) is realised by the simulator's own step
    (same contact modes): the base tilt accelerations (about body x and z; yaw about the
    vertical body y is left free, a point foot pushes no moment about it) equal alpha_des up
    to the damping of S^+; and S agrees with finite differences of the step's acceleration in
    the stance-leg torques. (Damping of S^+ set to ~0 here: the default 1e-4 leaves a 2e-4
    relative residual.)"""
    q, tau, contacts = _single_stance_state(sim, balanced)
    s = SimSettings()
    ref, helper = _static_plan(sim, q, tau)
    base = PlanController(ref, sim.act_q, sim.act_v, sim.nv, "ff+pd")
    v = np.zeros(sim.nv)
    ctrl = AttitudeController(base, sim, s, contacts, helper.reference, np.full(sim.nv, 1e3),
                              AttitudeGains(foot_gain=0.0, cone_margin=0.0, yaw_weight=0.0,
                                            damping=1e-12))
    # a rotated reference (2 deg about a random horizontal body axis) asks for a moment
    axis = rng.normal(size=3)
    axis[1] = 0.0
    axis *= np.radians(2.0) / np.linalg.norm(axis)
    Mr = pin.XYZQUATToSE3(q[:7]) * pin.SE3(pin.exp3(axis), np.zeros(3))
    ctrl.reference = lambda _t: (Mr, np.zeros(6))
    tau0 = base(0.0, q, v)
    tau_cmd = tau0 + ctrl.correction(0.0, q, v, tau0)
    assert ctrl.last["scale"] == 1.0
    *_, info = step(sim, q, v, tau_cmd, copy.deepcopy(contacts), s, base.pd_gains())
    want = ctrl.desired_alpha(0.0, q, v)
    assert np.linalg.norm(want) > 1.0
    tilt = [0, 2]
    np.testing.assert_allclose(info.accel[3:6][tilt], want[tilt],
                               atol=1e-7 * np.linalg.norm(ctrl.last["d_acc"]))
    # S by finite differences of the step
    idx = leg_joint_indices(sim, "right")
    _, S_full, *_ = ctrl.predict(q, v, tau0)
    *_, i0 = step(sim, q, v, tau0, copy.deepcopy(contacts), s, base.pd_gains())
    for j in idx:
        e = np.zeros(sim.nv)
        e[j] = 1e-3
        *_, i1 = step(sim, q, v, tau0 + e, copy.deepcopy(contacts), s, base.pd_gains())
        fd = (i1.accel - i0.accel) / 1e-3
        np.testing.assert_allclose(fd, S_full[:, j], atol=1e-6 * np.abs(S_full[:, j]).max())


def test_gains_are_checked():
    with pytest.raises(InputError):
        AttitudeGains(kp=-1.0)
    with pytest.raises(InputError):
        AttitudeGains(kd=float("nan"))
    with pytest.raises(InputError):
        AttitudeGains(cone_margin=1.0)


def test_cli_control_mode(aslb_cli, tmp_path):
    """``walk --simulate --control ff+pd+att`` reports the mode; bad gains: one-line error."""
    res = aslb_cli("walk", "--steps", "2", "--simulate", "--control", "ff+pd+att", "--json",
                   "--no-plots", "--out", str(tmp_path / "w"))
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["simulation"]["control"] == "ff+pd+att"
    assert np.isfinite(out["velocity_error_rms"])
    assert (tmp_path / "w" / "walk.npz").is_file()
    bad = aslb_cli("walk", "--steps", "1", "--simulate", "--control", "ff+pd+att",
                   "--att-kp", "-1", "--no-plots", "--out", str(tmp_path / "b"))
    assert_one_line_error(bad, 2)
