"""Lumped closed-loop ASLB dynamics in ACTIVE coordinates, eq. (21)-(22), and the loop constraints.

Coordinates
-----------
* Tree model: ``urdf/aslb.urdf`` with a free-flyer root (nq 17, nv 16), joints by name.
* Active configuration ``q_a`` (13): base [x, y, z, qx, qy, qz, qw] (F_B in the world), then
  right [theta0, theta1, theta3], left [theta0, theta1, theta3] [rad].  Active velocity ``v_a``
  (12, the paper's q-dot in R12): base spatial velocity [v, omega] in F_B (Pinocchio LOCAL), then
  the six active joint rates.  Pinocchio's world is z-up, gravity -z.
* ``T = d v_tree / d v_a`` (16 x 12): identity on base and active joints, the passive rows are the
  passive Jacobian (eq. 4).  With M, C (Coriolis matrix), G of the tree:
  ``M_a = T' M T``, ``C_a = T' (M Tdot + C T)``, ``G_a = T' G``, ``S = T' S_tree``; the loop
  forces drop out because ``K T = 0`` (K: loop-constraint Jacobian).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from aslb_coop.errors import InputError
from aslb_coop.robots.aslb import kinematics as kin
from aslb_coop.robots.aslb.params import ACTIVE_INDICES, LEGS, LOOP_CLOSURES, foot_frame
from aslb_coop.robots.aslb.urdf import tree_model

NQ_ACTIVE = 13
NV_ACTIVE = 12


def joint_v_index(model: pin.Model, leg: str, k: int) -> int:
    """Tree velocity index of ``<leg>_theta<k>``."""
    return model.joints[model.getJointId(f"{leg}_theta{k}")].idx_v


def loop_constraint_models(model: pin.Model | None = None) -> list[pin.RigidConstraintModel]:
    """One ``CONTACT_3D`` RigidConstraintModel per declared loop closure (v1 == v2, LOCAL).

    The out-of-plane row is identically satisfied (parallel axes), hence redundant: solve with
    the proximal settings of :func:`constraint_forward_dynamics` (mu > 0).
    """
    model = model or tree_model()
    out = []
    for lc in LOOP_CLOSURES:
        fa = model.frames[model.getFrameId(lc.frame_a)]
        fb = model.frames[model.getFrameId(lc.frame_b)]
        cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model,
                                      fa.parentJoint, fa.placement,
                                      fb.parentJoint, fb.placement, pin.ReferenceFrame.LOCAL)
        cm.name = f"{lc.leg}_loop"
        out.append(cm)
    return out


def _split_active(q_a) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    q = np.asarray(q_a, dtype=float).reshape(-1)
    if q.shape != (NQ_ACTIVE,) or not np.all(np.isfinite(q)):
        raise InputError(f"active configuration must be {NQ_ACTIVE} finite numbers")
    return q[:7], {"right": q[7:10], "left": q[10:13]}


def active_to_tree(q_a, model: pin.Model | None = None) -> np.ndarray:
    """Tree configuration (17) from the active one (13): passive joints closed form (5)-(9)."""
    base, th = _split_active(q_a)
    return kin.tree_configuration(base, th["right"], th["left"], model or tree_model())


def tree_to_active(q_tree, model: pin.Model | None = None) -> np.ndarray:
    """Active configuration (13) from a tree configuration (passive entries dropped)."""
    model = model or tree_model()
    q = np.asarray(q_tree, dtype=float)
    out: list[Any] = [q[:7]]
    for leg in LEGS:
        out.append([q[model.joints[model.getJointId(f"{leg}_theta{k}")].idx_q]
                    for k in ACTIVE_INDICES])
    return np.concatenate([np.ravel(x) for x in out])


def leg_velocity_map(theta_a, leg: str) -> np.ndarray:
    """T of one leg (5 x 3): rates of theta0..theta4 from the active rates, eq. (4)."""
    t = np.zeros((5, 3))
    for j, k in enumerate(ACTIVE_INDICES):
        t[k, j] = 1.0
    jpa = kin.passive_jacobian(theta_a, leg)
    t[2], t[4] = jpa[0], jpa[1]
    return t


def leg_velocity_map_dot(theta_a, theta_dot, leg: str) -> np.ndarray:
    """dT/dt of one leg (5 x 3) along the active rates ``theta_dot``."""
    td = np.zeros((5, 3))
    jd = passive_jacobian_dot(theta_a, theta_dot, leg)
    td[2], td[4] = jd[0], jd[1]
    return td


def velocity_map(q_a, model: pin.Model | None = None) -> np.ndarray:
    """T = d v_tree / d v_a (16 x 12), passive rows from eq. (4)."""
    model = model or tree_model()
    _, th = _split_active(q_a)
    t = np.zeros((model.nv, NV_ACTIVE))
    t[:6, :6] = np.eye(6)
    for n, leg in enumerate(LEGS):
        rows = [joint_v_index(model, leg, k) for k in range(5)]
        t[rows, 6 + 3 * n:9 + 3 * n] = leg_velocity_map(th[leg], leg)
    return t


def passive_jacobian_dot(theta_a, theta_dot, leg: str) -> np.ndarray:
    """d/dt J_pa (2x3) = -J_p^{-1} (dJ_a/dt + dJ_p/dt J_pa)."""
    g = kin.leg_geometry(leg)
    tp = kin.passive_angles(theta_a, leg)
    j_a, j_p = kin.closure_jacobians(theta_a, tp, leg)
    jpa = -np.linalg.solve(j_p, j_a)
    w1, w3 = float(theta_dot[1]), float(theta_dot[2])
    w2, w4 = jpa @ np.array([w1, w3])
    t1, t3 = theta_a[1], theta_a[2]
    t12, t34 = t1 + tp[0], t3 + tp[1]
    u = kin.unit
    dj_a = np.column_stack([-g.a2 * w1 * u(t1) - g.a3 * (w1 + w2) * u(t12),
                            g.a4 * w3 * u(t3) + g.a5 * (w3 + w4) * u(t34)])
    dj_p = np.column_stack([-g.a3 * (w1 + w2) * u(t12), g.a5 * (w3 + w4) * u(t34)])
    out = np.zeros((2, 3))
    out[:, 1:] = -np.linalg.solve(j_p, dj_a + dj_p @ jpa)
    return out


def velocity_map_dot(q_a, v_a, model: pin.Model | None = None) -> np.ndarray:
    """dT/dt (16 x 12) along the active velocity ``v_a``."""
    model = model or tree_model()
    _, th = _split_active(q_a)
    v = np.asarray(v_a, dtype=float).reshape(-1)
    if v.shape != (NV_ACTIVE,) or not np.all(np.isfinite(v)):
        raise InputError(f"active velocity must be {NV_ACTIVE} finite numbers")
    td = np.zeros((model.nv, NV_ACTIVE))
    for n, leg in enumerate(LEGS):
        rows = [joint_v_index(model, leg, k) for k in range(5)]
        td[rows, 6 + 3 * n:9 + 3 * n] = leg_velocity_map_dot(th[leg], v[6 + 3 * n:9 + 3 * n], leg)
    return td


def selection_matrix() -> np.ndarray:
    """S (12 x 6) of eq. (21): active torques [right th0, th1, th3, left th0, th1, th3]."""
    s = np.zeros((NV_ACTIVE, 6))
    s[6:, :] = np.eye(6)
    return s


@dataclass
class LumpedDynamics:
    """Eq. (21) in active coordinates: M (12x12), C (Coriolis MATRIX, 12x12), G (12), S (12x6).

    ``J_feet[leg]`` (3 x 12): foot point velocity in the WORLD frame (LOCAL_WORLD_ALIGNED).
    """

    M: np.ndarray
    C: np.ndarray
    G: np.ndarray
    S: np.ndarray
    J_feet: dict[str, np.ndarray]
    T: np.ndarray
    Tdot: np.ndarray

    def bias(self, v_a) -> np.ndarray:
        """C(q, qd) qd + G(q) [N, N m]."""
        return self.C @ np.asarray(v_a, dtype=float) + self.G


def lumped_dynamics(q_a, v_a, model: pin.Model | None = None) -> LumpedDynamics:
    """M, C, G of eq. (21) by projection of the tree dynamics through T."""
    model = model or tree_model()
    data = model.createData()
    q = active_to_tree(q_a, model)
    t = velocity_map(q_a, model)
    td = velocity_map_dot(q_a, v_a, model)
    v = t @ np.asarray(v_a, dtype=float)
    m_tree = pin.crba(model, data, q)
    m_tree = np.triu(m_tree) + np.triu(m_tree, 1).T
    c_tree = pin.computeCoriolisMatrix(model, data, q, v).copy()
    g_tree = pin.computeGeneralizedGravity(model, data, q).copy()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    feet = {}
    for leg in LEGS:
        j = pin.getFrameJacobian(model, data, model.getFrameId(foot_frame(leg)),
                                 pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
        feet[leg] = j @ t
    m_a = t.T @ m_tree @ t
    return LumpedDynamics(M=0.5 * (m_a + m_a.T), C=t.T @ (m_tree @ td + c_tree @ t),
                          G=t.T @ g_tree, S=selection_matrix(), J_feet=feet, T=t, Tdot=td)


def lumped_forward_dynamics(q_a, v_a, tau, foot_forces: dict[str, np.ndarray] | None = None,
                            model: pin.Model | None = None) -> np.ndarray:
    """Active accelerations of eq. (22): M^{-1}(-C qd - G + S tau + sum J_C' F_C) [12].

    ``foot_forces[leg]``: force on the foot [N], world frame.
    """
    dyn = lumped_dynamics(q_a, v_a, model)
    rhs = dyn.S @ np.asarray(tau, dtype=float) - dyn.bias(v_a)
    for leg, f in (foot_forces or {}).items():
        rhs += dyn.J_feet[leg].T @ np.asarray(f, dtype=float)
    return np.linalg.solve(dyn.M, rhs)


def tree_torque(tau, model: pin.Model | None = None) -> np.ndarray:
    """Tree generalized force (16) for active torques ``tau`` (6); passive joints get 0."""
    model = model or tree_model()
    tau = np.asarray(tau, dtype=float).reshape(-1)
    if tau.shape != (6,):
        raise InputError("tau must hold 6 active torques [N m]")
    out = np.zeros(model.nv)
    for n, leg in enumerate(LEGS):
        for j, k in enumerate(ACTIVE_INDICES):
            out[joint_v_index(model, leg, k)] = tau[3 * n + j]
    return out


def constraint_forward_dynamics(q_a, v_a, tau, foot_forces: dict[str, np.ndarray] | None = None,
                                model: pin.Model | None = None,
                                accuracy: float = 1e-13, mu: float = 1e-9,
                                max_iter: int = 200) -> np.ndarray:
    """Tree accelerations (16) from ``pinocchio.constraintDynamics`` with the loop constraints."""
    model = model or tree_model()
    data = model.createData()
    q = active_to_tree(q_a, model)
    v = velocity_map(q_a, model) @ np.asarray(v_a, dtype=float)
    tau_t = tree_torque(tau, model)
    if foot_forces:
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for leg, f in foot_forces.items():
            j = pin.getFrameJacobian(model, data, model.getFrameId(foot_frame(leg)),
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
            tau_t += j.T @ np.asarray(f, dtype=float)
    cms = pin.StdVec_RigidConstraintModel()
    cds = pin.StdVec_RigidConstraintData()
    for cm in loop_constraint_models(model):
        cms.append(cm)
        cds.append(cm.createData())
    pin.initConstraintDynamics(model, data, cms, cds)
    prox = pin.ProximalSettings(accuracy, mu, max_iter)
    return pin.constraintDynamics(model, data, q, v, tau_t, cms, cds, prox).copy()
