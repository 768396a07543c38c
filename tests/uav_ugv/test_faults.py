"""Fault models: delay exactness, loss statistics, unicycle prediction, noise, wind, manoeuvres."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from uav_ugv.errors import ScenarioError
from uav_ugv.world.faults import (
    QUAD_NOISE_SCALE,
    ROVER_NOISE_SCALE,
    FaultConfig,
    NeighbourChannel,
    fault_rngs,
    predict_rover,
    state_noise,
)
from uav_ugv.world.manoeuvre import RoverManoeuvre
from uav_ugv.world.wind import WindGust


def _unicycle_truth(x0: np.ndarray, tau: float) -> np.ndarray:
    def f(_t, x):
        return [x[3] * math.cos(x[2]), x[3] * math.sin(x[2]), x[4], 0.0, 0.0]

    sol = solve_ivp(f, (0.0, tau), x0, rtol=1e-12, atol=1e-12, method="DOP853")
    return sol.y[:, -1]


# ---------------------------------------------------------------- config
@pytest.mark.parametrize("kw", [
    {"delay_s": -0.1}, {"loss_prob": 1.0}, {"loss_prob": -0.01}, {"noise_sigma": -1},
    {"wind_n": float("nan")}, {"rover_accel": -1}, {"rover_yaw_rate": 5.0}, {"seed": -3},
    {"seed": 1.5}, {"delay_s": "abc"}, {"delay_s": 11.0}, {"predict": "yes"},
])
def test_fault_config_rejects_bad_values(kw):
    with pytest.raises(ScenarioError):
        FaultConfig(**kw)


def test_fault_config_roundtrip_and_nominal():
    f = FaultConfig(delay_s=0.1, loss_prob=0.2, noise_sigma=0.01, wind_n=1, seed=7)
    d = f.to_dict()
    assert d == {"delay_s": 0.1, "loss_prob": 0.2, "noise_sigma": 0.01, "wind_n": 1.0,
                 "rover_accel": 0.0, "rover_yaw_rate": 0.0, "seed": 7, "predict": True,
                 "wind_steady": (0.0, 0.0, 0.0), "terrain": "flat"}
    assert FaultConfig.from_dict(d) == f
    assert not f.nominal and FaultConfig(seed=4).nominal
    with pytest.raises(ScenarioError):
        FaultConfig.from_dict({"delay": 0.1})


# ---------------------------------------------------------------- prediction
@pytest.mark.parametrize("wz", [0.0, 1e-12, 0.3, -0.8])
def test_predict_rover_is_exact_for_constant_velocity(wz):
    x0 = np.array([1.0, -2.0, 0.7, 0.9, wz])
    for tau in (0.0, 0.05, 1.3, 7.0):
        np.testing.assert_allclose(predict_rover(x0, tau), _unicycle_truth(x0, tau) if tau else x0,
                                   atol=1e-9)


def test_predict_rover_is_continuous_in_wz():
    x0 = np.array([0.0, 0.0, 0.2, 1.0, 0.0])
    a = predict_rover(x0, 2.0)
    x0[4] = 1e-8
    np.testing.assert_allclose(predict_rover(x0, 2.0), a, atol=1e-7)


# ---------------------------------------------------------------- channel
def _drive(chan: NeighbourChannel, x0: np.ndarray, dt: float, n: int):
    """Send the true constant-velocity rover state every step; return (truth, estimate, age)."""
    out = []
    for k in range(n):
        t = k * dt
        x = predict_rover(x0, t)
        chan.send(t, x)
        est = chan.receive(t)
        out.append((x, est, chan.age))
    return out


def test_channel_nominal_is_identity():
    f = FaultConfig()
    chan = NeighbourChannel(0.02, f, fault_rngs(0)["channel"])
    for x, est, age in _drive(chan, np.array([0, 0, 0.3, 0.5, 0.2]), 0.02, 50):
        np.testing.assert_array_equal(est, x)
        assert age == 0.0
    assert chan.lost == 0 and chan.sent == 50


def test_channel_delay_is_exact():
    dt, delay = 0.02, 0.1
    chan = NeighbourChannel(dt, FaultConfig(delay_s=delay), fault_rngs(0)["channel"])
    # piecewise motion: the received (unpredicted) message is exactly the one sent delay_s ago
    sent = {}
    for k in range(60):
        t = k * dt
        x = np.array([k, 2 * k, 0.0, 0.0, 0.0], dtype=float)  # zero velocity: prediction = copy
        sent[k] = x
        chan.send(t, x)
        est = chan.receive(t)
        if k >= 5:
            np.testing.assert_array_equal(est, sent[k - 5])
            assert chan.age == pytest.approx(delay)
            assert chan.max_age_steps == 5
        elif k > 0:  # before the first delayed message, the prior (sent at t = 0) is used
            np.testing.assert_array_equal(est, sent[0])


def test_channel_prediction_removes_delay_for_constant_velocity():
    dt = 0.05
    f = FaultConfig(delay_s=0.3, loss_prob=0.4, seed=3)
    chan = NeighbourChannel(dt, f, fault_rngs(f.seed)["channel"])
    rows = _drive(chan, np.array([3.0, -1.0, 0.4, 0.8, -0.25]), dt, 400)
    err = max(np.max(np.abs(est - x)) for x, est, _ in rows)
    assert err < 1e-9
    assert max(age for *_, age in rows) > 0.3  # losses made the estimate older than the delay
    # without prediction the estimate lags by exactly (age x speed) along the path
    f_hold = FaultConfig(delay_s=0.3, loss_prob=0.4, seed=3, predict=False)
    chan = NeighbourChannel(dt, f_hold, fault_rngs(f_hold.seed)["channel"])
    x0 = np.array([3.0, -1.0, 0.4, 0.8, 0.0])
    for x, est, age in _drive(chan, x0, dt, 200)[1:]:
        assert np.linalg.norm(x[:2] - est[:2]) == pytest.approx(0.8 * age, abs=1e-9)


def test_channel_loss_statistics():
    p, n, dt = 0.3, 20000, 0.01
    chan = NeighbourChannel(dt, FaultConfig(loss_prob=p), np.random.default_rng(11))
    ages = []
    x = np.zeros(5)
    for k in range(n):
        chan.send(k * dt, x)
        chan.receive(k * dt)
        ages.append(chan.max_age_steps)
    frac = chan.lost / (n - 1)  # the first message is the prior, never lost
    assert abs(frac - p) < 4 * math.sqrt(p * (1 - p) / n)
    assert chan.delivered == n - 1 - chan.lost
    # staleness in steps is geometric: P(age = k) = p^k (1 - p), mean p / (1 - p)
    ages = np.array(ages[1:])
    assert abs(ages.mean() - p / (1 - p)) < 0.03
    for k in range(4):
        assert abs(np.mean(ages == k) - p**k * (1 - p)) < 0.015


def test_channel_seed_reproducible_and_independent_of_other_faults():
    def pattern(f):
        chan = NeighbourChannel(0.02, f, fault_rngs(f.seed)["channel"])
        return [chan.send(k * 0.02, np.zeros(5)) for k in range(300)]

    a = pattern(FaultConfig(loss_prob=0.5, seed=9))
    assert a == pattern(FaultConfig(loss_prob=0.5, seed=9))
    assert a == pattern(FaultConfig(loss_prob=0.5, wind_n=2.0, noise_sigma=0.1, seed=9))
    assert a != pattern(FaultConfig(loss_prob=0.5, seed=10))


def test_channel_rejects_bad_state():
    chan = NeighbourChannel(0.02, FaultConfig(), np.random.default_rng(0))
    with pytest.raises(ScenarioError):
        chan.receive(0.0)
    with pytest.raises(ScenarioError):
        chan.send(0.0, np.array([0, 0, np.nan, 0, 0]))
    with pytest.raises(ScenarioError):
        chan.send(0.0, np.zeros(12))


# ---------------------------------------------------------------- noise
def test_state_noise_statistics_and_identity():
    rng = np.random.default_rng(5)
    xq = np.arange(12.0)
    assert np.array_equal(state_noise(xq, rng, 0.0, "quad"), xq)
    samples = np.array([state_noise(xq, rng, 0.05, "quad") for _ in range(4000)]) - xq
    np.testing.assert_allclose(samples.std(axis=0), 0.05 * QUAD_NOISE_SCALE, rtol=0.06)
    np.testing.assert_allclose(samples.mean(axis=0), 0.0, atol=4 * 0.05 / math.sqrt(4000))
    xr = np.ones(5)
    s = np.array([state_noise(xr, rng, 0.2, "rover") for _ in range(4000)]) - xr
    np.testing.assert_allclose(s.std(axis=0), 0.2 * ROVER_NOISE_SCALE, rtol=0.06)
    with pytest.raises(ScenarioError):
        state_noise(xr, rng, 0.1, "quad")
    with pytest.raises(ScenarioError):
        state_noise(xr, rng, 0.1, "boat")


# ---------------------------------------------------------------- wind
def test_wind_bounded_reproducible_and_mean():
    f = FaultConfig(wind_n=1.5, seed=2)
    w = WindGust(f, fault_rngs(f.seed)["wind"])
    ts = np.arange(0.0, 2000.0, 0.1)
    forces = np.array([w.force(t) for t in ts])
    assert np.all(np.linalg.norm(forces, axis=1) <= 1.5 + 1e-12)
    assert np.linalg.norm(forces, axis=1).max() > 0.6  # really gusting
    # the gust modes average out: the time mean is the mean wind (0.5 wind_n, horizontal)
    np.testing.assert_allclose(forces.mean(axis=0), w.mean, atol=0.05)
    assert np.linalg.norm(w.mean) == pytest.approx(0.75)
    w2 = WindGust(f, fault_rngs(f.seed)["wind"])
    np.testing.assert_array_equal(w2.force(12.3), w.force(12.3))
    assert np.array_equal(WindGust(FaultConfig(), np.random.default_rng(0)).force(3.0),
                          np.zeros(3))


# ---------------------------------------------------------------- rover manoeuvres
def _rover_rollout(man, x0, m_r=1.0, j_r=0.1, b=0.3, dt=0.005, T=60.0):
    x = np.array(x0, dtype=float)
    out = []
    for k in range(int(T / dt)):
        t = k * dt
        fr, fl = man.traction(t, x, m_r, j_r, b)
        xdot = np.array([x[3] * math.cos(x[2]), x[3] * math.sin(x[2]), x[4],
                         (fr + fl) / m_r, 0.5 * b * (fr - fl) / j_r])
        x = x + dt * xdot
        out.append((t, x.copy(), man.reference(t)))
    return out


def test_manoeuvre_nominal_zero_traction():
    man = RoverManoeuvre(FaultConfig(), np.random.default_rng(0), v0=0.5, yaw_rate0=0.1)
    x = np.array([0, 0, 0, 0.5, 0.1])
    for t in (0.0, 5.0, 100.0):
        np.testing.assert_allclose(man.traction(t, x, 1.0, 0.1, 0.3), 0.0, atol=1e-15)
        assert man.reference(t) == (0.5, 0.0, 0.1)


def test_manoeuvre_tracks_profile_within_bounds():
    f = FaultConfig(rover_accel=0.5, rover_yaw_rate=0.3, seed=4)
    man = RoverManoeuvre(f, fault_rngs(f.seed)["rover"], v0=0.5)
    rows = _rover_rollout(man, [0, 0, 0, 0.5, 0])
    refs = np.array([r for *_, r in rows])
    xs = np.array([x for _, x, _ in rows])
    assert refs[:, 0].min() >= 0.2 - 1e-12 and refs[:, 0].max() <= 1.0 + 1e-12
    assert set(np.round(refs[:, 2] / 0.3).astype(int)) <= {-1, 0, 1}
    assert np.ptp(refs[:, 0]) > 0.2 and np.any(refs[:, 2] != 0)  # it really manoeuvres
    # the reference acceleration is the derivative of the reference speed, bounded by rover_accel
    dv = np.diff(refs[:, 0]) / 0.005
    assert np.all(np.abs(dv) <= 0.5 + 1e-6)
    np.testing.assert_allclose(dv, refs[1:, 1], atol=0.5 * 1.01)  # equal except at switches
    assert np.mean(np.abs(dv - refs[1:, 1]) < 1e-6) > 0.99
    # the traction law tracks speed and yaw rate closely (first-order lags)
    assert np.max(np.abs(xs[:, 3] - refs[:, 0])) < 0.05
    assert np.mean(np.abs(xs[:, 4] - refs[:, 2])) < 0.03
    man2 = RoverManoeuvre(f, fault_rngs(f.seed)["rover"], v0=0.5)
    assert [man2.reference(t) for t in (1, 9, 33)] == [man.reference(t) for t in (1, 9, 33)]


def test_manoeuvre_with_the_sim_rover_model():
    """Same tracking through ``models.rover_dynamics`` (FRD, yaw_sign = -1) and RK4."""
    from uav_ugv.vehicles.models import rk4, rover_dynamics
    from uav_ugv.vehicles.params import RoverParams

    rp = RoverParams.from_urdf()
    f = FaultConfig(rover_accel=0.3, rover_yaw_rate=0.2, seed=1)
    man = RoverManoeuvre(f, fault_rngs(f.seed)["rover"], v0=0.4)
    x, dt = np.array([0.0, 0.0, 0.0, 0.4, 0.0]), 0.02
    werr = []
    for k in range(2000):
        t = k * dt
        u = man.traction(t, x, rp.mass, rp.j_z, rp.track_width, yaw_sign=-1.0, f_max=rp.f_max)
        assert np.all(np.abs(u) <= rp.f_max)
        x = rk4(rover_dynamics, x, u, dt, rp)
        v_ref, _, w_ref = man.reference(t + dt)
        assert abs(x[3] - v_ref) < 0.05
        werr.append(abs(x[4] - w_ref))
    assert np.mean(werr) < 0.03
