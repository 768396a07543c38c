"""Cooperation graph G = (N, E) over interface NODES, owned by agents (paper Sec. 3 and 4.3).

Conventions
-----------
* Nodes are integers ``0..N-1`` (the paper numbers them from 1: paper node ``k`` is our ``k-1``).
* An edge ``GraphEdge(src=j, dst=i, weight=w)`` is the pair ``(j, i)`` of eq. (1): node ``i``
  receives information from node ``j``, so ``A[i, j] = A[dst, src] = w``.
* A bidirectional (rigid) link is two edges, one each way.
* ``laplacian("paper")`` is ``I - A`` (eq. 24); ``laplacian("standard")`` is ``D - A`` with ``D``
  the in-degree (row-sum) diagonal.  Both coincide for the paper's unit-weight, degree-one graphs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from aslb_coop.errors import InputError


@dataclass
class GraphAgent:
    """One agent of the cooperative system and the interface nodes it owns."""

    name: str
    nodes: list[int] = field(default_factory=list)


@dataclass(frozen=True)
class GraphEdge:
    """Directed edge ``(src, dst)``: node ``dst`` receives from node ``src`` with ``weight`` > 0."""

    src: int
    dst: int
    weight: float = 1.0


@dataclass
class CoopGraph:
    """Agents owning nodes, and weighted directed edges between nodes."""

    agents: list[GraphAgent]
    edges: list[GraphEdge]

    def __post_init__(self) -> None:
        self.validate()

    # ------------------------------------------------------------------ structure
    @property
    def num_nodes(self) -> int:
        """N: number of nodes (every node is owned by exactly one agent)."""
        return sum(len(a.nodes) for a in self.agents)

    def validate(self) -> None:
        """Raise InputError unless nodes are 0..N-1, owned once, and edges are valid."""
        owned = [n for a in self.agents for n in a.nodes]
        n = len(owned)
        if sorted(owned) != list(range(n)):
            raise InputError(f"graph nodes must be 0..{n - 1}, each owned once; got {owned}")
        names = [a.name for a in self.agents]
        if len(set(names)) != len(names):
            raise InputError(f"duplicate agent names in graph: {names}")
        for e in self.edges:
            if not (0 <= e.src < n and 0 <= e.dst < n):
                raise InputError(f"edge ({e.src}, {e.dst}) refers to a node outside 0..{n - 1}")
            if e.src == e.dst:
                raise InputError(f"self-loop on node {e.src} is not allowed (eq. 1: j != i)")
            if not (np.isfinite(e.weight) and e.weight > 0):
                raise InputError(f"edge ({e.src}, {e.dst}) weight must be finite and > 0")

    def agent_of_node(self, node: int) -> int:
        """Index of the agent owning ``node``."""
        for k, a in enumerate(self.agents):
            if node in a.nodes:
                return k
        raise InputError(f"node {node} is not owned by any agent")

    def edge_weight(self, i: int, j: int) -> float:
        """a_ij of eq. (1): weight of the edge (j, i), i.e. from node j to node i; 0 if absent."""
        return float(sum(e.weight for e in self.edges if e.dst == i and e.src == j))

    def links(self) -> list[tuple[int, int, float]]:
        """Undirected node pairs ``(i, j)`` with ``i < j`` joined by at least one edge.

        The weight is the mean of the two directions' weights (one direction counts as 0).
        """
        pairs: dict[tuple[int, int], float] = {}
        for e in self.edges:
            key = (min(e.src, e.dst), max(e.src, e.dst))
            pairs[key] = pairs.get(key, 0.0) + 0.5 * e.weight
        return [(i, j, w) for (i, j), w in sorted(pairs.items())]

    # ------------------------------------------------------------------ matrices
    def adjacency(self, sparse: bool = False) -> np.ndarray | sp.csr_matrix:
        """Node adjacency A (N x N), eq. (1): ``A[i, j] = a_ij > 0`` iff (j, i) in E.

        Dense by default; ``sparse=True`` gives the same matrix as ``scipy.sparse.csr_matrix``.
        """
        n = self.num_nodes
        a = np.zeros((n, n))
        for e in self.edges:
            a[e.dst, e.src] += e.weight
        return sp.csr_matrix(a) if sparse else a

    def laplacian(self, kind: str = "paper", sparse: bool = False) -> np.ndarray | sp.csr_matrix:
        """Laplacian: ``"paper"`` -> I - A (eq. 24); ``"standard"`` -> D - A (D = row sums)."""
        a = np.asarray(self.adjacency())
        if kind == "paper":
            lap = np.eye(a.shape[0]) - a
        elif kind == "standard":
            lap = np.diag(a.sum(axis=1)) - a
        else:
            raise InputError(f"unknown Laplacian kind '{kind}' (choose 'paper' or 'standard')")
        return sp.csr_matrix(lap) if sparse else lap

    def consensus_matrix(self, p: int, independent: bool = True) -> sp.csr_matrix:
        """Constraint rows of eq. (26) for a signal of size ``p`` stacked per node.

        ``independent=True``: one block row ``sqrt(w) (e_i - e_j)^T (x) I_p`` per linked pair
        (i < j); these rows span the same space as ``L (x) I_p`` without its redundant rows, and
        ``B^T B`` equals the standard Laplacian (x) I_p for symmetric weights.
        ``independent=False``: the full ``expand(laplacian("paper"), p)`` of eq. (25)-(26).
        """
        if not independent:
            return expand(self.laplacian("paper"), p).tocsr()
        links = self.links()
        n = self.num_nodes
        inc = np.zeros((len(links), n))
        for r, (i, j, w) in enumerate(links):
            inc[r, i] = np.sqrt(w)
            inc[r, j] = -np.sqrt(w)
        return expand(inc, p).tocsr()

    def node_selection(self, p: int) -> sp.csr_matrix:
        """``E (x) I_p`` with ``E[node, agent] = 1`` when the agent owns the node: it stacks one
        per-agent signal per node, e.g. ``[x1, x1, x2, x3]`` from ``[x1, x2, x3]`` in eq. (26)."""
        e = np.zeros((self.num_nodes, len(self.agents)))
        for k, a in enumerate(self.agents):
            e[a.nodes, k] = 1.0
        return expand(e, p)

    # ------------------------------------------------------------------ I/O
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict: agents, edges ({from, to, weight}), adjacency, laplacian."""
        return {
            "agents": [{"name": a.name, "nodes": list(a.nodes)} for a in self.agents],
            "edges": [{"from": e.src, "to": e.dst, "weight": e.weight} for e in self.edges],
            "adjacency": self.adjacency().tolist(),
            "laplacian": self.laplacian("paper").tolist(),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> CoopGraph:
        """Inverse of :meth:`to_dict` (extra agent keys ignored); InputError if malformed."""
        try:
            agents = [GraphAgent(str(a["name"]), [int(n) for n in a["nodes"]]) for a in d["agents"]]
            edges = [
                GraphEdge(int(e["from"]), int(e["to"]), float(e.get("weight", 1.0)))
                for e in d["edges"]
            ]
        except (KeyError, TypeError, ValueError) as err:
            raise InputError(f"malformed graph description: {err!r}") from None
        g = cls(agents, edges)
        if "adjacency" in d and not np.allclose(np.asarray(d["adjacency"], float), g.adjacency()):
            raise InputError("graph description: 'adjacency' disagrees with 'edges'")
        return g


def expand(m: np.ndarray | sp.spmatrix, p: int) -> sp.csr_matrix:
    """Kronecker expansion ``M (x) I_p`` of eq. (25), as a sparse matrix."""
    if p < 1:
        raise InputError(f"signal size p must be >= 1, got {p}")
    return sp.kron(sp.csr_matrix(m), sp.identity(p, format="csr"), format="csr")
