"""The stay on the platform: the rest check against known offsets, and the governor's lift-off."""

from __future__ import annotations

import numpy as np
import pytest

from uav_ugv.control import lmpc
from uav_ugv.control.governor import Governor
from uav_ugv.landing.final_approach import LandingAux, LandingConfig
from uav_ugv.landing.resting import OnPad, rest_estimate, rest_verdict
from uav_ugv.vehicles.params import QuadParams, RoverParams

CFG = LandingConfig()
DT = 0.02
QP = QuadParams.from_urdf()


def _rows(offset, sigma, n, t0=0.0, seed=0):
    rng = np.random.default_rng(seed)
    t = t0 + DT * np.arange(n)
    e = np.asarray(offset, float) + sigma * rng.standard_normal((n, 2))
    return np.column_stack([t, e])


def _even_rows(offset, sigma, n, t0=0.0):
    """Fixes of std ~sigma whose running mean stays at ``offset`` (+-1 patterns): the verdict
    of every look is known beforehand."""
    k = np.arange(n)
    e = np.asarray(offset, float) + sigma * np.column_stack([(-1.0) ** k, (-1.0) ** (k // 2)])
    return np.column_stack([t0 + DT * k, e])


def test_rest_estimate_is_the_mean_with_the_std_of_the_mean():
    rows = _rows([0.01, -0.02], 0.07, 400)
    est = rest_estimate(rows, 1.0, 5.0)  # stamps 1.0 .. 5.0 s: 201 fixes
    sel = rows[(rows[:, 0] >= 1.0 - 1e-9) & (rows[:, 0] <= 5.0 + 1e-9), 1:]
    assert est.n == 201 and np.allclose(est.mean, sel.mean(axis=0))
    assert est.sem == pytest.approx(max(sel.std(axis=0, ddof=1)) / np.sqrt(201))
    assert est.sem == pytest.approx(0.07 / np.sqrt(201), rel=0.15)
    assert np.all(np.abs(est.mean - [0.01, -0.02]) < 4 * est.sem)


@pytest.mark.parametrize(("offset", "sigma", "final", "verdict"), [
    ([0.005, 0.0], 0.07, False, "keep"),  # near the centre, 5 cm fixes on both agents
    ([0.04, 0.0], 0.07, False, "lift-off"),  # 4 cm off: confidently outside
    ([0.0, -0.0195], 0.0, False, "keep"),  # exact fixes: the tolerance itself
    ([0.0, -0.0205], 0.0, False, "lift-off"),
    ([0.017, 0.0], 0.07, False, None),  # close to the edge: wait for more fixes ...
    ([0.017, 0.0], 0.07, True, "lift-off"),  # ... and at the end keep only if confident
    ([0.022, 0.0], 0.07, False, None),  # outside, but not confidently: wait
])
def test_keeps_or_lifts_off_only_when_confident(offset, sigma, final, verdict):
    est = rest_estimate(_even_rows(offset, sigma, 300), 0.0, 6.0)  # sem 4 mm at 7 cm fixes
    assert rest_verdict(est, CFG, final) == verdict


def test_too_few_fixes_wait_then_keep_the_landing():
    est = rest_estimate(_rows([0.05, 0.0], 0.0, CFG.rest_min_fixes - 1), 0.0, 10.0)
    assert est.n == CFG.rest_min_fixes - 1
    assert rest_verdict(est, CFG, False) is None and rest_verdict(est, CFG, True) == "keep"


def test_sequential_check_decides_clear_cases_at_once_and_waits_on_close_ones():
    t0, t_from = 10.0, 10.0 + CFG.rest_settle
    t_first = t_from + DT * (CFG.rest_min_fixes - 1)  # the first look: rest_min_fixes fixes
    t_end = t_from + CFG.rest_check
    n = int(round(CFG.rest_check / DT)) + 1  # fixes stamped t_from .. t_end
    # 4 cm off; centred before the window (touchdown slide) is ignored
    rows = np.vstack([_rows([0.0, 0.0], 0.0, 25, t0=t0), _rows([0.04, 0.0], 0.01, n, t_from)])
    pad = OnPad(t0, 9.0, np.zeros(2), QP, CFG)
    assert pad.check(t_first - DT, rows) is None
    assert pad.check(t_first, rows) == "lift-off"
    assert pad.summary()["offset_m"] == pytest.approx(0.04, abs=0.005)
    assert pad.summary()["fixes"] == CFG.rest_min_fixes
    assert pad.check(t_end, rows[:0]) == "lift-off"  # fixed once given
    # 1.9 cm off with 5 cm fixes: undecided until the window ends, then not kept
    close = _even_rows([0.019, 0.0], 0.07, n, t_from)
    pad = OnPad(t0, 9.0, np.zeros(2), QP, CFG)
    verdicts = [pad.check(t, close) for t in t_from + DT * np.arange(n - 1)]
    assert set(verdicts) == {None} and pad.check(t_end, close) == "lift-off"
    assert pad.summary()["fixes"] == n
    assert OnPad(0.0, 9.0, np.zeros(2), QP, CFG).check(CFG.rest_settle, None) == "keep"  # none


def test_governor_lifts_off_after_a_landing_off_the_centre(monkeypatch):
    """Idle on the pad until the verdict; lift-off (counted as a go-around): thrust up until
    the gear leaves, then the LMPC flies the hop; the next contact after leaving is a new
    touchdown."""
    qp, rp = QP, RoverParams.from_urdf()
    gov = Governor(qp, rp)
    calls = []
    real = lmpc.Lmpc.solve

    def spy(self, *a, **k):
        calls.append(k.get("cone"))
        return real(self, *a, **k)

    monkeypatch.setattr(lmpc.Lmpc, "solve", spy)
    x_q = np.zeros(12)
    x_q[2] = -rp.dock_height - 0.07
    x_r = np.zeros(5)
    u = np.array([qp.hover_thrust, 0.0, 0.0, 0.0])
    rows = _rows([0.035, 0.0], 0.01, 150)
    t_first = CFG.rest_settle + DT * (CFG.rest_min_fixes - 1)  # 3.5 cm off: decided at once
    k = 0
    while k * DT < t_first - 1e-9:
        u, info = gov.step(k * DT, x_q, u, x_r, LandingAux(contact=True, rel_fixes=rows))
        assert info.fallback == "idle" and gov.landed and not gov.kept
        k += 1
    assert not calls and u[0] == gov.cfg.idle_thrust
    u, info = gov.step(k * DT, x_q, u, x_r, LandingAux(contact=True, rel_fixes=rows))
    assert not gov.landed and gov.approach.relaunches == 1 and gov.approach.go_arounds == 1
    # the gear still touches: thrust up at the touchdown tilt, no MPC (linearised at idle)
    assert info.fallback == "lift-off" and not calls
    assert u[0] == pytest.approx(CFG.lift_factor * qp.hover_thrust)
    u, info = gov.step((k + 1) * DT, x_q, u, x_r, LandingAux(contact=True))
    assert not gov.landed and not calls
    x_q[2] -= 0.03  # the gear left the plate: the LMPC flies the hop
    u, info = gov.step((k + 2) * DT, x_q, u, x_r, LandingAux(contact=False))
    assert info.fallback == "lift-off" and calls == [True] and not gov.landed
    gov.step((k + 3) * DT, x_q, u, x_r, LandingAux(contact=True))
    assert gov.landed and len(gov.stays) == 2 and gov.stays[0].verdict == "lift-off"


def test_camera_fixes_judge_at_1cm_from_5_fixes_and_too_few_hop():
    sharp = 0.0003  # [m] the camera's fixes at rest (0.5 px, 5 mrad attitude noise)
    for offset, verdict in ((0.0085, "keep"), (0.0115, "lift-off")):
        est = rest_estimate(_even_rows([offset, 0.0], sharp, CFG.camera_rest_min_fixes),
                            0.0, 1.0)
        assert rest_verdict(est, CFG, False, camera=True) == verdict
        # the same fixes as broadcast ones: too few, and 2 cm
        assert rest_verdict(est, CFG, False) is None
    few = rest_estimate(_rows([0.03, 0.0], sharp, CFG.camera_rest_min_fixes - 1), 0.0, 10.0)
    assert rest_verdict(few, CFG, False, camera=True) is None
    assert rest_verdict(few, CFG, True, camera=True) == "lift-off"  # the marker hardly in view
