"""Fixed-pattern assembly of the coupled-dynamics QP of :mod:`aslb_coop.core.coupled`.

The sparsity of ``H = diag{M_i}`` and of the consensus rows ``A`` depends only on the split, so
both CSC matrices (``indices``, ``indptr``) are built ONCE; each state only writes values into
their preallocated ``data`` arrays, in place:

* ``H.data``: agent k's block is one contiguous run of the CSC data (block diagonal), filled by
  one ``numpy.take`` from its CRBA matrix (upper triangle, which Pinocchio always fills);
* ``A.data``: the child's ``-sqrt(w) I6`` entries are constants, set once; the parent's
  ``sqrt(w) J_p`` entries are taken from the LOCAL frame Jacobian at precomputed positions;
* ``g`` and ``b`` are preallocated vectors.

Agents of a :class:`~aslb_coop.core.agents.CoopSplit` (Pinocchio trees) take a fast path: one
CRBA and one RNEA per agent; forward kinematics at zero acceleration (drifts and velocities in
``data.a``, ``data.v``) and joint Jacobians only on agents that parent a cut.
Other agents (the agent protocol only: ``mass_matrix``, ``bias``) take the generic path.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
import scipy.sparse as sp

from aslb_coop.core.agents import AgentModel, CoopSplit, support_dofs


def csc_pattern(rows: np.ndarray, cols: np.ndarray, shape: tuple[int, int]):
    """(CSC matrix with zero data, position in ``data`` of each (row, col) entry)."""
    coo = sp.coo_matrix((np.arange(1, len(rows) + 1, dtype=float), (rows, cols)), shape=shape)
    csc = coo.tocsc()
    if csc.nnz != len(rows):
        raise RuntimeError("duplicate entries in sparsity pattern")
    where = np.empty(len(rows), dtype=np.intp)
    where[csc.data.astype(np.intp) - 1] = np.arange(len(rows))
    csc.data = np.zeros(len(rows))
    return csc, where


class CoupledAssembly:
    """H, g, A, b of the coupled QP of one split, with fixed CSC patterns filled in place."""

    def __init__(self, split: Any, off: np.ndarray, scale: list[float]) -> None:
        self.split, self.off, self.scale = split, off, scale
        agents, cuts = split.agents, split.cuts
        self.n, self.neq = int(off[-1]), 6 * len(cuts)
        self.fast = isinstance(split, CoopSplit) and all(isinstance(a, AgentModel)
                                                         for a in agents)
        # H: block k is the contiguous run hrun[k] of H.data, read from M_k at hsrc[k]
        rows, cols = [np.zeros(0, int)], [np.zeros(0, int)]
        self.hsrc: list[np.ndarray] = []
        for k, a in enumerate(agents):
            r, c = a.mass_pattern()
            rows.append(r + off[k])
            cols.append(c + off[k])
            self.hsrc.append(np.minimum(r, c) * a.nv + np.maximum(r, c) if self.fast
                             else r * a.nv + c)
        self.H, hwhere = csc_pattern(np.concatenate(rows), np.concatenate(cols), (self.n,) * 2)
        self.hrun: list[slice] = []
        start = 0
        for k, src in enumerate(self.hsrc):
            pos = hwhere[start:start + len(src)]  # COO order of agent k -> CSC positions
            self.hsrc[k] = src[np.argsort(pos)]
            first = int(pos.min()) if len(pos) else 0
            self.hrun.append(slice(first, first + len(src)))
            if not np.array_equal(np.sort(pos), np.arange(first, first + len(src))):
                raise RuntimeError("agent block not contiguous in CSC order")
            start += len(src)
        # A: parent Jacobian entries (variable), child -sqrt(w) I6 (constant)
        rows, cols, self.a_cols = [], [], []
        for k, cut in enumerate(cuts):
            pa = agents[cut.parent_agent]
            jcols = support_dofs(pa.model, pa.model.frames[cut.parent_frame].parentJoint)
            self.a_cols.append(jcols)
            rows.append(np.repeat(6 * k + np.arange(6), len(jcols)))
            cols.append(np.tile(off[cut.parent_agent] + jcols, 6))
            rows.append(6 * k + np.arange(6))
            cols.append(off[cut.child_agent] + np.arange(6))
        self.A, awhere = csc_pattern(np.concatenate(rows + [np.zeros(0, int)]),
                                     np.concatenate(cols + [np.zeros(0, int)]),
                                     (self.neq, self.n))
        self.adst, self.asrc = [], []
        start = 0
        for k, cut in enumerate(cuts):
            nvp = agents[cut.parent_agent].model.nv  # columns of its frame Jacobian
            m = 6 * len(self.a_cols[k])
            self.adst.append(awhere[start:start + m])
            self.asrc.append((np.arange(6)[:, None] * nvp + self.a_cols[k][None, :]).ravel())
            self.A.data[awhere[start + m:start + m + 6]] = -scale[k]
            start += m + 6
        self.g, self.b = np.zeros(self.n), np.zeros(self.neq)
        self.velocity_mismatch = 0.0  # max |J_p v_parent - v_ff| of the last fill
        self.cuts_of = [[k for k, c in enumerate(cuts) if c.parent_agent == i]
                        for i in range(len(agents))]
        if self.fast:
            self._init_fast(split)

    # ------------------------------------------------------------------ fast path
    def _init_fast(self, split: CoopSplit) -> None:
        # agent k's (q_k, v_k) = one take from [q; neutral q of every agent] and [v; 0]
        nq, nv = split.model.nq, split.model.nv
        q0 = [pin.neutral(a.model) for a in split.agents]
        self.q_fill = np.concatenate([np.zeros(nq)] + q0)
        self.v_fill = np.zeros(nv + 1)
        self.q_take, self.v_take, start = [], [], nq
        for a, q0k in zip(split.agents, q0, strict=True):
            iq = start + np.arange(a.nq)
            iq[np.asarray(a.agent_iq, int)] = a.lumped_iq
            iv = np.full(a.nv, nv)
            iv[np.asarray(a.agent_iv, int)] = a.lumped_iv
            self.q_take.append(iq)
            self.v_take.append(iv)
            start += len(q0k)
        self.h_views = [self.H.data[r] for r in self.hrun]
        self.g_views = [self.g[self.off[k]:self.off[k + 1]] for k in range(len(split.agents))]
        self.b_views = [self.b[6 * i:6 * i + 6] for i in range(len(split.cuts))]
        self.vel = np.zeros((len(split.cuts), 6))  # J_p v_parent - v_ff per cut
        # lumped dof i lives at x[self.lumped_at[i]] (each lumped dof has exactly one owner)
        self.lumped_at = np.zeros(split.model.nv, dtype=np.intp)
        for k, a in enumerate(split.agents):
            self.lumped_at[np.asarray(a.lumped_iv, int)] = self.off[k] + np.asarray(a.agent_iv,
                                                                                   int)
        self.zeros = [np.zeros(a.nv) for a in split.agents]
        # a private copy of the lumped model with one frame per cut at its interface placement
        self.lumped = pin.Model(split.model)
        self.cut_frame = [self.lumped.addFrame(pin.Frame(
            f"coupled_interface_{i}", split.model.parents[c.lumped_joint], 0,
            split.model.jointPlacements[c.lumped_joint], pin.FrameType.OP_FRAME))
            for i, c in enumerate(split.cuts)]
        self.lumped_data = self.lumped.createData()

    def agent_states(self, q: np.ndarray, v: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """:meth:`CoopSplit.lumped_to_agents` with the index maps precomputed (one take per agent)
        and the interfaces as frames of the solver's copy of the lumped model."""
        split, model, data = self.split, self.lumped, self.lumped_data
        if model.nv > 0:
            pin.forwardKinematics(model, data, q, v)
        qf, vf = self.q_fill, self.v_fill
        qf[:len(q)] = q
        vf[:len(v)] = v
        out = [(qf.take(iq), vf.take(iv)) for iq, iv in zip(self.q_take, self.v_take,
                                                             strict=True)]
        for c, fid in zip(split.cuts, self.cut_frame, strict=True):
            qi, vi = out[c.child_agent]
            qi[:7] = pin.SE3ToXYZQUAT(pin.updateFramePlacement(model, data, fid))
            vi[:6] = pin.getFrameVelocity(model, data, fid, pin.LOCAL).vector
        return out

    def _fill_fast(self, q, v, tau, fexts) -> list[tuple[np.ndarray, np.ndarray]]:
        split, b, ad = self.split, self.b, self.A.data
        states = self.agent_states(q, v)
        vel = self.vel
        local = pin.LOCAL
        for k, (a, (qi, vi)) in enumerate(zip(split.agents, states, strict=True)):
            model, data = a.model, a.data
            if a.nv == 0:
                for i in self.cuts_of[k]:  # node fixed in the world: no Jacobian, no drift
                    b[6 * i:6 * i + 6] = 0.0
                    vel[i] = 0.0
                continue
            np.take(pin.crba(model, data, qi), self.hsrc[k], out=self.h_views[k])
            self.g_views[k][:] = pin.rnea(model, data, qi, vi, self.zeros[k]) if fexts is None \
                else pin.rnea(model, data, qi, vi, self.zeros[k], fexts[k])
            if not self.cuts_of[k]:
                continue
            pin.forwardKinematics(model, data, qi, vi, self.zeros[k])  # drift in data.a
            pin.computeJointJacobians(model, data, qi)
            for i in self.cuts_of[k]:
                frame, s = split.cuts[i].parent_frame, self.scale[i]
                jac = pin.getFrameJacobian(model, data, frame, local)
                ad[self.adst[i]] = s * jac.take(self.asrc[i])
                np.multiply(pin.getFrameAcceleration(model, data, frame, local).vector, -s,
                            out=self.b_views[i])
                vel[i] = pin.getFrameVelocity(model, data, frame, local).vector
        self.g[self.lumped_at] -= tau
        for i, c in enumerate(split.cuts):
            vel[i] -= states[c.child_agent][1][:6]
        self.velocity_mismatch = float(np.abs(vel).max(initial=0.0))
        return states

    # ------------------------------------------------------------------ generic path
    def _fill_generic(self, q, v, tau, fexts) -> list[tuple[np.ndarray, np.ndarray]]:
        split, g, b, ad = self.split, self.g, self.b, self.A.data
        states = split.lumped_to_agents(q, v)
        taus = split.scatter_tangent(tau)
        for k, (a, (qi, vi)) in enumerate(zip(split.agents, states, strict=True)):
            if a.nv:
                np.take(a.mass_matrix(qi), self.hsrc[k], out=self.H.data[self.hrun[k]])
            g[self.off[k]:self.off[k + 1]] = a.bias(qi, vi, None if fexts is None else
                                                   fexts[k]) - taus[k]
        prepared: set[int] = set()
        for i, cut in enumerate(split.cuts):
            pa = split.agents[cut.parent_agent]
            if pa.nv == 0:
                b[6 * i:6 * i + 6] = 0.0
                continue
            qp_, vp_ = states[cut.parent_agent]
            if cut.parent_agent not in prepared:
                pin.forwardKinematics(pa.model, pa.data, qp_, vp_, np.zeros(pa.nv))
                pin.computeJointJacobians(pa.model, pa.data, qp_)
                prepared.add(cut.parent_agent)
            jac = pin.getFrameJacobian(pa.model, pa.data, cut.parent_frame, pin.LOCAL)
            f = pa.model.frames[cut.parent_frame]
            s = self.scale[i]
            ad[self.adst[i]] = s * jac.take(self.asrc[i])
            b[6 * i:6 * i + 6] = -s * f.placement.actInv(pa.data.a[f.parentJoint]).vector
        self.velocity_mismatch = float("nan")  # not computed on this path
        return states

    def gather(self, x: np.ndarray, accels: list[np.ndarray]) -> np.ndarray:
        """Lumped tangent vector from the stacked agent one ``x`` (the split's
        ``gather_tangent`` of the per-agent ``accels`` on the generic path)."""
        if self.fast:
            return x[self.lumped_at]
        return self.split.gather_tangent(accels)

    def fill(self, q, v, tau, fexts=None) -> list[tuple[np.ndarray, np.ndarray]]:
        """Write the values of H, g, A, b at a lumped state (checked by the caller); return the
        agent states. ``fexts``: per-agent external forces (the split's ``scatter_fext``)."""
        if self.fast:
            return self._fill_fast(q, v, tau, fexts)
        return self._fill_generic(q, v, tau, fexts)
