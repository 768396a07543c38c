"""Stance sets: the walker's feet as sets of contacts that step together (a virtual biped).

The walking controller (:mod:`.walker`) steps two *virtual feet*, 'right' and 'left'. A biped's
virtual foot is one contact. A trot's is a diagonal pair (FR + HL: 'right', FL + HR: 'left')
at the pair's midpoint, and each real foot lands at the virtual foothold plus its nominal
offset from that midpoint, in the heading frame (for a symmetric trunk the two offsets of a
pair cancel, so the midpoint of the real feet is the virtual foot).

Why a virtual biped rather than a second walker: the H-LIP step-to-step law, the gait's phase
events, the swing curve and the tasks are the biped's unchanged; only the mapping of one
virtual foot onto its contacts (the QP's stance flags, the force ramp of the unloading set,
one swing task per member) is per-robot data. A trot's two virtual feet coincide (both pairs'
midpoints are the trunk's centre), so its H-LIP lateral orbit has zero width and no
no-crossing bound between virtual feet; real feet cannot cross while the virtual foothold
stays within half the hip spacing of the midline (measured by :func:`order_margin`).

The closed-loop runner logs and measures 'right' and 'left': :mod:`.virtual_feet` gives it
the virtual feet's position, contact, force and QP force. This module imports nothing heavy
(the gait configuration holds a :class:`StanceSets`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

VIRTUAL_FEET = ("right", "left")


@dataclass(frozen=True)
class StanceSets:
    """``members``: virtual foot ('right' | 'left') -> the contacts that step with it;
    ``offsets``: contact -> its nominal horizontal offset (forward, left) [m] from its
    virtual foot in the heading frame (absent: zero)."""

    members: dict[str, tuple[str, ...]] = field(
        default_factory=lambda: {"right": ("right",), "left": ("left",)})
    offsets: dict[str, tuple[float, float]] = field(default_factory=dict)

    @property
    def trivial(self) -> bool:
        """Each virtual foot is the contact of its own name (a biped)."""
        return all(m == (v,) for v, m in self.members.items())

    def offset(self, contact: str) -> np.ndarray:
        return np.asarray(self.offsets.get(contact, (0.0, 0.0)), dtype=float)

    def expand(self, flags: dict[str, bool]) -> dict[str, bool]:
        """Per-virtual-foot flags as per-contact flags."""
        return {c: flags[v] for v, m in self.members.items() for c in m}

    def any_contact(self, contact: dict[str, bool]) -> dict[str, bool]:
        """Per-contact contact flags with each virtual foot's (any member touches)."""
        out = dict(contact)
        for v, m in self.members.items():
            out[v] = out.get(v, False) or any(contact.get(c, False) for c in m)
        return out


BIPED = StanceSets()


def trot_sets(feet_xy: dict[str, np.ndarray]) -> StanceSets:
    """The trot's diagonal pairs from the standing feet (x forward, y left, base frame [m]):
    the front-left foot with the hind-right one ('left'), front-right with hind-left
    ('right'); offsets from each pair's midpoint."""
    if len(feet_xy) != 4:
        raise ValueError("a trot needs four feet")
    names = sorted(feet_xy, key=lambda c: (-feet_xy[c][0], -feet_xy[c][1]))
    front, hind = sorted(names[:2], key=lambda c: -feet_xy[c][1]), sorted(
        names[2:], key=lambda c: -feet_xy[c][1])
    pairs: dict[str, tuple[str, ...]] = {"left": (front[0], hind[1]),
                                         "right": (front[1], hind[0])}
    offsets = {}
    for m in pairs.values():
        mid = 0.5 * (np.asarray(feet_xy[m[0]])[:2] + np.asarray(feet_xy[m[1]])[:2])
        for c in m:
            d = np.asarray(feet_xy[c])[:2] - mid
            offsets[c] = (float(d[0]), float(d[1]))
    return StanceSets(pairs, offsets)


def order_margin(feet: dict[str, np.ndarray], sets: StanceSets, yaw: float) -> float:
    """How far [m] the feet (world) are from leaving their nominal order in the heading frame
    of ``yaw`` [rad]: the smallest lateral gap of the two feet at each end (front, hind) and
    sagittal gap of the two on each side, signed by the nominal offsets (<= 0: crossed; inf
    without offsets)."""
    c, s = np.cos(yaw), np.sin(yaw)
    H = np.array([[c, s], [-s, c]])
    loc = {k: H @ np.asarray(p)[:2] for k, p in feet.items() if k in sets.offsets}
    names = list(loc)
    out = float("inf")
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            d0 = sets.offset(a) - sets.offset(b)
            for ax in (0, 1):  # same end (or side): the other axis' order must hold
                if abs(d0[1 - ax]) < 0.25 * abs(d0[ax]):
                    out = min(out, float((loc[a] - loc[b])[ax] * np.sign(d0[ax])))
    return out


__all__ = ["BIPED", "VIRTUAL_FEET", "StanceSets", "order_margin", "trot_sets"]
