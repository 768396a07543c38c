"""Contact-phase optimisation, eq. (33)-(36), and the integer search on the current Nn.

Decision variables (eq. 33): the initial LIPM state of every phase, z = [^1x_1; ...; ^Np x_1]
(4 Np). Sample k of phase p is ^p x_k = Ad^(k-1) ^p x_1 (eq. 31). Constraints:

* initial: the position of ^1x_1 is the measured contact point (sensor); its velocity is free
  as in the paper ("find the initial conditions"), or the measured -u_B,xz (``fix_velocity``),
* continuity (34): velocity of Ad ^p x_Nn (one Euler step after the last sample, so a phase
  of Nn samples lasts Nn dt) equals the velocity of ^(p+1)x_1; the position jumps to the other
  foot (the next foothold, free),
* bounds (35): the position of every sample inside the contact leg's box; legs alternate.

Cost (36): sum over samples of (u_ref,xz + v)' Qs (u_ref,xz + v) + dr' Qp dr (the printed second
term repeats [0 I]; we read it as the position term it is weighted for).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from typing import cast

import numpy as np

from aslb_coop.walking.config import WalkConfig
from aslb_coop.walking.lipm import orbit, propagators, rollout
from aslb_coop.walking.qp import solve_reused_qp, violation
from aslb_coop.walking.soft import soften
from coop_common.qp import SOLVED, QpProblem, QpResult

FEAS_TOL = 1e-7  # [m, m/s] constraint tolerance to call a contact QP feasible


@dataclass
class ContactProblem:
    """Matrices of one contact QP (for a given current-phase horizon)."""

    H: np.ndarray
    g: np.ndarray
    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    horizons: list[int]
    legs: list[int]
    families: dict[str, slice]  # row ranges of A ("initial", "continuity") and C ("bounds")
    const: float                # constant part of the cost


@dataclass
class ContactPlan:
    """Solution of the contact phase: per-phase trajectories and the chosen current Nn."""

    Nn: int
    legs: list[int]
    horizons: list[int]
    phases: list[np.ndarray]           # each (Nn_p, 4): [dr_x, dr_z, v_x, v_z]
    cost: float                        # cost per sample (the search criterion)
    qp: QpResult
    searched: dict[int, tuple[str, float]] = field(default_factory=dict)  # Nn -> (status, cost)
    slack: float = 0.0                 # largest bound slack [m] (soft bounds only)

    @property
    def next_foothold(self) -> np.ndarray:
        """Initial contact point of phase 2 relative to the CoM, x-z [m] (passed to swing)."""
        return self.phases[1][0, 0:2].copy()


@lru_cache(maxsize=64)
def _propagators(omega0: float, dt: float, n: int) -> np.ndarray:
    """:func:`.lipm.propagators`, computed once per (omega0, dt, n) (read-only)."""
    out = propagators(omega0, dt, n)
    out.setflags(write=False)
    return out


def _phase_legs(first_leg: int, n: int) -> list[int]:
    return [first_leg if p % 2 == 0 else 5 - first_leg for p in range(n)]


def phase_targets(cfg: WalkConfig, nn: int, leg: int, u_ref_xz: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Targets (nn, 2) of dr and d/dt dr [m, m/s] in the cost (36) of one phase of ``nn``
    samples on leg ``leg``: the paper's dr -> 0, d/dt dr -> -u_ref, or (``cfg.lipm_orbit``, ours)
    the periodic LIPM orbit of :func:`.lipm.orbit` with mean velocity u_ref and the foot
    ``step_width / 2`` to its own side of the CoM (right leg: +z)."""
    u = np.asarray(u_ref_xz, float)
    if not cfg.lipm_orbit:
        return np.zeros((nn, 2)), np.tile(-u, (nn, 1))
    side = 0.5 * cfg.step_width * (1.0 if leg == 2 else -1.0)
    ox = orbit(cfg.omega0, cfg.dt, nn, 0.0, float(u[0]))
    oz = orbit(cfg.omega0, cfg.dt, nn, side, float(u[1]))
    if not cfg.orbit_sagittal:
        ox = np.stack([np.zeros(nn), np.full(nn, -u[0])], axis=1)
    return np.stack([ox[:, 0], oz[:, 0]], axis=1), np.stack([ox[:, 1], oz[:, 1]], axis=1)


