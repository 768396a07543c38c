"""The physics-engine interface that the closed-loop walking controller drives.

Every engine simulates one robot (``robot``, default the ASLB; see
:func:`aslb_coop.engines.engine_robot.engine_robot`) and exposes its state in the coordinates
of its Pinocchio tree model with a free-flyer root (the ASLB: ``urdf/aslb.urdf`` as in
``aslb_coop.simulate.rollout.aslb_sim_model``; a profiled robot: its URDF as
``aslb_coop.robots.loading.load_robot`` builds it): ``q = [p_world (3), quat_xyzw (4), joints
(nq - 7)]`` and ``v = [v_local (3), w_local (3), joint rates]`` (Pinocchio's free-flyer
velocity, expressed in the base frame). World frame: z up, ground plane ``z = ground_z``
(both engines take an optional ``terrain``, :mod:`aslb_coop.engines.terrain`, on that plane
and expose it as ``engine.terrain``, None when flat).
Torques are the actuated joint torques [N m] in the robot's order (the ASLB: its six active
joints, right leg then left leg; a profiled robot:
``aslb_coop.wbc.profile.actuated_joints``); other joints are unactuated. Contacts are keyed
by the robot's contact names (the ASLB and Bolt: 'right', 'left').
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np


@dataclass
class EngineState:
    """A measured instant. t [s]; q, v as above; per contact name ('right', 'left'): contact
    flag and contact force on the foot in the world frame [N] (zero when not in contact)."""

    t: float
    q: np.ndarray
    v: np.ndarray
    contact: dict[str, bool] = field(default_factory=dict)
    foot_force: dict[str, np.ndarray] = field(default_factory=dict)


@runtime_checkable
class Engine(Protocol):
    """A simulator of one robot driven by its actuated joint torques only."""

    name: str
    h: float  # physics time step [s]

    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Place the robot at (q, v) (loop closures consistent), time 0, forces cleared."""
        ...

    def step(self, tau: np.ndarray, n: int = 1) -> None:
        """Advance ``n`` physics steps holding the actuated torques ``tau`` [N m] (nu,)."""
        ...

    def state(self) -> EngineState:
        """The current state (a copy)."""
        ...

    def set_external_force(self, f_world: np.ndarray) -> None:
        """An external force [N] (3,) on the body (base_link origin), world frame, held until
        changed; ``np.zeros(3)`` removes it."""
        ...

    def closure_residual(self) -> float:
        """Largest loop-closure position error [m] at the current state (0.0 without loops)."""
        ...
