"""The sensor models against their parameters: white-noise std = density sqrt(rate), bias
random-walk growth s sqrt(t), encoder quantisation, the IMU's mean-over-the-period outputs."""

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.control.sensors import (
    GRAVITY,
    EncoderParams,
    ImuParams,
    SensorParams,
    Sensors,
    parse_sensors,
    quantise,
)
from aslb_coop.errors import InputError

DT = 0.002


def _imu_only(**kw) -> SensorParams:
    zero = dict(gyro_noise_density=0.0, gyro_bias_walk=0.0, gyro_bias0=0.0,
                accel_noise_density=0.0, accel_bias_walk=0.0, accel_bias0=0.0)
    return SensorParams(imu=ImuParams(**{**zero, **kw}),
                        encoder=EncoderParams(resolution=0.0, noise=0.0))


def test_white_noise_std_is_density_times_sqrt_rate():
    p = _imu_only(gyro_noise_density=2.4e-4, accel_noise_density=1.7e-3)
    s = Sensors(p, DT, 2, seed=3)
    g, a = [], []
    for k in range(20000):
        r = s(k * DT, np.eye(3), np.zeros(3), np.zeros(2))
        g.append(r.gyro)
        a.append(r.accel + GRAVITY)
    g, a = np.array(g[1:]), np.array(a[1:])
    assert g.std(axis=0) == pytest.approx(np.full(3, 2.4e-4 / np.sqrt(DT)), rel=0.03)
    assert a.std(axis=0) == pytest.approx(np.full(3, 1.7e-3 / np.sqrt(DT)), rel=0.03)
    assert np.abs(g.mean(axis=0)).max() < 4 * 2.4e-4 / np.sqrt(DT) / np.sqrt(g.shape[0])


def test_bias_random_walk_grows_as_sqrt_time():
    s_g, s_a, n, T = 1e-3, 2e-3, 300, 0.4
    ends = []
    for seed in range(n):
        s = Sensors(_imu_only(gyro_bias_walk=s_g, accel_bias_walk=s_a), DT, 1, seed=seed)
        for k in range(int(round(T / DT))):
            r = s(k * DT, np.eye(3), np.zeros(3), np.zeros(1))
        ends.append(np.r_[r.gyro, r.accel + GRAVITY])
    std = np.array(ends).std(axis=0)
    t = T  # the walk moves every tick, the first included
    # std of a sample std over n draws: 1 / sqrt(2 n) = 4 %
    assert std[:3] == pytest.approx(np.full(3, s_g * np.sqrt(t)), rel=0.15)
    assert std[3:] == pytest.approx(np.full(3, s_a * np.sqrt(t)), rel=0.15)


def test_imu_reads_the_mean_rate_and_specific_force_in_the_body_frame():
    w = np.array([0.3, -0.2, 0.5])
    acc = np.array([0.4, -0.1, 1.2])
    s = Sensors(_imu_only(), DT, 1)
    R0 = pin.rpy.rpyToMatrix(0.1, -0.2, 0.3)
    for k in range(5):
        t = k * DT
        R = R0 @ pin.exp3(w * t)
        r = s(t, R, acc * t, np.zeros(1))
    R_prev = R0 @ pin.exp3(w * 3 * DT)
    np.testing.assert_allclose(r.gyro, w, atol=1e-12)
    np.testing.assert_allclose(r.accel, R_prev.T @ (acc - GRAVITY), atol=1e-9)


def test_encoder_quantisation_and_velocity():
    res = 2 * np.pi / 4096
    p = SensorParams(imu=ImuParams(), encoder=EncoderParams(resolution=res, noise=0.0,
                                                            velocity_cutoff=50.0))
    s = Sensors(p, DT, 1)
    rate = 1.3
    errs, rates = [], []
    for k in range(2000):
        q = np.array([0.1 + rate * k * DT])
        r = s(k * DT, np.eye(3), np.zeros(3), q)
        errs.append(r.joints[0] - q[0])
        rates.append(r.joint_rates[0])
        assert r.joints[0] / res == pytest.approx(round(r.joints[0] / res), abs=1e-9)
    e = np.array(errs)
    assert np.abs(e).max() <= res / 2 + 1e-12
    assert e.std() == pytest.approx(res / np.sqrt(12), rel=0.1)   # uniform rounding error
    assert np.mean(rates[1000:]) == pytest.approx(rate, rel=0.01)  # the low-pass's DC gain 1
    np.testing.assert_allclose(quantise(np.array([0.26, -0.04]), 0.1), [0.3, 0.0], atol=1e-15)


def test_contact_switches_are_delayed_by_their_ticks():
    p = parse_sensors("default,switches=1")
    s = Sensors(p, DT, 1)
    r0 = s(0.0, np.eye(3), np.zeros(3), np.zeros(1), {"right": 50.0})
    r1 = s(DT, np.eye(3), np.zeros(3), np.zeros(1), {"right": 0.0})
    assert r0.switches == {"right": True} and r1.switches == {"right": True}
    assert s(2 * DT, np.eye(3), np.zeros(3), np.zeros(1), {"right": 0.0}).switches == \
        {"right": False}


@pytest.mark.parametrize("spec", ["default,gyro_noise=-1", "nope", "default,foo=1",
                                  "default,gyro_noise=x", "default,encoder_res=nan",
                                  "ideal,gyro_noise=1"])
def test_bad_sensor_specs_are_refused(spec):
    with pytest.raises(InputError):
        parse_sensors(spec)


def test_sensor_specs():
    assert parse_sensors("ideal").ideal
    p = parse_sensors("default,gyro_noise=0.001,encoder_res=0")
    assert p.imu.gyro_noise_density == 0.001 and p.encoder.resolution == 0.0
    assert not p.ideal and not p.switches.enabled
    with pytest.raises(InputError):
        SensorParams(imu=ImuParams(gyro_noise_density=-1.0))
