"""The balance pose: ``--pose SPEC`` and the references it gives at time t.

SPEC is comma-separated ``KEY=VALUE`` items:

* ``z=A`` [m]: CoM height sinusoid of amplitude A about the standing height;
* ``roll=A``, ``pitch=A``, ``yaw=A`` [deg]: sinusoids of the chest's (Talos: ``torso_2_link``;
  others: the base) orientation about the world x, y, z axes, composed as
  ``Rz(yaw s) Ry(pitch s) Rx(roll s) R0`` with ``s = sin(2 pi f t)``;
* ``f=HZ``: their frequency (default 0.5 Hz);
* ``JOINT=RAD``: a posture target for a joint, reached with a smooth 1 s ramp; it must be
  inside the joint's limits (InputError otherwise).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from aslb_coop.control.balance_robot import Reference
from aslb_coop.errors import InputError

SINE_KEYS = ("z", "roll", "pitch", "yaw")


@dataclass(frozen=True)
class PoseSpec:
    """Sinusoid amplitudes ``z`` [m], ``roll``/``pitch``/``yaw`` [rad], frequency ``f``
    [Hz], and static joint targets [rad] (name -> value)."""

    z: float = 0.0
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    f: float = 0.5
    joints: dict[str, float] = field(default_factory=dict)
    ramp: float = 1.0

    @property
    def moving(self) -> bool:
        return any(getattr(self, k) != 0.0 for k in SINE_KEYS)


def parse_pose(spec: str | None, model: pin.Model, joints: list[str]) -> PoseSpec:
    """``--pose`` SPEC -> PoseSpec; InputError (one line) on a malformed item, an unknown
    joint or a value outside the joint's limits."""
    if spec is None or not str(spec).strip():
        return PoseSpec()
    vals: dict[str, float] = {}
    targets: dict[str, float] = {}
    for item in str(spec).split(","):
        key, sep, text = item.partition("=")
        key = key.strip()
        try:
            x = float(text)
        except ValueError:
            x = float("nan")
        if not sep or not key or not np.isfinite(x):
            raise InputError(f"--pose '{item}': expected KEY=NUMBER (z=M, roll/pitch/yaw=DEG, "
                             "f=HZ or JOINT=RAD)")
        if key in SINE_KEYS or key == "f":
            vals[key] = x
            continue
        if key not in joints:
            raise InputError(f"--pose '{item}': '{key}' is not an actuated joint of the robot "
                             "(nor z, roll, pitch, yaw, f)")
        iq = model.joints[model.getJointId(key)].idx_q
        lo, hi = float(model.lowerPositionLimit[iq]), float(model.upperPositionLimit[iq])
        if not lo <= x <= hi:
            raise InputError(f"--pose '{item}': {x:g} rad is outside the limits of '{key}' "
                             f"[{lo:.4g}, {hi:.4g}] rad")
        targets[key] = x
    f = vals.get("f", 0.5)
    if not 0.0 < f <= 5.0:
        raise InputError(f"--pose: f must be in (0, 5] Hz, got {f:g}")
    if abs(vals.get("z", 0.0)) > 0.2:
        raise InputError(f"--pose: |z| must be <= 0.2 m, got {vals['z']:g}")
    for k in ("roll", "pitch", "yaw"):
        if abs(vals.get(k, 0.0)) > 45.0:
            raise InputError(f"--pose: |{k}| must be <= 45 deg, got {vals[k]:g}")
    return PoseSpec(vals.get("z", 0.0), np.radians(vals.get("roll", 0.0)),
                    np.radians(vals.get("pitch", 0.0)), np.radians(vals.get("yaw", 0.0)), f,
                    targets)


def _rotation(p: PoseSpec, t: float, R0: np.ndarray) -> np.ndarray:
    s = np.sin(2 * np.pi * p.f * t)
    return (pin.utils.rotate("z", p.yaw * s) @ pin.utils.rotate("y", p.pitch * s)
            @ pin.utils.rotate("x", p.roll * s) @ R0)


def _omega(p: PoseSpec, t: float, R0: np.ndarray, dt: float = 1e-4) -> np.ndarray:
    return pin.log3(_rotation(p, t + dt, R0) @ _rotation(p, t - dt, R0).T) / (2 * dt)


def pose_reference(p: PoseSpec, t: float, com0: np.ndarray, R0: np.ndarray,
                   q0: np.ndarray, model: pin.Model, dt: float = 1e-4) -> Reference:
    """The targets at t [s] about the standing CoM ``com0``, chest rotation ``R0`` and
    posture ``q0``."""
    w = 2 * np.pi * p.f
    s, c = np.sin(w * t), np.cos(w * t)
    com = com0 + np.array([0.0, 0.0, p.z * s])
    vcom = np.array([0.0, 0.0, p.z * w * c])
    acom = np.array([0.0, 0.0, -p.z * w * w * s])
    R = _rotation(p, t, R0)
    om = _omega(p, t, R0)
    dom = (_omega(p, t + dt, R0) - _omega(p, t - dt, R0)) / (2 * dt)
    q = np.array(q0, dtype=float)
    if p.joints:
        a = min(max(t / p.ramp, 0.0), 1.0)
        ramp = a * a * (3.0 - 2.0 * a)
        for name, x in p.joints.items():
            iq = model.joints[model.getJointId(name)].idx_q
            q[iq] = q0[iq] + ramp * (x - q0[iq])
    return Reference(com, vcom, acom, R, om, dom, q)


__all__ = ["SINE_KEYS", "PoseSpec", "parse_pose", "pose_reference"]
