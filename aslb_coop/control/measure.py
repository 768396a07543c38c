"""What the walking controller measures at an engine state: the whole-body QP's model terms
(:class:`~aslb_coop.wbc.terms.ModelTerms`) plus the base, CoM and feet.

ASLB (tree coordinates): the engine state (q, v) of the Pinocchio tree (free-flyer, passive
joints included) is reduced to the lumped active state (q_a, v_a) of
:mod:`aslb_coop.closed_loop` and split into the three agents' states; their eq. (28) terms
come from :meth:`AslbAgents.agent_dynamics` and enter the generic QP through
:mod:`aslb_coop.robots.aslb.wbc_terms`. The foot acceleration drift (world) is the tree's
classical foot acceleration at ``ddq = Tdot v_a`` (the passive joints follow the active ones
through T, eq. 4).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from aslb_coop.robots.aslb.agents import AslbAgents
from aslb_coop.robots.aslb.closed_loop import tree_to_active, velocity_map_dot
from aslb_coop.robots.aslb.params import LEGS
from aslb_coop.robots.aslb.wbc_terms import aslb_layout, aslb_terms
from aslb_coop.simulate.model import SimModel
from aslb_coop.wbc.terms import ContactTerms, ModelTerms


@dataclass
class Measured:
    """What the controller reads from one state: QP terms plus base/CoM/foot kinematics.
    p_base [m], R (world <- F_B), v_base_world [m/s], omega_local [rad/s] (F_B), com, vcom
    [m, m/s] (world); q_a, v_a the lumped coordinates (ASLB: active ones, 13 and 12);
    ``joint_rates[leg]`` [rad/s] of the leg agent's joints; q the engine configuration;
    ``k_com`` [N m s] the centroidal angular momentum (world axes, about the CoM) and
    ``mass`` [kg] the robot's."""

    terms: ModelTerms
    p_base: np.ndarray
    R: np.ndarray
    v_base_world: np.ndarray
    v_local: np.ndarray
    omega_local: np.ndarray
    com: np.ndarray
    vcom: np.ndarray
    q_a: np.ndarray
    v_a: np.ndarray
    q: np.ndarray | None = None
    joint_rates: dict[str, np.ndarray] | None = None
    k_com: np.ndarray | None = None
    mass: float = 0.0

    def foot(self, name: str) -> ContactTerms:
        """The contact ``name``'s terms (p, vel world for a point foot)."""
        return self.terms.contact(name)


class WbcModel:
    """The three agents and the tree model used to read the state."""

    def __init__(self, sim: SimModel) -> None:
        self.sim = sim
        self.model = pin.Model(sim.model)
        self.data = self.model.createData()
        self.agents = AslbAgents.build()
        self.layout = aslb_layout()

    def measure(self, q: np.ndarray, v: np.ndarray) -> Measured:
        """Reduce (q, v) and evaluate every model term the controller needs."""
        m, d, sim = self.model, self.data, self.sim
        q_a = tree_to_active(q, m)
        v_a = np.r_[v[:6], v[sim.act_v]]
        states = self.agents.split_state(q_a, v_a)
        M: list[np.ndarray] = []
        b: list[np.ndarray] = []
        Jb: dict[str, np.ndarray] = {}
        for k, (qi, vi) in enumerate(states):
            dyn = self.agents.agent_dynamics(k + 1, qi, vi)
            M.append(dyn.M)
            b.append(dyn.C @ vi + dyn.G)
            if k > 0 and dyn.J_contact is not None:
                Jb[LEGS[k - 1]] = dyn.J_contact
        ddq = velocity_map_dot(q_a, v_a, m) @ v_a
        pin.forwardKinematics(m, d, q, v, ddq)
        pin.updateFramePlacements(m, d)
        R = d.oMi[1].rotation.copy()
        Jw, drift, vf, pf = {}, {}, {}, {}
        for leg in LEGS:
            f = sim.feet[leg]
            Jw[leg] = R @ Jb[leg]
            drift[leg] = pin.getFrameClassicalAcceleration(
                m, d, f, pin.LOCAL_WORLD_ALIGNED).linear.copy()
            vf[leg] = pin.getFrameVelocity(m, d, f, pin.LOCAL_WORLD_ALIGNED).linear.copy()
            pf[leg] = d.oMf[f].translation.copy()
        pin.computeCentroidalMomentum(m, d, q, v)
        com, vcom = d.com[0].copy(), d.vcom[0].copy()
        k_com = d.hg.angular.copy()
        terms = aslb_terms(M, b, Jw, drift, vf, pf)
        rates = {"right": v_a[6:9].copy(), "left": v_a[9:12].copy()}
        return Measured(terms, q[:3].copy(), R, R @ v[:3], v[:3].copy(), v[3:6].copy(), com,
                        vcom, q_a, v_a, np.array(q, dtype=float), rates, k_com,
                        float(d.mass[0]))


__all__ = ["Measured", "WbcModel"]
