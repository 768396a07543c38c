"""Cooperative force optimisation, eq. (42)-(59): one QP over the three agents (sparse).

Agents by paper number: 1 body (nv 6), 2 right leg (nv 9), 3 left leg (nv 9); stacked state
x_k = [x_1; x_2; x_3] (24) at samples k = 1..N+1, inputs at k = 1..N: contact force F_C (3, F_B,
on the contact foot), node wrenches W_1..W_4 (4 x 6) and the active torques tau_2, tau_3.

Sign convention (derived; the printed (45) has G on the wrong side): every node wrench W_m is
the wrench the BODY applies on the LEG at F_B (as :mod:`aslb_coop.robots.aslb.reduced`), so

  body : M (x_{k+1} - x_k) + dt C x_k = dt (-G - J_A' W_1 - J_A' W_2)
  leg i: M (x_{k+1} - x_k) + dt C x_k = dt (-G + S tau_i + J_A' W_node(i) + [J_C' F_C if contact])

(Euler of eq. (43)-(45); node(2) = 3, node(3) = 4). The Laplacian coupling (26) makes the node
states and node wrenches agree: consensus(6) [J_A x_1; J_A x_1; J_A x_2; J_A x_3] = 0 and
consensus(6) [W_1; W_2; W_3; W_4] = 0. Decision variables are corrections (47) to the nominal
x, F_C, W (torques absolute). No-slip (53): J_C x_C,k = 0 (foot velocity in F_I is zero).
Friction pyramid (54)-(55) with n = y_B, t = x_B, s = z_B. Cost (56)-(59): Qu on (u_B,xz -
u_ref,xz), Qw on the leg joint accelerations dt (x_{k+1} - x_k) (eq. 59 as printed), plus
(ours) Qvert on u_B,y, Qomega on the body angular velocity, Qtrack on the swing-leg rates (to
the Bezier) and a tiny regularisation of the corrections.
Optional (ours): the stance foot, integrated from its joint rates, stays in its box.
Solved (:func:`solve_force`) with the consensus rows (26) in closed form
(:mod:`.consensus_reduction`) by DAQP, or ProxSuite sparse when DAQP fails.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import cast

import numpy as np
import scipy.sparse as sp

from aslb_coop.walking.consensus_reduction import consensus_reduction
from aslb_coop.walking.force_dynamics import dynamics_residual, recover_torques
from aslb_coop.walking.force_layout import NODE_OF_LEG, OFF, ForceLayout, unpack
from aslb_coop.walking.qp import solve_walking_qp
from aslb_coop.walking.sparse_rows import RowBuilder
from coop_common.qp import QpProblem, QpResult

FRICTION_C = 0.707          # pyramid factor of eq. (54)


@dataclass
class ForceProblem:
    """Data of one force QP (N intervals). ``dyn[k][a]``: AgentDynamics of agent a+1 at k."""

    dt: float
    dyn: list
    x_nom: np.ndarray           # (N+1, 24)
    F_nom: np.ndarray           # (N, 3)
    W_nom: np.ndarray           # (N, 4, 6)
    contact: int                # 2 or 3
    x0_body: np.ndarray         # (6,) fixed initial body velocity
    u_ref: np.ndarray           # (3,) or (N+1, 3): u_B,ref in F_B
    consensus: np.ndarray       # (r, 24): graph consensus rows for a signal of size 6
    mu: float
    Qu: float
    Qw: float
    Qvert: float
    Qomega: float
    Qreg: float = 1e-4
    Qtrack: float = 10.0        # ours: swing-leg joint rates -> the Bezier's nominal
    stance_box: tuple[np.ndarray, np.ndarray] | None = None
    stance_r0: np.ndarray | None = None
    #: touch-down (ours): (world-z row of R_IB, base height p_z [m], swing foot r_s(0) in F_B):
    #: the swing foot reaches the ground plane z = 0 at k = N+1 (Euler-integrated, fixed R).
    touchdown: tuple[np.ndarray, float, np.ndarray] | None = None

    @property
    def N(self) -> int:
        return self.F_nom.shape[0]


@dataclass
class ForceSolution:
    """Optimised trajectories and diagnostics of one force QP."""

    x: np.ndarray        # (N+1, 24)
    F: np.ndarray        # (N, 3)
    W: np.ndarray        # (N, 4, 6)
    tau: np.ndarray      # (N, 6): [tau_2 (right), tau_3 (left)]
    qp: QpResult
    dynamics_residual: float
    friction_violation: float
    binding: str         # constraint family with the largest violation ("" if none)


def friction_rows(mu: float) -> np.ndarray:
    """Rows P with P F <= 0 for the pyramid (54)-(55), F = [t, n, s] = [x, y, z] in F_B."""
    c = FRICTION_C * mu
    t, n, s = np.eye(3)
    return np.array([t - c * n, -t - c * n, s - c * n, -s - c * n,
                     t + s - 2 * c * n, -t - s - 2 * c * n])


def _dyn_blocks(p: ForceProblem, lay: ForceLayout, k: int, a: int):
    """Blocks and constant of agent a's Euler dynamics at interval k, in the corrections."""
    d = p.dyn[k][a]
    dt = p.dt
    r = slice(0, 6)  # the root rows (43)-(44); the joint rows only define tau (recovered after)
    blocks = [(lay.x(k, a), (dt * d.C - d.M)[r]), (lay.x(k + 1, a), d.M[r])]
    ja = d.J_interface
    if a == 0:
        for node in (0, 1):
            blocks.append((lay.w(k, node), dt * ja.T))
    else:
        leg = a + 1
        blocks.append((lay.w(k, NODE_OF_LEG[leg]), -dt * ja.T[r]))
        if leg == p.contact:
            blocks.append((lay.f(k), -dt * d.J_contact.T[r]))
    return blocks, d.G[r]


