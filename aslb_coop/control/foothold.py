"""The H-LIP foothold of a swing from the measured CoM state (:mod:`.hlip`), as pure functions.

All horizontal quantities are in the heading frame H (x forward, y left): the CoM relative to
the stance foot, its velocity (or the ALIP-equivalent velocity of the angular momentum about
the stance contact), the velocity target and the lateral path error. The sagittal step follows
the period-1 orbit, the lateral one the period-2 orbit of the step width; the feet may not cross
(minimum width) and the step is bounded by the kinematic reach about the predicted CoM.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aslb_coop.control.gait import GaitConfig
from aslb_coop.control.hlip import Hlip


@dataclass(frozen=True)
class FootholdPlan:
    """foothold (3,) world [m]; xs, ys the predicted (position [m], velocity [m/s]) at
    touchdown, heading frame; lateral_clamp [m] how much the no-crossing bound cut the step."""

    foothold: np.ndarray
    xs: np.ndarray
    ys: np.ndarray
    lateral_clamp: float


def momentum_velocity(com: np.ndarray, vcom: np.ndarray, k_com: np.ndarray, mass: float,
                      p_stance: np.ndarray, H: np.ndarray) -> np.ndarray:
    """The LIP velocity equivalent of the angular momentum about the stance contact,
    ``L = k_G + m (c - p) x v_c`` (ALIP state): (L_y, -L_x) / (m z) in the heading frame
    H [m/s]; it counts the legs' own momentum, which the CoM velocity alone misses."""
    r = com - p_stance
    L = k_com + mass * np.cross(r, vcom)
    Lh = H.T @ L[:2]
    return np.array([Lh[1], -Lh[0]]) / (mass * max(float(r[2]), 1e-3))


def widen_for_clamped_next(hl: Hlip, min_width: float, ys: np.ndarray, uy: float, side: int,
                           orbit: dict) -> float:
    """Lateral step uy [m] widened (never narrowed) when the next step, by the other leg,
    would hit the minimum width (the feet may not cross): this step is then chosen so that
    the state after both, the next one clamped, is nearest (position, velocity / lam) to
    the orbit; H-LIP step-to-step map x+ = A x + B u."""
    A, B = hl.A, hl.B
    x1 = A @ ys + B * uy
    xo1, uo1 = orbit[-side]
    u1 = hl.step(x1, xo1, uo1)
    u1c = max(u1, min_width) if -side > 0 else min(u1, -min_width)
    if u1c == u1:
        return uy
    W = np.diag([1.0, 1.0 / hl.lam])
    g = W @ (A @ B)
    r = W @ (orbit[side][0] - A @ A @ ys - B * u1c)
    u_ls = float(g @ r / (g @ g))
    return max(uy, u_ls) if side > 0 else min(uy, u_ls)


def hlip_foothold(cfg: GaitConfig, hl: Hlip, hl_lat: Hlip, H: np.ndarray, stance_xy: np.ndarray,
                  r: np.ndarray, vc: np.ndarray, t_left: float, v_ref: np.ndarray,
                  path_lat: float, side: int, ground_z: float) -> FootholdPlan:
    """Foothold of the swing on ``side`` (+1 left, -1 right) from the CoM r [m] relative to the
    stance foot at stance_xy [m] (world) and its velocity vc [m/s], both heading frame H (2, 2),
    predicted t_left [s] ahead to touchdown; v_ref [m/s] the velocity target, path_lat [m] the
    lateral CoM path error (heading frame); the foothold on the ground at ground_z [m]."""
    xs = hl.predict(np.array([r[0], vc[0]]), t_left)
    ys = hl.predict(np.array([r[1], vc[1]]), t_left)
    vy_d = v_ref[1] - cfg.lateral_gain * path_lat
    x_star, u_star = hl.orbit1(float(v_ref[0]))
    ux = hl.step(xs, x_star, u_star)
    xo, uo = hl_lat.orbit2(vy_d, cfg.width)[side]
    orbit = hl_lat.orbit2(vy_d, cfg.width)
    uy = hl_lat.step(ys, xo, uo)
    if cfg.lateral_lookahead:
        uy = widen_for_clamped_next(hl_lat, cfg.min_width, ys, uy, side, orbit)
    wanted = uy
    if cfg.no_crossing:
        uy = max(uy, cfg.min_width) if side > 0 else min(uy, -cfg.min_width)
    lateral_clamp = abs(uy - wanted)  # the feet may not cross: how much was cut [m]
    uy = float(np.clip(uy, -0.30, 0.30))
    # kinematic reach of the foothold relative to the predicted CoM at touchdown
    com_td = np.array([xs[0], ys[0]])
    step = np.array([ux, uy])
    rel = step - com_td
    rel[0] = np.clip(rel[0], -cfg.max_reach, cfg.max_reach)
    step[0] = com_td[0] + rel[0]
    out = np.empty(3)
    out[:2] = stance_xy + H @ step
    out[2] = ground_z
    return FootholdPlan(out, xs, ys, lateral_clamp)


__all__ = ["FootholdPlan", "hlip_foothold", "momentum_velocity", "widen_for_clamped_next"]
