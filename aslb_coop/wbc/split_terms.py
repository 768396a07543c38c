"""The generic robot hook of the whole-body QP: a :class:`~aslb_coop.core.agents.CoopSplit` of
any URDF, its contacts and actuated joints -> the QP layout and its terms at a lumped state.

Per agent, Pinocchio gives M_i (CRBA) and h_i (RNEA at zero acceleration), and the consensus
rows (26) come from :class:`~aslb_coop.core.coupled_assembly.CoupledAssembly` (the same
fixed-pattern assembly as the coupled forward dynamics), unscaled so that the multipliers are
the interface wrenches. Contacts and task frames are evaluated on the agent that owns them:
a child agent's free flyer duplicates its interface frame, so its frames are world frames.
A split with no cut is the lumped robot: one agent, one M, one h.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from aslb_coop.core.agents import CoopSplit
from aslb_coop.core.coupled_assembly import CoupledAssembly
from aslb_coop.errors import InputError
from aslb_coop.wbc.layout import WbcLayout
from aslb_coop.wbc.terms import ContactSpec, ContactTerms, ModelTerms

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass
class FrameRows:
    """A frame of an agent at the measured state: ``J`` (6, nv_agent) LOCAL_WORLD_ALIGNED
    Jacobian, ``drift`` (6) its classical acceleration at zero agent acceleration, velocity
    ``vel`` (6) [m/s; rad/s], world placement ``oMf``."""

    agent: int
    J: np.ndarray
    drift: np.ndarray
    vel: np.ndarray
    oMf: pin.SE3


def find_frame(split: CoopSplit, frame: str) -> tuple[int, int]:
    """(agent, frame id in that agent's model) of a lumped frame name; InputError if none."""
    if not split.model.existFrame(frame):
        raise InputError(f"frame '{frame}' does not exist in the model "
                         f"'{split.model.name}'")
    for k, a in enumerate(split.agents):
        if a.model.existFrame(frame):
            return k, a.model.getFrameId(frame)
    raise InputError(f"frame '{frame}' belongs to no agent of the split")


class SplitRobot:
    """Layout and terms of the whole-body QP of one split (see the module docstring)."""

    def __init__(self, split: CoopSplit, contacts: list[ContactSpec], actuated: list[str]):
        if not contacts:
            raise InputError(f"robot '{split.model.name}' declares no contacts (feet)")
        self.split = split
        self.contacts = list(contacts)
        off = np.cumsum([0] + [a.nv for a in split.agents])
        w = {(i, j): wt for i, j, wt in split.graph.links()}
        scale = [float(np.sqrt(w[(min(c.parent_node, c.child_node),
                                   max(c.parent_node, c.child_node))])) for c in split.cuts]
        self.asm = CoupledAssembly(split, off, scale)
        self.row_scale = np.repeat(1.0 / np.asarray(scale, dtype=float), 6) if scale \
            else np.zeros(0)
        self.frames = {c.name: find_frame(split, c.frame) for c in self.contacts}
        tau_dofs = []
        for name in actuated:
            if not split.model.existJointName(name):
                raise InputError(f"actuated joint '{name}' does not exist in the model")
            j = split.model.getJointId(name)
            iv = split.model.joints[j].idx_v
            k = next(k for k, a in enumerate(split.agents) if iv in set(a.lumped_iv))
            a = split.agents[k]
            tau_dofs.append((k, int(np.asarray(a.agent_iv)[list(a.lumped_iv).index(iv)])))
        self.layout = WbcLayout([a.nv for a in split.agents],
                                [(c.parent_agent, c.child_agent) for c in split.cuts],
                                self.contacts, [self.frames[c.name][0] for c in self.contacts],
                                tau_dofs)
        self.states: list[tuple[np.ndarray, np.ndarray]] = []
        self._dof_cache: dict[str, tuple[int, int]] = {}
        self._zero_tau = np.zeros(split.model.nv)

    # ------------------------------------------------------------------ terms
    def measure(self, q: np.ndarray, v: np.ndarray) -> ModelTerms:
        """M_i, h_i, consensus rows and contact terms at the lumped state (q, v); also leaves
        every agent's kinematics (zero acceleration) for :meth:`frame` and :meth:`com`."""
        asm = self.asm
        self.states = asm.fill(np.asarray(q, float), np.asarray(v, float), self._zero_tau)
        M, h = [], []
        Hd = asm.H.toarray()
        for k, a in enumerate(self.split.agents):
            sl = slice(int(asm.off[k]), int(asm.off[k + 1]))
            M.append(Hd[sl, sl])
            h.append(asm.g[sl].copy())
            if a.nv:
                qi, vi = self.states[k]
                pin.forwardKinematics(a.model, a.data, qi, vi, np.zeros(a.nv))
                pin.computeJointJacobians(a.model, a.data, qi)
                pin.updateFramePlacements(a.model, a.data)
        A = asm.A.toarray() * self.row_scale[:, None]
        b = asm.b * self.row_scale
        contacts = []
        for c in self.contacts:
            fr = self.frame(c.name)
            R = fr.oMf.rotation.copy()
            if c.kind == "point":
                contacts.append(ContactTerms(c.name, fr.agent, c.kind, fr.J[:3], fr.drift[:3],
                                             fr.vel[:3], fr.oMf.translation.copy(), R))
            else:  # LOCAL spatial terms of the sole frame
                k, fid = self.frames[c.name]
                a = self.split.agents[k]
                J = pin.getFrameJacobian(a.model, a.data, fid, pin.LOCAL)
                drift = pin.getFrameAcceleration(a.model, a.data, fid, pin.LOCAL).vector
                vel = pin.getFrameVelocity(a.model, a.data, fid, pin.LOCAL).vector
                contacts.append(ContactTerms(c.name, k, c.kind, J.copy(), drift.copy(),
                                             vel.copy(), fr.oMf.translation.copy(), R))
        return ModelTerms(M, h, A, b, contacts)

    def frame(self, name: str) -> FrameRows:
        """A contact's or any frame's rows at the last measured state."""
        k, fid = self.frames[name] if name in self.frames else find_frame(self.split, name)
        a = self.split.agents[k]
        J = pin.getFrameJacobian(a.model, a.data, fid, LWA).copy()
        acc = pin.getFrameClassicalAcceleration(a.model, a.data, fid, LWA).vector.copy()
        vel = pin.getFrameVelocity(a.model, a.data, fid, LWA).vector.copy()
        return FrameRows(k, J, acc, vel, pin.SE3(a.data.oMf[fid]))

    def com(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(J (3, n_x), drift (3), com (3), vcom (3)) of the whole robot's centre of mass,
        the mass-weighted sum over the agents [m, m/s, m/s^2]."""
        lo = self.layout
        J = np.zeros((3, lo.n))
        drift, c, vc = np.zeros(3), np.zeros(3), np.zeros(3)
        mass = 0.0
        for k, a in enumerate(self.split.agents):
            if a.nv == 0:
                continue
            qi, vi = self.states[k]
            pin.centerOfMass(a.model, a.data, qi, vi, np.zeros(a.nv))
            m = float(a.data.mass[0])
            if m <= 0.0:
                continue
            J[:, lo.agent[k]] = m * pin.jacobianCenterOfMass(a.model, a.data, qi)
            drift += m * a.data.acom[0]
            c += m * a.data.com[0]
            vc += m * a.data.vcom[0]
            mass += m
        return J / mass, drift / mass, c / mass, vc / mass

    def lumped_accel(self, x: np.ndarray) -> np.ndarray:
        """Lumped ddq from the agents' accelerations in ``x``."""
        n_a = self.layout.n_a
        accels = [x[sl] for sl in self.layout.agent]
        return self.asm.gather(np.asarray(x[:n_a]), accels)

    def lumped_dof(self, joint: str) -> tuple[int, int]:
        """(agent, agent dof) of a one-dof lumped joint."""
        if joint in self._dof_cache:
            return self._dof_cache[joint]
        self._dof_cache[joint] = self._find_dof(joint)
        return self._dof_cache[joint]

    def _find_dof(self, joint: str) -> tuple[int, int]:
        j = self.split.model.getJointId(joint)
        iv = self.split.model.joints[j].idx_v
        for k, a in enumerate(self.split.agents):
            if iv in set(a.lumped_iv):
                return k, int(np.asarray(a.agent_iv)[list(a.lumped_iv).index(iv)])
        raise InputError(f"joint '{joint}' belongs to no agent")


__all__ = ["FrameRows", "SplitRobot", "find_frame"]
