"""Lateral push recovery of the closed-loop walk in the Pinocchio engine: an 8 N push for
0.1 s at mid-stance (2.18 s), towards the swinging leg. The swing foot must reach the foothold
the H-LIP law retargets while the push acts, and the walk must go on."""

from __future__ import annotations

import numpy as np
import pytest

from aslb_coop.control import ClosedLoopConfig, GaitConfig, parse_push, walk_closed_loop
from aslb_coop.engines import make_engine

PUSH = "0,8,0@2.18+0.1"


def _walk(gait: GaitConfig, steps: int = 8):
    cfg = ClosedLoopConfig(steps=steps, gait=gait, pushes=(parse_push(PUSH),))
    return walk_closed_loop(cfg, make_engine("pinocchio", mu=0.7))


def _landing_error(res, t_after: float) -> float:
    """Horizontal distance [m] between the first foot landing after t_after [s] and the
    foothold it was swinging to (the planner's foothold on the tick before touchdown)."""
    a = res.arrays
    t, ph = a["t"], a["phase"]
    idx = np.where((ph[:-1] == 2) & (ph[1:] == 1))[0] + 1
    i = int(idx[np.searchsorted(t[idx], t_after)])
    fh = a["foothold"][i - 1, :2]
    feet = a["feet"][i + 5, :, :2]            # both feet just after the touchdown
    return float(np.min(np.linalg.norm(feet - fh, axis=1)))


@pytest.mark.slow
def test_lateral_push_recovered_with_foothold_rate():
    res = _walk(GaitConfig())
    assert not res.fell, res.fall_reason
    assert res.steps_completed == 8
    assert res.max_foot_slip_m < 2e-3
    # the foot lands where the retargeted foothold is (without the rate it lags by ~2 cm)
    assert _landing_error(res, 2.18) < 3e-3


@pytest.mark.slow
def test_without_foothold_rate_the_swing_lags_the_foothold():
    res = _walk(GaitConfig(foothold_rate_tau=-1.0))
    assert _landing_error(res, 2.18) > 1e-2
