"""Holding a biped on its commanded path when the controller's model is wrong (opt-in).

Why the bipeds drift with a wrong model (masses +-10 %, CoMs +-1 cm): the controller's CoM is
off the true one by a few mm, so the H-LIP foot placement (:mod:`.foothold`) works on a CoM
state with a constant offset, a steady disturbance of the step-to-step map. What acts on it:

* the lateral path feedback of the placement law (``GaitConfig.lateral_gain``, 0.5 1/s) is
  proportional: it stops the drift at a path error of (disturbance speed) / gain, 8 cm for
  4 cm/s, reached in about 1 / gain = 2 s, a large part of a 20-step walk;
* the per-step speed integral (:func:`.gait_phase.speed_bias`) acts two steps late (the bias
  set at a touchdown moves the foothold of the next swing, whose stance is the step after),
  and a per-step integral gain g with a delay of d steps is stable only for
  g < :func:`critical_gain` (d) (0.618 for d = 2): the ASLB's ``speed_gain`` 0.6 is at 97 % of
  it and the model error's larger plant gain tips it into a limit cycle (the bias between its
  clamps, the forward speed between 0.02 and 0.27 m/s for 0.13), whose fast phases run the
  lateral steps into the no-crossing bound; Bolt's 0.15 is stable but settles in ~10 steps.

The fix, :func:`with_trunk_path`: the horizontal trunk task of the walker
(``TaskGains.w_velocity``, toward the commanded velocity with ``kd_velocity`` and the path with
``kp_path``, the trot's; off for the bipeds by default) acts every control tick through the
centre of pressure (the ASLB's soles, both robots' double supports), without the placement's
step delay, and its path term is the integral action on the velocity error; the per-step
integral's sagittal gain goes to :data:`STEP_GAIN`, half the critical gain (the ASLB's 0.6
down, Bolt's 0.15 up).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from aslb_coop.control.gait import GaitConfig


def critical_gain(delay: int) -> float:
    """The largest stable gain g of the per-step integral b_{k+1} = b_k - g b_{k-delay}
    (the plant's response ``delay`` >= 1 steps late): 2 sin(pi / (4 delay + 2)) [-], where a
    root of z^(d+1) - z^d + g = 0 reaches the unit circle (at angle pi / (2 d + 1))."""
    if delay < 1:
        raise ValueError(f"delay must be >= 1 step, got {delay}")
    return float(2.0 * np.sin(np.pi / (4 * delay + 2)))


def integral_loop_radius(gain: float, delay: int) -> float:
    """Spectral radius of b_{k+1} = b_k - gain b_{k-delay} (per step; < 1: it converges,
    the error shrinking by this factor a step)."""
    c = np.zeros(delay + 2)
    c[0], c[1], c[-1] = 1.0, -1.0, gain
    return float(np.abs(np.roots(c)).max())


#: the per-step speed integral's gain of :func:`with_trunk_path`: half the critical gain of a
#: two-step delay (a gain margin of 2 for the plant gain a wrong model changes) [-]
STEP_GAIN = 0.5 * critical_gain(2)


def with_trunk_path(gait: GaitConfig, weight: float = 10.0, kp_path: float = 8.0,
                    kd_velocity: float = 5.0, step_gain: float | None = STEP_GAIN,
                    lateral_step_gain: float | None = None) -> GaitConfig:
    """``gait`` with the horizontal trunk task on: weight [-], path gain kp_path [1/s^2] and
    velocity gain kd_velocity [1/s] (the trot's, :func:`.split_walk_robot.trot_gait`), and the
    per-step speed integral's sagittal gain at ``step_gain`` and lateral one at
    ``lateral_step_gain`` [-] (None: the gait's own; the ASLB's 0 and Bolt's 0.15 measured
    best: 0.31 brought a fall to the ASLB, whose soles already hold it sideways)."""
    gains = replace(gait.gains, w_velocity=float(weight), kp_path=float(kp_path),
                    kd_velocity=float(kd_velocity))
    lateral = gait.lateral_speed_gain if lateral_step_gain is None else lateral_step_gain
    return replace(gait, gains=gains, lateral_speed_gain=float(lateral),
                   speed_gain=float(gait.speed_gain if step_gain is None else step_gain))


__all__ = ["STEP_GAIN", "critical_gain", "integral_loop_radius", "with_trunk_path"]
