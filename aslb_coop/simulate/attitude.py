"""Body-attitude servo through the legs in contact (control mode ``ff+pd+att``).

The planner assumes a slowly rotating body (eq. 29) and nothing in ``ff+pd`` regulates the body
attitude: the point-foot ASLB is a chain with a passive ball joint at the stance foot. This
controller uses only the six joint torques (clamped by the rollout) to servo the base
orientation on the plan's, Raibert style through the stance leg:

    alpha_des = Kp_att log3(R^T R_ref) + Kd_att (omega_ref - omega)     [rad/s^2, LOCAL F_B]
    tau = tau_ff+pd + S^+ (alpha_des - alpha_pred)

with ``alpha_pred`` the base angular acceleration the simulator's constrained dynamics would
produce under ``tau_ff+pd`` with the current contact modes (same implicit-PD step, same
Baumgarte rows) and ``S = d alpha / d tau_c`` [rad/s^2 / N m] its sensitivity to the torques
``tau_c`` of the legs in contact (the reaction those torques produce at the foot turns into a
body moment). ``S^+`` is a damped pseudo-inverse. The correction is scaled down until the
predicted stance forces stay inside the friction cone (shrunk by ``cone_margin``) and the
torques inside ``torque_limit``. Airborne: no correction. Conventions: omega = Pinocchio's LOCAL
base angular velocity v[3:6]; R_ref, omega_ref from the SE(3) interpolation of the plan's base
poses (:class:`aslb_coop.simulate.assist.BaseAssist`). This is a model-based controller: it
uses the simulator's own model (a perfect-model assumption) and full state feedback.

Swing-foot placement (``foot_gain`` > 0, Raibert): the swing foot's planned target is shifted
horizontally by ``foot_gain * (v_base - v_plan)`` [s * m/s] (world x-y), converted into a
joint-reference offset through the swing foot's Jacobian (first order of the inverse
kinematics), ramped in over the swing phase.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
import pinocchio as pin

from aslb_coop.errors import InputError
from aslb_coop.simulate.contact import FREE
from aslb_coop.simulate.control import PlanController

ATT_MODE = "ff+pd+att"

#: Default attitude gains [1/s^2], [1/s] (natural frequency 10 rad/s, damping ratio 1).
DEFAULT_KP_ATT = 100.0
DEFAULT_KD_ATT = 20.0


@dataclass
class AttitudeGains:
    """kp [1/s^2], kd [1/s] of the attitude servo; damping [-] (relative) of S^+; cone_margin
    [-] (the correction keeps |f_t| <= (1 - margin) mu f_n); foot_gain [s] (Raibert);
    yaw_weight [-]: weight of the yaw row (about the body y axis, the vertical: a point foot
    cannot push a moment about it, only leg reactions can); max_offset [m]: clamp of the
    foot-placement shift; foot_pos_gain [-]: adds foot_pos_gain (p_base - p_plan) (world
    horizontal) to the shift, so accumulated position drift is stepped out too; lin_kp
    [1/s^2], lin_kd [1/s]: base-position rows pulling the base onto the plan's, weighted
    lin_weight [-] in single and lin_weight_double [-] in double support (two feet on the
    ground: the robot is then fully actuated; in single support the point foot leaves three
    base dofs unactuated and the attitude takes them); swing_weight [-]: > 0 lets the swing
    leg's torques join the least squares (reaction moments), regularised 1/swing_weight^2
    times more than the stance leg's (0: stance legs only)."""

    kp: float = DEFAULT_KP_ATT
    kd: float = DEFAULT_KD_ATT
    damping: float = 1e-4
    cone_margin: float = 0.3
    foot_gain: float = 0.3
    yaw_weight: float = 1.0
    max_offset: float = 0.05
    foot_pos_gain: float = 0.0
    lin_kp: float = 100.0
    lin_kd: float = 20.0
    lin_weight: float = 0.0
    lin_weight_double: float = 0.0
    swing_weight: float = 0.0

    def __post_init__(self) -> None:
        vals = (self.kp, self.kd, self.damping, self.cone_margin, self.foot_gain,
                self.yaw_weight, self.max_offset, self.foot_pos_gain, self.lin_kp, self.lin_kd,
                self.lin_weight, self.lin_weight_double, self.swing_weight)
        if not all(np.isfinite(x) and x >= 0 for x in vals) or self.cone_margin >= 1:
            raise InputError(f"attitude gains must be finite and >= 0 (margin < 1), got {vals}")


def leg_joint_indices(sim, leg: str) -> np.ndarray:
    """Velocity indices of the actuated joints of ``leg`` (plan order: right first)."""
    legs = list(sim.feet)
    i = legs.index(leg)
    return np.asarray(sim.act_v[3 * i:3 * i + 3])


def rotation_error(R: np.ndarray, R_ref: np.ndarray) -> np.ndarray:
    """log3(R^T R_ref) [rad], the rotation that takes the body onto the reference (LOCAL)."""
    return pin.log3(R.T @ R_ref)


