"""The exact distributed solve, compiled: one C++ call per solve.

:class:`aslb_coop.core.distributed.DistributedSolver` (the Python reference) prepares each
agent's working copy (moved root, ABA regulariser) and index maps; they are handed once to the
compiled solver (``csrc/distributed.cpp``: the same up / root / down algorithm, agents of one
depth of the agent tree on a persistent thread pool when ``threads > 1``). :meth:`solve` returns
the lumped accelerations [m/s^2, rad/s^2] only (the Python solver also gives every agent's
acceleration and the interface wrenches).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from aslb_coop.core.distributed import BODY, FIXED, GENERIC, LEAF, DistributedSolver
from aslb_coop.errors import InputError
from coop_common.native import extension

__all__ = ["NativeDistributedSolver"]

ROLES = {LEAF: 0, BODY: 1, FIXED: 2, GENERIC: 3}
SOURCES = {"none": 0, "lumped": 1, "world": 2, "fk": 3}


def _src(n: int, runs: list) -> list[int]:
    """Per agent coordinate its lumped index (-1: kept, or from the lumped kinematics)."""
    out = np.full(n, -1, int)
    for dst, src in runs:
        out[dst] = np.arange(src.start, src.stop)
    return [int(i) for i in out]


def agent_spec(ag: Any, ext: Any) -> Any:
    """The compiled ``AgentSpec`` of one of :class:`DistributedSolver`'s working agents."""
    s = ext.AgentSpec()
    s.role = ROLES[ag.role]
    s.archive = str(ag.model.saveToString())
    s.parent = -1 if ag.parent is None else int(ag.parent)
    s.children = [int(c) for c in ag.children]
    s.attach = [int(j) for j in ag.attach]
    s.q_src = _src(ag.model.nq, ag.q_runs)
    s.v_src = _src(ag.model.nv, ag.v_runs)
    s.root_source = SOURCES[ag.root_source]
    s.parent_joint = int(ag.parent_joint)
    s.ie = np.asarray(ag.ie, float)
    s.ie_mass = float(ag.ie_mass)
    dst, src = [], []
    for d, a in ag.out_runs:
        dst += list(range(d.start, d.stop))
        src += list(range(a.start, a.stop))
    s.out_dst, s.out_src = dst, src
    return s


class NativeDistributedSolver:
    """Built once per split (a :class:`CoopSplit` of Pinocchio trees); ``threads`` [1, ...]
    counts the caller (``threads - 1`` persistent workers)."""

    def __init__(self, split: Any, threads: int = 1) -> None:
        if threads < 1:
            raise InputError(f"threads must be >= 1, got {threads}")
        ref = DistributedSolver(split)
        if ref.protocol is not None:
            raise InputError("the compiled distributed solve needs a split of Pinocchio trees")
        ext = extension()
        self.split = split
        self.roles = [ag.role for ag in ref.agents]
        self.impl = ext.DistributedNative(str(split.model.saveToString()),
                                          [agent_spec(ag, ext) for ag in ref.agents], threads)

    @property
    def threads(self) -> int:
        return int(self.impl.threads)

    def _check(self, q, v, tau) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        q, v, tau = (np.asarray(x, float) for x in (q, v, tau))
        sp = self.split
        if q.shape != (sp.lumped_nq,) or v.shape != (sp.lumped_nv,) or \
                tau.shape != (sp.lumped_nv,):
            raise InputError(f"q, v, tau need sizes {sp.lumped_nq}, {sp.lumped_nv}, "
                             f"{sp.lumped_nv}; got {q.size}, {v.size}, {tau.size}")
        return q, v, tau

    def solve(self, q, v, tau) -> np.ndarray:
        """Lumped forward dynamics ``ddq`` at (q, v) under ``tau`` [N m] (no external force)."""
        try:
            return self.impl.solve(q, v, tau)
        except (TypeError, ValueError):
            self._check(q, v, tau)  # the sizes, as one clear error
            raise

    def time_solve(self, q, v, tau, n: int = 1000) -> float:
        """Median [us] of ``n`` solves timed inside C++ (no Python call in the loop)."""
        return float(self.impl.time_solve(*self._check(q, v, tau), int(n))) * 1e-3


def time_aba_native(model: Any, q, v, tau, n: int = 1000) -> float:
    """Median [us] of ``n`` ``pinocchio::aba`` calls compiled with the same flags, in C++."""
    return float(extension().time_aba(str(model.saveToString()), np.asarray(q, float),
                                      np.asarray(v, float), np.asarray(tau, float), int(n))) * 1e-3
