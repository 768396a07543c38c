"""Model terms of the cooperative whole-body QP at one state: what a robot hook measures.

A robot (any :class:`~aslb_coop.core.agents.CoopSplit`, or the ASLB's reduced split) hands the
QP, per agent i, its eq. (28) terms ``M_i`` and ``h_i = C_i v_i + G_i``; the consensus rows
(26) of every graph edge, ``A a = b`` (acceleration level, one 6-row block per cut, the
parent-side node acceleration minus the child's free-flyer one); and, per contact, the
Jacobian of the contact on the agent that owns it, its drift and velocity.

Contact conventions:

* ``point``: the force [N] is expressed in the world frame; ``J`` (3 x nv_i) maps the agent's
  velocity to the contact point's world velocity, ``drift`` [m/s^2] is the point's
  acceleration at zero agent acceleration (world);
* ``surface``: the wrench ``[f; tau]`` [N; N m] is expressed in the contact frame (z the sole
  normal, at the sole centre); ``J`` (6 x nv_i) is the frame's LOCAL spatial Jacobian,
  ``drift`` its LOCAL spatial acceleration at zero agent acceleration.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

CONTACT_DIMS = {"point": 3, "surface": 6}


@dataclass(frozen=True)
class ContactSpec:
    """A contact of the robot: its ``name`` (a leg's name for a biped: 'right', 'left'), the
    model ``frame`` at the contact point or sole centre, its ``kind`` ('point' or 'surface')
    and, for a rectangular sole, the half length (along the frame's x) and half width (y)
    [m]."""

    name: str
    frame: str
    kind: str = "point"
    half_length: float = 0.0
    half_width: float = 0.0

    @property
    def dim(self) -> int:
        return CONTACT_DIMS[self.kind]


@dataclass
class ContactTerms:
    """One contact at the measured state: owning agent, Jacobian, drift, velocity (see the
    module docstring for the frames), world position ``p`` [m] and rotation ``R``
    (world <- contact frame)."""

    name: str
    agent: int
    kind: str
    J: np.ndarray
    drift: np.ndarray
    vel: np.ndarray
    p: np.ndarray
    R: np.ndarray = field(default_factory=lambda: np.eye(3))

    @property
    def dim(self) -> int:
        return CONTACT_DIMS[self.kind]


@dataclass
class ModelTerms:
    """Every value the QP needs at one state. ``M``/``h`` per agent; ``consensus_A``
    (6 n_cuts, sum nv_i) and ``consensus_b`` [m/s^2, rad/s^2] (eq. 26); ``contacts`` in the
    layout's contact order."""

    M: list[np.ndarray]
    h: list[np.ndarray]
    consensus_A: np.ndarray
    consensus_b: np.ndarray
    contacts: list[ContactTerms]

    def contact(self, name: str) -> ContactTerms:
        for c in self.contacts:
            if c.name == name:
                return c
        raise KeyError(name)


__all__ = ["CONTACT_DIMS", "ContactSpec", "ContactTerms", "ModelTerms"]
