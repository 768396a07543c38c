"""The complementary filter on the measured configuration."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from aslb_coop.control.estimator import ConfigurationFilter


def _config(t: float) -> tuple[np.ndarray, np.ndarray]:
    """A moving active configuration and its exact rates (constant body-frame twist)."""
    v_lin, w = np.array([0.1, -0.05, 0.02]), np.array([0.3, -0.2, 0.5])
    th_dot = np.linspace(-0.5, 0.5, 6)
    M = pin.exp6(pin.Motion(t * v_lin, t * w))     # constant twist in F_B
    q = np.r_[M.translation, pin.Quaternion(M.rotation).coeffs(), 0.1 + t * th_dot]
    return q, np.r_[v_lin, w, th_dot]


def _err(a: np.ndarray, b: np.ndarray) -> tuple[float, float, float]:
    Ra = pin.Quaternion(a[6], a[3], a[4], a[5]).toRotationMatrix()
    Rb = pin.Quaternion(b[6], b[3], b[4], b[5]).toRotationMatrix()
    return (float(np.linalg.norm(a[:3] - b[:3])), float(np.linalg.norm(pin.log3(Ra.T @ Rb))),
            float(np.abs(a[7:] - b[7:]).max()))


def test_filter_tracks_exact_motion():
    """Exact rates, exact measurements: the estimate follows the motion to integration error."""
    f, dt = ConfigurationFilter(0.05), 0.002
    for k in range(200):
        q, v = _config(k * dt)
        est = f(q, v, dt)
    assert max(_err(est, q)) < 1e-4


def test_filter_reduces_position_noise():
    """Noisy positions and angles, exact rates: the estimate's error std is several times
    smaller than the measurement noise (about sqrt(k / 2) = 0.14 at tau 0.05 s, dt 2 ms)."""
    rng = np.random.default_rng(3)
    f, dt, sig = ConfigurationFilter(0.05), 0.002, 1e-3
    e_meas, e_est = [], []
    for k in range(1500):
        q, v = _config(k * dt)
        qm = q.copy()
        qm[:3] += rng.normal(0.0, sig, 3)
        qm[7:] += rng.normal(0.0, sig, 6)
        est = f(qm, v, dt)
        if k > 300:
            e_meas.append(qm[7:] - q[7:])
            e_est.append(est[7:] - q[7:])
    assert np.std(e_est) < 0.3 * np.std(e_meas)