def assemble(p: ForceProblem):
    """(H, g, A, b, C, l, u, rows_eq, rows_in, layout) of the force QP in the corrections."""
    n_int = p.N
    lay = ForceLayout(n_int)
    nom = lay.pack(p.x_nom, p.F_nom, p.W_nom)
    eq = RowBuilder(lay.size)
    # rows stage by stage (the interval's rows next to its variables): ProxSuite's sparse
    # factorisation of the KKT matrix then stays banded (the same equations in any row order).
    # Rows are added with their constants; b = constant - A nom once they are all in.
    eq.add([(lay.x(0, 0), np.eye(6))], p.x0_body, family="initial state")
    cons = p.consensus
    ac = p.contact - 1
    zeros = np.zeros(cons.shape[0])
    for k in range(n_int + 1):
        ja = [p.dyn[min(k, n_int - 1)][a].J_interface for a in range(3)]
        eq.add([(lay.x(k, 0), cons[:, 0:6] @ ja[0] + cons[:, 6:12] @ ja[0]),
                (lay.x(k, 1), cons[:, 12:18] @ ja[1]), (lay.x(k, 2), cons[:, 18:24] @ ja[2])],
               zeros, family="state consensus (26)")
        if k == n_int:
            break
        eq.add([(lay.x(k, ac), p.dyn[k][ac].J_contact)], 0.0, family="no-slip contact (53)")
        eq.add([(lay.w(k, 0), cons)], zeros, family="wrench consensus (26)")
        for a in range(3):
            blocks, grav = _dyn_blocks(p, lay, k, a)
            eq.add(blocks, -p.dt * grav, family=f"dynamics (45) agent {a + 1}")
    ineq = RowBuilder(lay.size)
    pf = friction_rows(p.mu)
    for k in range(n_int):
        ineq.add([(lay.f(k), pf)], -np.inf, -pf @ p.F_nom[k], family="friction pyramid (55)")
    if p.stance_box is not None and p.stance_r0 is not None:
        lo, hi = p.stance_box
        acc = []
        for k in range(n_int):
            jq = p.dyn[k][ac].J_contact[:, 6:9]
            acc.append((lay.x(k, ac) + 6, p.dt * jq))
            const = p.stance_r0 + _apply(acc, nom)
            ineq.add(list(acc), lo - const, hi - const, family="stance foot box (ours)")
    if p.touchdown is not None:
        row, pz, rs0 = p.touchdown
        sa = 5 - p.contact - 1
        blocks = []
        for k in range(n_int):
            blocks.append((lay.x(k, 0), p.dt * row[None, :] @ np.eye(3, 6)))
            blocks.append((lay.x(k, sa) + 6, p.dt * row[None, :] @ p.dyn[k][sa].J_contact[:, 6:9]))
        eq.add(blocks, -pz - row @ rs0, family="touch-down (ours)")
    b, _ = eq.bounds()
    b = b - eq.product(nom)
    # cost (56)-(59): H depends only on the configuration (built once per one), g on nom
    g = _cost_gradient(p, lay, nom)
    H = _cost_hessian(n_int, p.contact, p.Qu, p.Qvert, p.Qomega, p.Qtrack, p.Qw, p.dt,
                      p.Qreg).copy()
    A = eq.matrix()
    C = ineq.matrix()
    lo, hi = ineq.bounds()
    return H, g, A, b, C, lo, hi, eq, ineq, lay, nom


