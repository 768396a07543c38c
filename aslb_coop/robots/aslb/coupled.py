"""Coupled dynamics of the three reduced ASLB agents: one sparse Gauss least-constraint QP.

Same structure as :mod:`aslb_coop.core.coupled` (H = diag{M_i}, g = col{C_i v_i + G_i - S_i tau_i
- J_C,i' F_C,i}, equality rows = the acceleration consensus of eq. (26) built from
``agents.graph.consensus_matrix(6)`` on the node-stacked accelerations [J_A,1 a_1; J_A,2 a_1;
J_A,3 a_2; J_A,4 a_3]), but on the agents of :mod:`aslb_coop.robots.aslb.agents`, whose legs
carry the 5R closure reduced into their coordinates.  All nodes sit at F_B with constant Jacobians
[I6 0], so the consensus drift is zero.

KKT: ``H x + g + A' y = 0``; ``W = sqrt(w) y`` per link is the wrench the BODY applies on the
LEG at F_B ([force N; torque N m], F_B axes); the body receives -W (action = minus reaction).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import cast

import numpy as np
import scipy.sparse as sp

from aslb_coop.errors import InputError, SolverError
from aslb_coop.robots.aslb.agents import AslbAgents
from coop_common.qp import QpProblem, QpSettings, solve_qp

METHODS = ("proxqp_sparse", "proxqp_dense", "kkt_sparse", "kkt_dense")


@dataclass
class AslbCoupledResult:
    """Result of :func:`aslb_coupled_forward_dynamics`."""

    a: np.ndarray                      # lumped active accelerations (12), closed_loop order
    agent_accels: list[np.ndarray]     # [a_1 (6), a_2 (9), a_3 (9)]
    wrenches: dict[str, np.ndarray]    # body-on-leg wrench at F_B per leg [N; N m]
    consensus_residual: float          # max |A x - b|
    status: str
    solve_ms: float = 0.0              # wall time of the solver call [ms]


def _agent_taus(tau) -> list[np.ndarray]:
    t = np.asarray(tau, dtype=float).reshape(-1)
    if t.shape != (6,) or not np.all(np.isfinite(t)):
        raise InputError("tau must hold 6 finite active torques [N m]")
    return [np.zeros(0), t[:3], t[3:]]


def assemble(agents: AslbAgents, q_a, v_a, tau, foot_forces: dict[str, np.ndarray] | None = None):
    """(H, g, A, b) of the coupled QP at a lumped active state; foot forces in F_B [N]."""
    states = agents.split_state(q_a, v_a)
    taus = _agent_taus(tau)
    blocks, gs, jnodes = [], [], []
    for k, (qi, vi) in enumerate(states):
        dyn = agents.agent_dynamics(k + 1, qi, vi)
        g = dyn.C @ vi + dyn.G
        if dyn.S is not None:
            g = g - dyn.S @ taus[k]
            leg = agents.agents[k].leg
            f = (foot_forces or {}).get(cast(str, leg))  # leg agents have S and a leg
            if f is not None:
                f = np.asarray(f, dtype=float).reshape(-1)
                if f.shape != (3,) or not np.all(np.isfinite(f)):
                    raise InputError(f"foot force of the {leg} leg must be 3 finite numbers [N]")
                g = g - cast(np.ndarray, dyn.J_contact).T @ f
        blocks.append(dyn.M)
        gs.append(g)
        jnodes.append(dyn.J_interface)
    off = np.cumsum([0] + [b.shape[0] for b in blocks])
    node_rows = []
    owner = [0, 0, 1, 2]  # node -> agent (eq. 23: Agent 1 owns nodes 1 and 2)
    for node, k in enumerate(owner):
        row = np.zeros((6, off[-1]))
        row[:, off[k]:off[k + 1]] = jnodes[k]
        node_rows.append(row)
        del node
    n_mat = sp.csr_matrix(np.vstack(node_rows))
    a_mat = (agents.graph.consensus_matrix(6) @ n_mat).tocsc()
    h_mat = sp.block_diag(blocks, format="csc")
    return h_mat, np.concatenate(gs), a_mat, np.zeros(a_mat.shape[0]), off


def aslb_coupled_forward_dynamics(agents: AslbAgents, q_a, v_a, tau,
                                  foot_forces: dict[str, np.ndarray] | None = None,
                                  method: str = "proxqp_sparse",
                                  eps: float = 1e-12) -> AslbCoupledResult:
    """Accelerations of the three coupled agents and the interface wrenches (eq. 26, 28)."""
    if method not in METHODS:
        raise InputError(f"unknown method '{method}' (choose {', '.join(METHODS)})")
    h_mat, g, a_mat, b, off = assemble(agents, q_a, v_a, tau, foot_forces)
    n, neq = h_mat.shape[0], a_mat.shape[0]
    t0 = time.perf_counter()
    if method.startswith("kkt"):
        if method == "kkt_dense":
            kkt = np.block([[h_mat.toarray(), a_mat.toarray().T],
                            [a_mat.toarray(), np.zeros((neq, neq))]])
            sol = np.linalg.solve(kkt, np.concatenate([-g, b]))
        else:
            from scipy.sparse.linalg import splu

            kkt = sp.bmat([[h_mat, a_mat.T], [a_mat, None]], format="csc")
            sol = splu(kkt).solve(np.concatenate([-g, b]))
        x, y, status = sol[:n], sol[n:], "solved"
    else:
        backend = "dense" if method == "proxqp_dense" else "sparse"
        problem = QpProblem(h_mat, g, a_mat, b, name="ASLB coupled dynamics QP")
        res = solve_qp(problem, backend, QpSettings(eps_abs=eps, eps_rel=0.0, max_iter=1000))
        status = res.status
        if not res.ok:
            raise SolverError(problem.name, status, f"primal residual {res.primal_residual:.3g}")
        x, y = res.x, res.y
    solve_ms = 1e3 * (time.perf_counter() - t0)
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise SolverError("ASLB coupled dynamics QP", "nan", "non-finite solution")
    accels = [x[off[k]:off[k + 1]].copy() for k in range(3)]
    links = agents.graph.links()  # [(0, 2, w), (1, 3, w)]: body-right, body-left
    wrenches = {}
    for r, (i, j, w) in enumerate(links):
        leg = agents.agents[agents.graph.agent_of_node(j)].leg
        wrenches[leg] = np.sqrt(w) * y[6 * r:6 * r + 6]
        del i
    a = np.r_[accels[0], accels[1][6:], accels[2][6:]]
    return AslbCoupledResult(a=a, agent_accels=accels, wrenches=wrenches,
                             consensus_residual=float(np.max(np.abs(a_mat @ x - b))),
                             status=status, solve_ms=solve_ms)
