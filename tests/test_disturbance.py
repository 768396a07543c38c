"""External-force observer: converges to a constant force on the real quad model, tracks gusts."""

from __future__ import annotations

import numpy as np
import pytest

from uav_ugv.disturbance import ForceObserver
from uav_ugv.exceptions import ScenarioError
from uav_ugv.faults import FaultConfig, WindGust, fault_rngs, state_noise
from uav_ugv.governor import hover_brake
from uav_ugv.models import quad_dynamics, rk4
from uav_ugv.params import QuadParams


def _fly(force_of_t, n=300, dt=0.02, noise=0.0, seed=0):
    qp = QuadParams.from_urdf()
    obs = ForceObserver(qp, dt, tau=0.3)
    rng = np.random.default_rng(seed)
    x = np.zeros(12)
    x[2], x[3], x[6] = -1.0, 0.5, 0.1
    u = np.array([qp.hover_thrust, 0, 0, 0])
    est, true = [], []
    for k in range(n):
        t = k * dt
        est.append(obs.update(state_noise(x, rng, noise, "quad"), u))
        true.append(force_of_t(t - dt))  # the force acting over the last period
        u = hover_brake(x, qp) + np.array([0.3 * np.sin(3 * t), 0.01 * np.cos(5 * t), 0, 0])
        x = rk4(quad_dynamics, x, u, dt, qp, force_of_t(t))
    return np.array(est), np.array(true), obs


def test_observer_converges_to_a_constant_force():
    f = np.array([0.8, -0.5, 0.3])
    est, _, _ = _fly(lambda t: f)
    np.testing.assert_allclose(est[-1], f, atol=0.01)  # RK4 vs mid-point attitude: < 1 cN
    np.testing.assert_allclose(est[0], 0.0)
    est0, _, _ = _fly(lambda t: np.zeros(3))
    assert np.max(np.abs(est0[50:])) < 0.01  # no force, no estimate


def test_observer_tracks_gusts_and_tolerates_noise():
    fc = FaultConfig(wind_n=1.0, seed=5)
    wind = WindGust(fc, fault_rngs(fc.seed)["wind"])
    est, true, _ = _fly(wind.force, n=1000)
    err = np.linalg.norm(est[100:] - true[100:], axis=1)
    assert np.sqrt(np.mean(err**2)) < 0.1  # gusts are slow (<= 3 rad/s) vs tau = 0.3 s
    est_n, true_n, _ = _fly(wind.force, n=1000, noise=0.002)
    err_n = np.linalg.norm(est_n[100:] - true_n[100:], axis=1)
    assert np.sqrt(np.mean(err_n**2)) < 0.3


def test_observer_skips_nonfinite_and_validates():
    qp = QuadParams.from_urdf()
    obs = ForceObserver(qp, 0.02)
    x = np.zeros(12)
    obs.update(x, np.array([qp.hover_thrust, 0, 0, 0]))
    bad = x.copy()
    bad[4] = np.nan
    assert np.all(np.isfinite(obs.update(bad, np.array([qp.hover_thrust, 0, 0, 0]))))
    assert obs.skipped == 1
    big = x.copy()
    big[3] = 10.0  # 500 m/s^2 jump: clipped to f_max
    assert np.linalg.norm(obs.update(big, np.array([qp.hover_thrust, 0, 0, 0]))) <= 5.0 + 1e-12
    with pytest.raises(ScenarioError):
        ForceObserver(qp, 0.02, tau=0.001)
