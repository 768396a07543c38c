"""Final approach (margin, touchdown permission, go-around) and the governor's input guard."""

from __future__ import annotations

import numpy as np
import pytest

from uav_ugv.control import lmpc, nmpc, rti
from uav_ugv.control.governor import Governor, GovernorConfig
from uav_ugv.landing.final_approach import FinalApproach, LandingAux, LandingConfig
from uav_ugv.vehicles.params import QuadParams, RoverParams

CFG = LandingConfig()
DT = 0.02


def _run(fa, n, h, e, v=0.0, sigma=0.0, t0=0.0):
    out = None
    for k in range(n):
        out = fa.update(t0 + k * DT, h, e, v, sigma)
    return out


def test_margin_grows_with_the_estimate_covariance():
    fa = FinalApproach()
    assert fa.margin(0.0) == CFG.margin0
    assert fa.margin(0.02) == pytest.approx(CFG.margin0 + CFG.k_sigma * 0.02)
    target, floor = fa.update(0.0, 1.0, 0.5, 0.0, 0.02)
    assert floor == pytest.approx(fa.margin(0.02)) and target == pytest.approx(
        floor + CFG.hover_offset)


def test_go_around_outside_the_cone_close_to_the_pad():
    fa = FinalApproach()
    h = 0.1
    e_out = (h + CFG.b) / CFG.kappa + CFG.e_ga + 0.01  # outside the widened cone
    n_ga = int(round(CFG.t_ga / DT))
    _run(fa, n_ga - 2, h, e_out)  # not yet: must persist t_ga
    assert fa.phase == "descend" and fa.go_arounds == 0
    target, _ = _run(fa, 4, h, e_out, t0=(n_ga - 2) * DT)
    assert fa.phase == "go-around" and fa.go_arounds == 1 and target == CFG.h_safe
    # climbing: the target stays up until 0.8 h_safe, then the approach is retried
    assert _run(fa, 10, 0.3, 0.0, t0=1.0)[0] == CFG.h_safe and fa.phase == "go-around"
    fa.update(2.0, 0.8 * CFG.h_safe + 0.01, 0.0, 0.0, 0.0)
    assert fa.phase == "descend" and fa.go_arounds == 1


def test_no_go_around_inside_the_cone_or_high_up():
    fa = FinalApproach()
    _run(fa, 200, 0.1, 0.5 * (0.1 + CFG.b) / CFG.kappa)  # inside the cone, 4 s
    _run(fa, 200, CFG.h_close + 0.05, 5.0, t0=4.0)  # far off, but high
    assert fa.go_arounds == 0


def test_go_around_after_waiting_at_the_floor_unaligned():
    fa = FinalApproach()
    floor = fa.margin(0.0)
    e = 2 * CFG.touch_tol  # inside the cone, not aligned enough to touch
    n = int(round(CFG.t_wait / DT))
    _run(fa, n - 1, floor + 0.01, e)
    assert fa.phase == "descend"
    _run(fa, 3, floor + 0.01, e, t0=(n - 1) * DT)
    assert fa.phase == "go-around" and fa.go_arounds == 1


def test_touchdown_permission_when_aligned_and_slow():
    fa = FinalApproach()
    floor = fa.margin(0.0)
    assert fa.update(0.0, floor + 0.02, CFG.touch_tol / 2, 2 * CFG.touch_speed, 0.0)[0] > 0
    n = int(round(CFG.touch_hold / DT))  # aligned and slow: the touchdown after touch_hold
    _run(fa, n, floor + 0.02, CFG.touch_tol / 2, CFG.touch_speed / 2, t0=DT)
    assert fa.phase == "descend"
    target, fl = fa.update((n + 1) * DT, floor + 0.02, CFG.touch_tol / 2, CFG.touch_speed / 2, 0.0)
    assert fa.phase == "touch" and target == fl == -CFG.touch_depth


