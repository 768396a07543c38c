"""Exact divide and conquer for any split of the agent protocol: Schur condensation onto roots.

An agent below a cut has its interface root in its first 6 coordinates (the cut's free flyer)
and obeys ``M a + h = [W; 0]`` with ``h = bias - tau`` and ``W`` the wrench its parent applies
at the interface [N; N m] (eq. 28). Eliminating its joint block gives ``W = IA a_root + b``
(:func:`condense`); its parent adds ``J' IA J`` and ``J' (IA d + b)`` to its own terms (``J``,
``d``: LOCAL Jacobian and drift of the cut's parent frame, so ``a_root = J a_parent + d``,
eq. 23-26); the root agent solves its augmented system, and accelerations flow back down
(:func:`expand`). :class:`CondensedSolver` runs this on agents that only speak the protocol
(``mass_matrix``, ``bias``; e.g. the ASLB's reduced agents); it is also the agents-with-children
step of :class:`aslb_coop.core.distributed.DistributedSolver`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from aslb_coop.errors import InputError, SolverError


@dataclass
class DistributedDynamics:
    """Result of :meth:`DistributedSolver.solve` (same conventions as ``CoupledDynamics``)."""

    a: np.ndarray  # lumped ddq [m/s^2, rad/s^2]
    agent_accels: list[np.ndarray]  # per agent, free-flyer part in the interface frame
    wrenches: list[np.ndarray]  # per cut (split.cuts order): parent-on-child, interface frame
    solve_ms: float  # wall time of the whole solve [ms]
    root_checks: list = field(default_factory=list)  # (ABA output, prescribed root accel.)
    velocity_residual: float = 0.0  # velocities are shared by construction
    status: str = "solved"
    method: str = "distributed"

    @property
    def consensus_residual(self) -> float:
        """max over the cuts of |a_node - a_root| [m/s^2, rad/s^2]: each pair (a_node, a_root)
        of ``root_checks`` holds a cut's parent-node acceleration (or the root acceleration
        an agent's ABA reproduced) and the child's root acceleration, eq. (26)."""
        return max((float(np.max(np.abs(d[:6] - a))) for d, a in self.root_checks),
                   default=0.0)


def node_accelerations(split, states, accels) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per cut, (the parent's node frame LOCAL spatial acceleration recomputed by Pinocchio's
    forward kinematics at the parent's state and solved acceleration, the child's root
    acceleration): the consensus (26) checked on the solution, independently of the solver's
    own Jacobians and drifts."""
    out = []
    for cut in split.cuts:
        pa = split.agents[cut.parent_agent]
        if pa.nv == 0:  # a node fixed in the world
            node = np.zeros(6)
        else:
            qp_, vp_ = states[cut.parent_agent]
            pin.forwardKinematics(pa.model, pa.data, qp_, vp_, accels[cut.parent_agent])
            node = pin.getFrameAcceleration(pa.model, pa.data, cut.parent_frame,
                                            pin.LOCAL).vector.copy()
        out.append((node, np.asarray(accels[cut.child_agent])[:6]))
    return out


