"""The ASLB as a split of reduced agents for the generic ``CoupledSolver``.

Each of the paper's three agents (:mod:`aslb_coop.robots.aslb.agents`) speaks the generic agent
protocol (``nv``, ``mass_pattern``, ``mass_matrix``, ``bias``) in its reduced coordinates: the
legs' passive joints are eliminated through T (eq. 4), so M_i = T' M_tree T and the bias holds
T' (M_tree dT/dt v + C_tree T v + G_tree) - J_C' F_C (eq. 28).  The lumped state is the active
one of :mod:`aslb_coop.robots.aslb.closed_loop` (q 13, v 12); the lumped torque is S tau (12).
Both nodes of the body sit at F_B, the origin of its free flyer, so each cut's parent frame is
the body's root joint frame (LOCAL Jacobian [I6 0], no drift).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aslb_coop.core.agents import CutInfo
from aslb_coop.core.graph import CoopGraph
from aslb_coop.errors import InputError
from aslb_coop.robots.aslb.agents import AslbAgent, AslbAgents
from aslb_coop.robots.aslb.params import LEGS


@dataclass
class ReducedAgent:
    """One ASLB agent in reduced coordinates (index ``index`` of :class:`AslbAgents`)."""

    agents: AslbAgents
    index: int

    @property
    def agent(self) -> AslbAgent:
        return self.agents.agents[self.index]

    @property
    def name(self) -> str:
        return self.agent.name

    @property
    def model(self):
        return self.agent.model

    @property
    def data(self):
        return self.agent.data

    @property
    def nq(self) -> int:
        return self.agent.nq

    @property
    def nv(self) -> int:
        return self.agent.nv

    def mass_pattern(self) -> tuple[np.ndarray, np.ndarray]:
        """Reduced M_i is dense: every (row, col)."""
        r, c = np.meshgrid(np.arange(self.nv), np.arange(self.nv), indexing="ij")
        return r.ravel(), c.ravel()

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M_i = T' M_tree T (symmetrised) [kg, kg m^2]."""
        return self.agents.agent_dynamics(self.index + 1, q, np.zeros(self.nv)).M

    def bias(self, q: np.ndarray, v: np.ndarray, foot_force: np.ndarray | None = None):
        """C_i v_i + G_i - J_C,i' F_C,i with the foot force F_C,i [N] in F_B."""
        dyn = self.agents.agent_dynamics(self.index + 1, q, v)
        g = dyn.C @ v + dyn.G
        if foot_force is not None and dyn.J_contact is not None:
            g = g - dyn.J_contact.T @ foot_force
        return g


@dataclass
class ReducedSplit:
    """The split protocol of :class:`~aslb_coop.core.coupled.CoupledSolver` for the ASLB."""

    aslb: AslbAgents
    agents: list[ReducedAgent] = field(init=False)
    cuts: list[CutInfo] = field(init=False)
    graph: CoopGraph = field(init=False)

    def __post_init__(self) -> None:
        self.agents = [ReducedAgent(self.aslb, k) for k in range(3)]
        self.graph = self.aslb.graph
        root = self.aslb.agents[0].model.getFrameId("root_joint")
        # paper order: body (nodes 0, 1), right leg (node 2), left leg (node 3), eq. (23)
        self.cuts = [CutInfo(joint=f"{leg}_theta0", lumped_joint=-1, parent_agent=0,
                             child_agent=k + 1, parent_node=k, child_node=k + 2,
                             parent_frame=root, child_frame=-1)
                     for k, leg in enumerate(LEGS)]

    lumped_nq = 13
    lumped_nv = 12

    def lumped_to_agents(self, q_a, v_a) -> list[tuple[np.ndarray, np.ndarray]]:
        return self.aslb.split_state(q_a, v_a)

    def scatter_tangent(self, tau12: np.ndarray) -> list[np.ndarray]:
        """Per-agent generalized forces from the lumped S tau (12)."""
        t = np.asarray(tau12, dtype=float)
        return [np.zeros(6), np.r_[np.zeros(6), t[6:9]], np.r_[np.zeros(6), t[9:12]]]

    def scatter_fext(self, foot_forces: dict[str, np.ndarray] | None):
        """Per-agent foot forces [N] in F_B (none on the body)."""
        if foot_forces is None:
            return None
        out: list[np.ndarray | None] = [None]
        for leg in LEGS:
            f = foot_forces.get(leg)
            if f is not None:
                f = np.asarray(f, dtype=float).reshape(-1)
                if f.shape != (3,) or not np.all(np.isfinite(f)):
                    raise InputError(f"foot force of the {leg} leg must be 3 finite numbers [N]")
            out.append(f)
        return out

    def gather_tangent(self, xs: list[np.ndarray]) -> np.ndarray:
        """Lumped active vector (12): body, right active, left active."""
        return np.r_[xs[0], xs[1][6:], xs[2][6:]]


@dataclass
class AslbCoupledResult:
    """Result of :func:`aslb_coupled_forward_dynamics`."""

    a: np.ndarray                      # lumped active accelerations (12), closed_loop order
    agent_accels: list[np.ndarray]     # [a_1 (6), a_2 (9), a_3 (9)]
    wrenches: dict[str, np.ndarray]    # body-on-leg wrench at F_B per leg [N; N m]
    consensus_residual: float          # max |A x - b|
    status: str
    solve_ms: float = 0.0              # wall time of the solver call [ms]


def aslb_coupled_forward_dynamics(agents: AslbAgents, q_a, v_a, tau,
                                  foot_forces: dict[str, np.ndarray] | None = None,
                                  method: str = "proxqp_sparse") -> AslbCoupledResult:
    """Accelerations of the three coupled agents and the body-on-leg wrenches (eq. 26, 28), by
    the generic :class:`~aslb_coop.core.coupled.CoupledSolver` (built once per agents and
    method; ``"distributed"``: the generic divide and conquer); ``tau``: the 6 active torques
    [N m], foot forces [N] in F_B."""
    from aslb_coop.core.coupled import METHODS, CoupledSolver
    from aslb_coop.core.distributed import DistributedSolver
    from aslb_coop.robots.aslb.closed_loop import selection_matrix

    if method not in (*METHODS, "distributed"):
        raise InputError(f"unknown method '{method}' (choose {', '.join(METHODS)}, distributed)")
    t = np.asarray(tau, dtype=float).reshape(-1)
    if t.shape != (6,) or not np.all(np.isfinite(t)):
        raise InputError("tau must hold 6 finite active torques [N m]")
    cache = agents.__dict__.setdefault("_coupled_solvers", {})
    if method not in cache:
        split = ReducedSplit(agents)
        cache[method] = (DistributedSolver(split) if method == "distributed"
                         else CoupledSolver(split, method))
    res = cache[method].solve(q_a, v_a, selection_matrix() @ t, foot_forces)
    return AslbCoupledResult(a=res.a, agent_accels=res.agent_accels,
                             wrenches=dict(zip(LEGS, res.wrenches, strict=True)),
                             consensus_residual=res.consensus_residual, status=res.status,
                             solve_ms=res.solve_ms)