@pytest.mark.parametrize("noisy", [False, True])
def test_hold_waived_with_noisy_fixes(noisy):
    """An offset jittering between 0.5 and 1.5 touch_tol: no 0.3 s stretch of samples stays
    inside the tolerance, so with precise fixes the quad goes around after t_wait; with fixes
    noisier than hold_fix_max the first sample inside starts the touchdown."""
    fa = FinalApproach()
    sig = 2 * CFG.hold_fix_max if noisy else CFG.hold_fix_max
    h = fa.margin(0.0) + 0.02
    for k in range(int(round(CFG.t_wait / DT)) + 5):
        e = CFG.touch_tol * (1.5 if k % 2 == 0 else 0.5)
        fa.update(k * DT, h, e, 0.0, 0.0, 0.0, sig)
        if fa.phase != "descend":
            break
    if noisy:
        assert fa.phase == "touch" and k == 1
    else:
        assert fa.phase == "go-around" and fa.go_arounds == 1


def test_retries_are_bounded():
    fa = FinalApproach(LandingConfig(max_go_arounds=2, t_ga=0.04))
    t = 0.0
    for _ in range(5):
        t = t + 1.0
        _run(fa, 5, 0.05, 2.0, t0=t)
        fa.update(t + 0.5, CFG.h_safe, 0.0, 0.0, 0.0)
    assert fa.go_arounds == 3 and fa.phase == "go-around"  # holds h_safe after 2 retries


# ------------------------------------------------------------------ governor input guard
@pytest.fixture(scope="module")
def gov_parts():
    return QuadParams.from_urdf(), RoverParams.from_urdf()


def _no_solver(*_a, **_k):
    raise AssertionError("a solver was called with a non-finite input")


def _inputs():
    x_q = np.zeros(12)
    x_q[:3] = [0.3, 0.2, -1.0]
    return x_q, np.array([9.81, 0, 0, 0]), np.array([0.0, 0.0, 0.0, 0.5, 0.1])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("where", ["x_q", "u_prev", "x_r", "t", "d_hat", "pad_offset",
                                   "pad_rate", "sigma", "sigma_fix", "rel_fixes"])
def test_nonfinite_input_falls_back_without_any_solver_call(monkeypatch, gov_parts, bad,
                                                            where):
    qp, rp = gov_parts
    gov = Governor(qp, rp)
    monkeypatch.setattr(lmpc.Lmpc, "solve", _no_solver)
    monkeypatch.setattr(nmpc.Nmpc, "solve", _no_solver)
    monkeypatch.setattr(rti.RtiNmpc, "solve", _no_solver)
    x_q, u_prev, x_r = _inputs()
    t = 0.0
    aux = {"d_hat": np.zeros(3), "pad_offset": np.array([0.0, 0.0, -0.1]),
           "pad_rate": np.zeros(3), "sigma": 0.0}
    if where == "x_q":
        x_q[4] = bad
    elif where == "u_prev":
        u_prev[0] = bad
    elif where == "x_r":
        x_r[2] = bad
    elif where == "t":
        t = bad
    elif where in ("sigma", "sigma_fix"):
        aux[where] = bad
    elif where == "rel_fixes":
        aux[where] = np.array([[0.0, 0.01, 0.0], [0.02, bad, 0.0]])
    else:
        aux[where] = np.array([0.0, bad, 0.0])
    u, info = gov.step(t, x_q, u_prev, x_r, LandingAux(**aux))
    assert np.all(np.isfinite(u))
    assert np.all(u >= qp.u_min()) and np.all(u <= qp.u_max())
    assert info.fallback == "nonfinite-input" and gov.failures["nonfinite_input"] == 1