@dataclass(frozen=True)
class PhaseBlock:
    """One phase's share of eq. (35)-(36) on its 4 variables ^p x_1."""

    H: np.ndarray      # (4, 4) cost Hessian
    g: np.ndarray      # (4,) cost gradient
    const: float       # constant cost
    C: np.ndarray      # (2 nn, 4) sample positions (bounds rows)
    lo: np.ndarray     # (2 nn,)
    hi: np.ndarray     # (2 nn,)


def phase_block(cfg: WalkConfig, prop: np.ndarray, nn: int, leg: int,
                u_ref_xz: np.ndarray) -> PhaseBlock:
    """Cost (36) and bounds (35) of a phase of ``nn`` samples on leg ``leg`` (vectorised over
    the samples; ``prop`` from :func:`.lipm.propagators`)."""
    pr, pv = prop[:nn, 0:2, :], prop[:nn, 2:4, :]
    r_t, v_t = phase_targets(cfg, nn, leg, u_ref_xz)
    H = 2.0 * (cfg.Qs * np.einsum("kij,kil->jl", pv, pv)
               + cfg.Qp * np.einsum("kij,kil->jl", pr, pr))
    g = -2.0 * (cfg.Qs * np.einsum("kij,ki->j", pv, v_t)
                + cfg.Qp * np.einsum("kij,ki->j", pr, r_t))
    const = cfg.Qs * float(np.sum(v_t * v_t)) + cfg.Qp * float(np.sum(r_t * r_t))
    blo, bhi = cfg.contact_bounds(leg)
    return PhaseBlock(H, g, const, pr.reshape(2 * nn, 4), np.tile(blo, nn), np.tile(bhi, nn))


def build_contact_qp(cfg: WalkConfig, x0: np.ndarray, contact_leg: int, nn1: int,
                     u_ref_xz: np.ndarray, fix_velocity: bool = False,
                     later: list[PhaseBlock] | None = None) -> ContactProblem:
    """Assemble eq. (33)-(36) for current horizon ``nn1`` and initial state ``x0`` (4,).
    ``later``: the blocks of phases 2..Np when already built (they do not depend on ``nn1``)."""
    npz = cfg.Np
    horizons = [nn1] + [cfg.nn_future] * (npz - 1)
    legs = _phase_legs(contact_leg, npz)
    n = 4 * npz
    prop = _propagators(cfg.omega0, cfg.dt, max(horizons))
    if later is None:
        later = [phase_block(cfg, prop, nn, leg, u_ref_xz)
                 for nn, leg in zip(horizons[1:], legs[1:], strict=True)]
    blocks = [phase_block(cfg, prop, nn1, legs[0], u_ref_xz), *later]
    H = np.zeros((n, n))
    g = np.zeros(n)
    C = np.zeros((2 * sum(horizons), n))
    row = 0
    for p, blk in enumerate(blocks):
        j = slice(4 * p, 4 * p + 4)
        H[j, j] = blk.H
        g[j] = blk.g
        C[row:row + blk.C.shape[0], j] = blk.C
        row += blk.C.shape[0]
    const = sum(blk.const for blk in blocks)
    n_init = 4 if fix_velocity else 2
    A = np.zeros((n_init + 2 * (npz - 1), n))
    A[:n_init, :n_init] = np.eye(n_init)
    b = np.zeros(A.shape[0])
    b[:n_init] = np.asarray(x0, float)[:n_init]
    for p in range(npz - 1):
        r = slice(n_init + 2 * p, n_init + 2 * p + 2)
        A[r, 4 * p:4 * p + 4] = prop[horizons[p], 2:4, :]
        A[r, 4 * p + 6:4 * p + 8] = -np.eye(2)
    fam = {"initial": slice(0, n_init), "continuity": slice(n_init, A.shape[0]),
           "bounds": slice(0, C.shape[0])}
    return ContactProblem(H, g, A, b, C, np.concatenate([blk.lo for blk in blocks]),
                          np.concatenate([blk.hi for blk in blocks]), horizons, legs, fam, const)


def binding_family(prob: ContactProblem, x: np.ndarray) -> str:
    """Name of the constraint family with the largest violation at ``x``."""
    eq = np.abs(prob.A @ x - prob.b)
    vin = violation(prob.C, x, prob.lo, prob.hi)
    worst = {"initial": eq[prob.families["initial"]].max(initial=0.0),
             "continuity": eq[prob.families["continuity"]].max(initial=0.0),
             "bounds (35)": vin.max(initial=0.0)}
    return max(worst, key=cast("Callable[[str], float]", worst.get))


