"""Unilateral Coulomb point contact of a foot with the ground: the plane z = ground_z, or a
terrain (anything with ``height(x, y)`` [m] and unit upward ``normal(x, y)``, e.g.
:class:`aslb_coop.engines.terrain.Terrain`) on it.

The ground under a foot point p is the terrain's tangent plane at (p_x, p_y) (:func:`ground_under`:
its height and normal n, e_z on the plane). Modes: ``free`` (no force), ``stick`` (3 rows:
the foot point held at its anchor, the ground point under it), ``slide`` (1 row: the normal
velocity/acceleration, n . (p - ground point) held at 0; the force is f_n (n + mu d) with d
the unit tangential friction direction, opposite to the slip velocity). A contact holds only
while f_n = n . f >= 0 and, when sticking, |f - f_n n| <= mu f_n (Coulomb circle about n);
otherwise it lifts (free) or slides. On the plane every expression reduces to the flat one
(n = e_z exactly).
Forces are the ground's force on the robot, world frame [N] (impulses [N s] at impacts).

Impacts: a touchdown is resolved in one step as an impulse problem. A foot that already carries
a finite load ``f`` [N] keeps transmitting it over the step in which the impact happens, so its
unilateral and friction checks are on the total impulse of the step, ``P + h f`` [N s]
(:func:`load_impulse`), not on the impact impulse ``P`` alone; the landing foot (no load yet)
is checked on ``P``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import cast

import numpy as np

FREE, STICK, SLIDE = "free", "stick", "slide"
E_Z = np.array([0.0, 0.0, 1.0])


def ground_under(p: np.ndarray, ground_z: float, terrain=None) -> tuple[float, np.ndarray]:
    """(ground height [m], unit upward normal) under the point p [m]: the plane ``ground_z``
    (normal e_z) or ``ground_z`` plus the terrain's height."""
    if terrain is None:
        return float(ground_z), E_Z
    return (float(ground_z) + float(terrain.height(p[0], p[1])),
            np.asarray(terrain.normal(p[0], p[1]), dtype=float).reshape(3))


def tangential(x: np.ndarray, n: np.ndarray) -> np.ndarray:
    """The part of x orthogonal to the unit normal n (on the plane: x with z = 0)."""
    return x - (x @ n) * n


@dataclass
class FootContact:
    """State of one foot: mode, stick anchor [m], friction direction, stance bookkeeping."""

    mode: str = FREE
    anchor: np.ndarray = field(default_factory=lambda: np.zeros(3))
    fdir: np.ndarray = field(default_factory=lambda: np.zeros(3))
    touchdown: np.ndarray = field(default_factory=lambda: np.zeros(3))
    stance_slip: float = 0.0
    free_steps: int = 0
    in_stance: bool = False
    history: list[float] = field(default_factory=list)
    load: np.ndarray = field(default_factory=lambda: np.zeros(3))
    normal: np.ndarray = field(default_factory=lambda: E_Z)

    def make_stick(self, p: np.ndarray, ground_z: float, normal: np.ndarray | None = None
                   ) -> None:
        """Stick at the ground point under p (height ``ground_z`` [m], ``normal``: e_z)."""
        if self.mode == FREE:
            self.load = np.zeros(3)
        self.mode = STICK
        self.anchor = np.array([p[0], p[1], ground_z])
        self.normal = E_Z if normal is None else normal

    def start_stance(self, p: np.ndarray, ground_z: float, normal: np.ndarray | None = None
                     ) -> None:
        """A new stance (touchdown): the previous one's slip goes to ``history``."""
        if self.in_stance:
            self.history.append(self.stance_slip)
        self.make_stick(p, ground_z, normal)
        self.touchdown = self.anchor.copy()
        self.stance_slip = 0.0
        self.in_stance = True
        self.free_steps = 0

    def recontact(self, p: np.ndarray, ground_z: float, steps_same_stance: int,
                  normal: np.ndarray | None = None) -> None:
        """Back on the ground: the same stance if it left less than ``steps_same_stance`` steps
        ago (a bounce or rocking, not a step), else a new one."""
        if self.in_stance and self.free_steps < steps_same_stance:
            self.make_stick(p, ground_z, normal)
            self.free_steps = 0
        else:
            self.start_stance(p, ground_z, normal)

    def slips(self) -> list[float]:
        """Slip [m] of every stance so far (the current one included)."""
        return self.history + ([self.stance_slip] if self.in_stance else [])


