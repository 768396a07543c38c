"""The stay on the platform: the rest check against known offsets, and the governor's lift-off."""

from __future__ import annotations

import numpy as np
import pytest

from uav_ugv import lmpc
from uav_ugv.governor import Governor
from uav_ugv.landing import LandingAux, LandingConfig
from uav_ugv.params import QuadParams, RoverParams
from uav_ugv.resting import OnPad, keeps_landing, rest_estimate

CFG = LandingConfig()
DT = 0.02
QP = QuadParams.from_urdf()


def _rows(offset, sigma, n, t0=0.0, seed=0):
    rng = np.random.default_rng(seed)
    t = t0 + DT * np.arange(n)
    e = np.asarray(offset, float) + sigma * rng.standard_normal((n, 2))
    return np.column_stack([t, e])


def test_rest_estimate_is_the_mean_with_the_std_of_the_mean():
    rows = _rows([0.01, -0.02], 0.07, 400)
    est = rest_estimate(rows, 1.0, 5.0)  # stamps 1.0 .. 5.0 s: 201 fixes
    sel = rows[(rows[:, 0] >= 1.0 - 1e-9) & (rows[:, 0] <= 5.0 + 1e-9), 1:]
    assert est.n == 201 and np.allclose(est.mean, sel.mean(axis=0))
    assert est.sem == pytest.approx(max(sel.std(axis=0, ddof=1)) / np.sqrt(201))
    assert est.sem == pytest.approx(0.07 / np.sqrt(201), rel=0.15)
    assert np.all(np.abs(est.mean - [0.01, -0.02]) < 4 * est.sem)


@pytest.mark.parametrize(("offset", "sigma", "keep"), [
    ([0.005, 0.0], 0.07, True),  # near the centre, 5 cm fixes on both agents
    ([0.03, 0.0], 0.07, False),  # 3 cm off
    ([0.0, -0.0195], 0.0, True),  # exact fixes: the tolerance itself
    ([0.0, -0.0205], 0.0, False),
    ([0.017, 0.0], 0.07, False),  # inside, but not confidently (|m| + s > dock_tol)
])
def test_keeps_only_a_landing_confidently_inside_the_tolerance(offset, sigma, keep):
    est = rest_estimate(_rows(offset, sigma, 100), 0.0, 2.0)
    assert keeps_landing(est, CFG) is keep


def test_too_few_fixes_keep_the_landing():
    est = rest_estimate(_rows([0.05, 0.0], 0.0, CFG.rest_min_fixes - 1), 0.0, 10.0)
    assert est.n == CFG.rest_min_fixes - 1 and keeps_landing(est, CFG)


def test_verdict_after_the_window_from_the_fixes_inside_it():
    pad = OnPad(10.0, 9.0, np.zeros(2), QP, CFG)
    # off the centre inside the window; centred before it (touchdown slide) is ignored
    rows = np.vstack([_rows([0.0, 0.0], 0.0, 25, t0=10.0), _rows([0.04, 0.0], 0.01, 100, 10.5)])
    t_end = 10.0 + CFG.rest_settle + CFG.rest_check
    assert pad.check(t_end - DT, rows) is None
    assert pad.check(t_end, rows) == "lift-off"
    assert pad.summary()["offset_m"] == pytest.approx(0.04, abs=0.005)
    assert pad.check(t_end + 1.0, rows[:0]) == "lift-off"  # fixed once given
    assert OnPad(0.0, 9.0, np.zeros(2), QP, CFG).check(5.0, None) == "keep"  # no fixes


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
    t_end = CFG.rest_settle + CFG.rest_check
    k = 0
    while k * DT < t_end - 1e-9:
        u, info = gov.step(k * DT, x_q, u, x_r, LandingAux(contact=True, rel_fixes=rows))
        assert info.fallback == "idle" and gov.landed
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
