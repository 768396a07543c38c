"""Agent URDF export: each URDF reloaded by Pinocchio has the in-memory agent's M and h."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from aslb_coop.core.export import load_agent_model, write_split
from aslb_coop.core.graph import CoopGraph
from aslb_coop.core.split import split_model
from aslb_coop.robots.loading import check_urdf_tree, load_robot
from tests.conftest import DATA  # noqa: E402

NESTED = ["left_hip_roll", "right_hip_roll", "torso_yaw", "shoulder", "left_knee", "elbow"]


def _perm(reloaded: pin.Model, agent_model: pin.Model):
    """Agent (q, v) indices in the reloaded model's joint order (matched by joint name)."""
    iq, iv = [], []
    for j in range(1, reloaded.njoints):
        name = reloaded.names[j]
        ja = 1 if name == "root_joint" else agent_model.getJointId(name)
        assert ja < agent_model.njoints, name
        jm = agent_model.joints[ja]
        iq += range(jm.idx_q, jm.idx_q + jm.nq)
        iv += range(jm.idx_v, jm.idx_v + jm.nv)
    return np.array(iq, int), np.array(iv, int)


@pytest.mark.parametrize(
    "robot,cuts", [("biped3.urdf", None), ("humanoid_small.urdf", NESTED), ("ur5", None)]
)
def test_exported_agents_reproduce_dynamics(tmp_path, robot, cuts, rng):
    src = DATA / robot if (DATA / robot).exists() else robot
    r = load_robot(src)
    s = split_model(r.model, cuts)
    out = write_split(s, tmp_path / "out", r.path)
    g = json.loads((out / "graph.json").read_text())
    # graph.json: agents, edges, adjacency, laplacian consistent with the split
    graph = CoopGraph.from_dict(g)
    np.testing.assert_array_equal(graph.adjacency(), s.graph.adjacency())
    np.testing.assert_array_equal(np.array(g["laplacian"]), s.graph.laplacian())
    assert [a["nv"] for a in g["agents"]] == [a.nv for a in s.agents]
    assert {e["weight"] for e in g["edges"]} == {1.0}
    q = pin.randomConfiguration(r.model, -np.ones(r.model.nq), np.ones(r.model.nq))
    v = rng.normal(size=r.model.nv)
    states = s.lumped_to_agents(q, v)
    for a, ga, (qi, vi) in zip(s.agents, g["agents"], states, strict=True):
        path = out / ga["urdf"]
        check_urdf_tree(path.read_text(), str(path))  # one valid tree
        yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
        m2 = load_agent_model(path, ga["root"] == "free_flyer")
        assert (m2.nq, m2.nv) == (a.nq, a.nv) == (ga["nq"], ga["nv"])
        if a.nv == 0:
            continue
        iq, iv = _perm(m2, a.model)
        d2 = m2.createData()
        m_re = pin.crba(m2, d2, qi[iq])
        m_re = np.triu(m_re) + np.triu(m_re, 1).T
        np.testing.assert_allclose(m_re, a.mass_matrix(qi)[np.ix_(iv, iv)], atol=1e-10)
        h_re = pin.rnea(m2, d2, qi[iq], vi[iv], np.zeros(m2.nv))
        np.testing.assert_allclose(h_re, a.bias(qi, vi)[iv], atol=1e-10)
        assert set(ga["bodies"]) <= {f.name for f in m2.frames}


def test_output_is_all_or_nothing(tmp_path, monkeypatch):
    r = load_robot(DATA / "biped3.urdf")
    s = split_model(r.model)
    import aslb_coop.core.export as au

    calls = {"n": 0}
    real = au.agent_robot

    def flaky(*args, **kw):
        calls["n"] += 1
        if calls["n"] == 2:
            raise RuntimeError("disk on fire")
        return real(*args, **kw)

    monkeypatch.setattr(au, "agent_robot", flaky)
    with pytest.raises(RuntimeError):
        write_split(s, tmp_path / "out")
    assert not (tmp_path / "out").exists()
    assert list(tmp_path.iterdir()) == []