def test_fallback_uses_the_last_finite_state_and_recovers(gov_parts):
    qp, rp = gov_parts
    gov = Governor(qp, rp)
    x_q, u_prev, x_r = _inputs()
    x_q[3] = 1.0  # moving: the brake acts on the last finite state
    u0, info0 = gov.step(0.0, x_q, u_prev, x_r)
    assert info0.fallback == ""
    bad = x_q.copy()
    bad[:] = np.nan
    u1, info1 = gov.step(0.02, bad, u0, x_r)
    assert info1.fallback == "nonfinite-input" and np.all(np.isfinite(u1))
    assert u1[2] != 0.0  # pitch torque braking the forward speed of the last good state
    u2, info2 = gov.step(0.04, x_q, u1, x_r)
    assert info2.fallback == "" and np.all(np.isfinite(u2))


def test_touchdown_ramps_the_thrust_to_idle(monkeypatch, gov_parts):
    """The thrust ramps to idle while the touchdown tilt is held (friction then carries the
    wind the tilted thrust held: no slide while W <= mu m g), or levelled with hold_tilt 0."""
    qp, rp = gov_parts
    gov = Governor(qp, rp)
    monkeypatch.setattr(lmpc.Lmpc, "solve", _no_solver)
    x_q, u_prev, x_r = _inputs()
    x_q[6:8] = [0.2, -0.1]  # tilted at touchdown
    ramp = gov.cfg.idle_ramp_s
    u, info = gov.step(0.0, x_q, u_prev, x_r, LandingAux(contact=True))
    assert info.fallback == "idle" and u[0] == pytest.approx(u_prev[0])
    assert u[1] == pytest.approx(0.0, abs=1e-12) and u[2] == pytest.approx(0.0, abs=1e-12)
    x_lev = x_q.copy()
    x_lev[6:8] = [0.1, -0.05]  # the contact levels it: torques back toward the held tilt
    u, _ = gov.step(ramp / 2, x_lev, u, x_r)  # latched, no contact flag needed
    assert u[0] == pytest.approx(0.5 * (u_prev[0] + gov.cfg.idle_thrust))
    assert u[1] > 0 and u[2] < 0
    u, info = gov.step(ramp + 0.02, x_q, u, x_r)
    assert info.fallback == "idle" and np.array_equal(u, [gov.cfg.idle_thrust, 0, 0, 0])
    level = Governor(qp, rp, GovernorConfig(hold_tilt=0.0))
    u, _ = level.step(0.0, x_q, u_prev, x_r, LandingAux(contact=True))
    assert u[1] < 0 and u[2] > 0  # torques against the roll and the pitch


def test_touch_descent_paused_while_drifting_off():
    """Granted at |e| <= touch_tol; drifting beyond touch_abort while still high holds the
    height until the offset is back within touch_tol; low feet go on; paused for t_wait, it
    goes around."""
    cfg = LandingConfig(touch_hold=0.0)  # granted on the first sample that meets the conditions
    fa = FinalApproach(cfg)
    floor = fa.margin(0.0)
    h = floor + 0.02
    assert fa.update(0.0, h, 0.5 * cfg.touch_tol, 0.0, 0.0)[0] == -cfg.touch_depth
    assert fa.phase == "touch"
    target, _ = fa.update(0.02, h, cfg.touch_abort + 0.002, 0.0, 0.0)
    assert fa.phase == "touch" and fa.paused and target == pytest.approx(h)
    mid = 0.5 * (cfg.touch_tol + cfg.touch_abort)  # hysteresis: still paused
    assert fa.update(0.04, h, mid, 0.0, 0.0)[0] == pytest.approx(h)
    assert fa.update(0.06, h, 0.5 * cfg.touch_tol, 0.0, 0.0)[0] == -cfg.touch_depth
    target, _ = fa.update(0.08, 0.5 * cfg.touch_abort_h, cfg.touch_abort + 0.002, 0.0, 0.0)
    assert target == -cfg.touch_depth and fa.go_arounds == 0
    off = cfg.touch_abort + 0.002  # paused for t_wait: a go-around
    fa.update(1.0, h, off, 0.0, 0.0)
    fa.update(1.0 + 0.5 * cfg.t_wait, h, off, 0.0, 0.0)
    assert fa.phase == "touch" and fa.paused
    assert fa.update(1.0 + cfg.t_wait, h, off, 0.0, 0.0)[0] == cfg.h_safe
    assert fa.phase == "go-around" and fa.go_arounds == 1


