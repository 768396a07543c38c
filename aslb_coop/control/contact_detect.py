"""Contact detection from the estimated foot force and the gait phase (not the engine's flags).

Foot force from the joint torques: a leg agent's joint rows of eq. (28) read
``M_j a + h_j = tau_j + J_j^T f`` (the interface wrench acts on its root rows only); with the
leg's acceleration neglected (quasi-static), ``f = J_j^{-T} (h_j - tau_j)`` [N] (world), from
the controller's model at the estimated state and the torques it commanded.

The gait phase gates it (:class:`ContactDetector`): a scheduled stance foot stays in contact
while its normal force exceeds ``off`` x the weight (the trailing foot of a double support
is unloaded, then dropped); a foot not in contact (the swing foot, past ``min_swing`` of the
swing, or a stance foot that lost its load) is in contact again when the normal force
exceeds ``on`` x the weight or its foot switch (if any) closes. A swing foot that lands
softly carries no load until the controller gives it one, so a swing foot past
``late_swing`` of its swing that has stopped descending (vertical speed above ``-v_stop``
[m/s]; the swing's own landing descends at its touchdown speed) less than ``gap`` [m] above
the stance foot (leg kinematics) is also in contact: the ground under it is unknown, so
``gap`` is the largest step up it takes for ground (3 cm; a 4 mm gap, flat ground, kept
the ASLB swinging on bumps of 1 cm).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aslb_coop.wbc.layout import WbcLayout
from aslb_coop.wbc.terms import ModelTerms


def foot_forces(terms: ModelTerms, layout: WbcLayout, tau: np.ndarray) -> dict[str, np.ndarray]:
    """Quasi-static foot force [N] (world) of every point contact from the torques ``tau``."""
    out = {}
    for c, k in zip(layout.contacts, layout.contact_agent, strict=True):
        rows = [(d, j) for j, (a, d) in enumerate(layout.tau_dofs) if a == k]
        dofs = [d for d, _ in rows]
        tj = np.asarray(tau, float)[[j for _, j in rows]]
        ct = terms.contact(c.name)
        Jj = ct.J[:3, dofs]
        out[c.name] = np.linalg.lstsq(Jj.T, terms.h[k][dofs] - tj, rcond=None)[0]
    return out


@dataclass(frozen=True)
class DetectorParams:
    """Normal-force thresholds [fraction of the weight] and the earliest touchdown
    [fraction of the swing]."""

    on: float = 0.4
    off: float = 0.05
    min_swing: float = 0.7
    late_swing: float = 0.9
    gap: float = 0.03
    v_stop: float = 0.02


class ContactDetector:
    """``contact = detector(stance, swing, swing_fraction, f_normal, switches)``."""

    def __init__(self, weight: float, legs: tuple[str, ...],
                 params: DetectorParams | None = None) -> None:
        self.p = params or DetectorParams()
        self.weight = float(weight)
        self.state = {leg: True for leg in legs}

    def __call__(self, stance: dict[str, bool], swing_fraction: float,
                 f_normal: dict[str, float],
                 switches: dict[str, bool] | None = None,
                 height: dict[str, float] | None = None,
                 vz: dict[str, float] | None = None) -> dict[str, bool]:
        p, w = self.p, self.weight
        for leg, sched in stance.items():
            fz = float(f_normal.get(leg, 0.0))
            sw = bool(switches.get(leg, False)) if switches else False
            loaded = fz > (p.off if self.state[leg] else p.on) * w or sw   # hysteresis
            landed = (not sched and swing_fraction >= p.late_swing and height is not None
                      and height.get(leg, np.inf) < p.gap
                      and (vz is None or vz.get(leg, 0.0) > -p.v_stop))
            self.state[leg] = (loaded or landed) and (sched or swing_fraction >= p.min_swing)
        return dict(self.state)


__all__ = ["ContactDetector", "DetectorParams", "foot_forces"]
