"""Cooperative task prioritisation, paper Sec. 8.3, eq. (71)-(84).

Conventions
-----------
* A task t acts on a subset s of the state (p, v, e, w: 3 components each of the quad state):
  eps_t = a_ij (x_j[s] - x_i[s]) (71) with x_j the neighbour (the rover's docking reference).
* The local state space (LSS) of a task is S = [x_j; x_i] (2 n entries, here n = 12) and
  eps_t' = M_t S' with M_t = a_ij [P_s, -P_s] (72)-(73), P_s the row selector of subset s.
* Priorities: a mapping {subset: rank}, rank 1 = highest; tasks are stacked in rank order.
* Recursive null-space projection (75)-(76): S_1 = M_1^+ eps_1,
  S_t = S_{t-1} + (M_t Phi_{t-1})^+ (eps_t - M_t S_{t-1}),
  Phi_1 = I - M_1^+ M_1, Phi_t = Phi_{t-1} - (M_t Phi_{t-1})^+ (M_t Phi_{t-1}).
  This is linear in the stacked eps: S_T = Psi eps (77).
* Task weight (79)/(81): Q_eps = Psi^T blkdiag(Qs, Qs) Psi with Qs (n x n) weighting each half
  of S.  For the paper's disjoint state-subset tasks M_t Phi_{t-1} = M_t, so Psi = [M_1^+ ...
  M_T^+] and Psi^T Psi = I / (2 a_ij^2): Remark 1's gammas are then all equal (the ordering holds
  with equality) and the priorities only order eps; they change the solution when tasks overlap.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from uav_ugv.errors import ScenarioError

SUBSETS: dict[str, slice] = {"p": slice(0, 3), "v": slice(3, 6), "e": slice(6, 9),
                             "w": slice(9, 12)}
#: weight of the rover -> quad edge of the docking leader-follower graph
DOCKING_EDGE_WEIGHT = 1.0
DEFAULT_PRIORITIES: dict[str, int] = {"p": 2, "v": 3, "e": 1, "w": 4}
_ATOL = 1e-9  # singular values below this (absolute) count as exhausted null space


def _pinv(a: np.ndarray) -> np.ndarray:
    """Moore-Penrose inverse with an ABSOLUTE singular-value cut-off (robust once Phi ~ 0)."""
    u, s, vt = np.linalg.svd(a, full_matrices=False)
    keep = s > _ATOL
    return (vt[keep].T / s[keep]) @ u[:, keep].T


def docking_edge_weight() -> float:
    """a_ij of the docking pair's leader-follower graph (Sec. 8): rover node 0 leads quad node 1.

    The graph has one directed edge rover -> quad of unit weight, so a_ij = 1; the governor
    scales the rover's shared state by it.
    """
    return DOCKING_EDGE_WEIGHT


def ordered_subsets(priorities: Mapping[str, int] | None = None) -> list[str]:
    """Subset names sorted by rank (1 first); validates the mapping."""
    pr = dict(DEFAULT_PRIORITIES if priorities is None else priorities)
    if not pr or set(pr) - set(SUBSETS):
        raise ScenarioError(f"priorities must map a subset of {list(SUBSETS)} to ranks, got {pr}")
    if len(set(pr.values())) != len(pr):
        raise ScenarioError(f"priority ranks must be distinct, got {pr}")
    return sorted(pr, key=lambda s: pr[s])


def task_matrix(sel: slice | Sequence[int], n: int, a_ij: float) -> np.ndarray:
    """M_t = a_ij [P_s, -P_s] of eq. (72)-(73), shape (n_s, 2 n), for S = [x_j; x_i]."""
    p = np.eye(n)[sel]
    return a_ij * np.hstack([p, -p])


def nullspace_recursion(ms: Sequence[np.ndarray]) -> tuple[np.ndarray, list[np.ndarray]]:
    """Psi of eq. (77) and the projectors Phi_t of eq. (76) for tasks ``ms`` in priority order."""
    nst = ms[0].shape[1]
    sizes = [m.shape[0] for m in ms]
    offs = np.concatenate([[0], np.cumsum(sizes)])
    ne = int(offs[-1])
    psi = np.zeros((nst, ne))
    phi = np.eye(nst)
    phis = []
    for t, m in enumerate(ms):
        sel = np.zeros((sizes[t], ne))
        sel[:, offs[t]:offs[t + 1]] = np.eye(sizes[t])
        mp = m @ phi
        k = _pinv(mp)
        psi = psi + k @ (sel - m @ psi)  # S_t = S_{t-1} + K_t (eps_t - M_t S_{t-1})
        phi = phi - k @ mp
        phis.append(phi.copy())
    return psi, phis


def prioritized_velocity(ms: Sequence[np.ndarray], eps: Sequence[np.ndarray]) -> np.ndarray:
    """S_T' from eq. (75) evaluated task by task (reference for ``nullspace_recursion``)."""
    phi = np.eye(ms[0].shape[1])
    s = _pinv(ms[0]) @ eps[0]
    phi = phi - _pinv(ms[0]) @ ms[0]
    for m, e in zip(ms[1:], eps[1:], strict=True):
        mp = m @ phi
        k = _pinv(mp)
        s = s + k @ (e - m @ s)
        phi = phi - k @ mp
    return s


