"""``split aslb`` writes graph.json in the split core's schema (plus the ASLB's reduction)."""

from __future__ import annotations

import json

import numpy as np

from aslb_coop.core.export import write_split
from aslb_coop.core.split import split_model
from aslb_coop.robots.aslb.export import write_aslb_split
from aslb_coop.robots.aslb.urdf import tree_model


def test_aslb_graph_json_is_the_core_schema(tmp_path):
    generic = json.loads((write_split(split_model(tree_model()), tmp_path / "g")
                          / "graph.json").read_text())
    aslb = json.loads((write_aslb_split(tmp_path / "a") / "graph.json").read_text())
    assert set(generic) <= set(aslb)
    for row in aslb["agents"]:
        assert set(generic["agents"][0]) <= set(row)
    # the cuts name the paper's agents: right leg = agent 1 on node 2, left leg = agent 2 on 3
    assert [(c["joint"], c["child_agent"], c["child_node"]) for c in aslb["cuts"]] == [
        ("right_theta0", 1, 2), ("left_theta0", 2, 3)]
    names = [a["name"] for a in aslb["agents"]]
    for c in aslb["cuts"]:
        assert names[c["child_agent"]] == c["joint"].split("_")[0] + "_leg"
    assert [(a["nq"], a["nv"], a["tree_nv"]) for a in aslb["agents"]] == [
        (7, 6, 6), (10, 9, 11), (10, 9, 11)]
    np.testing.assert_array_equal(aslb["adjacency"], generic["adjacency"])
