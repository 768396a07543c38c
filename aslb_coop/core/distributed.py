"""Exact distributed forward dynamics of a split: divide and conquer over the tree of agents.

Every agent works on its own small Pinocchio model; only 6x6 blocks and 6-vectors travel along
the graph's edges (Featherstone's articulated-body recursion, with agents as the bodies):

1. *up*: each agent below a cut condenses its joints onto its interface root: the articulated
   inertia ``IA`` (6x6, PSD, singular along the cut joint's axis) and bias ``f1`` (6) such that
   the wrench its parent applies on it is ``W = IA (a_root - g_root) + f1`` [N; N m], with
   ``a_root`` its root's LOCAL spatial acceleration and ``g_root = [R^T g; 0]``. A leaf gets both
   from ONE ``pinocchio.aba`` call (``data.Yaba[1]``, ``data.f[1]``); an agent with children of
   its own adds theirs, ``J^T IA J`` and ``J^T (IA a_gf0 + f1)``, to its CRBA/RNEA terms and
   condenses by a Schur complement on its (positive definite) joint block;
2. the root agent solves its own small system (6x6 for a free-floating base body);
3. *down*: each child receives its root's acceleration ``a_gf = a_root - g_root`` (6), gets
   ``W`` from its condensed equation and its joint accelerations from a second ``pinocchio.aba``
   call whose root is driven by ``tau_root = (IA + I_e) a_gf + f1 + v x* I_e v``.

A child agent's massless root makes ABA singular at that root, so the solver's copy of a child
model carries a small isotropic rotational inertia ``I_e`` on it (removed again from ``IA``, and
only used to drive the root to the prescribed acceleration; joint accelerations do not depend
on it). The solver's copy also places the child's root at its parent joint's frame (the
interface placement ``P`` moves into the cut joint), so a child of the floating base takes
``q[:7], v[:6]`` directly. Results are returned in
the conventions of :class:`aslb_coop.core.coupled.CoupledSolver`: agent accelerations with the
free-flyer part in the interface frame, wrenches parent-on-child in the interface frame (eq.
28). A split whose agents are not Pinocchio trees (only the agent protocol, e.g. the ASLB's
reduced agents) runs :class:`aslb_coop.core.condense.CondensedSolver`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from aslb_coop.core.condense import (
    CondensedSolver,
    DistributedDynamics,
    add_child,
    condense,
    expand,
)
from aslb_coop.core.split import CoopSplit, root_joint
from aslb_coop.core.tree_copies import (
    child_model,
    linear_map_matrix,
    local_gravity,
    root_regulariser,
    slice_runs,
    spd_solve,
)
from aslb_coop.errors import InputError

__all__ = ["DistributedDynamics", "DistributedSolver", "distributed_forward_dynamics"]

LEAF, BODY, FIXED, GENERIC = "leaf", "body", "fixed", "generic"


@dataclass
class _Agent:
    """The solver's working copy of one agent and its buffers."""

    role: str
    model: pin.Model
    data: pin.Data
    parent: int | None
    children: list[int] = field(default_factory=list)
    attach: list[int] = field(default_factory=list)  # per child: joint id in this model
    q: np.ndarray = field(default_factory=lambda: np.zeros(0))
    v: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tau: np.ndarray = field(default_factory=lambda: np.zeros(0))
    iq: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # lumped -> q buffer
    iv: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    root_source: str = "none"  # "lumped" (root = lumped free flyer), "world", "fk"
    parent_joint: int = 0  # lumped joint the root sits on
    ie: np.ndarray = field(default_factory=lambda: np.zeros((6, 6)))  # regulariser inertia
    ie_mass: float = 0.0
    to_interface_motion: np.ndarray = field(default_factory=lambda: np.eye(6))
    to_interface_force: np.ndarray = field(default_factory=lambda: np.eye(6))
    q_runs: list = field(default_factory=list)  # (agent slice, lumped slice) copies of q
    v_runs: list = field(default_factory=list)  # same for v and tau
    out_runs: list = field(default_factory=list)  # (lumped slice, agent slice) for ddq


