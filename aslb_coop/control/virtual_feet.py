"""The virtual feet of :mod:`.stance_sets` as the closed-loop runner sees them.

The runner (:mod:`.closed_loop_walk`) logs and measures the walker's two feet, 'right' and
'left'; for a robot whose virtual foot is several contacts, :class:`VirtualFeetMeasured`
answers ``foot('left')`` with the members' mean, :class:`VirtualFeetEngine` reports the
virtual foot's contact (any member) and force (the sum), and :func:`virtual_solution` the QP's
force of a virtual foot (the sum).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from aslb_coop.control.measure import Measured
from aslb_coop.control.stance_sets import StanceSets
from aslb_coop.engines.base import EngineState
from aslb_coop.wbc.qp import WbcSolution
from aslb_coop.wbc.terms import ContactTerms


def virtual_foot(name: str, members: list[ContactTerms]) -> ContactTerms:
    """The virtual foot ``name``: its members' mean position, velocity and drift (no
    Jacobian: tasks act on the members)."""
    return ContactTerms(name, -1, "point", np.zeros((3, 0)),
                        np.mean([c.drift for c in members], axis=0),
                        np.mean([c.vel for c in members], axis=0),
                        np.mean([c.p for c in members], axis=0))


@dataclass
class VirtualFeetMeasured(Measured):
    """A :class:`Measured` whose :meth:`foot` also answers for the virtual feet."""

    sets: StanceSets = field(default_factory=StanceSets)

    def foot(self, name: str) -> ContactTerms:
        m = self.sets.members.get(name)
        if m is None or m == (name,):
            return self.terms.contact(name)
        return virtual_foot(name, [self.terms.contact(c) for c in m])


class VirtualSolution(WbcSolution):
    """A QP solution whose :meth:`force` of a virtual foot is its members' sum [N]."""

    sets: StanceSets

    def force(self, contact: str) -> np.ndarray:
        m = self.sets.members.get(contact)
        if m is None or contact in self.layout.force:
            return super().force(contact)
        return np.sum([super(VirtualSolution, self).force(c) for c in m], axis=0)


def virtual_solution(sol: WbcSolution, sets: StanceSets) -> WbcSolution:
    """``sol`` answering ``force`` for the virtual feet of ``sets`` too (``sol`` itself when
    each virtual foot is a contact)."""
    if sets.trivial:
        return sol
    out = VirtualSolution(sol.x, sol.ok, sol.status, sol.solve_ms, sol.iterations, sol.layout)
    out.sets = sets
    return out


def virtual_state(st: EngineState, sets: StanceSets) -> EngineState:
    """An engine state with each virtual foot's contact (any member) and force (sum)."""
    forces = dict(st.foot_force)
    for v, m in sets.members.items():
        if v not in forces:
            forces[v] = np.sum([np.asarray(st.foot_force.get(c, np.zeros(3))) for c in m],
                               axis=0)
    return replace(st, contact=sets.any_contact(st.contact), foot_force=forces)


class VirtualFeetEngine:
    """An engine whose :meth:`state` also reports the virtual feet (:func:`virtual_state`);
    everything else is the wrapped engine's."""

    def __init__(self, engine, sets: StanceSets) -> None:
        self.engine, self.sets = engine, sets

    def __getattr__(self, name: str):
        return getattr(self.engine, name)

    def state(self) -> EngineState:
        return virtual_state(self.engine.state(), self.sets)


__all__ = ["VirtualFeetEngine", "VirtualFeetMeasured", "VirtualSolution", "virtual_foot",
           "virtual_solution", "virtual_state"]