def task_weight(psi: np.ndarray, qs: np.ndarray) -> np.ndarray:
    """Q_eps = Psi^T blkdiag(Qs, Qs) Psi, eq. (79)/(81)."""
    n = qs.shape[0]
    w = np.zeros((2 * n, 2 * n))
    w[:n, :n] = qs
    w[n:, n:] = qs
    return psi.T @ w @ psi


def gammas(psi: np.ndarray, sizes: Sequence[int]) -> np.ndarray:
    """Remark 1: gamma_t with L(eps) = S^T S = sum_t gamma_t |eps_t|^2 (mean diagonal per block).

    Raises ScenarioError when Psi^T Psi is not block-diagonal-scalar (Remark 1 does not apply).
    """
    g = psi.T @ psi
    offs = np.concatenate([[0], np.cumsum(sizes)])
    out = []
    for t in range(len(sizes)):
        blk = g[offs[t]:offs[t + 1], offs[t]:offs[t + 1]]
        out.append(float(np.mean(np.diag(blk))))
    d = np.zeros_like(g)
    for t in range(len(sizes)):
        d[offs[t]:offs[t + 1], offs[t]:offs[t + 1]] = out[t] * np.eye(sizes[t])
    if not np.allclose(g, d, atol=1e-9 * max(1.0, float(np.abs(g).max()))):
        raise ScenarioError("Psi^T Psi is not block-scalar: Remark 1 does not apply")
    return np.array(out)


def state_error_weight(qs: np.ndarray, a_ij: float = 1.0,
                       priorities: Mapping[str, int] | None = None) -> np.ndarray:
    """W (n x n) with eps^T Q_eps eps = (x_j - x_i)^T W (x_j - x_i), the cost the MPCs use.

    eps = a_ij Pi (x_j - x_i), Pi the rank-ordered stack of the prioritised subsets (a subset
    missing from ``priorities`` is not tracked).
    """
    n = qs.shape[0]
    order = ordered_subsets(priorities)
    ms = [task_matrix(SUBSETS[s], n, a_ij) for s in order]
    psi, _ = nullspace_recursion(ms)
    q_eps = task_weight(psi, qs)
    pi = np.vstack([np.eye(n)[SUBSETS[s]] for s in order])
    return (a_ij ** 2) * pi.T @ q_eps @ pi


def lifted_weight(w: np.ndarray, horizon: int) -> np.ndarray:
    """Q_bar_eps of eq. (83)-(84): the stage weight repeated over the horizon (block diagonal)."""
    return np.kron(np.eye(horizon), w)