def solve_contact(prob: ContactProblem, cfg: WalkConfig,
                  slack_weight: float | None = None) -> tuple[QpResult, bool, float]:
    """Solve one contact QP; return (result, feasible, cost per sample). ``slack_weight``:
    soft bounds (35) (:mod:`.soft`); ``result.x`` then ends with the slacks."""
    if slack_weight is not None:
        n = prob.H.shape[0]
        H, g, A, C, lo, hi = soften(prob.H, prob.g, prob.A, prob.C, prob.lo, prob.hi,
                                    slack_weight)
        res = solve_reused_qp(QpProblem(H, g, A, prob.b, C, lo, hi,
                                         name="contact_qp.solve_contact_soft"),
                               max_iter=300, max_iter_in=50)
        x = res.x[:n]
        ok = res.status == SOLVED and bool(np.all(np.isfinite(res.x)))
        cost = 0.5 * x @ prob.H @ x + prob.g @ x + prob.const if ok else np.inf
        return res, ok, float(cost / sum(prob.horizons))
    res = solve_reused_qp(QpProblem(prob.H, prob.g, prob.A, prob.b, prob.C, prob.lo, prob.hi,
                                     name="contact_qp.solve_contact"),
                           max_iter=300, max_iter_in=50)
    x = res.x
    ok = bool(np.all(np.isfinite(x)))
    if ok:
        viol = max(np.abs(prob.A @ x - prob.b).max(initial=0.0),
                   violation(prob.C, x, prob.lo, prob.hi).max(initial=0.0))
        ok = res.status == "PROXQP_SOLVED" and viol <= FEAS_TOL
    cost = 0.5 * x @ prob.H @ x + prob.g @ x + prob.const if ok else np.inf
    return res, ok, float(cost / sum(prob.horizons))


def plan_contact(cfg: WalkConfig, x0: np.ndarray, contact_leg: int,
                 u_ref_xz: np.ndarray, fix_velocity: bool = False,
                 rtol: float = 1e-9, slack_weight: float | None = None
                 ) -> ContactPlan | tuple[None, ContactProblem, QpResult]:
    """Integer search on the current Nn in [Nn_min, Nn_max] (later phases nominal).

    The chosen Nn has the best cost per sample among the feasible horizons; among ties
    (relative ``rtol``) the smallest. Returns ``(None, problem, result)`` of the nominal
    horizon when no horizon is feasible (the caller reports the binding family).
    """
    best = None
    searched: dict[int, tuple[str, float]] = {}
    nn_max = cfg.nn_search_max
    if fix_velocity and slack_weight is None:
        # phase 1 is fully determined by x0: its bounds (35) fail for every Nn beyond the first
        # sample that leaves the box, so those horizons need no QP
        lo, hi = cfg.contact_bounds(contact_leg)
        traj = rollout(np.asarray(x0, float), cfg.omega0, cfg.dt, nn_max)
        out = np.flatnonzero(np.any((traj[:, 0:2] < lo - FEAS_TOL)
                                    | (traj[:, 0:2] > hi + FEAS_TOL), axis=1))
        if out.size:
            nn_max = min(nn_max, max(int(out[0]), cfg.Nn_min))
    legs = _phase_legs(contact_leg, cfg.Np)
    prop = _propagators(cfg.omega0, cfg.dt, max(nn_max, cfg.nn_future))
    later = [phase_block(cfg, prop, cfg.nn_future, leg, u_ref_xz) for leg in legs[1:]]
    for nn1 in range(cfg.Nn_min, nn_max + 1):
        prob = build_contact_qp(cfg, x0, contact_leg, nn1, u_ref_xz, fix_velocity, later)
        res, ok, cost = solve_contact(prob, cfg, slack_weight)
        searched[nn1] = (res.status if ok else f"{res.status}/infeasible", cost)
        if ok and (best is None or cost < best[0] - rtol * abs(best[0])):
            best = (cost, nn1, prob, res)
    if best is None:
        return None, prob, res
    cost, nn1, prob, res = best
    phases = []
    prop = _propagators(cfg.omega0, cfg.dt, max(prob.horizons))
    for p, nn in enumerate(prob.horizons):
        x1 = res.x[4 * p:4 * p + 4]
        phases.append(np.einsum("kij,j->ki", prop[:nn], x1))
    n = prob.H.shape[0]
    slack = float(res.x[n:].max(initial=0.0)) if slack_weight is not None else 0.0
    return ContactPlan(nn1, prob.legs, prob.horizons, phases, cost, res, searched, slack)