def test_no_touchdown_without_confidence_in_the_horizontal_estimate():
    cfg = LandingConfig(k_sigma_xy=1.0, touch_hold=0.0)
    fa = FinalApproach(cfg)
    floor = fa.margin(0.0)
    e = cfg.touch_tol / 2
    sig_bad = (cfg.dock_tol - e) / cfg.k_sigma_xy + 0.001
    fa.update(0.0, floor + 0.02, e, 0.0, 0.0, sig_bad)
    assert fa.phase == "descend"
    fa.update(0.02, floor + 0.02, e, 0.0, 0.0, sig_bad - 0.002)
    assert fa.phase == "touch"


def test_altitude_guard_beside_the_rover(gov_parts):
    from uav_ugv.control.fallback import hover_brake

    qp, rp = gov_parts
    gov = Governor(qp, rp)
    x_q = np.zeros(12)
    x_q[:3] = [5.0, 0.0, -rp.dock_height - 0.15]  # 15 cm above the pad's height, 5 m away
    x_q[5] = 0.5  # sinking
    x_r = np.array([0.0, 0.0, 0.0, 0.5, 0.0])
    u, info = gov.step(0.0, x_q, np.array([9.81, 0, 0, 0]), x_r)
    assert info.fallback == "altitude-guard" and gov.guard_steps == 1
    assert np.allclose(u, hover_brake(x_q, qp)) and u[0] > qp.hover_thrust  # climbs
    x_q[5] = -0.5  # climbing already: the controllers fly
    _, info = gov.step(0.02, x_q, u, x_r)
    assert info.fallback != "altitude-guard"


def test_touchdown_waits_for_the_conditions_to_hold():
    """With ``touch_hold`` the touchdown conditions must hold that long: one noisy sample of
    the offset inside ``touch_tol`` does not start the descent, a steady one does."""
    from dataclasses import replace

    fa = FinalApproach(replace(CFG, touch_hold=0.1))
    h = fa.margin(0.0) + 0.02
    e_in, e_out = CFG.touch_tol / 2, CFG.touch_tol * 1.5
    for k in range(20):  # inside and outside in turn: never 0.1 s in a row
        fa.update(k * DT, h, e_out if k % 2 else e_in, 0.0, 0.0)
    assert fa.phase == "descend"
    _run(fa, 5, h, e_in, t0=20 * DT)  # 0.08 s inside: not yet
    assert fa.phase == "descend"
    _run(fa, 2, h, e_in, t0=25 * DT)  # 0.1 s inside
    assert fa.phase == "touch"


def test_lift_off_hops_to_the_hover_height_then_lands_again():
    """After a landing off the centre: up to the hover height for at least relaunch_hover s
    (counted as a go-around and a relaunch), then the usual descent and touchdown."""
    cfg = LandingConfig(touch_hold=0.0)
    fa = FinalApproach(cfg)
    floor = fa.margin(0.0)
    fa.relaunch()
    assert fa.phase == "lift-off" and fa.go_arounds == fa.relaunches == 1
    target, _ = fa.update(0.0, 0.0, 0.0, 0.0, 0.0)  # on the pad, aligned: no touchdown yet
    assert fa.phase == "lift-off" and target == pytest.approx(floor + cfg.hover_offset)
    h_up = floor + cfg.hover_offset
    _run(fa, int(round(cfg.relaunch_hover / DT)) - 1, h_up, 0.0, t0=DT)
    assert fa.phase == "lift-off"  # high enough, but not long enough
    fa.update(cfg.relaunch_hover + DT, h_up, 0.0, 0.0, 0.0)
    assert fa.phase == "touch" and fa.go_arounds == 1
