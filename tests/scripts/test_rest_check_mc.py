"""scripts/rest_check_mc.py: its verdicts are the governor's own rest check."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import load_script
from uav_ugv.landing.final_approach import LandingConfig
from uav_ugv.landing.resting import OnPad
from uav_ugv.vehicles.params import QuadParams

mc = load_script("rest_check_mc")


@pytest.mark.parametrize(("offset", "seed"), [(0.004, 0), (0.019, 1), (0.035, 2)])
def test_the_monte_carlo_verdict_is_the_one_the_quad_on_the_pad_gives(offset, seed):
    """Step ``OnPad.check`` through the same fixes: same verdict, decided on the same fix."""
    cfg = LandingConfig()
    dt, t0 = mc.DT, 3.0
    n = int(round(cfg.rest_check / dt)) + 1
    rng = np.random.default_rng(seed)
    e = np.array([offset, 0.0]) + 0.0707 * rng.standard_normal((n, 2))
    rows = np.column_stack([t0 + cfg.rest_settle + dt * np.arange(n), e])
    mean, sem = mc.running_mean(e)
    v_mc, k_mc = mc.verdict(mean, sem, cfg, sequential=True)
    pad = OnPad(t0, 9.0, np.zeros(2), QuadParams.from_urdf(), cfg)
    for k in range(1, n + 1):
        if pad.check(float(rows[k - 1, 0]), rows[:k]) is not None:
            break
    assert (pad.verdict, pad.estimate.n) == (v_mc, k_mc)


def test_three_std_keep_fewer_landings_outside_the_tolerance_for_a_longer_check():
    m = {name: mc.evaluate(cfg, seq, 1000, 0.0143, 0.0707, 4.0, 0)
         for name, (cfg, seq) in mc.rules().items()}
    assert m["current"]["kept_outside"] < 0.5 * min(m["k2"]["kept_outside"],
                                                    m["before"]["kept_outside"])
    assert m["current"]["outside_of_kept"] < 0.5 * m["k2"]["outside_of_kept"]
    assert m["current"]["verdict_s"] > m["k2"]["verdict_s"]  # the price: more fixes
