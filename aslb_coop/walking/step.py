"""One step of the walk: contact QP -> swing QP -> nominal trajectories -> force QP (Sec. 5)."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from aslb_coop.errors import SolverError, UnreachableTargetError
from aslb_coop.robots.aslb import kinematics as kin
from aslb_coop.walking.config import WalkConfig
from aslb_coop.walking.contact_jacobian import contact_jacobian
from aslb_coop.walking.contact_qp import ContactPlan, binding_family, plan_contact
from aslb_coop.walking.force_qp import ForceProblem, ForceSolution, solve_force
from aslb_coop.walking.nominal import (
    LEG_NAME,
    agent_states,
    leg_rates_stance,
    leg_rates_swing,
    nominal_wrenches,
    stacked,
)
from aslb_coop.walking.swing_qp import SwingPlan, plan_swing


@dataclass
class WalkState:
    """Robot state between steps. Angles [rad], body velocity [v; omega] in F_B [m/s, rad/s]."""

    base_pos: np.ndarray     # (3,) world [m]
    base_quat: np.ndarray    # (4,) xyzw, world <- F_B
    x_body: np.ndarray       # (6,)
    theta: dict              # {2: (3,), 3: (3,)}
    contact_leg: int
    time: float = 0.0

    @property
    def base_q(self) -> np.ndarray:
        """Body configuration [xyz, quat xyzw] (7)."""
        return np.r_[self.base_pos, self.base_quat]


@dataclass
class StepPlan:
    """Everything planned for one step, with per-QP timings [ms]."""

    contact: ContactPlan
    swing: SwingPlan
    problem: ForceProblem
    force: ForceSolution
    theta_nom: dict          # {leg: (N+1, 3)} nominal angles
    solve_ms: dict


class StepFailure(SolverError):
    """A QP of the step failed: carries the partial plan for reporting."""


def plan_step(cfg: WalkConfig, agents, state: WalkState, u_ref: np.ndarray,
              consensus: np.ndarray) -> StepPlan:
    """Plan one step from ``state`` (the function benchmarks time). Raises StepFailure."""
    t_all = time.perf_counter()
    c_leg = state.contact_leg
    s_leg = 5 - c_leg
    com = cfg.com
    r_c = kin.foot_position(state.theta[c_leg], LEG_NAME[c_leg])
    r_s = kin.foot_position(state.theta[s_leg], LEG_NAME[s_leg])
    x0 = np.r_[(r_c - com)[[0, 2]], -state.x_body[[0, 2]]]
    t0 = time.perf_counter()
    plan = plan_contact(cfg, x0, c_leg, u_ref[[0, 2]], fix_velocity=cfg.contact_fix_velocity)
    ms = {"contact": 1e3 * (time.perf_counter() - t0)}
    if isinstance(plan, tuple):
        _, prob, res = plan
        raise StepFailure("contact-phase QP", res.status,
                          f"no horizon Nn in [{cfg.Nn_min}, {cfg.nn_search_max}] is feasible; "
                          f"binding: "
                          f"{binding_family(prob, res.x)} (contact leg {c_leg})")
    n = plan.Nn
    goal = com + np.array([plan.next_foothold[0], 0.0, plan.next_foothold[1]])
    goal[1] = _ground_y(state, goal, dz=float(u_ref[1]) * n * cfg.dt)
    t0 = time.perf_counter()
    sw = plan_swing(cfg, r_s, goal, s_leg, n)
    ms["swing"] = 1e3 * (time.perf_counter() - t0)
    if not sw.qp.ok or sw.bound_violation > 1e-7:
        raise StepFailure("swing-phase QP", sw.qp.status,
                          f"binding: bounds (40) of leg {s_leg}, "
                          f"violation {sw.bound_violation:.3g}")
    t0 = time.perf_counter()
    try:
        prob, th_nom = _nominal_problem(cfg, agents, state, plan, sw, u_ref, consensus, r_c)
    except UnreachableTargetError as err:
        raise StepFailure("nominal trajectories (IK of the planned feet)", "unreachable",
                          str(err)) from None
    ms["nominal"] = 1e3 * (time.perf_counter() - t0)
    fs = solve_force(prob)
    ms["force"] = fs.qp.solve_ms
    ms["total"] = 1e3 * (time.perf_counter() - t_all)
    if not fs.qp.ok or fs.binding:
        raise StepFailure("force QP", fs.qp.status, f"binding: {fs.binding or 'unknown'}")
    return StepPlan(plan, sw, prob, fs, th_nom, ms)


def _nominal_problem(cfg, agents, state, plan, sw, u_ref, consensus, r_c):
    c_leg = state.contact_leg
    s_leg = 5 - c_leg
    n = plan.Nn
    com = cfg.com
    stance = plan.phases[0]
    th_c = np.empty((n + 1, 3))
    th_s = np.empty((n + 1, 3))
    th_c[0] = state.theta[c_leg]
    th_s[0] = state.theta[s_leg]
    for k in range(1, n + 1):
        dr = stance[min(k, n - 1)]
        target = com + np.array([dr[0], r_c[1] - com[1], dr[1]])
        th_c[k] = _ik(target, c_leg, th_c[k - 1])
        th_s[k] = _ik(sw.positions[k], s_leg, th_s[k - 1])
    x_nom = np.empty((n + 1, 24))
    dyn = []
    th = {c_leg: th_c, s_leg: th_s}
    for k in range(n + 1):
        xb = state.x_body.copy() if k == 0 else np.r_[-stance[min(k, n - 1), 2], u_ref[1],
                                                        -stance[min(k, n - 1), 3], 0, 0, 0]
        # legs' rates: stance from no-slip, swing from the Bezier velocity
        qd_c = leg_rates_stance(contact_jacobian(agents, c_leg, np.r_[state.base_q, th_c[k]]),
                                xb)
        qd_s = leg_rates_swing(th_s[k], s_leg, sw.velocities[k])
        qd = {c_leg: qd_c, s_leg: qd_s}
        x_nom[k] = stacked(xb, qd[2], qd[3])
        if k < n:
            sts = agent_states(state.base_q, x_nom[k], th[2][k], th[3][k])
            dyn.append([agents.agent_dynamics(a + 1, q, v) for a, (q, v) in enumerate(sts)])
    f_nom = np.empty((n, 3))
    w_nom = np.empty((n, 4, 6))
    for k in range(n):
        f_nom[k], w_nom[k], _ = nominal_wrenches(cfg.dt, dyn[k], x_nom[k], x_nom[k + 1], c_leg,
                                                 consensus)
    prob = ForceProblem(
        dt=cfg.dt, dyn=dyn, x_nom=x_nom, F_nom=f_nom, W_nom=w_nom, contact=c_leg,
        x0_body=state.x_body.copy(), u_ref=_force_reference(cfg, plan, u_ref, n),
        consensus=consensus,
        mu=cfg.mu, Qu=cfg.Qu, Qw=cfg.Qw, Qvert=cfg.Qvert, Qomega=cfg.Qomega, Qreg=cfg.Qreg,
        Qtrack=cfg.Qtrack,
        stance_box=_box_with(cfg.foot_box(c_leg), r_c) if cfg.stance_box else None,
        stance_r0=r_c, touchdown=_touchdown(state, s_leg) if cfg.touchdown else None,
    )
    return prob, th


def _ik(target: np.ndarray, leg: int, previous: np.ndarray) -> np.ndarray:
    """IK of a planned foot point, unwrapped next to ``previous`` [rad]; raises
    UnreachableTargetError when the plan left the workspace."""
    th = kin.inverse_kinematics(target, LEG_NAME[leg])
    return previous + (th - previous + np.pi) % (2 * np.pi) - np.pi


def _box_with(box: tuple[np.ndarray, np.ndarray], r: np.ndarray):
    """The stance box grown to contain the measured stance foot ``r`` (never infeasible at k=1)."""
    return np.minimum(box[0], r), np.maximum(box[1], r)


def _ground_y(state: WalkState, r: np.ndarray, dz: float = 0.0) -> float:
    """F_B y of the ground plane (world z = 0) below the F_B point (r_x, ., r_z) [m], for the
    body raised by ``dz`` [m] (its predicted vertical travel until touch-down)."""
    import pinocchio as pin

    rot = pin.Quaternion(state.base_quat[3], *state.base_quat[:3]).toRotationMatrix()
    row = rot[2]
    return float((-state.base_pos[2] - dz - row[0] * r[0] - row[2] * r[2]) / row[1])


def _touchdown(state: WalkState, s_leg: int):
    """(world-z row of R_IB, base height, swing foot in F_B) for the touch-down row (ours)."""
    import pinocchio as pin

    rot = pin.Quaternion(state.base_quat[3], *state.base_quat[:3]).toRotationMatrix()
    r_s = kin.foot_position(state.theta[s_leg], LEG_NAME[s_leg])
    return rot[2].copy(), float(state.base_pos[2]), r_s


def _force_reference(cfg: WalkConfig, plan: ContactPlan, u_ref: np.ndarray, n: int) -> np.ndarray:
    """u_B reference of the force QP per sample (N+1, 3): u_ref (eq. 56), or (ours,
    ``track_plan_lateral``) the contact plan's lateral u_B = -d/dt dr_z, balance-consistent."""
    ref = np.tile(np.asarray(u_ref, float), (n + 1, 1))
    if cfg.track_plan_lateral:
        vz = -plan.phases[0][:, 3]
        ref[:n, 2] = vz[:n]
        ref[n, 2] = -plan.phases[1][0, 3]
    return ref
