"""The variable layout of the cooperative whole-body QP, from the sizes of a split.

``x = [a_1 .. a_n, W_1 .. W_c, F_1 .. F_k, tau]``: the agents' accelerations in their eq. (28)
coordinates, the interface wrench of every cut (the parent's action on the child, in the
interface frame [N; N m]), one force (point) or wrench (surface) per contact, and the actuated
torques [N m]. ``tau_map`` (sum nv_i, n_tau) places each torque on the agent coordinate that
its joint drives.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aslb_coop.errors import InputError
from aslb_coop.wbc.terms import ContactSpec


@dataclass
class WbcLayout:
    """Slices of ``x`` by name. ``agent_nv``: nv of each agent; ``cuts``: per cut its
    (parent agent, child agent); ``contacts`` in order; ``tau_dofs``: per torque, its (agent,
    agent dof); ``contact_agent``: the agent that owns each contact."""

    agent_nv: list[int]
    cuts: list[tuple[int, int]]
    contacts: list[ContactSpec]
    contact_agent: list[int]
    tau_dofs: list[tuple[int, int]]
    a_off: np.ndarray = field(init=False)
    agent: list[slice] = field(init=False)
    wrench: list[slice] = field(init=False)
    force: dict[str, slice] = field(init=False)
    tau: slice = field(init=False)
    n: int = field(init=False)
    n_a: int = field(init=False)

    def __post_init__(self) -> None:
        for c in self.contacts:
            if c.kind not in ("point", "surface"):
                raise InputError(f"contact '{c.name}': unknown type '{c.kind}' (point or "
                                 "surface)")
            if c.kind == "surface" and not (c.half_length > 0 and c.half_width > 0):
                raise InputError(f"contact '{c.name}': a surface contact needs a sole half "
                                 "length and half width > 0 [m]")
        self.a_off = np.cumsum([0] + list(self.agent_nv))
        self.n_a = int(self.a_off[-1])
        self.agent = [slice(int(self.a_off[k]), int(self.a_off[k + 1]))
                      for k in range(len(self.agent_nv))]
        i = self.n_a
        self.wrench = []
        for _ in self.cuts:
            self.wrench.append(slice(i, i + 6))
            i += 6
        self.force = {}
        for c in self.contacts:
            self.force[c.name] = slice(i, i + c.dim)
            i += c.dim
        self.tau = slice(i, i + len(self.tau_dofs))
        self.n = i + len(self.tau_dofs)

    @property
    def n_tau(self) -> int:
        return len(self.tau_dofs)

    @property
    def n_cuts(self) -> int:
        return len(self.cuts)

    @property
    def n_force(self) -> int:
        return sum(c.dim for c in self.contacts)

    @property
    def f_start(self) -> int:
        return self.n_a + 6 * self.n_cuts

    def tau_map(self) -> np.ndarray:
        """(n_a, n_tau): 1 where torque j drives agent coordinate ``a_off[agent] + dof``."""
        S = np.zeros((self.n_a, self.n_tau))
        for j, (k, d) in enumerate(self.tau_dofs):
            S[self.a_off[k] + d, j] = 1.0
        return S

    def agent_rows(self, k: int, J: np.ndarray) -> np.ndarray:
        """A task Jacobian on agent k's acceleration (m, nv_k) as rows on ``x`` (m, n)."""
        J = np.atleast_2d(np.asarray(J, dtype=float))
        out = np.zeros((J.shape[0], self.n))
        out[:, self.agent[k]] = J
        return out


__all__ = ["WbcLayout"]
