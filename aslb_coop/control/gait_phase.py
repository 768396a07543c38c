"""The gait's phase state and the events that move it, as pure functions.

Phases: 'start' (an initial double support that moves the CoM over the first stance foot),
'ss' single support of T_S, 'ds' double support of T_D. A swing ends at touchdown (contact, or
the descending foot predicted at the ground before the next tick), lands early when the H-LIP
asks for a lateral step the no-crossing bound cuts (timing adaptation), and a double support
ends early when the trailing foot slides.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aslb_coop.control.gait import GaitConfig


@dataclass
class PhaseState:
    """Where the gait is: phase 'start' | 'ds' | 'ss', its start time [s] and duration [s],
    the swing leg (or the next one in double support), lift-off point and foothold [m]."""

    phase: str = "start"
    t0: float = 0.0
    T: float = 0.0
    swing: str = "left"
    p0: np.ndarray = field(default_factory=lambda: np.zeros(3))
    foothold: np.ndarray = field(default_factory=lambda: np.zeros(3))
    steps: int = 0
    touchdowns: list[float] = field(default_factory=list)


def adapted_swing_duration(cfg: GaitConfig, T: float, el: float, lateral_clamp: float) -> float:
    """Step timing adaptation: when the lateral step the H-LIP asks for would cross the
    feet (cut by lateral_clamp [m], more than ``cfg.timing_clamp``), land this swing (duration
    T [s], el [s] into it) early, at ``cfg.min_swing_ratio`` of T_S at the soonest: the next
    step, by the other leg, can then go where this one could not, one divergence period
    sooner."""
    if cfg.timing_clamp <= 0.0 or lateral_clamp <= cfg.timing_clamp:
        return T
    return max(min(T, el + cfg.timing_remaining), cfg.min_swing_ratio * cfg.T_S)


def foothold_rate(rate: np.ndarray, d: np.ndarray, dt: float, tau: float) -> np.ndarray:
    """Low-passed rate [m/s] of the retargeted foothold that moved by d [m] over dt [s] (time
    constant tau [s]; tau < 0: the rate is held): the swing velocity reference carries it, so
    the swing foot follows a foothold that moves instead of lagging it by kd / kp times its
    speed."""
    if tau < 0.0:
        return rate
    a = dt / (dt + tau)
    return (1.0 - a) * rate + a * d / dt


def trailing_slides(cfg: GaitConfig, phase: str, foot_vel: np.ndarray) -> bool:
    """In double support, the foot about to lift slides (horizontal speed of foot_vel above
    ``cfg.slip_lift`` [m/s]): lift it now rather than drag it through the phase (not
    while turning: the unloading foot then carries the yaw couple to the end)."""
    if phase != "ds" or cfg.slip_lift <= 0.0 or cfg.yaw_rate != 0.0:
        return False  # turning: the double support is where the yaw is made, keep it all
    return float(np.hypot(*foot_vel[:2])) > cfg.slip_lift


def touchdown_imminent(cfg: GaitConfig, el: float, T: float, foot_p: np.ndarray,
                       foot_vel: np.ndarray, ground_z: float, dt: float) -> bool:
    """Late in the swing (el [s] of T [s], from ``predict_from`` of it), the swing foot,
    descending, reaches the ground before the next tick (period dt [s]): switch to double
    support now, so that the torques acting at the contact are the ones that hold both feet
    inside the friction pyramid (not the swing's)."""
    if cfg.predict_touchdown <= 0.0 or el < cfg.predict_from * T:
        return False
    vz = float(foot_vel[2])
    gap = float(foot_p[2] - ground_z)
    return vz < -0.02 and gap < -vz * cfg.predict_touchdown * dt


def speed_bias(cfg: GaitConfig, v_bias: np.ndarray, H: np.ndarray, v_ref: np.ndarray,
               t: float, com_xy: np.ndarray, td_log: list[tuple[float, np.ndarray]]
               ) -> np.ndarray:
    """Per-step integral action on the velocity target of the placement law (clamped):
    the sagittal error of the last step, the lateral one over the last two steps (one
    period of the lateral sway), both heading frame H (2, 2); v_ref [m/s] the heading-frame
    target, td_log the (time [s], CoM [m]) of the touchdowns before this one at t [s]."""
    (t1, c1), (t2, c2) = td_log[-2], td_log[-3]
    vx = (H.T @ (com_xy - c1[:2]))[0] / max(t - t1, 1e-6)
    vy = (H.T @ (com_xy - c2[:2]))[1] / max(t - t2, 1e-6)
    err = v_ref - np.array([vx, vy])
    err[1] *= cfg.lateral_speed_gain / max(cfg.speed_gain, 1e-12)
    return np.clip(v_bias + cfg.speed_gain * err, -0.15, 0.15)


__all__ = ["PhaseState", "adapted_swing_duration", "foothold_rate", "speed_bias",
           "touchdown_imminent", "trailing_slides"]