@dataclass
class RowBlock:
    """Constraint rows: ``Jc x = gamma`` with force ``Jf^T lam`` (Jf = Jc unless sliding)."""

    Jc: np.ndarray
    Jf: np.ndarray
    gamma: np.ndarray
    owner: str


def contact_block(
    leg: str,
    c: FootContact,
    J: np.ndarray,
    drift: np.ndarray | None,
    p: np.ndarray,
    v: np.ndarray | None,
    mu: float,
    kp: float,
    kd: float,
    ground_z: float,
    level: str,
) -> RowBlock:
    """Rows of one contact. ``level``: 'acc' (Baumgarte-stabilised acceleration rows, foot
    velocity ``v`` [m/s] and position ``p`` [m]), 'vel' (impact: post-velocity zero) or
    'pos' (position residual, for the projection); ``ground_z`` [m]: the ground's height
    under the foot (its normal: ``c.normal``)."""
    if c.mode == STICK:
        Jc, Jf = J, J
        if level == "acc":
            gamma = -cast(np.ndarray, drift) - kd * cast(np.ndarray, v) - kp * (p - c.anchor)
        elif level == "vel":
            gamma = np.zeros(3)
        else:
            gamma = -(p - c.anchor)
    elif c.mode == SLIDE:
        n = c.normal
        Jc = (n @ J)[None, :]
        Jf = ((n + mu * c.fdir) @ J)[None, :]
        gap = n @ (p - np.array([p[0], p[1], ground_z]))
        if level == "acc":
            gamma = np.array([-(n @ cast(np.ndarray, drift)) - kd * (n @ cast(np.ndarray, v))
                              - kp * gap])
        elif level == "vel":
            gamma = np.zeros(1)
        else:
            gamma = np.array([-gap])
    else:
        raise ValueError(f"contact {leg} is free")
    return RowBlock(Jc, Jf, gamma, leg)


def contact_force(c: FootContact, lam: np.ndarray, mu: float) -> np.ndarray:
    """World force [N] (or impulse) of a contact from its multipliers."""
    if c.mode == STICK:
        return lam.copy()
    if c.mode == SLIDE:
        return lam[0] * (c.normal + mu * c.fdir)
    return np.zeros(3)


def load_impulse(c: FootContact, h: float) -> np.ndarray:
    """Impulse [N s] of the contact's last acceleration-level force ``c.load`` [N] over a step
    h [s], in the multipliers' space of its current mode (3 world components when sticking,
    the normal component when sliding, nothing when free)."""
    if c.mode == STICK:
        return h * c.load
    if c.mode == SLIDE:
        return h * c.load[2:3]
    return np.zeros(0)


def check_mode(c: FootContact, lam: np.ndarray, mu: float, tol: float = 1e-9) -> float:
    """Violation of this contact's mode by its multipliers (0 if consistent).

    Positive values rank how badly: a negative normal force (-> lift) or a sticking tangential
    force outside the cone (-> slide)."""
    if c.mode == STICK:
        fn = lam @ c.normal
        t = tangential(lam, c.normal)
        ft = np.hypot(np.hypot(t[0], t[1]), t[2])
        if fn < -tol:
            return -fn + 1.0
        return max(0.0, ft - mu * fn - tol)
    if c.mode == SLIDE:
        return -lam[0] + 1.0 if lam[0] < -tol else 0.0
    return 0.0


def switch_mode(c: FootContact, lam: np.ndarray, mu: float) -> None:
    """Apply the transition that ``check_mode`` flagged."""
    if c.mode == STICK:
        if lam @ c.normal < 0:
            c.mode = FREE
        else:
            ft = tangential(lam, c.normal)
            c.mode = SLIDE
            c.fdir = ft / max(np.linalg.norm(ft), 1e-300)
    elif c.mode == SLIDE:
        c.mode = FREE