def _sensitivity(Mf, blocks) -> np.ndarray:
    """d a / d tau (nv, nv) of M a = tau + Jf^T lam, Jc a = gamma (``Mf``: Cholesky of M)."""
    from scipy.linalg import cho_solve

    Minv = cho_solve(Mf, np.eye(Mf[0].shape[0]))
    if not blocks:
        return Minv
    Jc = np.vstack([b.Jc for b in blocks])
    Jf = np.vstack([b.Jf for b in blocks])
    MinvJfT = Minv @ Jf.T
    G = Jc @ MinvJfT
    return Minv - MinvJfT @ np.linalg.lstsq(G, Jc @ Minv, rcond=1e-12)[0]


@dataclass
class AttitudeController:
    """tau(t, q, v) = the ``ff+pd`` torques plus the attitude correction (see module doc).

    ``base``: a PlanController in mode ``ff+pd``; ``sim``, ``settings``: the simulator's model
    and SimSettings; ``contacts``: the live contact states (the rollout's dict); ``reference``:
    callable t -> (SE3 base pose, twist LOCAL) of the plan; ``limit`` (nv,) torque limits [N m].
    """

    base: PlanController
    sim: Any  # SimModel
    settings: Any  # SimSettings
    contacts: dict
    reference: Callable[[float], tuple[Any, np.ndarray]]
    limit: np.ndarray
    gains: AttitudeGains = field(default_factory=AttitudeGains)
    contact_leg: np.ndarray | None = None
    last: dict = field(default_factory=dict)

    @property
    def plan(self):
        return self.base.plan

    @property
    def mode(self) -> str:
        return "ff+pd+att"

    @property
    def kp(self):
        return self.base.kp

    @property
    def kd(self):
        return self.base.kd

    def pd_gains(self):
        return self.base.pd_gains()

    def desired_alpha(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Desired base angular acceleration [rad/s^2] (LOCAL F_B)."""
        M_ref, xi = self.reference(t)
        R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
        e = rotation_error(R, M_ref.rotation)
        w_ref = (R.T @ M_ref.rotation) @ xi[3:]
        return self.gains.kp * e + self.gains.kd * (w_ref - v[3:6])

    def predict(self, q, v, tau):
        """(alpha_pred, S over all nv torques, contacts after the active set, forces, a) of
        one simulator step from (q, v) under ``tau`` (nv)."""
        from aslb_coop.simulate.contact import contact_block
        from aslb_coop.simulate.integrator import (
            cholesky_factor,
            closure_blocks,
            solve_active_set,
        )
        from aslb_coop.simulate.model import evaluate

        sim, s = self.sim, self.settings
        kin = evaluate(sim, q, v)
        M_eff, f = kin.M, tau - kin.b
        gains = self.pd_gains()
        if gains is not None:
            kp_v, kd_v = gains
            M_eff = kin.M + np.diag(s.h * kd_v + s.h**2 * kp_v)
            f = f - s.h * kp_v * v
        Mf = cholesky_factor(M_eff)
        cl = closure_blocks(kin.J_cl, kin.drift_cl, kin.err_cl, v, s, "acc")
        contacts = copy.deepcopy(self.contacts)

        def rows_acc(leg, c):
            return contact_block(leg, c, kin.J_foot[leg], kin.drift_foot[leg], kin.p_foot[leg],
                                 kin.v_foot[leg], s.mu, s.baumgarte_kp, s.baumgarte_kd,
                                 sim.ground_z, "acc")

        a, forces, _ = solve_active_set(sim, Mf, f, cl, contacts, rows_acc, s)
        blocks = cl + [rows_acc(leg, c) for leg, c in contacts.items() if c.mode != FREE]
        return a[3:6], _sensitivity(Mf, blocks), contacts, forces, a

    def desired_base_accel(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Desired base acceleration [m/s^2, rad/s^2] (LOCAL F_B, linear first) that pulls the
        base pose onto the plan's: lin_kp e_lin + lin_kd (v_ref - v) (e = log6(M^-1 M_ref));
        angular part = :meth:`desired_alpha`."""
        M_ref, xi = self.reference(t)
        M = pin.XYZQUATToSE3(np.asarray(q[:7], dtype=float))
        dM = M.inverse() * M_ref
        e = pin.log6(dM).vector
        v_ref = dM.action @ xi
        lin = self.gains.lin_kp * e[:3] + self.gains.lin_kd * (v_ref[:3] - v[:3])
        return np.r_[lin, self.desired_alpha(t, q, v)]

    def correction(self, t, q, v, tau0) -> np.ndarray:
        """Torque correction (nv) [N m] on top of ``tau0``: damped weighted least squares on
        the base-acceleration rows (angular weights [1, yaw_weight, 1], linear lin_weight)
        over the torques of the legs in contact."""
        stance = [leg for leg, c in self.contacts.items() if c.mode != FREE]
        if not stance:
            return np.zeros_like(tau0)
        _, S_full, contacts, forces0, a0 = self.predict(q, v, tau0)
        g = self.gains
        legs = stance + ([leg for leg in self.contacts if leg not in stance]
                         if g.swing_weight > 0 else [])
        idx = np.concatenate([leg_joint_indices(self.sim, leg) for leg in legs])
        reg = np.r_[np.ones(3 * len(stance)),
                    np.full(idx.size - 3 * len(stance), 1.0 / max(g.swing_weight, 1e-12)**2)]
        S = S_full[0:6][:, idx]
        d_acc = self.desired_base_accel(t, q, v) - a0[:6]
        lw = g.lin_weight_double if len(stance) > 1 else g.lin_weight
        w = np.array([lw] * 3 + [1.0, g.yaw_weight, 1.0])
        rows = w > 0
        SW = (w[:, None] * S)[rows]
        lam = g.damping * max(1.0, np.trace(SW @ SW.T) / max(int(rows.sum()), 1))
        dtau_c = np.linalg.solve(SW.T @ SW + lam * np.diag(reg), SW.T @ (w * d_acc)[rows])
        dtau = np.zeros_like(tau0)
        dtau[idx] = dtau_c
        scale = self._admissible_scale(q, v, tau0, dtau, contacts, forces0)
        self.last = {"alpha0": a0[3:6], "d_acc": d_acc, "scale": scale, "S": S, "idx": idx}
        return scale * dtau

    def _admissible_scale(self, q, v, tau0, dtau, contacts, forces0) -> float:
        """Largest s in [0, 1] (bisection on the linear force response) keeping the torques
        within limits and the predicted sticking forces inside the shrunk cone."""
        s = 1.0
        with np.errstate(divide="ignore", invalid="ignore"):
            big = np.abs(dtau) > 0
            room = np.where(big, (self.limit - np.sign(dtau) * tau0) / np.abs(dtau), np.inf)
        s = float(np.clip(np.min(room), 0.0, 1.0)) if np.any(big) else 1.0
        _, _, _, forces1, _ = self.predict(q, v, tau0 + dtau)
        mu = (1.0 - self.gains.cone_margin) * self.settings.mu

        def ok(x):
            for leg, f0 in forces0.items():
                f = f0 + x * (forces1.get(leg, f0) - f0)
                if f[2] < 0 or np.hypot(f[0], f[1]) > mu * f[2] + 1e-9:
                    return False
            return True

        if ok(s):
            return s
        if not ok(0.0):
            return s          # already outside: the correction is what can bring it back
        lo, hi = 0.0, s
        for _ in range(12):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if ok(mid) else (lo, mid)
        return lo

    def swing_offset(self, t: float, q: np.ndarray, v: np.ndarray):
        """(swing leg, joint-reference offset (3,) [rad]) of the Raibert foot placement, or
        None. World-horizontal foot shift dp = foot_gain * ramp * (v_base - v_plan) (clamped
        to ``max_offset`` [m]), dtheta = J_foot^-1 R^T dp (kinematics.foot_jacobian, F_B)."""
        from aslb_coop.robots.aslb import kinematics as kin

        if self.gains.foot_gain <= 0 and self.gains.foot_pos_gain <= 0:
            return None
        if self.contact_leg is None:
            return None
        k = self.plan.index(t)
        cl = self.contact_leg
        swing = {2: "left", 3: "right"}.get(int(cl[k]))
        if swing is None or self.contacts[swing].mode != FREE:
            return None
        a = k
        while a > 0 and cl[a - 1] == cl[k]:
            a -= 1
        b = k
        while b < cl.size - 1 and cl[b + 1] == cl[k]:
            b += 1
        t_a, t_b = self.plan.t[a], self.plan.t[min(b + 1, self.plan.t.size - 1)]
        ramp = float(np.clip((t - t_a) / max(t_b - t_a, 1e-9), 0.0, 1.0))
        M_ref, xi = self.reference(t)
        R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
        dv = R @ v[:3] - M_ref.rotation @ xi[:3]
        de = q[:3] - M_ref.translation
        dp = ramp * (self.gains.foot_gain * np.array([dv[0], dv[1], 0.0])
                     + self.gains.foot_pos_gain * np.array([de[0], de[1], 0.0]))
        n = np.linalg.norm(dp)
        if n > self.gains.max_offset:
            dp *= self.gains.max_offset / n
        idx = leg_joint_indices(self.sim, swing)
        i0 = list(self.sim.feet).index(swing) * 3
        th = q[self.sim.act_q[i0:i0 + 3]]
        dth = np.linalg.lstsq(kin.foot_jacobian(th, swing), R.T @ dp, rcond=1e-6)[0]
        return idx, i0, dth

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        tau0 = self.base(t, q, v)
        sw = self.swing_offset(t, q, v)
        if sw is not None:
            idx, i0, dth = sw
            tau0[idx] += cast(np.ndarray, self.base.kp)[i0:i0 + 3] * dth  # set in __post_init__
        return tau0 + self.correction(t, q, v, tau0)
