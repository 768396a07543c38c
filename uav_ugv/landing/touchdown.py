"""Touchdown and resting bookkeeping of one docking run (true states, contact substeps).

Touchdown: the first instant a foot presses on the platform.  Its vertical speed is the quad
CoM's velocity relative to the platform point under it along the platform normal (positive:
approaching), its horizontal speed the tangential rest.  Impact impulse [N s]: the integral of
the total normal force from touchdown to the end of the compression (normal relative speed
<= 0).  Resting: >= 3 feet pressing, relative speed < ``rest_speed`` and the CoM within
``tol_xy`` of the pad centre (platform plane); docked once resting for ``hold_s``.  Slid off:
after touchdown the CoM left the platform's footprint.  Lift-off: every foot ``liftoff_h``
above the platform plane; it ends the stay (a docking is undone), and the next contact is a new
touchdown (``touchdowns``; ``touchdown`` is the first).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_ugv.vehicles.contact import FootContact, PlatformState
from uav_ugv.vehicles.models import cross
from uav_ugv.vehicles.params import ContactParams


@dataclass
class Touchdown:
    """Touchdown metrics (SI)."""

    time_s: float
    vertical_speed_mps: float
    horizontal_speed_mps: float
    impulse_ns: float = 0.0
    peak_force_n: float = 0.0

    def to_dict(self) -> dict:
        return {k: float(v) for k, v in self.__dict__.items()}


class TouchdownMonitor:
    """Feed ``record`` every integration step; read the outcome attributes."""

    def __init__(self, cp: ContactParams, tol_xy: float = 0.02, rest_speed: float = 0.05,
                 hold_s: float = 1.0, liftoff_h: float = 0.02) -> None:
        self.cp, self.tol_xy, self.rest_speed, self.hold_s = cp, tol_xy, rest_speed, hold_s
        self.liftoff_h = liftoff_h
        self.touchdowns: list[Touchdown] = []
        self.airborne = True  # no stay on the platform (before touchdown, after a lift-off)
        self._compressing = False
        self.in_contact = False
        self.penetration_max = 0.0
        self.resting_time = 0.0
        self.hold_start: float | None = None
        self.dock_time: float | None = None
        self.dock_error: np.ndarray | None = None
        self.slid_off = False
        self.slid_time: float | None = None

    def record(self, t: float, h: float, x: np.ndarray, plat: PlatformState,
               fc: FootContact) -> None:
        """State after a step of ``h`` [s] ending at ``t`` [s]."""
        rel = x[:3] - plat.p
        v_rel = x[3:6] - (plat.v + cross(plat.w, rel))
        n = plat.normal
        vn = float(v_rel @ n)
        f_n = float(fc.f_n.sum())
        self.in_contact = bool(fc.in_contact.any())
        if fc.in_contact.any():
            self.penetration_max = max(self.penetration_max,
                                       float(np.max(fc.depth[fc.in_contact])))
        if self.airborne and self.in_contact:
            self.touchdowns.append(Touchdown(t, vn, float(np.linalg.norm(v_rel - vn * n))))
            self.airborne, self._compressing = False, True
        if self.airborne:
            return
        if float(np.max(fc.depth)) < -self.liftoff_h:
            self.airborne, self.hold_start, self.dock_time, self.dock_error = True, None, None, None
            return
        td = self.touchdowns[-1]
        td.peak_force_n = max(td.peak_force_n, f_n)
        if self._compressing:
            td.impulse_ns += f_n * h
            self._compressing = vn > 0.0
        s = rel @ plat.rot
        hx, hy = self.cp.half_size
        if not self.slid_off and (abs(s[0]) > hx or abs(s[1]) > hy):
            self.slid_off, self.slid_time = True, t
        resting = (int(fc.in_contact.sum()) >= 3 and float(np.linalg.norm(v_rel)) < self.rest_speed)
        if resting:
            self.resting_time += h
        if resting and float(np.hypot(s[0], s[1])) <= self.tol_xy:
            self.hold_start = t if self.hold_start is None else self.hold_start
            if self.dock_time is None and t - self.hold_start >= self.hold_s - 1e-9:
                self.dock_time = self.hold_start
                self.dock_error = rel.copy()
        else:
            self.hold_start = None

    @property
    def touchdown(self) -> Touchdown | None:
        """The first touchdown."""
        return self.touchdowns[0] if self.touchdowns else None

    @property
    def docked(self) -> bool:
        return self.dock_time is not None and not self.slid_off
