"""Gait settings of the closed-loop walking controller (timing, geometry, gains, weights)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aslb_coop.control.stance_sets import StanceSets
from aslb_coop.errors import InputError


@dataclass
class TaskGains:
    """PD gains of the whole-body tasks [1/s^2], [1/s] and their weights [-]; w_velocity:
    the weight of a horizontal base task toward the commanded velocity (gain kd_velocity
    [1/s]) and path (kp_path [1/s^2]) while walking (0: none, a biped's feet alone steer
    it)."""

    kp_att: float = 150.0
    kd_att: float = 25.0
    kp_height: float = 150.0
    kd_height: float = 25.0
    kp_swing: float = 900.0
    kd_swing: float = 60.0
    kp_ds: float = 60.0
    kd_ds: float = 15.0
    kd_joint: float = 2.0
    w_att: float = 100.0
    w_yaw_ss: float = 10.0
    w_yaw_ds: float = 100.0
    w_height: float = 100.0
    w_swing: float = 100.0
    w_ds: float = 20.0
    w_ds_sagittal: float = 10.0
    w_pitch_start: float = 100.0
    w_joint: float = 1e-3
    w_velocity: float = 0.0
    kd_velocity: float = 5.0
    kp_path: float = 2.0


@dataclass
class GaitConfig:
    """Walking gait. u_ref [m/s] in the initial heading frame F_I (x forward, y up, z right);
    T_S, T_D [s] single/double support; T_start [s] initial double support (the CoM is shifted
    over the first stance foot); height [m] of the base origin above the ground; width [m]
    nominal lateral step (period-2 H-LIP orbit), min_width [m] the smallest lateral distance a
    step may leave between the feet; swing_height [m], touchdown_speed [m/s], swing_land [-]
    (see :mod:`.swing`);
    retarget_until [-] fraction of the swing after which the foothold is frozen;
    lateral_gain [1/s] feedback of the lateral path error on the lateral velocity target;
    speed_gain, lateral_speed_gain [-] per-step integral gains of the step-average velocity
    error (sagittal; lateral, over two steps; the lateral path feedback already integrates);
    poles: eigenvalues of the H-LIP step-to-step loop (lateral_poles: of the lateral one,
    None: the same; default deadbeat, which a large push needs:
    with 0.3 the lateral recovery overshoots into a sway of several steps);
    max_reach [m] horizontal bound of
    the foothold relative to the CoM; first_swing: the leg that steps first;
    impact_aware: land along the velocity whose impact impulse is normal (:mod:`.impact`),
    its horizontal part at most landing_xy_max [m/s]; impact_on: the foot whose impulse is
    made normal ('landing' or 'stance'); predict_touchdown [-]: switch to double support when
    the descending swing foot is less than this many control periods from the ground (0: on
    the engine's contact only), from predict_from [-] of the swing on; slip_lift [m/s]: end a
    double support early when the trailing foot slides faster than this (0: never);
    foothold_rate_tau [s]: low-pass time constant of the retargeted foothold's rate fed to the
    swing velocity reference (negative: not fed); lateral_lookahead: widen a lateral step
    when the next one, by the other leg, would be clamped at min_width; yaw_rate [rad/s]: the
    commanded turning rate of the heading (positive: to the left); momentum_state: plan the
    foothold from the angular momentum about the stance contact (ALIP state) instead of the
    CoM velocity; timing_clamp [m]: land a swing early when its lateral step is cut by more
    than this by the no-crossing bound (0: never), timing_remaining [s] after now, at
    min_swing_ratio [-] of T_S at the soonest; height_range [m]: the base
    heights the robot's legs allow; stance: the contacts of each virtual foot (None: a
    biped, each foot its contact; :mod:`.stance_sets`); no_crossing: bound the lateral step
    by min_width (off for a trot, whose two virtual feet coincide); paper_reference: solve the
    paper's step QPs at every lift-off for the logged step reference (:mod:`.paper_planner`,
    the ASLB's model)."""

    u_ref: tuple[float, float, float] = (0.10, 0.0, 0.0)
    T_S: float = 0.20
    T_D: float = 0.03
    T_start: float = 0.70
    start_ratio: float = 0.3
    height: float = 0.30
    width: float = 0.08
    min_width: float = 0.05
    foot_z: float = 0.08
    swing_height: float = 0.035
    touchdown_speed: float = 0.15
    swing_land: float = 0.9
    retarget_until: float = 0.85
    lateral_gain: float = 0.5
    speed_gain: float = 0.6
    lateral_speed_gain: float = 0.0
    poles: tuple[float, float] = (0.0, 0.0)
    lateral_poles: tuple[float, float] | None = (0.0, 0.0)
    max_reach: float = 0.14
    first_swing: str = "left"
    impact_aware: bool = True
    impact_on: str = "landing"
    predict_touchdown: float = 1.5
    predict_from: float = 0.9
    slip_lift: float = 0.02
    landing_xy_max: float = 0.08
    foothold_rate_tau: float = 0.01
    lateral_lookahead: bool = False
    yaw_rate: float = 0.0
    momentum_state: bool = False
    timing_clamp: float = 0.0
    timing_remaining: float = 0.05
    min_swing_ratio: float = 0.6
    height_range: tuple[float, float] = (0.2, 0.36)
    stance: StanceSets | None = None
    no_crossing: bool = True
    paper_reference: bool = True
    gains: TaskGains = field(default_factory=TaskGains)

    def __post_init__(self) -> None:
        vals = [*self.u_ref, self.T_S, self.T_D, self.T_start, self.height, self.width,
                self.min_width, self.swing_height, self.touchdown_speed, self.yaw_rate]
        if not np.all(np.isfinite(vals)):
            raise InputError("gait parameters must be finite")
        lo, hi = self.height_range
        if not (self.T_S > 0 and self.T_D > 0 and self.T_start >= self.T_D
                and lo <= self.height <= hi and self.min_width > 0
                and (self.width >= self.min_width or not self.no_crossing)):
            raise InputError(f"gait: need T_S, T_D > 0, T_start >= T_D, height in [{lo:g}, "
                             f"{hi:g}] m, width >= min_width > 0")
        if self.impact_on not in ("landing", "stance") or not self.landing_xy_max >= 0:
            raise InputError("gait: impact_on must be 'landing' or 'stance', landing_xy_max >= 0")
        if self.first_swing not in ("right", "left"):
            raise InputError("first_swing must be 'right' or 'left'")


__all__ = ["GaitConfig", "TaskGains"]