def condense(m: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(IA, b, x)`` of ``M a + h = [W; 0]`` with the joint block eliminated: ``W = IA a_f + b``,
    ``x = M_jj^-1 [M_jf, -h_j]`` (6x6, 6, (n-6)x7)."""
    x = np.linalg.solve(m[6:, 6:], np.column_stack([m[6:, :6], -h[6:]]))
    return m[:6, :6] - m[:6, 6:] @ x[:, :6], h[:6] + m[:6, 6:] @ x[:, 6], x


def expand(x: np.ndarray, a_root: np.ndarray) -> np.ndarray:
    """Full accelerations ``[a_root; M_jj^-1 (-h_j - M_jf a_root)]`` from :func:`condense`'s x."""
    return np.r_[a_root, x[:, 6] - x[:, :6] @ a_root]


def add_child(m: np.ndarray, h: np.ndarray, jac: np.ndarray, ia: np.ndarray, b: np.ndarray,
              drift: np.ndarray) -> None:
    """Add a condensed child (``IA``, ``b``) hanging at a frame (``jac``, ``drift``), in place."""
    m += jac.T @ ia @ jac
    h += jac.T @ (ia @ drift + b)


class CondensedSolver:
    """Built once per split of the agent protocol; :meth:`solve` like ``CoupledSolver.solve``.

    Cuts must form a tree rooted at agent 0 whose children carry their root in their first 6
    coordinates.
    """

    def __init__(self, split) -> None:
        self.split = split
        n = len(split.agents)
        self.children: list[list[int]] = [[] for _ in range(n)]
        self.parent_cut: dict[int, int] = {}
        for i, c in enumerate(split.cuts):
            if c.child_agent in self.parent_cut or c.child_agent == 0:
                raise InputError("distributed dynamics need a tree of agents rooted at agent 0")
            self.children[c.parent_agent].append(i)
            self.parent_cut[c.child_agent] = i
        self.order: list[int] = [0]  # parents before children
        for k in self.order:
            self.order.extend(split.cuts[i].child_agent for i in self.children[k])
        if len(self.order) != n:
            raise InputError("distributed dynamics need every agent connected to agent 0")

    def _frame_terms(self, k: int, q, v) -> list[tuple[np.ndarray, np.ndarray]]:
        """LOCAL Jacobian and drift of every child cut's parent frame on agent ``k``."""
        a = self.split.agents[k]
        out = []
        if self.children[k]:
            pin.forwardKinematics(a.model, a.data, q, v, np.zeros(a.nv))
            pin.computeJointJacobians(a.model, a.data, q)
        for i in self.children[k]:
            f_id = self.split.cuts[i].parent_frame
            jac = pin.getFrameJacobian(a.model, a.data, f_id, pin.LOCAL)
            f = a.model.frames[f_id]
            out.append((jac, f.placement.actInv(a.data.a[f.parentJoint]).vector))
        return out

    def solve(self, q, v, tau, fext=None):
        """Agent accelerations, lumped ddq and parent-on-child wrenches (interface frames)."""
        t0 = time.perf_counter()
        sp_ = self.split
        q, v, tau = (np.asarray(x, dtype=float).ravel() for x in (q, v, tau))
        if q.shape != (sp_.lumped_nq,) or v.shape != (sp_.lumped_nv,) or \
                tau.shape != (sp_.lumped_nv,):
            raise InputError(f"q, v, tau need sizes {sp_.lumped_nq}, {sp_.lumped_nv}, "
                             f"{sp_.lumped_nv}; got {q.size}, {v.size}, {tau.size}")
        states = sp_.lumped_to_agents(q, v)
        taus = sp_.scatter_tangent(tau)
        fx = sp_.scatter_fext(fext)
        n = len(sp_.agents)
        m: list = [None] * n
        h: list = [None] * n
        frames: list = [None] * n
        ia: list = [None] * n
        b: list = [None] * n
        xs: list = [None] * n
        for k in reversed(self.order):  # up: children condense onto their roots
            a = sp_.agents[k]
            qk, vk = states[k]
            m[k] = np.array(a.mass_matrix(qk), dtype=float)
            h[k] = a.bias(qk, vk, None if fx is None else fx[k]) - taus[k]
            frames[k] = self._frame_terms(k, qk, vk)
            for i, (jac, drift) in zip(self.children[k], frames[k], strict=True):
                c = sp_.cuts[i].child_agent
                add_child(m[k], h[k], jac, ia[c], b[c], drift)
            if k:
                ia[k], b[k], xs[k] = condense(m[k], h[k])
        acc: list = [None] * n
        a_in: list = [None] * n
        wrenches: list = [None] * len(sp_.cuts)
        for k in self.order:  # down: roots' accelerations flow to the children
            acc[k] = np.linalg.solve(m[k], -h[k]) if k == 0 else expand(xs[k], a_in[k])
            if k:
                wrenches[self.parent_cut[k]] = ia[k] @ a_in[k] + b[k]
            for i, (jac, drift) in zip(self.children[k], frames[k], strict=True):
                a_in[sp_.cuts[i].child_agent] = jac @ acc[k] + drift
        a_lumped = sp_.gather_tangent(acc)
        if not np.all(np.isfinite(a_lumped)):
            raise SolverError("distributed dynamics", "nan", "non-finite accelerations")
        ms = 1e3 * (time.perf_counter() - t0)
        return DistributedDynamics(a=a_lumped, agent_accels=acc, wrenches=wrenches,
                                   solve_ms=ms, root_checks=node_accelerations(sp_, states, acc))
