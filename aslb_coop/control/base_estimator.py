"""The controller's state from the sensors alone: IMU + leg kinematics fused by the
contact-aided invariant EKF (:mod:`.inekf`), contacts from the estimated foot force and the
gait phase (:mod:`.contact_detect`), joints from the encoders (:mod:`.sensors`).

``q, v = estimator(reading, stance, swing_fraction, f_normal)`` gives the engine coordinates
of the estimate (the robot hook composes them: the ASLB's passive joints from its closures).
The estimate's world frame is the one the robot starts in: position and heading at the start
are known (they define the frame; both are unobservable afterwards). The tilt and the gyro
bias come from a static alignment (:meth:`BaseEstimator.align`, the robot standing still
before it walks): roll and pitch from the mean specific force, the gyro bias from the mean
rate; their initial stds are what that leaves (the accelerometer bias over g, the gyro's
white noise over sqrt(samples)). Without an alignment the filter starts from the given
orientation with the tilt std ``InekfParams.tilt0``; the velocity starts at zero.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import pinocchio as pin

from aslb_coop.control.contact_detect import ContactDetector, DetectorParams
from aslb_coop.control.inekf import ContactInekf, InekfParams
from aslb_coop.control.sensors import SensorParams, SensorReading


@dataclass
class EstimatorConfig:
    """The filter's noise model and the contact detector's thresholds."""

    inekf: InekfParams = field(default_factory=InekfParams)
    detector: DetectorParams = field(default_factory=DetectorParams)


class BaseEstimator:
    """Per control tick: propagate with the IMU, detect contacts, correct with the stance
    feet's kinematics; ``robot``: a walk-robot hook (``foot_kinematics``, ``compose_state``)."""

    def __init__(self, robot, sensors: SensorParams, config: EstimatorConfig, dt: float,
                 R0: np.ndarray, p0: np.ndarray, weight: float, seed: int = 0,
                 legs: tuple[str, ...] = ("right", "left")) -> None:
        self.robot, self.dt = robot, float(dt)
        self.config, self.legs = config, legs
        self.filt = ContactInekf(config.inekf, legs, R0, np.zeros(3), np.asarray(p0, float))
        self.detector = ContactDetector(weight, legs, config.detector)
        enc = sensors.encoder
        self.sig_joint2 = enc.resolution**2 / 12.0 + enc.noise**2
        self.started = False
        self.contact = {leg: True for leg in legs}

    def align(self, readings: list[SensorReading], sensors: SensorParams) -> None:
        """Static alignment on ``readings`` taken standing still: the tilt from the mean
        specific force (the heading kept), the gyro bias from the mean rate."""
        f = self.filt
        acc = np.mean([r.accel for r in readings], axis=0)
        gyro = np.mean([r.gyro for r in readings], axis=0)
        up_b = acc / np.linalg.norm(acc)               # world z in the base frame
        up_est = f.R.T @ np.array([0.0, 0.0, 1.0])     # the same from the prior orientation
        axis = np.cross(up_est, up_b)
        ang = np.arctan2(np.linalg.norm(axis), float(up_est @ up_b))
        corr = pin.exp3(axis / max(np.linalg.norm(axis), 1e-12) * ang) if ang > 0 else np.eye(3)
        R = f.R @ corr.T                                # R^T z = up_b
        imu, n = sensors.imu, len(readings)
        tilt = max(imu.accel_bias0 / 9.81, 1e-4)
        bg = max(imu.gyro_noise_density / np.sqrt(self.dt * n), 1e-6)
        p = replace(self.config.inekf, tilt0=tilt, gyro_bias0=bg)
        self.filt = ContactInekf(p, self.legs, R, np.zeros(3), f.p)
        self.filt.bg = gyro.copy()

    def __call__(self, r: SensorReading, stance: dict[str, bool], swing_fraction: float,
                 f_normal: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
        f = self.filt
        if self.started:
            f.propagate(r.gyro, r.accel, self.dt)
        fk = self.robot.foot_kinematics(r.joints)
        if self.started:
            z = {leg: float((f.R @ p)[2]) for leg, (p, _) in fk.items()}
            ground = min((z[leg] for leg, s in stance.items() if s), default=0.0)
            height = {leg: z[leg] - ground for leg in z}
            w = r.gyro - f.bg
            vz = {leg: float((f.v + f.R @ (np.cross(w, p) + J @ r.joint_rates))[2])
                  for leg, (p, J) in fk.items()}
            self.contact = self.detector(stance, swing_fraction, f_normal, r.switches, height,
                                         vz)
        self.started = True
        h = {leg: (p, self.sig_joint2 * J @ J.T) for leg, (p, J) in fk.items()}
        f.set_contacts(self.contact, h)
        f.correct(h)
        return self.robot.compose_state(f.p, f.R, f.R.T @ f.v, r.gyro - f.bg, r.joints,
                                        r.joint_rates)

    @property
    def velocity(self) -> np.ndarray:
        """Estimated base velocity [m/s] (world)."""
        return self.filt.v.copy()

    @property
    def position(self) -> np.ndarray:
        return self.filt.p.copy()


def estimator_errors(t: np.ndarray, p_true: np.ndarray, v_true: np.ndarray,
                     p_est: np.ndarray, v_est: np.ndarray) -> dict[str, float]:
    """Velocity error rms [m/s] (3-D, world), final position error [m] (3-D, of the
    displacement since the start) and drift [% of the horizontal distance walked: the
    straight line from start to end, which the sway does not lengthen]."""
    if not len(t):
        return {"velocity_rms": float("nan"), "position_error_m": float("nan"),
                "drift_percent": float("nan"), "distance_m": 0.0}
    dv = np.linalg.norm(v_est - v_true, axis=1)
    e = (p_est - p_est[0]) - (p_true - p_true[0])
    dist = float(np.linalg.norm(p_true[-1, :2] - p_true[0, :2]))
    err = float(np.linalg.norm(e[-1]))
    return {"velocity_rms": float(np.sqrt(np.mean(dv**2))), "position_error_m": err,
            "drift_percent": 100.0 * err / dist if dist > 1e-6 else float("nan"),
            "distance_m": dist}


__all__ = ["BaseEstimator", "EstimatorConfig", "estimator_errors"]
