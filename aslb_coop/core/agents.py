"""Data of a split (see :mod:`aslb_coop.core.split`): agents, cuts, and the lumped <-> agent maps.

Conventions are those of :mod:`aslb_coop.core.split`: a child agent's free-flyer root duplicates its
interface frame's placement ``[xyz, quat xyzw]`` and LOCAL spatial velocity ``[v; w]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from aslb_coop.core.graph import CoopGraph
from aslb_coop.errors import InputError


def support_dofs(model: pin.Model, joint: int) -> np.ndarray:
    """Velocity indices of the joints supporting ``joint`` (root .. joint)."""
    idx: list[int] = []
    for j in model.supports[joint]:
        jm = model.joints[j]
        if j > 0:
            idx.extend(range(jm.idx_v, jm.idx_v + jm.nv))
    return np.array(idx, int)


def mass_pattern(model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) of the structurally non-zero entries of M (ancestor-related dofs)."""
    rows, cols = [], []
    for j in range(1, model.njoints):
        sup = support_dofs(model, j)
        jm = model.joints[j]
        own = np.arange(jm.idx_v, jm.idx_v + jm.nv)
        for r in own:
            for c in sup:
                rows.append(r)
                cols.append(c)
                if c not in own:
                    rows.append(c)
                    cols.append(r)
    return np.array(rows, int), np.array(cols, int)


@dataclass
class CutInfo:
    """One cut: the lumped joint, the two agents, the two graph nodes, the node frames."""

    joint: str
    lumped_joint: int
    parent_agent: int
    child_agent: int
    parent_node: int
    child_node: int
    parent_frame: int  # frame id of the node in the parent agent's model
    child_frame: int  # frame id of the interface in the child agent's model (on its free flyer)


