"""The paper's step QPs, re-solved every step from the measured state with soft bounds.

At every lift-off: the contact-phase LIPM QP (30)-(36) from the measured CoM state relative to
the stance foot (F_B x-z, measured velocity), over ``Np`` phases with the current-phase horizon
searched in [Nn_min, Nn] (the step timing it proposes), and the swing Bezier QP (39)-(41) from
the swing foot to the foothold of the placement law (F_B). Bounds (35), (40) are soft
(:mod:`aslb_coop.walking.soft`, weight ``slack_weight``), so a plan always exists; the
largest slack [m] is reported. The plans are the step references logged next to the
simulation (plan vs simulation); the executed foothold is the H-LIP feedback law's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from aslb_coop.walking.config import WalkConfig
from aslb_coop.walking.contact_qp import plan_contact
from aslb_coop.walking.swing_qp import plan_swing

LEG_INDEX = {"right": 2, "left": 3}


@dataclass
class StepReference:
    """One step's paper plan: next foothold (world) [m], proposed step duration [s], swing
    Bezier samples (world) [m], contact and swing slacks [m]."""

    foothold: np.ndarray
    duration: float
    swing: np.ndarray
    contact_slack: float
    swing_slack: float


class PaperPlanner:
    """Builds the WalkConfig of the running gait and solves both QPs per step."""

    def __init__(self, T_step: float, T_swing: float, width: float, height: float,
                 com_body: np.ndarray, mu: float, u_ref, slack_weight: float = 1e6,
                 samples: int = 5) -> None:
        common: dict[str, Any] = dict(Np=4, Nn=samples + 1, Nn_min=samples - 1, Nn_future=samples,
                      r2_0=(0.0, -height, 0.5 * width), r3_0=(0.0, -height, -0.5 * width),
                      com_offset=tuple(float(x) for x in com_body), mu=mu,
                      u_ref=tuple(float(x) for x in u_ref), swing_height=0.035)
        self.contact_cfg = WalkConfig(dt=T_step / samples, **common)
        self.swing_cfg = WalkConfig(dt=T_swing / samples, **common)
        self.samples = samples
        self.slack_weight = slack_weight
        self.slack_max = 0.0

    def plan(self, R: np.ndarray, p_base: np.ndarray, com: np.ndarray, vcom: np.ndarray,
             stance: str, p_stance: np.ndarray, swing: str, p_swing: np.ndarray,
             foothold: np.ndarray, u_ref_xz: np.ndarray) -> StepReference | None:
        """Both QPs from the measured state (world inputs, F_B inside); None if unsolved."""
        dr = R.T @ (p_stance - com)
        vb = R.T @ vcom
        x0 = np.array([dr[0], dr[2], -vb[0], -vb[2]])
        cp = plan_contact(self.contact_cfg, x0, LEG_INDEX[stance], np.asarray(u_ref_xz),
                          fix_velocity=True, slack_weight=self.slack_weight)
        if isinstance(cp, tuple):
            return None
        nf = cp.next_foothold
        com_b = R.T @ (com - p_base)
        fh_b = com_b + np.array([nf[0], 0.0, nf[1]])
        fh = p_base + R @ fh_b
        fh[2] = p_stance[2]
        start = R.T @ (p_swing - p_base)
        goal = R.T @ (foothold - p_base)
        sw = plan_swing(self.swing_cfg, start, goal, LEG_INDEX[swing], self.samples,
                        slack_weight=self.slack_weight)
        swing_world = p_base + sw.positions @ R.T
        self.slack_max = max(self.slack_max, cp.slack, sw.slack)
        return StepReference(fh, cp.Nn * self.contact_cfg.dt, swing_world, cp.slack, sw.slack)


__all__ = ["PaperPlanner", "StepReference"]
