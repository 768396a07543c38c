"""Kalman filters of the docking estimation: force observer, rover constant-turn EKF, pad KF."""

from __future__ import annotations

import numpy as np
import pytest

from uav_ugv.estimation.kalman import (
    DisturbanceObserver,
    PadKF,
    QuadForceKF,
    RelativeFixes,
    RoverKF,
)
from uav_ugv.vehicles import models
from uav_ugv.vehicles.params import QuadParams
from uav_ugv.world.faults import ROVER_NOISE_SCALE, predict_rover

QP = QuadParams.from_urdf()
DT = 0.02


@pytest.mark.parametrize("sigma,tol", [(0.0, 0.02), (0.01, 0.25)])
def test_force_observer_converges_on_a_constant_force(sigma, tol):
    """A tilted quad under a constant thrust and an unknown constant force F: the extended
    state d converges to F (the plant is integrated with RK4, the filter uses its own model)."""
    rng = np.random.default_rng(3)
    f_true = np.array([2.0, -1.5, 0.7])
    x = np.zeros(12)
    x[6:8] = [0.05, -0.08]
    u = np.array([10.5, 0.0, 0.0, 0.0])
    kf = QuadForceKF(QP, DT, sigma, sigma)
    est = []
    for _ in range(200):  # 4 s
        meas = x.copy()
        meas[:6] += sigma * rng.standard_normal(6)
        kf.update(meas, u)
        est.append(kf.force)
        x = models.rk4(models.quad_dynamics, x, u, DT, QP, f_true)
    est = np.array(est)
    assert np.abs(est[-50:] - f_true).max() < tol
    assert np.abs(est[0]).max() == 0.0  # starts from zero: the convergence is the filter's


def test_force_observer_frozen_holds_the_estimate():
    kf = QuadForceKF(QP, DT, 0.0, 0.0)
    x = np.zeros(12)
    u = np.array([QP.hover_thrust, 0, 0, 0])
    for _ in range(100):
        kf.update(x, u)
        x = models.rk4(models.quad_dynamics, x, u, DT, QP, np.array([1.0, 0, 0]))
    d = kf.force
    kf.frozen = True
    for _ in range(50):  # a contact force would leak into d: frozen, it does not
        kf.update(x, u)
        x = models.rk4(models.quad_dynamics, x, u, DT, QP, np.array([-3.0, 0, 5.0]))
    assert np.allclose(kf.force, d)


def _turning_truth(t):
    x0 = np.array([1.0, -2.0, 0.4, 0.8, 0.2])
    return predict_rover(x0, t)


def test_rover_kf_is_exact_on_a_noise_free_constant_turn_with_delay():
    kf = RoverKF(np.zeros(5))
    delay = 0.2
    for k in range(200):
        t = k * DT
        if t >= delay:
            kf.update(t - delay, _turning_truth(t - delay))
        if k > 20:
            x, _ = kf.estimate(t)
            assert np.allclose(x, _turning_truth(t), atol=1e-6)


def test_rover_kf_filters_noisy_delayed_lossy_messages():
    rng = np.random.default_rng(7)
    sigma = 0.05 * ROVER_NOISE_SCALE
    kf = RoverKF(sigma)
    delay, errs, nees = 0.2, [], []
    for k in range(600):
        t = k * DT
        stamp = t - delay
        if stamp >= 0 and rng.random() > 0.3:  # 30 % of the messages lost
            kf.update(stamp, _turning_truth(stamp) + sigma * rng.standard_normal(5))
        if t > 4.0:
            x, p = kf.estimate(t)
            e = x - _turning_truth(t)
            errs.append(e[:2])
            nees.append(e[:2] @ np.linalg.solve(p[:2, :2], e[:2]))
    rms = np.sqrt(np.mean(np.sum(np.array(errs) ** 2, axis=1) / 2))
    assert rms < 0.5 * sigma[0]  # much better than one raw message (and 0.2 s late)
    # the covariance bounds the errors (conservative: it allows for manoeuvres, the truth has none)
    assert 0.1 < np.mean(nees) / 2 < 2.0