class DistributedSolver:
    """Built once per split; :meth:`solve` gives every agent's acceleration and the wrenches."""

    def __init__(self, split: Any) -> None:
        self.split = split
        self.protocol = None if isinstance(split, CoopSplit) else CondensedSolver(split)
        if self.protocol is not None:
            return
        lumped = split.model
        self.gravity = np.array(lumped.gravity.linear)
        self.g_world = -np.array(lumped.gravity.vector)  # universe a_gf = -g
        rj = root_joint(lumped)
        self.root_iq = (np.arange(lumped.joints[rj].idx_q, lumped.joints[rj].idx_q + 7)
                        if rj else np.zeros(0, int))
        self.needs_fk = False
        self.agents: list[_Agent] = []
        cut_of = {c.child_agent: c for c in split.cuts}
        for k, a in enumerate(split.agents):
            cut = cut_of.get(k)
            if cut is None:
                model = pin.Model(a.model)
                role = FIXED if a.nv == 0 else GENERIC
                if a.nv == 6 and model.njoints == 2 and \
                        model.joints[1].shortname() == "JointModelFreeFlyer":
                    role = BODY
                ag = _Agent(role, model, model.createData(), None)
            else:
                p = lumped.jointPlacements[cut.lumped_joint]
                model = child_model(a.model, p)
                ag = _Agent(LEAF, model, model.createData(), cut.parent_agent,
                            parent_joint=int(lumped.parents[cut.lumped_joint]))
                ag.to_interface_motion = linear_map_matrix(pin.SE3.actInv, p, pin.Motion)
                ag.to_interface_force = linear_map_matrix(pin.SE3.actInv, p, pin.Force)
                pj = ag.parent_joint
                ag.root_source = "world" if pj == 0 else ("lumped" if pj == rj else "fk")
                self.needs_fk |= ag.root_source == "fk"
            self._buffers(ag, a)
            self.agents.append(ag)
        for cut in sorted(split.cuts, key=lambda c: c.child_agent):
            par = self.agents[cut.parent_agent]
            par.children.append(cut.child_agent)
            pj = self.agents[cut.child_agent].parent_joint
            par.attach.append(split.agents[cut.parent_agent].joint_map.get(pj, 0) if pj else 0)
            if par.role == BODY and par.attach[-1] != 1:
                par.role = GENERIC
        for ag in self.agents:
            if ag.role == LEAF and ag.children:
                ag.role = GENERIC
            if ag.role == LEAF:
                ine, ag.ie_mass = root_regulariser(ag.model)
                ag.model.inertias[1] = ag.model.inertias[1] + ine
                ag.data = ag.model.createData()
                ag.ie = ine.matrix()
        self.order = list(range(len(self.agents)))  # parents precede children
        self.cut_index = {c.child_agent: i for i, c in enumerate(split.cuts)}
        root = self.agents[0]
        self.root_k = root.model.inertias[1].matrix() if root.role == BODY else None
        self._a = np.zeros(lumped.nv)
        self._zero6 = np.zeros(6)

    def _buffers(self, ag: _Agent, a) -> None:
        m = ag.model
        ag.q, ag.v, ag.tau = pin.neutral(m), np.zeros(m.nv), np.zeros(m.nv)
        iq = np.zeros(m.nq, int)
        iv = np.zeros(m.nv, int)
        iq[a.agent_iq] = a.lumped_iq
        iv[a.agent_iv] = a.lumped_iv
        if ag.root_source == "lumped":
            j0 = self.split.model.joints[ag.parent_joint]
            iq[:7] = self.root_iq
            iv[:6] = np.arange(j0.idx_v, j0.idx_v + 6)
        ag.iq, ag.iv = iq, iv
        if ag.parent is None or ag.root_source == "lumped":
            ag.q_runs, ag.v_runs = slice_runs(np.arange(m.nq), iq), slice_runs(np.arange(m.nv), iv)
        else:
            ag.q_runs = slice_runs(a.agent_iq, a.lumped_iq)
            ag.v_runs = slice_runs(a.agent_iv, a.lumped_iv)
        ag.out_runs = slice_runs(a.lumped_iv, a.agent_iv)

    # ------------------------------------------------------------------ state
    def _scatter(self, ag: _Agent, q, v, tau) -> None:
        """Agent state: its own coordinates, and its root at its parent joint's frame."""
        for dst, src in ag.q_runs:
            ag.q[dst] = q[src]
        for dst, src in ag.v_runs:
            ag.v[dst] = v[src]
            ag.tau[dst] = tau[src]
        if ag.root_source == "fk":
            d = self.split.data
            ag.q[:7] = pin.SE3ToXYZQUAT(d.oMi[ag.parent_joint])
            ag.v[:6] = d.v[ag.parent_joint].vector

    # ------------------------------------------------------------------ up / down
    def _generic_up(self, ag: _Agent, ia: list, b: list, fext: list | None) -> tuple:
        """CRBA/RNEA terms plus the children's condensed blocks; condensed if below a cut."""
        m, d = ag.model, ag.data
        pin.forwardKinematics(m, d, ag.q, ag.v, np.zeros(m.nv))
        drift = [np.array(d.a[j].vector) if j else self._zero6 for j in ag.attach]
        h = (pin.nonLinearEffects(m, d, ag.q, ag.v).copy() if fext is None else
             pin.rnea(m, d, ag.q, ag.v, np.zeros(m.nv), fext).copy())
        pin.computeJointJacobians(m, d, ag.q)
        mm = pin.crba(m, d, ag.q)
        mm = np.triu(mm) + np.triu(mm, 1).T
        jac = {}
        if ag.parent is None:
            h -= ag.tau
        else:  # a child's root is driven by its parent's wrench, not by a torque
            h[6:] -= ag.tau[6:]
        for c, j, d0 in zip(ag.children, ag.attach, drift, strict=True):
            if j == 0:  # hangs from the world: no coupling to this agent's dofs
                continue
            jac[c] = pin.getJointJacobian(m, d, j, pin.LOCAL).copy()
            add_child(mm, h, jac[c], ia[c], b[c], d0)
        if ag.parent is None:
            return mm, jac, drift, h
        ia_own, b_own, x = condense(mm, h)
        return mm, jac, drift, h, x, ia_own, b_own

    @staticmethod
    def _generic_down(ag: _Agent, up: tuple, a_root) -> np.ndarray:
        """Accelerations of an agent with children (its own coordinates, moved root)."""
        if ag.parent is None:
            mm, _, _, h = up
            return spd_solve(mm, -h)
        return expand(up[4], a_root)

    def _leaf_bias(self, ag: _Agent, y: np.ndarray, ddq0: np.ndarray) -> np.ndarray:
        """``b`` of ``W = IA a_root + b`` from the ABA pass at zero root torque."""
        b = -(y @ ddq0)
        # the regulariser's mass: its own gravity and gyroscopic wrench, taken out again
        g = local_gravity(ag.q[3:7], self.gravity)
        b[:3] += ag.ie_mass * (g[:3] - np.cross(ag.v[3:6], ag.v[:3]))
        return b

    # ------------------------------------------------------------------ solve
    def solve(self, q, v, tau, fext=None) -> DistributedDynamics:
        """Coupled forward dynamics at lumped state (q, v) and lumped torque ``tau`` [N m];
        ``fext``: optional lumped external forces (one per joint, LOCAL joint frames)."""
        if self.protocol is not None:
            return self.protocol.solve(q, v, tau, fext)
        t0 = time.perf_counter()
        sp_ = self.split
        if q.shape != (sp_.lumped_nq,) or v.shape != (sp_.lumped_nv,) or \
                tau.shape != (sp_.lumped_nv,):
            raise InputError(f"q, v, tau need sizes {sp_.lumped_nq}, {sp_.lumped_nv}, "
                             f"{sp_.lumped_nv}; got {np.size(q)}, {np.size(v)}, {np.size(tau)}")
        if fext is not None and len(fext) != sp_.model.njoints:
            raise InputError(f"fext needs {sp_.model.njoints} forces (one per joint)")
        fx = sp_.scatter_fext(fext) if fext is not None else [None] * len(self.agents)
        if self.needs_fk:
            pin.forwardKinematics(sp_.model, sp_.data, q, v)
        agents = self.agents
        n = len(agents)
        ia: list = [None] * n  # up each edge: IA (6x6) and b (6), W = IA a_root + b
        bias: list = [None] * n
        up: list = [None] * n
        for k in self.order:  # states flow down, condensed inertias flow up
            self._scatter(agents[k], q, v, tau)
        for k in reversed(self.order):
            ag = agents[k]
            if ag.role == LEAF:
                ag.tau[:6] = 0.0
                ddq0 = (pin.aba(ag.model, ag.data, ag.q, ag.v, ag.tau) if fx[k] is None else
                        pin.aba(ag.model, ag.data, ag.q, ag.v, ag.tau, fx[k]))
                y = ag.data.Yaba[1]  # a view: the second pass recomputes the same values
                up[k] = (y, ddq0[:6])
                ia[k] = y - ag.ie
                bias[k] = self._leaf_bias(ag, y, ddq0[:6]) if ag.ie_mass else -(y @ ddq0[:6])
            elif ag.role == GENERIC:
                up[k] = self._generic_up(ag, ia, bias, fx[k])
                if ag.parent is not None:
                    ia[k], bias[k] = up[k][5], up[k][6]
        a_in: list = [None] * n  # down each edge: the child's root acceleration (6)
        acc: list = [None] * n
        wrenches: list = [None] * len(sp_.cuts)
        out = self._a
        root = agents[0]
        if root.role == BODY and self.root_k is not None:
            mbar = self.root_k.copy()
            rhs = root.tau - pin.nonLinearEffects(root.model, root.data, root.q, root.v)
            if fx[0] is not None:  # a force on the free body is its generalized force
                rhs += fx[0][1].vector
            for c in root.children:
                mbar += ia[c]
                rhs -= bias[c]
            acc[0] = spd_solve(mbar, rhs)
            for dst, src in root.out_runs:
                out[dst] = acc[0][src]
            for c in root.children:
                a_in[c] = acc[0]
        elif root.role == FIXED:
            acc[0] = np.zeros(0)
            for c in root.children:
                a_in[c] = self._zero6
        checks: list = []
        for k in self.order:
            ag = agents[k]
            if ag.role == LEAF:
                y, ddq0 = up[k]
                a_root = a_in[k]
                ag.tau[:6] = y @ (a_root - ddq0)  # drives the root to a_root
                ddq = (pin.aba(ag.model, ag.data, ag.q, ag.v, ag.tau) if fx[k] is None else
                       pin.aba(ag.model, ag.data, ag.q, ag.v, ag.tau, fx[k]))
                checks.append((ddq, a_root))
            elif ag.role == GENERIC:
                ddq = self._generic_down(ag, up[k], a_in[k])
                jac, drift = up[k][1], up[k][2]
                for c, j, d0 in zip(ag.children, ag.attach, drift, strict=True):
                    a_in[c] = d0 if j == 0 else jac[c] @ ddq + d0
            else:
                continue
            if ag.parent is not None:
                wrenches[self.cut_index[k]] = ag.to_interface_force @ (ia[k] @ a_in[k] + bias[k])
                ddq = ddq.copy()
                ddq[:6] = ag.to_interface_motion @ ddq[:6]
            acc[k] = ddq
            for dst, src in ag.out_runs:
                out[dst] = ddq[src]
        ms = 1e3 * (time.perf_counter() - t0)
        return DistributedDynamics(a=out.copy(), agent_accels=acc, wrenches=wrenches,
                                   solve_ms=ms, root_checks=checks)


def distributed_forward_dynamics(split: CoopSplit, q, v, tau) -> DistributedDynamics:
    """:meth:`DistributedSolver.solve` with the solver cached on the split."""
    cache = split.__dict__.setdefault("_coupled_solvers", {})
    if "distributed" not in cache:
        cache["distributed"] = DistributedSolver(split)
    return cache["distributed"].solve(np.asarray(q, float), np.asarray(v, float),
                                      np.asarray(tau, float))