@dataclass
class AgentModel:
    """One agent: its own Pinocchio model and where its coordinates live in the lumped model."""

    name: str
    model: pin.Model
    data: pin.Data
    joints: list[str]  # lumped joint names it owns (its free-flyer root excluded)
    bodies: list[str]  # link (BODY frame) names it owns
    nodes: list[int]
    parent_agent: int | None
    interface_frame: int | None  # frame id of its interface (below a cut), else None
    node_frames: dict[int, int] = field(default_factory=dict)  # graph node -> frame id
    has_free_flyer_root: bool = False  # a 6-DoF root duplicating the interface coordinates
    lumped_iq: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # agent q idx -> lumped
    lumped_iv: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    agent_iq: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # matching agent idx
    agent_iv: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    joint_map: dict[int, int] = field(default_factory=dict)  # lumped joint id -> agent joint id

    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def nv(self) -> int:
        return self.model.nv

    # ---------------------------------------------------------------- eq. (28) terms
    def mass_pattern(self) -> tuple[np.ndarray, np.ndarray]:
        """(rows, cols) of the structurally non-zero entries of M_i."""
        return mass_pattern(self.model)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M_i(q_i) of eq. (28) [kg, kg m^2], symmetric (CRBA)."""
        if self.nv == 0:  # Pinocchio algorithms are not safe on joint-less models
            return np.zeros((0, 0))
        m = pin.crba(self.model, self.data, q)
        return np.triu(m) + np.triu(m, 1).T

    def coriolis_matrix(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """C_i(q_i, v_i) with C_i v_i the Coriolis/centrifugal term of eq. (28)."""
        if self.nv == 0:
            return np.zeros((0, 0))
        return pin.computeCoriolisMatrix(self.model, self.data, q, v).copy()

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """G_i(q_i) of eq. (28) [N, N m]."""
        if self.nv == 0:
            return np.zeros(0)
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def bias(self, q: np.ndarray, v: np.ndarray, fext: list | None = None) -> np.ndarray:
        """C_i v_i + G_i - sum J^T f_ext (RNEA at zero accel.), f_ext in LOCAL joint frames."""
        a0 = np.zeros(self.nv)
        if self.nv == 0:
            return a0
        if fext is None:
            return pin.rnea(self.model, self.data, q, v, a0).copy()
        return pin.rnea(self.model, self.data, q, v, a0, fext).copy()

    def node_jacobian(self, q: np.ndarray, node: int) -> np.ndarray:
        """J_A,m of eq. (28): LOCAL 6 x nv_i Jacobian of the node frame, rows [v; w]."""
        if self.nv == 0:
            return np.zeros((6, 0))
        pin.computeJointJacobians(self.model, self.data, q)
        return pin.getFrameJacobian(self.model, self.data, self.node_frames[node], pin.LOCAL)


@dataclass
class CoopSplit:
    """A lumped model split into agents, with the cuts and the cooperation graph."""

    model: pin.Model
    data: pin.Data
    agents: list[AgentModel]
    cuts: list[CutInfo]
    graph: CoopGraph

    @property
    def lumped_nv(self) -> int:
        return self.model.nv

    @property
    def lumped_nq(self) -> int:
        return self.model.nq

    @property
    def agents_nv(self) -> int:
        """Sum of the agents' nv (lumped nv + 6 per cut)."""
        return sum(a.nv for a in self.agents)

    def lumped_to_agents(self, q: np.ndarray, v: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """Agent states ``(q_i, v_i)``; free-flyer roots get their interface frame's placement and
        LOCAL spatial velocity (so velocity consensus holds by construction)."""
        if self.model.nv > 0:  # Pinocchio algorithms are not safe on joint-less models
            pin.forwardKinematics(self.model, self.data, q, v)
        out = []
        for a in self.agents:
            qi = pin.neutral(a.model)
            vi = np.zeros(a.nv)
            qi[a.agent_iq] = q[a.lumped_iq]
            vi[a.agent_iv] = v[a.lumped_iv]
            out.append((qi, vi))
        for c in self.cuts:
            par = self.model.parents[c.lumped_joint]
            xp = self.model.jointPlacements[c.lumped_joint]
            o_m = self.data.oMi[par] * xp
            qi, vi = out[c.child_agent]
            qi[:7] = pin.SE3ToXYZQUAT(o_m)
            vi[:6] = xp.actInv(self.data.v[par]).vector
        return out

    def agents_to_lumped(
        self, qs: list[np.ndarray], vs: list[np.ndarray] | None = None
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Lumped ``(q, v)`` from agent states (duplicated interface coordinates dropped)."""
        q = pin.neutral(self.model)
        for a, qi in zip(self.agents, qs, strict=True):
            q[a.lumped_iq] = qi[a.agent_iq]
        if vs is None:
            return q, None
        return q, self.gather_tangent(vs)

    def gather_tangent(self, xs: list[np.ndarray]) -> np.ndarray:
        """Lumped tangent vector (v, a or tau) from per-agent ones (interface dofs dropped)."""
        out = np.zeros(self.model.nv)
        for a, xi in zip(self.agents, xs, strict=True):
            out[a.lumped_iv] = np.asarray(xi)[a.agent_iv]
        return out

    def scatter_tangent(self, x: np.ndarray) -> list[np.ndarray]:
        """Per-agent tangent vectors (e.g. tau) from a lumped one; interface dofs get 0."""
        outs = []
        for a in self.agents:
            xi = np.zeros(a.nv)
            xi[a.agent_iv] = np.asarray(x)[a.lumped_iv]
            outs.append(xi)
        return outs

    def scatter_fext(self, fext: list | None) -> list | None:
        """Per-agent external-force vectors (LOCAL joint frames) from a lumped one."""
        if fext is None:
            return None
        if len(fext) != self.model.njoints:
            raise InputError(f"fext needs {self.model.njoints} forces (one per joint)")
        outs = []
        for a in self.agents:
            fa = [pin.Force.Zero() for _ in range(a.model.njoints)]
            for lj, aj in a.joint_map.items():
                fa[aj] = pin.Force(fext[lj])
            outs.append(fa)
        return outs