def test_rover_kf_ignores_stale_messages():
    kf = RoverKF(np.full(5, 0.01))
    kf.update(1.0, _turning_truth(1.0))
    x1 = kf.x.copy()
    kf.update(0.5, _turning_truth(0.5) + 1.0)
    assert np.array_equal(kf.x, x1) and kf.stamp == 1.0


def test_pad_kf_tracks_a_ramp_and_reduces_noise():
    rng = np.random.default_rng(2)
    sig = np.array([0.001, 0.001, 0.02])
    kf = PadKF(sig)
    errs, rates = [], []
    for k in range(1000):
        t = k * DT
        truth = np.array([0.01, -0.02, -0.1 + 0.02 * t])
        kf.update(t, truth + sig * rng.standard_normal(3))
        if t > 3:
            off, rate, s_z = kf.estimate(t)
            errs.append(off - truth)
            rates.append(rate)
    errs, rates = np.array(errs), np.array(rates)
    rms = np.sqrt(np.mean(errs ** 2, axis=0))
    assert np.all(rms < sig) and rms[2] < 0.7 * sig[2]
    assert np.mean(rates, axis=0) == pytest.approx([0.0, 0.0, 0.02], abs=0.01)
    assert np.std(errs[:, 2]) < s_z < 2 * np.std(errs[:, 2])


def test_disturbance_observer_estimates_constant_force():
    qp = QP
    obs = DisturbanceObserver(qp, 0.02)
    force = np.array([0.4, -0.3, 0.2])
    x = np.zeros(12)
    x[2] = -1.0
    u = np.array([qp.hover_thrust, 0.0, 0.001, 0.0])
    for _ in range(300):
        obs.update(x, u)
        x = models.rk4(models.quad_dynamics, x, u, 0.02, qp, force)
    np.testing.assert_allclose(obs.d, force, atol=1e-3)


def test_relative_fixes_recover_a_resting_offset_on_a_turning_tilted_platform():
    """A quad resting at a known offset in the platform plane of a turning, tilted rover;
    messages 0.2 s late: noise-free fixes give the offset exactly, noisy ones within 4 std."""
    dock_h, delay = 0.1, 0.2
    rot_tilt = models.rot_zyx(np.array([0.08, -0.05, 0.0]))
    s_plane = np.array([0.015, -0.01, -0.06])  # forward, left, and the CoM above the plate
    for sigma in (0.0, 0.05):
        rng = np.random.default_rng(3)
        fx = RelativeFixes(DT, dock_h)
        truth = {}
        for k in range(300):
            t = k * DT
            x_r = _turning_truth(t)
            rot = models.rot_zyx(np.array([0.0, 0.0, x_r[2]])) @ rot_tilt
            pad = np.array([x_r[0], x_r[1], -0.3]) + rot @ np.array([0.0, 0.0, -dock_h])
            truth[k] = (x_r, np.array([pad[0] - x_r[0], pad[1] - x_r[1], pad[2]]))
            fx.add_fix(t, pad + rot @ s_plane + sigma * rng.standard_normal(3))
            if t >= delay:
                j = int(round((t - delay) / DT))
                x_m, pad_m = truth[j]
                fx.add_message(j * DT, x_m + sigma * ROVER_NOISE_SCALE * rng.standard_normal(5),
                               pad_m)
        rows = fx.rows()
        assert rows.shape[1] == 3 and np.all(np.diff(rows[:, 0]) > 0)
        assert rows[-1, 0] == pytest.approx(299 * DT - delay)
        assert rows[-1, 0] - rows[0, 0] <= fx.keep_s + 1e-9
        if sigma == 0.0:
            # the platform frame's x, y differ from the rover heading frame only at second
            # order in the tilt
            assert np.allclose(rows[:, 1:], s_plane[:2], atol=2e-4)
        else:
            m = rows[:, 1:].mean(axis=0)
            sem = sigma * np.sqrt(2.0) / np.sqrt(rows.shape[0])
            assert np.all(np.abs(m - s_plane[:2]) < 4 * sem)
