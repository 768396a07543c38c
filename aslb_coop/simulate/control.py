"""Joint-space controllers that replay a walking plan on the simulator.

Modes: ``ff`` -- the planned active-joint torques alone (zero-order hold over each plan sample,
as the Euler-discretised plan applies tau_k on [t_k, t_k+1)); ``ff+pd`` -- the same plus a PD
on the planned active-joint trajectory,
tau = tau_plan(t) + Kp (q_ref(t) - q_a) + Kd (v_ref(t) - v_a),
with q_ref the piecewise-linear interpolation of the planned active angles and v_ref its slope
(so the reference is self-consistent even where the plan's v_active is not the derivative of
its q_active). Angles [rad], rates [rad/s], torques [N m].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aslb_coop.errors import InputError

MODES = ("ff", "ff+pd")
#: Every ``--control`` of the rollout: MODES plus the body-attitude servo of
#: :mod:`aslb_coop.simulate.attitude` (``ff+pd`` + stance-leg attitude torques).
ALL_MODES = (*MODES, "ff+pd+att")

#: Default PD gains per active joint (right theta0, theta1, theta3, left theta0, theta1, theta3).
DEFAULT_KP = np.array([30.0, 30.0, 30.0, 30.0, 30.0, 30.0])   # [N m / rad]
DEFAULT_KD = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1.0])         # [N m s / rad]


@dataclass
class PlanReference:
    """Planned active-joint samples: t (K,) [s], q (K, 6) [rad], tau (K, 6) [N m]."""

    t: np.ndarray
    q: np.ndarray
    tau: np.ndarray

    def __post_init__(self) -> None:
        self.t = np.asarray(self.t, dtype=float)
        self.q = np.asarray(self.q, dtype=float)
        self.tau = np.asarray(self.tau, dtype=float)
        K = self.t.shape[0]
        if K < 2 or self.q.shape != (K, 6) or self.tau.shape != (K, 6):
            raise InputError(f"plan reference needs t (K>=2), q (K,6), tau (K,6); got "
                             f"{self.t.shape}, {self.q.shape}, {self.tau.shape}")
        if not (np.all(np.isfinite(self.q)) and np.all(np.isfinite(self.tau))):
            raise InputError("plan reference contains NaN or inf")
        if np.any(np.diff(self.t) <= 0):
            raise InputError("plan times must increase strictly")

    def index(self, t: float) -> int:
        """Sample k with t_k <= t < t_k+1 (clamped to [0, K-2])."""
        k = int(np.searchsorted(self.t, t, side="right")) - 1
        return min(max(k, 0), self.t.shape[0] - 2)

    def torque(self, t: float) -> np.ndarray:
        """Zero-order hold of the planned torque [N m]."""
        return self.tau[self.index(t)]

    def joint_reference(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Piecewise-linear q_ref(t) [rad] and its slope v_ref(t) [rad/s]."""
        k = self.index(t)
        dt = self.t[k + 1] - self.t[k]
        slope = (self.q[k + 1] - self.q[k]) / dt
        s = min(max(t - self.t[k], 0.0), dt)
        return self.q[k] + s * slope, slope


@dataclass
class PlanController:
    """tau_full(t, q, v) for the simulator: the active-joint torques scattered into nv."""

    plan: PlanReference
    act_q: np.ndarray
    act_v: np.ndarray
    nv: int
    mode: str = "ff+pd"
    kp: np.ndarray | float | None = None
    kd: np.ndarray | float | None = None

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise InputError(f"unknown control mode '{self.mode}' (choose {', '.join(MODES)})")
        self.kp = DEFAULT_KP.copy() if self.kp is None else np.broadcast_to(
            np.asarray(self.kp, dtype=float), (6,)).copy()
        self.kd = DEFAULT_KD.copy() if self.kd is None else np.broadcast_to(
            np.asarray(self.kd, dtype=float), (6,)).copy()
        if np.any(self.kp < 0) or np.any(self.kd < 0):
            raise InputError("PD gains must be non-negative")

    def active_torque(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Active-joint torques [N m] (plan order)."""
        tau = self.plan.torque(t).copy()
        if self.mode == "ff+pd":
            q_ref, v_ref = self.plan.joint_reference(t)
            tau += self.kp * (q_ref - q[self.act_q]) + self.kd * (v_ref - v[self.act_v])
        return tau

    def pd_gains(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(Kp, Kd) scattered over the nv velocity indices, for the implicit PD of ``step``."""
        if self.mode != "ff+pd":
            return None
        kp, kd = np.zeros(self.nv), np.zeros(self.nv)
        kp[self.act_v], kd[self.act_v] = self.kp, self.kd
        return kp, kd

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        out = np.zeros(self.nv)
        out[self.act_v] = self.active_torque(t, q, v)
        return out