def _cost_gradient(p: ForceProblem, lay: ForceLayout, nom: np.ndarray) -> np.ndarray:
    """g of the cost at the nominal (corrections 0): the terms of :func:`_cost_hessian` (the
    Qtrack term targets the nominal itself, so its gradient is zero)."""
    n_int = p.N
    g = np.zeros(lay.size)
    uref = np.broadcast_to(np.asarray(p.u_ref, float), (n_int + 1, 3))
    body = lay.STRIDE * np.arange(1, n_int + 1)  # lay.x(k, 0), k = 1..N
    weights = np.array([p.Qu, p.Qvert, p.Qu])
    g[body[:, None] + np.arange(3)] += 2 * weights * (nom[body[:, None] + np.arange(3)]
                                                      - uref[1:])
    omega = body[:, None] + np.arange(3, 6)
    g[omega] += 2 * p.Qomega * nom[omega]
    wq = p.Qw * p.dt**2  # eq. (59) as printed: qdd ~ dt (x_{k+1} - x_k)
    joints = np.r_[OFF[1] + 6:OFF[1] + 9, OFF[2] + 6:OFF[2] + 9]
    i0 = (lay.STRIDE * np.arange(n_int))[:, None] + joints  # (N, 6): the legs' joints at k
    i1 = i0 + lay.STRIDE                                      # ... and at k + 1
    dv = nom[i1] - nom[i0]
    g[i0] += -2 * wq * dv
    g[i1] += 2 * wq * dv
    return g


@lru_cache(maxsize=64)
def _cost_hessian(n_int: int, contact: int, Qu: float, Qvert: float, Qomega: float,
                  Qtrack: float, Qw: float, dt: float, Qreg: float) -> sp.csc_matrix:
    """H of the cost (56)-(59) plus the regularisation Qreg: Qu on u_B,xz, Qvert on u_B,y,
    Qomega on omega_B, Qtrack on the swing-leg rates, Qw on dt (x_{k+1} - x_k) of the legs'
    joints (do not modify the cached matrix: copy it)."""
    lay = ForceLayout(n_int)
    n = lay.size
    diag = np.zeros(n)
    body = lay.STRIDE * np.arange(1, n_int + 1)  # lay.x(k, 0), k = 1..N
    diag[body] += 2 * Qu
    diag[body + 2] += 2 * Qu
    diag[body + 1] += 2 * Qvert
    diag[body[:, None] + np.arange(3, 6)] += 2 * Qomega
    sa = 5 - contact - 1
    diag[(lay.STRIDE * np.arange(n_int + 1) + OFF[sa] + 6)[:, None] + np.arange(3)] += 2 * Qtrack
    wq = Qw * dt**2
    joints = np.r_[OFF[1] + 6:OFF[1] + 9, OFF[2] + 6:OFF[2] + 9]
    i0 = ((lay.STRIDE * np.arange(n_int))[:, None] + joints).ravel()  # joints at k
    i1 = i0 + lay.STRIDE                                                # ... and at k + 1
    diag[i0] += 2 * wq
    diag[i1] += 2 * wq
    diag += 2 * Qreg
    off = np.full(i0.size, -2 * wq)
    return sp.csc_matrix((np.concatenate([diag, off, off]),
                          (np.concatenate([np.arange(n), i0, i1]),
                           np.concatenate([np.arange(n), i1, i0]))), shape=(n, n))


