"""Constrained forward dynamics and one time step of the simulator.

Dynamics: M a + b = tau + sum_k Jf_k^T lam_k with the constraint rows Jc_k a = gamma_k
(loop closures and feet in contact), i.e. the KKT system that ``pinocchio.constraintDynamics``
solves for rigid constraints (cross-checked in tests); we assemble it ourselves because a
sliding Coulomb contact makes it non-symmetric (Jf != Jc). Multipliers by least squares, since
a planar loop closed by a 3D point constraint has one redundant row (accelerations unique).

Drift stabilisation: Baumgarte on the acceleration rows (gamma = -drift - Kd e' - Kp e) plus a
post-stabilisation at the start of every step: mass-weighted Gauss-Newton projection of q onto
the closures and the sticking contacts (to ``proj_tol``), then mass-orthogonal projection of v
onto their tangent space. Time stepping: semi-implicit (symplectic) Euler,
v+ = v + h a(q, v), q+ = q (+) h v+. Touchdown of a free foot (z <= ground, descending) is a
plastic impact: v+ = v- + M^-1 Jf^T P with Jc v+ = 0, resolved with the same active set;
a foot already loaded is checked on its impulse over the step, P + h f (f its last contact
force [N]), see :mod:`aslb_coop.simulate.contact`.

End of a slide: a sliding contact whose tangential velocity would reverse within the step
(v_t+ . v_t- <= 0 under the semi-implicit update) is switched to stick with the stop row
J_t a = -drift_t - v_t / h (tangential velocity zero at the step end) and re-checked by the
same active set: if its stick force leaves the cone it slides again.

Ground: the plane ``sim.ground_z`` or, with ``SimSettings.terrain``, that height plus the
terrain's, each contact against the terrain's tangent plane under its point
(:func:`aslb_coop.simulate.contact.ground_under`); a sliding contact's normal follows its point.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
from scipy.linalg import LinAlgError, cho_factor, cho_solve

from aslb_coop.errors import SolverError
from aslb_coop.simulate.contact import (
    FREE,
    SLIDE,
    STICK,
    FootContact,
    RowBlock,
    check_mode,
    contact_block,
    contact_force,
    ground_under,
    load_impulse,
    switch_mode,
    tangential,
)
from aslb_coop.simulate.model import SimModel, evaluate, evaluate_positions


@dataclass
class SimSettings:
    """Integrator settings. h [s]; Baumgarte kp [1/s^2], kd [1/s]; mu [-]; slip_eps [m/s];
    a free foot at the ground (gap <= gap_tol [m]) approaching faster than v_impact [m/s] lands
    with an impact, slower it rests (acceleration-level active set); a foot back on the ground
    within same_stance_s [s] of leaving it continues the same stance (rocking, not a step);
    terrain: the ground's shape on ``sim.ground_z`` (``height(x, y)``, ``normal(x, y)``;
    None: the plane)."""

    h: float = 1e-3
    baumgarte_kp: float = 400.0
    baumgarte_kd: float = 40.0
    mu: float = 0.7
    slip_eps: float = 1e-4
    proj_tol: float = 1e-11
    v_impact: float = 1e-3
    gap_tol: float = 1e-6
    same_stance_s: float = 0.02
    proj_iter: int = 6
    active_set_iter: int = 8
    terrain: Any = None


@dataclass
class StepInfo:
    """What happened in one step: contact forces [N] (world), impacts, closure residual [m]."""

    forces: dict[str, np.ndarray] = field(default_factory=dict)
    impulses: dict[str, np.ndarray] = field(default_factory=dict)
    closure_residual: float = 0.0
    accel: np.ndarray | None = None
    assist: np.ndarray | None = None


def cholesky_factor(M: np.ndarray):
    """Cholesky factor of a mass matrix; SolverError if it is not positive definite/finite."""
    try:
        return cho_factor(M)
    except (LinAlgError, ValueError) as err:
        raise SolverError("simulation step", "bad mass matrix", str(err)) from None


def solve_rows(Mf, f: np.ndarray, blocks: list[RowBlock]) -> tuple[np.ndarray, list[np.ndarray]]:
    """Solve M x = f + sum Jf^T lam, Jc x = gamma. ``Mf``: Cholesky factor of M."""
    x0 = cho_solve(Mf, f)
    if not blocks:
        return x0, []
    Jc = np.vstack([b.Jc for b in blocks])
    Jf = np.vstack([b.Jf for b in blocks])
    gamma = np.concatenate([b.gamma for b in blocks])
    MinvJfT = cho_solve(Mf, Jf.T)
    G = Jc @ MinvJfT
    lam = np.linalg.lstsq(G, gamma - Jc @ x0, rcond=1e-12)[0]
    x = x0 + MinvJfT @ lam
    if not np.all(np.isfinite(x)):
        raise SolverError("simulation step", "non-finite", "constraint dynamics produced NaN")
    out, i = [], 0
    for b in blocks:
        r = b.gamma.shape[0]
        out.append(lam[i:i + r])
        i += r
    return x, out


def closure_blocks(J_cl, drift_cl, err_cl, v, s: SimSettings, level: str) -> list[RowBlock]:
    if J_cl.shape[0] == 0:
        return []
    if level == "acc":
        gamma = -drift_cl - s.baumgarte_kd * (J_cl @ v) - s.baumgarte_kp * err_cl
    elif level == "vel":
        gamma = np.zeros(J_cl.shape[0])
    else:
        gamma = -err_cl
    return [RowBlock(J_cl, J_cl, gamma, "_closure")]


def solve_active_set(sim, Mf, f, cl_blocks, contacts, rows_of, s: SimSettings,
                     preload_h: float = 0.0):
    """Solve with the contacts' modes, switching the worst-violating contact until consistent.

    ``rows_of(leg, c)`` builds a contact's RowBlock. ``preload_h`` [s] > 0 (impacts): each
    contact's modes are checked on its impulse plus its load impulse ``preload_h * c.load``
    (:func:`load_impulse`), the total impulse of the step. Returns (x, {leg: force or
    impulse}, multipliers of ``cl_blocks``)."""
    for _ in range(s.active_set_iter):
        legs = [leg for leg, c in contacts.items() if c.mode != FREE]
        blocks = cl_blocks + [rows_of(leg, contacts[leg]) for leg in legs]
        x, lams = solve_rows(Mf, f, blocks)
        lam_of = dict(zip(legs, lams[len(cl_blocks):], strict=True))
        worst, worst_leg = 0.0, None
        total = {leg: lam_of[leg] + load_impulse(contacts[leg], preload_h) if preload_h > 0
                 else lam_of[leg] for leg in legs}
        for leg in legs:
            viol = check_mode(contacts[leg], total[leg], s.mu)
            if viol > worst:
                worst, worst_leg = viol, leg
        if worst_leg is None:
            forces = {leg: contact_force(contacts[leg], lam_of[leg], s.mu) for leg in legs}
            return x, forces, lams[:len(cl_blocks)]
        switch_mode(contacts[worst_leg], total[worst_leg], s.mu)
    raise SolverError("simulation contact active set", "no consistent contact modes",
                      f"after {s.active_set_iter} switches")


def _position_blocks(sim, pos, contacts, terrain=None) -> list[RowBlock]:
    _, J_cl, err_cl, J_foot, p_foot = pos
    blocks = []
    if J_cl.shape[0]:
        blocks.append(RowBlock(J_cl, J_cl, -err_cl, "_closure"))
    for leg, c in contacts.items():
        if c.mode != FREE:
            z = ground_under(p_foot[leg], sim.ground_z, terrain)[0]
            blocks.append(contact_block(leg, c, J_foot[leg], None, p_foot[leg], None, 0.0,
                                        0.0, 0.0, z, "pos"))
    return blocks


def project_state(sim: SimModel, q, v, contacts, s: SimSettings):
    """Post-stabilisation: q onto the constraint manifold, v onto its tangent (mass metric)."""
    pos = evaluate_positions(sim, q)
    for _ in range(s.proj_iter):
        blocks = _position_blocks(sim, pos, contacts, s.terrain)
        res = max((np.abs(b.gamma).max() for b in blocks), default=0.0)
        if res <= s.proj_tol:
            break
        Mf = cholesky_factor(pos[0])
        for b in blocks:
            b.Jf = b.Jc
        dq, _ = solve_rows(Mf, np.zeros(sim.nv), blocks)
        q = pin.integrate(sim.model, q, dq)
        pos = evaluate_positions(sim, q)
    blocks = _position_blocks(sim, pos, contacts, s.terrain)
    for b in blocks:
        b.Jf = b.Jc
        b.gamma = np.zeros_like(b.gamma)
    if blocks:
        Mv = pos[0] @ v
        v, _ = solve_rows(cholesky_factor(pos[0]), Mv, blocks)
    return q, v, pos


def step(sim: SimModel, q, v, tau, contacts: dict[str, FootContact], s: SimSettings,
         pd_gains: tuple[np.ndarray, np.ndarray] | None = None, assist=None):
    """Advance (q, v) by one time step h under generalized force ``tau`` (nv) [N, N m].

    ``pd_gains`` = (Kp, Kd), diagonal per velocity index [N m/rad, N m s/rad], declares the
    joint PD already contained in ``tau`` (evaluated at the step start); it is then integrated
    linearly implicitly, (M + h Kd + h^2 Kp) a = tau - b - h Kp v + J^T lam, which keeps stiff
    gains stable at any h. Returns (q+, v+, q_start, v_start, info); (q_start, v_start) is the
    state after impacts and projection, i.e. the state the step starts from (log this one).
    ``assist(q, v, kin) -> [RowBlock]``: extra bilateral acceleration rows (a diagnostic
    "puppet" on the base); their multipliers (the assisting generalized force) go to
    ``info.assist``."""
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v)) and np.all(np.isfinite(tau))):
        raise SolverError("simulation step", "non-finite", "state or torque is NaN/inf")
    info = StepInfo()
    pos = evaluate_positions(sim, q)
    M, J_cl, err_cl, J_foot, p_foot = pos
    landing = []
    same = max(1, int(round(s.same_stance_s / s.h)))
    for leg, c in contacts.items():
        if c.mode != FREE:
            continue
        c.free_steps += 1
        z, n = ground_under(p_foot[leg], sim.ground_z, s.terrain)
        gap, vz = p_foot[leg][2] - z, (J_foot[leg] @ v) @ n
        if gap <= 0.0 and vz < -s.v_impact:
            landing.append(leg)
            c.recontact(p_foot[leg], z, same, n)
        elif gap <= s.gap_tol and vz <= s.v_impact:
            c.recontact(p_foot[leg], z, same, n)   # resting: no impact, the
            # acceleration-level active set decides (it lifts again if N would be < 0)
    if landing:
        Mf = cholesky_factor(M)
        cl = closure_blocks(J_cl, None, err_cl, v, s, "vel")
        for b in cl:
            b.gamma = -(b.Jc @ v)

        def rows_vel(leg, c):
            return contact_block(leg, c, J_foot[leg], None, p_foot[leg], None, s.mu, 0.0, 0.0,
                                 ground_under(p_foot[leg], sim.ground_z, s.terrain)[0], "vel")

        for leg, c in contacts.items():
            if c.mode == SLIDE:
                vt = tangential(J_foot[leg] @ v, c.normal)
                c.fdir = -vt / max(np.linalg.norm(vt), 1e-300)
        dv, info.impulses, _ = solve_active_set(sim, Mf, np.zeros(sim.nv), cl, contacts,
                                             lambda leg, c: _impact_rows(leg, c, v, rows_vel),
                                             s, preload_h=s.h)
        v = v + dv
    q, v, pos = project_state(sim, q, v, contacts, s)
    kin = evaluate(sim, q, v, pos)
    info.closure_residual = float(np.abs(kin.err_cl).max()) if kin.err_cl.size else 0.0
    for leg, c in contacts.items():
        if c.mode == SLIDE:
            z, c.normal = ground_under(kin.p_foot[leg], sim.ground_z, s.terrain)
            vt = tangential(kin.v_foot[leg], c.normal)
            if np.linalg.norm(vt) < s.slip_eps:
                c.make_stick(kin.p_foot[leg], z, c.normal)
            else:
                c.fdir = -vt / np.linalg.norm(vt)
        if c.mode != FREE:
            c.stance_slip = max(c.stance_slip,
                                float(np.hypot(*(kin.p_foot[leg][:2] - c.touchdown[:2]))))
    M_eff, f = kin.M, tau - kin.b
    if pd_gains is not None:
        kp_v, kd_v = (np.asarray(g, dtype=float) for g in pd_gains)
        M_eff = kin.M + np.diag(s.h * kd_v + s.h**2 * kp_v)
        f = f - s.h * kp_v * v
    Mf = cholesky_factor(M_eff)
    cl = closure_blocks(kin.J_cl, kin.drift_cl, kin.err_cl, v, s, "acc")

    stopping: set[str] = set()

    def rows_acc(leg, c):
        blk = contact_block(leg, c, kin.J_foot[leg], kin.drift_foot[leg], kin.p_foot[leg],
                            kin.v_foot[leg], s.mu, s.baumgarte_kp, s.baumgarte_kd,
                            ground_under(kin.p_foot[leg], sim.ground_z, s.terrain)[0], "acc")
        if leg in stopping and c.mode == STICK:
            blk.gamma[:2] = -kin.drift_foot[leg][:2] - kin.v_foot[leg][:2] / s.h
        return blk

    extra = assist(q, v, kin) if assist is not None else []
    a, info.forces, lam_fixed = solve_active_set(sim, Mf, f, cl + extra, contacts, rows_acc, s)
    for leg, c in contacts.items():
        if c.mode == SLIDE and slide_reverses(kin.v_foot[leg], kin.J_foot[leg] @ a
                                              + kin.drift_foot[leg], s.h, c.normal):
            stopping.add(leg)
            c.make_stick(kin.p_foot[leg], *ground_under(kin.p_foot[leg], sim.ground_z,
                                                        s.terrain))
    if stopping:
        a, info.forces, lam_fixed = solve_active_set(sim, Mf, f, cl + extra, contacts,
                                                     rows_acc, s)
    for leg, c in contacts.items():
        c.load = info.forces.get(leg, np.zeros(3)).copy()
    if extra:
        info.assist = np.concatenate(lam_fixed[len(cl):])
    info.accel = a
    v_next = v + s.h * a
    q_next = pin.integrate(sim.model, q, s.h * v_next)
    return q_next, v_next, q, v, info


def slide_reverses(v_foot: np.ndarray, a_foot: np.ndarray, h: float,
                   normal: np.ndarray | None = None) -> bool:
    """Whether a sliding foot's tangential velocity [m/s] (orthogonal to the ground's
    ``normal``, default e_z) reverses (or stops) within a step of h [s] under its acceleration
    a_foot [m/s^2]: v_t+ . v_t- <= 0 with v_t+ = v_t- + h a_t."""
    if normal is None:
        vt, at = v_foot[:2], a_foot[:2]
    else:
        vt, at = tangential(v_foot, normal), tangential(a_foot, normal)
    return float(vt @ (vt + h * at)) <= 0.0


def _impact_rows(leg, c: FootContact, v, rows_vel) -> RowBlock:
    """Impact rows with the pre-impact velocity moved to the right-hand side: Jc dv = -Jc v-."""
    blk = rows_vel(leg, c)
    blk.gamma = blk.gamma - blk.Jc @ v
    return blk


def initial_contacts(sim: SimModel, q, tol: float = 1e-6, terrain=None
                     ) -> dict[str, FootContact]:
    """Feet within ``tol`` [m] of the ground (the plane, or ``terrain`` on it) start sticking
    at their current point."""
    _, _, _, _, p_foot = evaluate_positions(sim, q)
    out = {}
    for leg, p in p_foot.items():
        c = FootContact()
        z, n = ground_under(p, sim.ground_z, terrain)
        if p[2] <= z + tol:
            c.start_stance(p, z, n)
        out[leg] = c
    return out


__all__ = ["SimSettings", "StepInfo", "step", "initial_contacts", "solve_rows", "STICK"]
