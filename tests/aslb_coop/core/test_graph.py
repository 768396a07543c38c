"""CoopGraph: the paper's matrices (eq. 1, 23-26) and graph.json round trip."""

from __future__ import annotations

import json

import numpy as np
import pytest

from aslb_coop.core.graph import CoopGraph, GraphAgent, GraphEdge, expand
from aslb_coop.core.split import split_model
from aslb_coop.errors import InputError


def aslb_graph() -> CoopGraph:
    """The ASLB's graph as the split core builds it (cuts at both theta0 joints)."""
    from aslb_coop.robots.aslb.urdf import tree_model

    return split_model(tree_model(), ["right_theta0", "left_theta0"]).graph


EQ23 = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [1, 0, 0, 0], [0, 1, 0, 0]], float)


def test_aslb_adjacency_is_eq23_and_laplacian_eq24():
    g = aslb_graph()
    np.testing.assert_array_equal(g.adjacency(), EQ23)
    np.testing.assert_array_equal(g.laplacian("paper"), np.eye(4) - EQ23)
    # degree-one unit-weight graph: paper and standard Laplacians coincide
    np.testing.assert_array_equal(g.laplacian("standard"), g.laplacian("paper"))
    assert [a.nodes for a in g.agents] == [[0, 1], [2], [3]]


def test_adjacency_direction_eq1():
    # (j, i) in E means node i receives from j: a_ij > 0, i.e. A[dst, src]
    agents = [GraphAgent("a", [0]), GraphAgent("b", [1])]
    g = CoopGraph(agents, [GraphEdge(src=0, dst=1, weight=2.5)])
    a = g.adjacency()
    assert a[1, 0] == 2.5 and a[0, 1] == 0.0
    assert g.edge_weight(1, 0) == 2.5 and g.edge_weight(0, 1) == 0.0
    np.testing.assert_allclose(g.laplacian("standard"), [[0, 0], [-2.5, 2.5]])


def test_expand_is_kron_eq25():
    g = aslb_graph()
    lap = g.laplacian()
    big = expand(lap, 6)
    np.testing.assert_array_equal(big.toarray(), np.kron(lap, np.eye(6)))
    assert big.shape == (24, 24)


def test_consensus_eq26_zero_iff_linked_nodes_agree(rng):
    g = aslb_graph()
    p = 6
    x1, x2, x3 = rng.normal(size=(3, p))
    full = g.consensus_matrix(p, independent=False)
    rows = g.consensus_matrix(p)
    # L x = 0 with x = [x1, x1, x2, x3] fails unless the linked nodes share the signal
    x = np.concatenate([x1, x1, x2, x3])
    np.testing.assert_array_equal(g.node_selection(p) @ np.concatenate([x1, x2, x3]), x)
    assert np.linalg.norm(full @ x) > 1e-3
    agree = np.concatenate([x1, x2, x1, x2])  # node1 = node3, node2 = node4
    assert np.linalg.norm(full @ agree) < 1e-14
    assert np.linalg.norm(rows @ agree) < 1e-14
    # the independent rows span exactly the row space of L (x) I_p
    r_full = np.linalg.matrix_rank(full.toarray())
    r_rows = np.linalg.matrix_rank(rows.toarray())
    r_both = np.linalg.matrix_rank(np.vstack([full.toarray(), rows.toarray()]))
    assert r_full == r_rows == r_both == rows.shape[0] == 2 * p
    # B^T B is the standard Laplacian expanded
    btb = (rows.T @ rows).toarray()
    np.testing.assert_allclose(btb, np.kron(g.laplacian("standard"), np.eye(p)))


def test_round_trip_json():
    g = aslb_graph()
    d = json.loads(json.dumps(g.to_dict()))
    g2 = CoopGraph.from_dict(d)
    np.testing.assert_array_equal(g2.adjacency(), EQ23)
    assert [a.name for a in g2.agents] == [a.name for a in g.agents]
    assert g2.agent_of_node(3) == 2


@pytest.mark.parametrize(
    "agents,edges",
    [
        ([GraphAgent("a", [0]), GraphAgent("b", [0])], []),  # node owned twice
        ([GraphAgent("a", [0]), GraphAgent("b", [2])], []),  # gap in numbering
        ([GraphAgent("a", [0]), GraphAgent("b", [1])], [GraphEdge(0, 5)]),
        ([GraphAgent("a", [0]), GraphAgent("b", [1])], [GraphEdge(1, 1)]),
        ([GraphAgent("a", [0]), GraphAgent("b", [1])], [GraphEdge(0, 1, -1.0)]),
        ([GraphAgent("a", [0]), GraphAgent("b", [1])], [GraphEdge(0, 1, float("nan"))]),
    ],
)
def test_invalid_graphs_raise(agents, edges):
    with pytest.raises(InputError):
        CoopGraph(agents, edges)


def test_from_dict_malformed():
    with pytest.raises(InputError):
        CoopGraph.from_dict({"agents": [{"name": "a"}], "edges": []})
    d = aslb_graph().to_dict()
    d["adjacency"][0][0] = 7.0
    with pytest.raises(InputError):
        CoopGraph.from_dict(d)


def test_sparse_variants_equal_dense():
    import scipy.sparse as sp

    g = aslb_graph()
    for dense, sparse in [(g.adjacency(), g.adjacency(sparse=True)),
                          (g.laplacian(), g.laplacian(sparse=True)),
                          (g.laplacian("standard"), g.laplacian("standard", sparse=True))]:
        assert sp.issparse(sparse)
        np.testing.assert_array_equal(sparse.toarray(), dense)