def _apply(blocks, vec: np.ndarray) -> np.ndarray:
    out = None
    for c0, blk in blocks:
        blk = np.atleast_2d(blk)
        y = blk @ vec[c0:c0 + blk.shape[1]]
        out = y if out is None else out + y
    return cast(np.ndarray, out)


def solve_force(p: ForceProblem) -> ForceSolution:
    """Assemble and solve the force QP (its consensus rows in closed form,
    :mod:`.consensus_reduction`; ``qp.x`` then holds every correction, ``qp.y`` the duals of
    the other equality rows); report residuals and the binding family."""
    H, g, A, b, C, lo, hi, eq, ineq, lay, nom = assemble(p)
    # the consensus rows (26) in closed form: the same QP on about half the variables. Its
    # tolerance 1e-12 costs about one iteration more and keeps the solution within ~1e-9
    # (relative) of the exact minimiser (an active-set solve of the full QP)
    red = consensus_reduction(A, b, eq.families.get("state consensus (26)", [])
                              + eq.families.get("wrench consensus (26)", []))
    hr, gr, ar, br, cr, lr, ur = red.reduce(H, g, b, C, lo, hi)
    qp = QpProblem(hr, gr, ar, br, cr, lr, ur, name="force_qp.solve_force")
    # DAQP (dual active set) is ~4x faster than ProxSuite at this size; it needs independent
    # equality rows and a strictly convex cost, so a failed solve is repeated by the proximal
    # ProxSuite (which also reports the infeasible problems as before)
    res = solve_walking_qp(qp, backend="daqp", eps=1e-12, max_iter=1000)
    if not res.ok:
        res = solve_walking_qp(qp, backend="sparse", eps=1e-12, max_iter=1000,
                               max_iter_in=100)
    res.x = red.full(res.x)  # the corrections of every variable
    full = nom + res.x
    x, F, W = unpack(lay, full)
    tau = recover_torques(p, x, F, W) if np.all(np.isfinite(full)) else np.full((p.N, 6), np.nan)
    if not np.all(np.isfinite(full)):
        return ForceSolution(x, F, W, tau, res, np.inf, np.inf, "non-finite solution")
    r_dyn = float(dynamics_residual(p, x, F, W, tau).max(initial=0.0))
    fv = float(np.maximum(F @ friction_rows(p.mu).T, 0.0).max(initial=0.0))
    eviol = np.abs(A @ res.x - b)
    iviol = np.maximum(np.maximum(lo - C @ res.x, C @ res.x - hi), 0.0)
    worst, name = 0.0, ""
    for fam in eq.families:
        v = eviol[eq.family_rows(fam)].max(initial=0.0)
        if v > worst:
            worst, name = v, fam
    for fam in ineq.families:
        v = iviol[ineq.family_rows(fam)].max(initial=0.0)
        if v > worst:
            worst, name = v, fam
    return ForceSolution(x, F, W, tau, res, r_dyn, fv, name if worst > 1e-7 else "")
