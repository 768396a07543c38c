"""The paper's three ASLB agents (Sec. 4.3-4.5) with the legs' passive joints reduced, eq. (28).

Built from :func:`aslb_coop.split.split_model` of the tree model (cuts at ``<leg>_theta0``), then:

* every leg agent's free-flyer root is moved from the hip to ``F_B`` itself (the ``theta0`` joint
  placement becomes ``a0``), so its 6 root coordinates DUPLICATE the base's (Sec. 4.3) and the
  interface nodes 1, 2 (body) and 3, 4 (legs) all sit at the origin of ``F_B`` (nodes 1, 2
  coincide, Fig. 5).  Node velocities: LOCAL spatial velocity of F_B, ``[v; omega]``;
* the hip housings (theta0 motor stators, rigidly fixed to the body) are lumped on the leg
  agents' roots, so every M_i is positive definite (a massless root would leave the rotation
  about the theta0 axis without inertia); Agent 1 keeps the body alone;
* each leg's passive joints are eliminated through ``T_i = d v_tree,i / d v_i`` (eq. 4):
  ``M_i = T' M T``, ``C_i = T' (M Tdot + C T)``, ``G_i = T' G``.

Agents are numbered as in the paper: 1 floating base (nv 6), 2 right leg (nv 9), 3 left leg
(nv 9).  Leg state: q_i = [root xyz, quat xyzw (= base), theta0, theta1, theta3] (nq 10), v_i =
[root v, omega in F_B (= base), three active rates] (nv 9).  Graph: ``aslb_graph()``, eq. (23).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from . import kinematics as kin
from .aslb_params import ACTIVE_INDICES, PARAMS, LinkInertial, foot_frame
from .exceptions import InputError

AGENT_NAMES = ("body", "right_leg", "left_leg")
AGENT_LEGS: tuple[str | None, ...] = (None, "right", "left")


@dataclass
class AgentDynamics:
    """Eq. (28) terms of one agent at (q_i, v_i).

    M (nv x nv), C (Coriolis MATRIX, C v = Coriolis/centrifugal), G (nv); S (nv x 3) selects the
    active torques [theta0, theta1, theta3] (None for Agent 1); J_contact (3 x nv): velocity of
    the foot point in F_B axes (world velocity, expressed in F_B; its last 3 columns are
    :func:`aslb_coop.kinematics.foot_jacobian`), so J_contact' F_C is the generalized force of a
    foot force F_C given in F_B; J_interface (6 x nv): LOCAL spatial velocity of the agent's node
    at F_B; r_foot: foot position in F_B [m] (None for Agent 1).
    """

    M: np.ndarray
    C: np.ndarray
    G: np.ndarray
    S: np.ndarray | None
    J_contact: np.ndarray | None
    J_interface: np.ndarray
    r_foot: np.ndarray | None


def _inertia(li: LinkInertial, offset) -> pin.Inertia:
    return pin.Inertia(li.mass, np.asarray(offset, float) + np.asarray(li.com), li.matrix())


@dataclass
class AslbAgent:
    """One agent: its Pinocchio tree model and the reduction to its paper coordinates."""

    name: str
    leg: str | None
    model: pin.Model
    data: pin.Data
    theta_iq: list[int] = field(default_factory=list)  # agent-tree idx_q of theta0..theta4
    theta_iv: list[int] = field(default_factory=list)
    foot_frame: int = -1

    @property
    def nq(self) -> int:
        """Reduced configuration size (7 for the base, 10 for a leg)."""
        return 7 if self.leg is None else 10

    @property
    def nv(self) -> int:
        """Reduced velocity size (6 for the base, 9 for a leg)."""
        return 6 if self.leg is None else 9

    def tree_q(self, q_i: np.ndarray) -> np.ndarray:
        """Agent-tree configuration (passive joints filled, eq. 5-9)."""
        if self.leg is None:
            return q_i
        q = np.zeros(self.model.nq)
        q[:7] = q_i[:7]
        th = q_i[7:10]
        t2, t4 = kin.passive_angles(th, self.leg)
        for k, val in enumerate((th[0], th[1], t2, th[2], t4)):
            q[self.theta_iq[k]] = val
        return q

    def reduction(self, q_i: np.ndarray, v_i: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """T_i (nv_tree x nv_i) and dT_i/dt of the passive-joint elimination."""
        from .closed_loop import _jpa_dot

        if self.leg is None:
            return np.eye(6), np.zeros((6, 6))
        t = np.zeros((self.model.nv, 9))
        td = np.zeros_like(t)
        t[:6, :6] = np.eye(6)
        for j, k in enumerate(ACTIVE_INDICES):
            t[self.theta_iv[k], 6 + j] = 1.0
        th = q_i[7:10]
        jpa = kin.passive_jacobian(th, self.leg)
        jd = _jpa_dot(th, v_i[6:9], self.leg)
        for row, k in ((0, 2), (1, 4)):
            t[self.theta_iv[k], 6:] = jpa[row]
            td[self.theta_iv[k], 6:] = jd[row]
        return t, td


def _check_state(agent: AslbAgent, q_i, v_i) -> tuple[np.ndarray, np.ndarray]:
    q = np.asarray(q_i, dtype=float).reshape(-1)
    v = np.asarray(v_i, dtype=float).reshape(-1)
    if q.shape != (agent.nq,) or v.shape != (agent.nv,):
        raise InputError(f"agent '{agent.name}' needs q of size {agent.nq} and v of size "
                         f"{agent.nv}, got {q.size} and {v.size}")
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        raise InputError(f"agent '{agent.name}' state contains NaN or inf")
    return q, v


class AslbAgents:
    """The three agents of Sec. 4.3 and their graph (eq. 23)."""

    def __init__(self, agents: list[AslbAgent], split, graph) -> None:
        self.agents = agents
        self.split = split  # the raw split-core result (tree agents, nv 6, 11, 11)
        self.graph = graph

    @classmethod
    def build(cls) -> AslbAgents:
        """Split the tree model with the split core and reduce the legs."""
        from .closed_loop import tree_model
        from .graph import aslb_graph
        from .split import split_model

        lumped = tree_model()
        sp = split_model(lumped, ["right_theta0", "left_theta0"])
        by_name = {a.name: a for a in sp.agents}
        base_src = sp.agents[0]
        body_model = pin.Model(base_src.model)
        body_model.inertias[1] = _inertia(PARAMS.body, np.zeros(3))
        agents = [AslbAgent("body", None, body_model, body_model.createData())]
        for leg in ("right", "left"):
            src = by_name[f"{leg}_shoulder"]
            m = pin.Model(src.model)
            g = PARAMS.leg(leg)
            j0 = m.getJointId(f"{leg}_theta0")
            m.jointPlacements[j0] = pin.SE3(np.eye(3), np.array(g.a0))
            m.inertias[1] = _inertia(PARAMS.hip, g.a0)
            iq = [m.joints[m.getJointId(f"{leg}_theta{k}")].idx_q for k in range(5)]
            iv = [m.joints[m.getJointId(f"{leg}_theta{k}")].idx_v for k in range(5)]
            agents.append(AslbAgent(f"{leg}_leg", leg, m, m.createData(), iq, iv,
                                    m.getFrameId(foot_frame(leg))))
        return cls(agents, sp, aslb_graph())

    # ------------------------------------------------------------------ access
    def agent(self, agent: int) -> AslbAgent:
        """Agent by its paper number 1 (body), 2 (right leg), 3 (left leg)."""
        if agent not in (1, 2, 3):
            raise InputError(f"ASLB agent must be 1, 2 or 3, got {agent!r}")
        return self.agents[agent - 1]

    @property
    def sizes(self) -> list[int]:
        """[nv_1, nv_2, nv_3] = [6, 9, 9]."""
        return [a.nv for a in self.agents]

    def split_state(self, q_a, v_a) -> list[tuple[np.ndarray, np.ndarray]]:
        """Agent states from the lumped active state (13, 12) of :mod:`closed_loop`."""
        q = np.asarray(q_a, dtype=float).reshape(-1)
        v = np.asarray(v_a, dtype=float).reshape(-1)
        if q.shape != (13,) or v.shape != (12,):
            raise InputError("lumped active state needs q of size 13 and v of size 12")
        return [(q[:7].copy(), v[:6].copy()),
                (np.r_[q[:7], q[7:10]], np.r_[v[:6], v[6:9]]),
                (np.r_[q[:7], q[10:13]], np.r_[v[:6], v[9:12]])]

    def merge_state(self, states) -> tuple[np.ndarray, np.ndarray]:
        """Lumped active (q_a, v_a) from agent states (the legs' duplicated roots dropped)."""
        (q1, v1), (q2, v2), (q3, v3) = states
        return np.r_[q1, q2[7:], q3[7:]], np.r_[v1, v2[6:], v3[6:]]

    # ------------------------------------------------------------------ eq. (28)
    def agent_dynamics(self, agent: int, q_i, v_i) -> AgentDynamics:
        """M_i, C_i, G_i, S_i, J_C,i, J_A,i and r_c,i of eq. (27)-(28) at (q_i, v_i)."""
        ag = self.agent(agent)
        q, v = _check_state(ag, q_i, v_i)
        qt = ag.tree_q(q)
        t, td = ag.reduction(q, v)
        m, d = ag.model, ag.data
        vt = t @ v
        mt = pin.crba(m, d, qt)
        mt = np.triu(mt) + np.triu(mt, 1).T
        ct = pin.computeCoriolisMatrix(m, d, qt, vt).copy()
        gt = pin.computeGeneralizedGravity(m, d, qt).copy()
        mm = t.T @ mt @ t
        dyn = AgentDynamics(M=0.5 * (mm + mm.T), C=t.T @ (mt @ td + ct @ t), G=t.T @ gt,
                            S=None, J_contact=None, J_interface=np.eye(6, ag.nv), r_foot=None)
        if ag.leg is not None:
            dyn.S = np.vstack([np.zeros((6, 3)), np.eye(3)])
            pin.computeJointJacobians(m, d, qt)
            pin.updateFramePlacements(m, d)
            rot = d.oMi[1].rotation
            jw = pin.getFrameJacobian(m, d, ag.foot_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            dyn.J_contact = rot.T @ jw[:3] @ t
            dyn.r_foot = rot.T @ (d.oMf[ag.foot_frame].translation - d.oMi[1].translation)
        return dyn

    def coupled_forward_dynamics(self, q_a, v_a, tau, foot_forces=None, method="proxqp_sparse"):
        """Coupled QP of the three agents, see :func:`aslb_coop.aslb_coupled.
        aslb_coupled_forward_dynamics` (foot forces [N] in F_B)."""
        from .aslb_coupled import aslb_coupled_forward_dynamics

        return aslb_coupled_forward_dynamics(self, q_a, v_a, tau, foot_forces, method)


def certify_aslb(samples: int = 20, seed: int = 0, method: str = "proxqp_sparse"):
    """Certificate of the ASLB agents (``aslb-coop check aslb``), see :mod:`aslb_certificate`."""
    from .aslb_certificate import certify_aslb as _certify

    return _certify(samples=samples, seed=seed, method=method)


def write_aslb_split(out):
    """Write the three agents (URDFs + graph.json) for ``aslb-coop split aslb --out DIR``."""
    from .aslb_export import write_aslb_split as _write

    return _write(out)
