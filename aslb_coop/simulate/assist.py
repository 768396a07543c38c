"""Diagnostic "puppet strings" on the base: which planner assumption breaks the gait?

``rotation``: the base orientation is held on the plan's by bilateral rows on the base angular
acceleration (what the planner's "slowly rotating body" assumption, eq. 29, silently supplies);
``pose``: the whole base pose follows the plan (what the LIPM + velocity-level body model
supplies). The multipliers of these rows are the external wrench [N, N m, base frame F_B] the
plan needs and the robot cannot produce by itself: its size measures the broken assumption.
Rows: a_base = Kp e + Kd (v_ref - v_base), e = log(M_base^-1 M_ref) (Pinocchio LOCAL), with
M_ref the SE(3) interpolation of the plan's base poses and v_ref its constant twist per sample.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from aslb_coop.errors import InputError
from aslb_coop.simulate.contact import RowBlock

ASSISTS = ("none", "rotation", "pose")


def _se3(x: np.ndarray) -> pin.SE3:
    return pin.XYZQUATToSE3(np.asarray(x, dtype=float))


@dataclass
class BaseAssist:
    """Bilateral base rows following the plan's base poses ``t`` (K,), ``poses`` (K, 7)."""

    kind: str
    t: np.ndarray
    poses: np.ndarray
    nv: int
    kp: float = 400.0
    kd: float = 40.0

    def __post_init__(self) -> None:
        if self.kind not in ASSISTS:
            raise InputError(f"unknown assist '{self.kind}' (choose {', '.join(ASSISTS)})")

    def reference(self, t: float) -> tuple[pin.SE3, np.ndarray]:
        """Interpolated base pose and its twist (LOCAL of the reference) [m/s, rad/s]."""
        k = int(np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, self.t.size - 2))
        dt = self.t[k + 1] - self.t[k]
        M0, M1 = _se3(self.poses[k]), _se3(self.poses[k + 1])
        xi = pin.log6(M0.inverse() * M1).vector / dt
        s = min(max(t - self.t[k], 0.0), dt)
        return M0 * pin.exp6(pin.Motion(xi * s)), xi

    def rows(self, t: float):
        """The ``assist`` callback of :func:`aslb_coop.simulate.integrator.step` at time t."""
        if self.kind == "none":
            return None
        M_ref, xi = self.reference(t)

        def build(q, v, kin):
            M = _se3(q[:7])
            dM = M.inverse() * M_ref
            e = pin.log6(dM).vector
            v_ref = dM.action @ xi
            gamma = self.kp * e + self.kd * (v_ref - v[:6])
            J = np.zeros((6, self.nv))
            J[:, :6] = np.eye(6)
            sel = slice(3, 6) if self.kind == "rotation" else slice(0, 6)
            return [RowBlock(J[sel], J[sel], gamma[sel], "_assist")]

        return build
