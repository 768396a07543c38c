"""Motors that are not ideal torque sources, between the controller and an engine.

``tau_engine = actuators(tau_command, joint_velocity)`` once per control tick: the command
arrives ``delay`` ticks late (the first one is held until then), and the joint friction
opposes the motion, Coulomb smoothed by tanh with the velocity scale ``v_scale`` plus
viscous:

    tau = tau_cmd(k - delay) - coulomb tanh(qdot / v_scale) - viscous qdot.

Defaults: one tick of delay (the bus and driver latency of a 1 kHz-class loop at the 500 Hz
control rate), 0.05 N m Coulomb and 0.02 N m s/rad viscous at the joint, tanh scale
0.05 rad/s (a 9:1 geared brushless joint of the ODRI / Solo class).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from aslb_coop.errors import InputError


@dataclass(frozen=True)
class ActuatorParams:
    """delay [control ticks]; coulomb [N m]; viscous [N m s/rad]; v_scale [rad/s]."""

    delay: int = 1
    coulomb: float = 0.05
    viscous: float = 0.02
    v_scale: float = 0.05

    def __post_init__(self) -> None:
        if not (self.delay >= 0 and np.isfinite(self.coulomb) and self.coulomb >= 0
                and np.isfinite(self.viscous) and self.viscous >= 0 and self.v_scale > 0):
            raise InputError("actuators need delay >= 0 ticks, coulomb >= 0 [N m], viscous >= "
                             "0 [N m s/rad] and v_scale > 0 [rad/s]")


def joint_friction(qdot: np.ndarray, p: ActuatorParams) -> np.ndarray:
    """Friction torque [N m] on joints moving at ``qdot`` [rad/s] (opposes the motion)."""
    qdot = np.asarray(qdot, dtype=float)
    return -p.coulomb * np.tanh(qdot / p.v_scale) - p.viscous * qdot


class Actuators:
    """The delay line and the friction of the actuated joints."""

    def __init__(self, params: ActuatorParams) -> None:
        self.p = params
        self.queue: deque[np.ndarray] = deque()

    def __call__(self, tau_cmd: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        self.queue.append(np.array(tau_cmd, dtype=float))
        while len(self.queue) > self.p.delay + 1:
            self.queue.popleft()
        return self.queue[0] + joint_friction(qdot, self.p)


__all__ = ["ActuatorParams", "Actuators", "joint_friction"]
