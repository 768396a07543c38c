"""Certificate for the ASLB agents: coupled reduced agents vs the closed-loop lumped model.

For ``samples`` random states (base pose ``pin.SE3.Random`` after ``pin.seed(seed)``; feet
uniform within 4 cm of the Sec. 6 initial feet, inverted on the declared branch; v_a, tau
standard normal; foot forces normal(0, 10 N) in F_B, all from ``numpy`` with ``seed``):

* accelerations: the coupled QP of :mod:`aslb_coop.aslb_coupled`, mapped to the tree
  (``T a + Tdot v``), against ``pinocchio.constraintDynamics`` of the tree with the loop
  constraints (max-norm over the 16 tree dofs);
* interface wrenches: the QP multipliers (body-on-leg at F_B) against an independent
  Newton-Euler balance of each leg: lumped RNEA's transmitted wrench across ``<leg>_theta0``
  (the loop forces are internal to the leg subtree and cancel) moved to F_B, plus the inertial
  and gravity wrench of the hip housing (which the leg agent carries).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .aslb_params import INITIAL_FEET, LEGS, PARAMS, foot_frame
from .certificate import TOLERANCE, Certificate
from .exceptions import InputError


def _random_state(rng: np.random.Generator):
    from . import kinematics as kin

    q = [pin.SE3ToXYZQUAT(pin.SE3.Random())]
    for leg in LEGS:
        q.append(kin.inverse_kinematics(INITIAL_FEET[leg] + rng.uniform(-0.04, 0.04, 3), leg))
    return (np.concatenate(q), rng.normal(size=12), rng.normal(size=6),
            {leg: rng.normal(scale=10.0, size=3) for leg in LEGS})


def reference_wrenches(q_a, v_a, ddq_tree, foot_forces_b) -> dict[str, np.ndarray]:
    """Body-on-leg wrench at F_B [N; N m] per leg from lumped RNEA (see module docstring)."""
    from .aslb_agents import _inertia
    from .closed_loop import active_to_tree, tree_model, velocity_map

    model = tree_model()
    data = model.createData()
    q = active_to_tree(q_a, model)
    v = velocity_map(q_a, model) @ v_a
    pin.framesForwardKinematics(model, data, q)
    rot_b = data.oMi[1].rotation
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for leg in LEGS:
        fid = model.getFrameId(foot_frame(leg))
        fr = model.frames[fid]
        f_world = rot_b @ np.asarray(foot_forces_b[leg], dtype=float)
        f_foot = pin.Force(data.oMf[fid].rotation.T @ f_world, np.zeros(3))
        fext[fr.parentJoint] = fext[fr.parentJoint] + fr.placement.act(f_foot)
    pin.rnea(model, data, q, v, ddq_tree, fext)
    v_b = pin.Motion(v[:6])
    a_b = pin.Motion(ddq_tree[:6]) - pin.Motion(rot_b.T @ model.gravity.linear, np.zeros(3))
    out = {}
    for leg in LEGS:
        j0 = model.getJointId(f"{leg}_theta0")
        hip = _inertia(PARAMS.hip, PARAMS.leg(leg).a0)
        f_hip = hip * a_b + v_b.cross(hip * v_b)
        out[leg] = (f_hip + data.liMi[j0].act(data.f[j0])).vector
    return out


def certify_aslb(samples: int = 20, seed: int = 0, tol: float = TOLERANCE,
                 method: str = "proxqp_sparse") -> Certificate:
    """Certify the three reduced ASLB agents (nv 6, 9, 9) against the closed-loop tree."""
    from .aslb_agents import AslbAgents
    from .aslb_coupled import aslb_coupled_forward_dynamics
    from .aslb_distributed import aslb_distributed_forward_dynamics
    from .closed_loop import constraint_forward_dynamics, lumped_dynamics

    if int(samples) < 1:
        raise InputError(f"--samples must be >= 1, got {samples}")
    agents = AslbAgents.build()
    rng = np.random.default_rng(seed)
    pin.seed(int(seed))
    e_acc = e_w = e_c = 0.0
    times = []
    for _ in range(int(samples)):
        qa, va, tau, f_b = _random_state(rng)
        res = (aslb_distributed_forward_dynamics(agents, qa, va, tau, f_b)
               if method == "distributed" else
               aslb_coupled_forward_dynamics(agents, qa, va, tau, f_b, method))
        rot = pin.XYZQUATToSE3(qa[:7]).rotation
        f_w = {leg: rot @ f for leg, f in f_b.items()}
        ddq = constraint_forward_dynamics(qa, va, tau, f_w)
        dyn = lumped_dynamics(qa, va)
        e_acc = max(e_acc, float(np.max(np.abs(dyn.T @ res.a + dyn.Tdot @ va - ddq))))
        w_ref = reference_wrenches(qa, va, ddq, f_b)
        for leg in LEGS:
            e_w = max(e_w, float(np.max(np.abs(res.wrenches[leg] - w_ref[leg]))))
        e_c = max(e_c, res.consensus_residual)
        times.append(res.solve_ms)
    ok = bool(np.isfinite(e_acc) and np.isfinite(e_w) and e_acc <= tol and e_w <= tol)
    return Certificate(
        robot="aslb", max_accel_error=e_acc, max_wrench_error=e_w, lumped_nv=12,
        agents=[{"name": a.name, "nq": a.nq, "nv": a.nv} for a in agents.agents], passed=ok,
        samples=int(samples), seed=int(seed), cuts=["right_theta0", "left_theta0"],
        method=method, tolerance=tol, max_consensus_residual=e_c,
        median_solve_ms=float(np.median(times)),
    )
