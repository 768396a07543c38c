"""The sensors a legged robot has, sampled at the control rate: an IMU on the base, joint
encoders and (optionally) foot contact switches. The controller sees only these readings
(:class:`SensorReading`), never the engine's state.

Defaults (:class:`SensorParams`) are datasheet-like:

* gyro: Bosch BMI088 (BST-BMI088-DS001), output noise density 0.014 deg/s/sqrt(Hz)
  (2.4e-4 rad/s/sqrt(Hz)); bias random walk 1e-5 rad/s/sqrt(s) and a residual turn-on bias
  of 0.1 deg/s (after a standstill calibration; the part's raw offset is +-1 deg/s);
* accelerometer: BMI088, noise density 175 ug/sqrt(Hz) (1.7e-3 m/s^2/sqrt(Hz)); bias random
  walk 1e-4 m/s^2/sqrt(s), residual turn-on bias 2 mg (raw offset +-20 mg);
* encoders: an optical 5000-line encoder read in quadrature on the motor behind a 9:1
  gearbox (ODRI / Solo / Bolt actuator): 180 000 counts per joint turn (3.5e-5 rad), plus
  2e-5 rad of white noise (backlash, shaft compliance);
* joint velocities: backward finite difference of the encoder angles, then a first-order
  low-pass at 100 Hz;
* contact switches (off by default): normal force above 5 N, read one tick late.

Discrete white noise at rate f [Hz] from a density n [unit/sqrt(Hz)]: std n sqrt(f); a bias
random walk of density s [unit/sqrt(s)] grows as s sqrt(t). The IMU reports the mean over the
last control period (its integrated delta-angle and delta-velocity outputs): the gyro
log(R_prev^T R) / dt, the accelerometer R_prev^T ((v_W - v_W,prev) / dt - g) (coning and
sculling neglected).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import pinocchio as pin

from aslb_coop.errors import InputError

GRAVITY = np.array([0.0, 0.0, -9.81])


@dataclass(frozen=True)
class ImuParams:
    """Gyro [rad/s] and accelerometer [m/s^2]: white-noise densities (per sqrt(Hz)), bias
    random walks (per sqrt(s)), turn-on bias std."""

    gyro_noise_density: float = 2.4e-4
    gyro_bias_walk: float = 1e-5
    gyro_bias0: float = 1.7e-3
    accel_noise_density: float = 1.7e-3
    accel_bias_walk: float = 1e-4
    accel_bias0: float = 0.02


@dataclass(frozen=True)
class EncoderParams:
    """Encoder resolution [rad] (0: none), white noise std [rad], and the cut-off [Hz] of the
    low-pass on the finite-difference joint velocity (0: none)."""

    resolution: float = 2.0 * np.pi / 180000.0
    noise: float = 2e-5
    velocity_cutoff: float = 100.0


@dataclass(frozen=True)
class ContactSwitchParams:
    """Foot switches: on, normal-force threshold [N], delay [control ticks]."""

    enabled: bool = False
    threshold: float = 5.0
    delay: int = 1


@dataclass(frozen=True)
class SensorParams:
    """The robot's sensors; ``ideal``: the controller reads the engine state (today's
    privileged path, for comparison)."""

    imu: ImuParams = field(default_factory=ImuParams)
    encoder: EncoderParams = field(default_factory=EncoderParams)
    switches: ContactSwitchParams = field(default_factory=ContactSwitchParams)
    ideal: bool = False

    def __post_init__(self) -> None:
        for group in (self.imu, self.encoder):
            for k, val in group.__dict__.items():
                if not (np.isfinite(val) and val >= 0):
                    raise InputError(f"sensor parameter {k} must be a finite number >= 0, "
                                     f"got {val}")
        s = self.switches
        if not (np.isfinite(s.threshold) and s.threshold >= 0 and s.delay >= 0):
            raise InputError("contact switches need a threshold >= 0 [N] and a delay >= 0")


#: the field of each --sensors key (``default``, ``ideal``, or ``default,KEY=VALUE,...``)
SPEC_KEYS = {"gyro_noise": ("imu", "gyro_noise_density"), "gyro_walk": ("imu", "gyro_bias_walk"),
             "gyro_bias": ("imu", "gyro_bias0"), "accel_noise": ("imu", "accel_noise_density"),
             "accel_walk": ("imu", "accel_bias_walk"), "accel_bias": ("imu", "accel_bias0"),
             "encoder_res": ("encoder", "resolution"), "encoder_noise": ("encoder", "noise"),
             "velocity_cutoff": ("encoder", "velocity_cutoff"),
             "switches": ("switches", "enabled")}


def parse_sensors(text: str) -> SensorParams:
    """``ideal`` | ``default`` | ``default,KEY=VALUE,...`` (keys :data:`SPEC_KEYS`;
    ``switches=1`` turns the foot switches on); InputError (one line) otherwise."""
    parts = [s.strip() for s in str(text).split(",")]
    if parts[0] == "ideal" and len(parts) == 1:
        return SensorParams(ideal=True)
    if parts[0] != "default":
        raise InputError(f"--sensors must be 'ideal', 'default' or 'default,KEY=VALUE,...', "
                         f"got '{text}'")
    groups: dict[str, dict] = {"imu": {}, "encoder": {}, "switches": {}}
    for item in parts[1:]:
        key, sep, val = item.partition("=")
        if not sep or key not in SPEC_KEYS:
            raise InputError(f"--sensors: '{item}' is not KEY=VALUE with KEY one of "
                             f"{', '.join(SPEC_KEYS)}")
        try:
            x = float(val)
        except ValueError:
            raise InputError(f"--sensors: {key} must be a number, got '{val}'") from None
        if not (np.isfinite(x) and x >= 0):
            raise InputError(f"--sensors: {key} must be a finite number >= 0, got {val}")
        g, name = SPEC_KEYS[key]
        groups[g][name] = bool(x) if g == "switches" else x
    base = SensorParams()
    return SensorParams(imu=replace(base.imu, **groups["imu"]),
                        encoder=replace(base.encoder, **groups["encoder"]),
                        switches=replace(base.switches, **groups["switches"]))


@dataclass
class SensorReading:
    """One control tick's measurements: gyro [rad/s] and accelerometer [m/s^2] in the base
    frame, joint angles [rad] and velocities [rad/s] (the robot's lumped joint order), foot
    switches (None when off)."""

    t: float
    gyro: np.ndarray
    accel: np.ndarray
    joints: np.ndarray
    joint_rates: np.ndarray
    switches: dict[str, bool] | None = None


def white_std(density: float, rate: float) -> float:
    """Per-sample std of white noise of ``density`` [unit/sqrt(Hz)] sampled at ``rate`` [Hz]."""
    return float(density * np.sqrt(rate))


def quantise(x: np.ndarray, resolution: float) -> np.ndarray:
    """Round to the nearest multiple of ``resolution`` (0: unchanged)."""
    return x if resolution <= 0 else np.round(x / resolution) * resolution


class Sensors:
    """``reading = sensors(t, R, v_world, joints, normal_forces)`` once per control period
    ``dt`` [s] from the true base orientation R (world <- base), base-origin velocity [m/s]
    (world) and joint angles [rad]; seeded."""

    def __init__(self, params: SensorParams, dt: float, n_joints: int, seed: int = 0) -> None:
        self.p, self.dt = params, float(dt)
        self.rng = np.random.default_rng(seed)
        imu = params.imu
        self.b_g = self.rng.normal(0.0, imu.gyro_bias0, 3)
        self.b_a = self.rng.normal(0.0, imu.accel_bias0, 3)
        self.prev: tuple[np.ndarray, np.ndarray] | None = None
        self.q_prev: np.ndarray | None = None
        self.rate = np.zeros(n_joints)
        self.switch_log: list[dict[str, bool]] = []

    def __call__(self, t: float, R: np.ndarray, v_world: np.ndarray, joints: np.ndarray,
                 normal_forces: dict[str, float] | None = None) -> SensorReading:
        imu, enc, dt, rng = self.p.imu, self.p.encoder, self.dt, self.rng
        R_prev, v_prev = self.prev if self.prev is not None else (R, v_world)
        w_true = pin.log3(R_prev.T @ R) / dt
        f_true = R_prev.T @ ((v_world - v_prev) / dt - GRAVITY)
        self.prev = (R.copy(), np.array(v_world, dtype=float))
        self.b_g = self.b_g + rng.normal(0.0, imu.gyro_bias_walk * np.sqrt(dt), 3)
        self.b_a = self.b_a + rng.normal(0.0, imu.accel_bias_walk * np.sqrt(dt), 3)
        gyro = w_true + self.b_g + rng.normal(0.0, white_std(imu.gyro_noise_density, 1 / dt), 3)
        accel = f_true + self.b_a + rng.normal(0.0, white_std(imu.accel_noise_density, 1 / dt),
                                               3)
        qj = quantise(np.asarray(joints, dtype=float) + rng.normal(0.0, enc.noise, len(joints)),
                      enc.resolution)
        if self.q_prev is not None:
            raw = (qj - self.q_prev) / dt
            a = 1.0 if enc.velocity_cutoff <= 0 else dt / (dt + 1 / (2 * np.pi *
                                                                       enc.velocity_cutoff))
            self.rate = (1.0 - a) * self.rate + a * raw
        self.q_prev = qj
        switches = None
        sw = self.p.switches
        if sw.enabled and normal_forces is not None:
            self.switch_log.append({k: bool(f > sw.threshold) for k, f in normal_forces.items()})
            switches = self.switch_log[max(0, len(self.switch_log) - 1 - sw.delay)]
        return SensorReading(t, gyro, accel, qj, self.rate.copy(), switches)


__all__ = ["ContactSwitchParams", "EncoderParams", "GRAVITY", "ImuParams", "SensorParams",
           "SensorReading", "Sensors", "parse_sensors", "quantise", "white_std"]
