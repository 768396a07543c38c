"""Velocity commands of the closed-loop walk: heading-frame velocity and yaw rate, and their
range.

A :class:`Command` is what a user asks of any biped: ``forward`` and ``left`` [m/s] in the
heading frame (x forward, y left, z up) and ``yaw_rate`` [rad/s] (positive: turning left).
The gait holds it as ``GaitConfig.u_ref = (forward, 0.0, -left)`` in F_I (x forward, y up,
z right) and ``GaitConfig.yaw_rate``. :data:`POINT_FOOT_BIPED_LIMITS` is the range the H-LIP
planner accepts for a point-foot biped (:func:`check_command`); the ASLB's paper plan has its
own reachable range (``aslb_coop.walking.config.check_vref``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from aslb_coop.errors import InputError


@dataclass(frozen=True)
class Command:
    """``forward``, ``left`` [m/s] in the heading frame; ``yaw_rate`` [rad/s]."""

    forward: float = 0.0
    left: float = 0.0
    yaw_rate: float = 0.0

    @property
    def u_ref(self) -> tuple[float, float, float]:
        """The gait's u_ref [m/s] in F_I (x forward, y up, z right)."""
        return (float(self.forward), 0.0, 0.0 - float(self.left))  # never -0.0

    @classmethod
    def from_u_ref(cls, u_ref, yaw_rate: float = 0.0) -> Command:
        """From a u_ref (vx, vy, vz) [m/s] in F_I; its vertical part is dropped."""
        return cls(float(u_ref[0]), 0.0 - float(u_ref[2]), float(yaw_rate))


@dataclass(frozen=True)
class CommandLimits:
    """Largest |forward|, |left| [m/s] and |yaw_rate| [rad/s] a planner accepts."""

    forward: float
    left: float
    yaw_rate: float


#: What the H-LIP planner of a point-foot biped accepts (Bolt's gait: 0.2 s steps of at most
#: about 0.35 leg lengths; the walk targets' commands are within +-0.3 m/s, +-0.1 m/s, +-0.4 rad/s).
POINT_FOOT_BIPED_LIMITS = CommandLimits(forward=0.4, left=0.2, yaw_rate=0.6)


def check_command(cmd: Command, limits: CommandLimits = POINT_FOOT_BIPED_LIMITS,
                  robot: str = "a point-foot biped") -> None:
    """InputError (one line) for a non-finite command or one outside ``limits``."""
    vals = {"forward": cmd.forward, "left": cmd.left, "yaw_rate": cmd.yaw_rate}
    if not all(math.isfinite(v) for v in vals.values()):
        raise InputError(f"the velocity command must be finite, got forward {cmd.forward}, "
                         f"left {cmd.left} m/s, yaw rate {cmd.yaw_rate} rad/s")
    for what, unit, flag, sym in (("forward", "m/s", "--vref", "VX"),
                                  ("left", "m/s", "--vref", "VY"),
                                  ("yaw_rate", "rad/s", "--yaw-rate", "W")):
        lim = getattr(limits, what)
        if abs(vals[what]) > lim + 1e-12:
            raise InputError(f"{flag} {sym} = {vals[what]:g} {unit} is outside what the planner "
                             f"of {robot} accepts (|{sym}| <= {lim:g} {unit})")


__all__ = ["POINT_FOOT_BIPED_LIMITS", "Command", "CommandLimits", "check_command"]
