"""Is the plan dynamically consistent? Full-model Newton-Euler residual of a walking plan.

The planner (Sec. 5) uses an LIPM for the CoM, assumes a slowly rotating body and keeps the
leg dynamics at velocity level. Here the plan's own motion (finite differences of ``q_tree``,
Euler: q_k+1 = q_k (+) dt v_k, a_k = (v_k+1 - v_k) / dt), contact force and torques are put
into the full closed-loop multibody model, projected on the independent coordinates
(base 6 + active joints 6) by the loop-closure velocity map T (16 x 12, T = dv_tree/dv_indep):

    r_k = T^T (M a_k + b(q_k, v_k) - J_c^T F_c,k) - [0_6; tau_k].

Its base rows are the wrench [N, N m] (F_B, Pinocchio LOCAL) that the plan lacks to realise its
own motion: what a simulation must miss; its joint rows are the torque mismatch [N m].
``best_*``: the same base residual with the stance force re-chosen in least squares (the best
any point-foot force could do for this motion): what remains is infeasible for the MOTION
itself (e.g. a non-rotating body over a point foot), whatever the planner's forces.
``stance_foot_height_*``: |world height| of the plan's stance foot above the initial ground, from
the plan's own ``q_tree`` (a body-frame, velocity-level plan does not know where the ground is).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from aslb_coop.simulate.model import SimModel, evaluate, evaluate_positions
from aslb_coop.simulate.plan import WalkPlan, load_plan


def velocity_map(sim: SimModel, J_cl: np.ndarray) -> np.ndarray:
    """T (nv x 12): tree velocities from [base 6, active 6] keeping the closures (J_cl T = 0)."""
    indep = np.r_[np.arange(6), sim.act_v]
    dep = np.setdiff1d(np.arange(sim.nv), indep)
    T = np.zeros((sim.nv, indep.size))
    T[indep, np.arange(indep.size)] = 1.0
    if dep.size and J_cl.shape[0]:
        T[dep] = -np.linalg.lstsq(J_cl[:, dep], J_cl[:, indep], rcond=1e-12)[0]
    return T


@dataclass
class PlanConsistency:
    """Residual statistics over the plan samples (rms and max) and the per-sample arrays."""

    base_force_rms_n: float
    base_force_max_n: float
    base_moment_rms_nm: float
    base_moment_max_nm: float
    torque_mismatch_rms_nm: float
    best_base_force_rms_n: float
    best_base_moment_rms_nm: float
    weight_n: float
    base_angular_speed_max: float
    stance_foot_height_max_m: float   # plan's stance foot above the initial ground (world z)
    stance_foot_height_rms_m: float
    residual: np.ndarray  # (K-2, 12)

    def summary(self) -> dict:
        return {k: float(v) for k, v in self.__dict__.items() if k != "residual"}


def plan_consistency(plan_src, sim: SimModel, forces_world: np.ndarray | None = None,
                     force_sign: float = 1.0) -> PlanConsistency:
    """Residual of the plan in the full model (see module docstring).

    ``forces_world``: optional (K, n_feet, 3) ground-on-robot forces [N] in the world frame, in
    ``sim.feet`` order; by default the plan's ``contact_force`` (F_B) on its ``contact_leg``
    (2 right, 3 left), times ``force_sign`` (+1: ground on robot)."""
    plan: WalkPlan = load_plan(plan_src)
    legs = list(sim.feet)
    m = sim.model
    K = plan.K
    if forces_world is None:
        fB = plan.contact_force if plan.contact_force is not None else np.zeros((K, 3))
        forces_world = np.zeros((K, len(legs), 3))
        for k in range(K):
            R = pin.Quaternion(*np.r_[plan.q_tree[k, 6], plan.q_tree[k, 3:6]]).toRotationMatrix()
            leg = {2: "right", 3: "left"}.get(int(plan.contact_leg[k]))
            if leg in legs:
                forces_world[k, legs.index(leg)] = force_sign * (R @ fB[k])
    vs = []
    for k in range(K - 1):
        dt = plan.t[k + 1] - plan.t[k]
        vs.append(pin.difference(m, plan.q_tree[k], plan.q_tree[k + 1]) / dt)
    res, best, wmax = [], [], 0.0
    heights = []
    ground = None
    for k in range(K):
        leg = {2: "right", 3: "left"}.get(int(plan.contact_leg[k]))
        if leg in legs:
            z = float(evaluate_positions(sim, plan.q_tree[k])[4][leg][2])
            if ground is None:
                ground = min(float(p[2]) for p in evaluate_positions(sim, plan.q_tree[0])[4]
                             .values())
            heights.append(z - ground)
    hs = np.abs(np.asarray(heights)) if heights else np.zeros(1)
    for k in range(K - 2):
        dt = plan.t[k + 1] - plan.t[k]
        a = (vs[k + 1] - vs[k]) / dt
        kin = evaluate(sim, plan.q_tree[k], vs[k])
        T = velocity_map(sim, kin.J_cl)
        gen = kin.M @ a + kin.b
        for i, leg in enumerate(legs):
            gen = gen - kin.J_foot[leg].T @ forces_world[k, i]
        r = T.T @ gen
        r[6:] -= plan.torques[k]
        res.append(r)
        leg = {2: "right", 3: "left"}.get(int(plan.contact_leg[k]))
        if leg in legs:
            B = (T.T @ kin.J_foot[leg].T)[:6]
            df = np.linalg.lstsq(B, r[:6], rcond=None)[0]
            best.append(r[:6] - B @ df)
        else:
            best.append(r[:6])
        wmax = max(wmax, float(np.linalg.norm(vs[k][3:6])))
    R = np.asarray(res).reshape(-1, 12)
    fn = np.linalg.norm(R[:, :3], axis=1) if R.size else np.zeros(1)
    mn = np.linalg.norm(R[:, 3:6], axis=1) if R.size else np.zeros(1)
    tn = np.linalg.norm(R[:, 6:], axis=1) if R.size else np.zeros(1)
    Bst = np.asarray(best).reshape(-1, 6)
    bf = np.linalg.norm(Bst[:, :3], axis=1) if Bst.size else np.zeros(1)
    bm = np.linalg.norm(Bst[:, 3:], axis=1) if Bst.size else np.zeros(1)
    weight = float(sum(Y.mass for Y in m.inertias) * np.linalg.norm(m.gravity.linear))
    rms = lambda x: float(np.sqrt(np.mean(x**2)))  # noqa: E731
    return PlanConsistency(rms(fn), float(fn.max()), rms(mn), float(mn.max()), rms(tn), rms(bf),
                           rms(bm), weight, wmax, float(hs.max()), rms(hs), R)
