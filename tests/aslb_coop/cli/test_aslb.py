"""``aslb-coop split aslb`` / ``check aslb``: the paper's three agents through the CLI."""

from __future__ import annotations

import json

import numpy as np


def test_split_aslb_writes_three_agents_with_adjacency_23(aslb_cli, tmp_path):
    out = tmp_path / "agents"
    res = aslb_cli("split", "aslb", "--out", out)
    assert res.returncode == 0, res.stderr
    assert sorted(p.name for p in out.iterdir()) == [
        ".coop-output.json", "body.urdf", "graph.json", "left_leg.urdf", "right_leg.urdf"]
    graph = json.loads((out / "graph.json").read_text())
    expected = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [1, 0, 0, 0], [0, 1, 0, 0]])
    np.testing.assert_array_equal(np.array(graph["adjacency"]), expected)


def test_check_aslb_json_passes_with_agents_6_9_9(aslb_cli):
    res = aslb_cli("check", "aslb", "--json", "--samples", "5")
    assert res.returncode == 0, res.stderr
    cert = json.loads(res.stdout)
    assert [a["nv"] for a in cert["agents"]] == [6, 9, 9]
    assert cert["max_accel_error"] <= 1e-8 and cert["max_wrench_error"] <= 1e-8


def test_check_aslb_honours_method(aslb_cli):
    res = aslb_cli("check", "aslb", "--method", "kkt_dense", "--samples", "3", "--json")
    assert res.returncode == 0, res.stderr
    cert = json.loads(res.stdout)
    assert cert["method"] == "kkt_dense" and cert["passed"]
