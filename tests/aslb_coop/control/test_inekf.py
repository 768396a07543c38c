"""The contact-aided invariant EKF on closed-form trajectories: its Jacobians by finite
differences, exactness without noise, convergence and covariance consistency (NEES)."""

import numpy as np
import pinocchio as pin

from aslb_coop.control.inekf import ContactInekf, InekfParams, invariant_error, transition
from aslb_coop.control.sensors import EncoderParams, ImuParams, SensorParams, Sensors

DT = 0.002
FEET = np.array([[0.05, -0.1, 0.0], [0.0, 0.1, 0.0]])


def wavy(t: float):
    """A closed-form base motion (R, v, p) [world]: forward drift, sway, bounce, turning."""
    p = np.array([0.1 * t + 0.02 * np.sin(3 * t), 0.03 * np.sin(2 * t),
                  0.3 + 0.01 * np.sin(5 * t)])
    v = np.array([0.1 + 0.06 * np.cos(3 * t), 0.06 * np.cos(2 * t), 0.05 * np.cos(5 * t)])
    R = pin.rpy.rpyToMatrix(0.05 * np.sin(2 * t), 0.05 * np.sin(3 * t), 0.2 * t)
    return R, v, p


def uniform(t: float):
    """Constant world acceleration and constant body rate: the discrete propagation is exact."""
    a, v0 = np.array([0.2, -0.1, 0.3]), np.array([0.1, 0.05, 0.0])
    R = pin.rpy.rpyToMatrix(0.1, -0.05, 0.2) @ pin.exp3(np.array([0.2, 0.1, -0.3]) * t)
    return R, v0 + a * t, np.array([0.0, 0.0, 0.3]) + v0 * t + 0.5 * a * t**2


def _filter(params, R, v, p, seed=None):
    f = ContactInekf(params, ("right", "left"), R, v, p)
    if seed is not None:   # an initial error drawn from the initial covariance
        rng = np.random.default_rng(seed)
        xi = rng.multivariate_normal(np.zeros(9), f.P[:9, :9])
        f.apply(np.r_[xi, np.zeros(f.dim - 9)])
    return f


def _run(traj, sensor_params, params, T, seed, sig_h, init_seed=None):
    """(errors, covariances) of a walk on ``traj`` with both feet in contact."""
    rng = np.random.default_rng(100 + seed)
    sens = Sensors(sensor_params, DT, 1, seed=seed)
    R, v, p = traj(0.0)
    sens(0.0, R, v, np.zeros(1))
    f = _filter(params, R, v, p, init_seed)

    def legs(R, p):
        return {n: (R.T @ (FEET[i] - p) + rng.normal(0, sig_h, 3), sig_h**2 * np.eye(3))
                for i, n in enumerate(f.names)}
    f.set_contacts({"right": True, "left": True}, legs(R, p))
    errs, covs = [], []
    for k in range(1, int(round(T / DT)) + 1):
        R, v, p = traj(k * DT)
        r = sens(k * DT, R, v, np.zeros(1))
        f.propagate(r.gyro, r.accel, DT)
        f.correct(legs(R, p))
        errs.append(invariant_error(f, R, v, p, FEET, sens.b_g, sens.b_a))
        covs.append(f.P.copy())
    return np.array(errs), np.array(covs)


def test_transition_matches_finite_differences():
    rng = np.random.default_rng(0)
    R = pin.rpy.rpyToMatrix(0.2, -0.1, 0.7)
    est = ContactInekf(InekfParams(), ("a", "b"), R, np.array([0.3, -0.2, 0.1]),
                       np.array([0.5, 0.2, 0.3]))
    est.d[:] = FEET
    est.bg, est.ba = np.array([0.01, -0.02, 0.005]), np.array([0.1, 0.05, -0.1])
    gyro, accel = np.array([0.5, -0.3, 1.1]), np.array([0.4, 0.3, 9.6])
    eps = 1e-6 * rng.standard_normal(est.dim)
    true = ContactInekf(InekfParams(), ("a", "b"), est.R, est.v, est.p)
    true.d[:], true.bg, true.ba = est.d, est.bg, est.ba
    true.apply(-eps)                     # est = exp(xi) true, est.bias = true.bias + zeta
    true.bg, true.ba = est.bg - eps[15:18], est.ba - eps[18:21]
    e0 = invariant_error(est, true.R, true.v, true.p, true.d, true.bg, true.ba)
    np.testing.assert_allclose(e0, eps, rtol=1e-4, atol=1e-12)
    R0, w_dt = est.R.copy(), (gyro - est.bg) * DT
    est.propagate(gyro, accel, DT)
    true.propagate(gyro, accel, DT)
    F = transition(R0, est.R, est.v, est.p, est.d, w_dt, DT)
    e1 = invariant_error(est, true.R, true.v, true.p, true.d, true.bg, true.ba)
    np.testing.assert_allclose(e1, F @ eps, atol=1e-11)
    assert np.abs(F @ eps - eps).max() > 1e-9       # the map does move the error


def test_measurement_jacobian_matches_finite_differences():
    rng = np.random.default_rng(1)
    R, v, p = wavy(0.3)
    true = ContactInekf(InekfParams(), ("a", "b"), R, v, p)
    true.d[:] = FEET
    eps = 1e-6 * rng.standard_normal(true.dim)
    est = ContactInekf(InekfParams(), ("a", "b"), R, v, p)
    est.d[:] = FEET
    est.apply(eps)
    for i in range(2):
        h = R.T @ (FEET[i] - p)
        z = est.R @ h + est.p - est.d[i]
        np.testing.assert_allclose(z, eps[6:9] - eps[9 + 3 * i:12 + 3 * i], atol=1e-11)


def test_zero_noise_is_exact():
    quiet = SensorParams(imu=ImuParams(0, 0, 0, 0, 0, 0), encoder=EncoderParams(0, 0, 0))
    err, _ = _run(uniform, quiet, InekfParams(), 1.0, 0, 0.0)
    assert np.abs(err).max() < 1e-9


def test_converges_and_is_consistent():
    params = InekfParams(contact_noise=1e-6, kinematics_noise=0.0, velocity0=0.2, tilt0=0.03)
    sens = SensorParams(imu=ImuParams(), encoder=EncoderParams(0, 0, 0))
    runs, nees, v_end = 12, [], []
    for s in range(runs):
        err, P = _run(wavy, sens, params, 1.5, s, 1e-3, init_seed=50 + s)
        nees.append([e @ np.linalg.solve(Pk, e) for e, Pk in zip(err, P, strict=True)])
        v_end.append(np.linalg.norm(err[-100:, 3:6], axis=1).mean())
        assert np.linalg.norm(err[0, 3:6]) > 5 * v_end[-1] or np.linalg.norm(err[0, 3:6]) < 0.02
    mean = np.array(nees).mean(axis=0)
    dim = 21
    # mean NEES over runs ~ chi2(runs * dim) / runs: within +-3 sigma of dim after the start
    band = 3.0 * np.sqrt(2 * dim / runs)
    assert abs(mean[100:].mean() - dim) < band
    assert max(v_end) < 0.01   # [m/s], from 0.2 m/s of initial velocity std
