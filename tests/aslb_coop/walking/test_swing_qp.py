"""Swing-phase QP (eq. 37-41): Bezier maps vs closed form, endpoints, bounds (40)."""

from __future__ import annotations

import numpy as np

from aslb_coop.walking.config import WalkConfig
from aslb_coop.walking.swing_qp import bernstein, bezier_maps, plan_swing


def test_bernstein_partition_and_derivative():
    s = np.linspace(0, 1, 11)
    b, db = bernstein(6, s)
    np.testing.assert_allclose(b.sum(axis=1), 1.0, atol=1e-14)
    h = 1e-6
    bp, _ = bernstein(6, s[1:-1] + h)
    bm, _ = bernstein(6, s[1:-1] - h)
    np.testing.assert_allclose(db[1:-1], (bp - bm) / (2 * h), atol=1e-7)


def test_bezier_maps_endpoints():
    jbc, jbv, _, _ = bezier_maps(6, 8)
    cb = np.arange(6.0)
    np.testing.assert_allclose(jbc[0] @ cb, cb[:3])
    np.testing.assert_allclose(jbc[-1] @ cb, cb[3:])
    assert np.abs(jbv[0]).max() == 0 and np.abs(jbv[-1]).max() == 0


def test_paper_swing_first_step():
    cfg = WalkConfig()
    start = np.asarray(cfg.r3_0)
    goal = np.array([0.06, -0.344, -0.18])
    sw = plan_swing(cfg, start, goal, 3, 8)
    assert sw.qp.ok
    np.testing.assert_allclose(sw.positions[0], start, atol=1e-12)
    np.testing.assert_allclose(sw.positions[-1], goal, atol=1e-12)
    lo, hi = cfg.foot_box(3)
    assert np.all(sw.positions[1:-1] >= lo - 1e-7) and np.all(sw.positions[1:-1] <= hi + 1e-7)
    assert sw.positions[:, 1].max() > start[1] + 0.5 * cfg.swing_height  # the foot lifts
    # velocities are d/dt of the curve through its control points (finite differences in s)
    T, h = 8 * cfg.dt, 1e-6
    s = np.linspace(0, 1, 9)[1:-1]
    bp, _ = bernstein(cfg.bezier_points, s + h)
    bm, _ = bernstein(cfg.bezier_points, s - h)
    fd = (bp - bm) @ sw.control_points / (2 * h * T)
    np.testing.assert_allclose(sw.velocities[1:-1], fd, atol=1e-6)


def test_bounds_bind():
    cfg = WalkConfig(swing_height=0.5)  # a huge clearance the box forbids
    sw = plan_swing(cfg, np.asarray(cfg.r3_0), np.array([0.06, -0.344, -0.18]), 3, 8)
    assert sw.qp.ok
    _, hi = cfg.foot_box(3)
    assert sw.positions[1:-1, 1].max() <= hi[1] + 1e-7
    assert sw.positions[1:-1, 1].max() >= hi[1] - 1e-4
