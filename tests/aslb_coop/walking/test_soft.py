"""Soft bounds of the step QPs: feasible problems unchanged, infeasible ones still planned."""

from __future__ import annotations

import numpy as np

from aslb_coop.walking.config import WalkConfig
from aslb_coop.walking.contact_qp import plan_contact
from aslb_coop.walking.soft import soften
from aslb_coop.walking.swing_qp import plan_swing


def _x0(cfg: WalkConfig, v: float) -> np.ndarray:
    r2 = np.asarray(cfg.r2_0)
    return np.r_[(r2 - cfg.com)[[0, 2]], -v, 0.0]


def test_soften_structure():
    H, g = np.eye(2), np.array([1.0, -1.0])
    C, lo, hi = np.array([[1.0, 0.0]]), np.array([0.5]), np.array([0.6])
    H2, g2, A2, C2, lo2, hi2 = soften(H, g, None, C, lo, hi, 1e4)
    assert H2.shape == (3, 3) and A2 is None and C2.shape == (3, 3)
    # x = (2, 0), s = 1.4 satisfies the relaxed rows: 2 + 1.4 >= 0.5, 2 - 1.4 <= 0.6, s >= 0
    z = np.array([2.0, 0.0, 1.4])
    assert np.all(C2 @ z >= lo2 - 1e-12) and np.all(C2 @ z <= hi2 + 1e-12)


def test_feasible_contact_plan_unchanged_by_slack():
    cfg = WalkConfig(contact_fix_velocity=True)
    x0 = _x0(cfg, 0.05)
    hard = plan_contact(cfg, x0, 2, np.array([0.1, 0.0]), fix_velocity=True)
    soft = plan_contact(cfg, x0, 2, np.array([0.1, 0.0]), fix_velocity=True,
                        slack_weight=1e8)
    assert not isinstance(hard, tuple) and not isinstance(soft, tuple)
    assert soft.slack < 1e-6
    np.testing.assert_allclose(soft.phases[1], hard.phases[1], atol=1e-4)


def test_infeasible_measured_state_still_planned():
    """A fast measured velocity drives phase 1 out of its box for every horizon: the hard QP
    has no plan, the soft one has one and reports how far the bounds were broken."""
    cfg = WalkConfig(contact_fix_velocity=True)
    x0 = _x0(cfg, 1.5)
    hard = plan_contact(cfg, x0, 2, np.array([0.1, 0.0]), fix_velocity=True)
    assert isinstance(hard, tuple)
    soft = plan_contact(cfg, x0, 2, np.array([0.1, 0.0]), fix_velocity=True,
                        slack_weight=1e6)
    assert not isinstance(soft, tuple)
    excess = 0.0
    for leg, ph in zip(soft.legs, soft.phases, strict=True):
        lo, hi = cfg.contact_bounds(leg)
        excess = max(excess, np.max(lo - ph[:, 0:2]), np.max(ph[:, 0:2] - hi))
    assert excess > 1e-3                      # the bounds are broken ...
    assert abs(soft.slack - excess) < 1e-4    # ... by exactly the reported slack


def test_swing_slack_zero_inside_box_positive_outside():
    cfg = WalkConfig()
    lo, hi = cfg.foot_box(3)
    start = 0.5 * (lo + hi)
    ok = plan_swing(cfg, start, start + np.array([0.05, 0.0, 0.0]), 3, 8, slack_weight=1e8)
    assert ok.slack < 1e-6 and ok.qp.ok
    # a goal far outside the box: the interior samples must leave it
    far = plan_swing(cfg, start, start + np.array([0.6, 0.0, 0.0]), 3, 8, slack_weight=1e6)
    assert far.qp.ok and far.slack > 1e-3
