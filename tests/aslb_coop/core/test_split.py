"""split_model: agent models vs the lumped Pinocchio model (kinematics, energy, mass matrix)."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.core.split import default_cuts, split_model
from aslb_coop.errors import CutError, RobotNotFoundError, UrdfError
from aslb_coop.robots.loading import MeshWarning, load_model, load_robot
from tests.conftest import DATA  # noqa: E402

EQ23 = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [1, 0, 0, 0], [0, 1, 0, 0]], float)
NESTED = ["left_hip_roll", "right_hip_roll", "torso_yaw", "shoulder", "left_knee", "elbow"]


def random_state(model, rng):
    lo = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -1.0)
    hi = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, 1.0)
    q = pin.randomConfiguration(model, np.maximum(lo, -3.0), np.minimum(hi, 3.0))
    return q, rng.normal(size=model.nv)


@pytest.fixture(scope="module")
def biped():
    return load_model(DATA / "biped3.urdf")


@pytest.fixture(scope="module")
def humanoid():
    return load_model(DATA / "humanoid_small.urdf")


def test_biped_default_split_matches_paper(biped):
    s = split_model(biped)
    assert [a.nv for a in s.agents] == [6, 9, 9]  # q1 in R6, q2, q3 in R9 (Sec. 4.3) as nv
    assert [a.nq for a in s.agents] == [7, 10, 10]  # quaternion free flyers
    assert s.lumped_nv == 12 and s.agents_nv == 12 + 6 * 2
    np.testing.assert_array_equal(s.graph.adjacency(), EQ23)
    assert [a.nodes for a in s.agents] == [[0, 1], [2], [3]]
    assert s.agents[1].joints == ["left_hip_roll", "left_hip_pitch", "left_knee"]
    assert "left_foot" in s.agents[1].bodies and "pelvis" in s.agents[0].bodies
    assert s.agents[1].parent_agent == 0 and s.agents[0].parent_agent is None
    assert s.agents[1].has_free_flyer_root and not s.agents[0].has_free_flyer_root


def _velocity_map(s, q):
    """T(q): stacked agent velocities = T lumped velocity (linear in v)."""
    cols = []
    for k in range(s.lumped_nv):
        e = np.zeros(s.lumped_nv)
        e[k] = 1.0
        cols.append(np.concatenate([vi for _, vi in s.lumped_to_agents(q, e)]))
    return np.array(cols).T


def _check_split(model, s, rng):
    d = model.createData()
    # every lumped joint and body owned exactly once
    owned = [j for a in s.agents for j in a.joints]
    movable = [n for j, n in enumerate(model.names) if j > 0]
    assert sorted(owned) == sorted(movable)
    bodies = [b for a in s.agents for b in a.bodies]
    lumped_bodies = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
    assert sorted(bodies) == sorted(lumped_bodies)
    mass = sum(a.model.inertias[j].mass for a in s.agents for j in range(a.model.njoints))
    assert mass == pytest.approx(pin.computeTotalMass(model), rel=1e-12)
    for _ in range(3):
        q, v = random_state(model, rng)
        states = s.lumped_to_agents(q, v)
        # world placements of every body agree with the lumped model
        pin.framesForwardKinematics(model, d, q)
        for a, (qi, _) in zip(s.agents, states, strict=True):
            pin.framesForwardKinematics(a.model, a.data, qi)
            for b in a.bodies:
                ref = d.oMf[model.getFrameId(b)]
                got = a.data.oMf[a.model.getFrameId(b)]
                np.testing.assert_allclose(got.homogeneous, ref.homogeneous, atol=1e-12)
        # kinetic energy: M_lumped = T^T diag(M_i) T ; potential energy adds up
        t = _velocity_map(s, q)
        blocks = [a.mass_matrix(qi) for a, (qi, _) in zip(s.agents, states, strict=True)]
        hblk = np.zeros((t.shape[0], t.shape[0]))
        o = 0
        for b in blocks:
            hblk[o:o + len(b), o:o + len(b)] = b
            o += len(b)
        m_ref = pin.crba(model, d, q)
        m_ref = np.triu(m_ref) + np.triu(m_ref, 1).T
        np.testing.assert_allclose(t.T @ hblk @ t, m_ref, atol=1e-10)
        np.testing.assert_allclose(np.concatenate([vi for _, vi in states]), t @ v, atol=1e-12)
        pot = sum(pin.computePotentialEnergy(a.model, a.data, qi)
                  for a, (qi, _) in zip(s.agents, states, strict=True) if a.nv)
        assert pot == pytest.approx(pin.computePotentialEnergy(model, d, q), abs=1e-10)
        # eq. (28) terms: C_i v_i + G_i is RNEA at zero acceleration
        for a, (qi, vi) in zip(s.agents, states, strict=True):
            if a.nv == 0:
                continue
            np.testing.assert_allclose(
                a.coriolis_matrix(qi, vi) @ vi + a.gravity(qi), a.bias(qi, vi), atol=1e-10
            )
        # round trip lumped -> agents -> lumped
        q2, v2 = s.agents_to_lumped([x for x, _ in states], [y for _, y in states])
        np.testing.assert_allclose(q2, q, atol=1e-14)
        np.testing.assert_allclose(v2, v, atol=1e-14)


def test_biped_agents_reproduce_lumped(biped, rng):
    _check_split(biped, split_model(biped), rng)


def test_nested_and_mid_limb_cuts(humanoid, rng):
    s = split_model(humanoid, NESTED)
    names = [a.name for a in s.agents]
    torso, arm = names.index("torso"), names.index("upper_arm")
    forearm, shank = names.index("forearm"), names.index("left_shank")
    assert s.agents[arm].parent_agent == torso  # arm under a torso that is itself an agent
    assert s.agents[forearm].parent_agent == arm  # continuous joint (nq 2, nv 1) cut
    assert s.agents[shank].parent_agent == names.index("left_hip")  # thigh | shank
    assert s.agents[shank].joints == ["left_knee"] and s.agents[shank].nv == 7
    assert s.agents[forearm].nq == 7 + 2 + 1 and s.agents[forearm].nv == 6 + 1 + 1
    assert s.agents[torso].joints == ["torso_yaw", "wheel_spin"]
    lap = s.graph.laplacian()
    assert np.allclose(lap.sum(axis=1), 0.0)  # every node has exactly one unit link
    _check_split(humanoid, s, rng)


def test_interface_jacobians(biped, rng):
    s = split_model(biped)
    q, v = random_state(biped, rng)
    states = s.lumped_to_agents(q, v)
    for c in s.cuts:
        child = s.agents[c.child_agent]
        jc = child.node_jacobian(states[c.child_agent][0], c.child_node)
        np.testing.assert_allclose(jc[:, :6], np.eye(6), atol=1e-14)
        np.testing.assert_allclose(jc[:, 6:], 0.0, atol=1e-14)
        par = s.agents[c.parent_agent]
        qp, vp = states[c.parent_agent]
        jp = par.node_jacobian(qp, c.parent_node)
        # velocity consensus: parent node velocity == child free-flyer velocity
        np.testing.assert_allclose(jp @ vp, states[c.child_agent][1][:6], atol=1e-12)


def test_fixed_base_arm_default_split():
    m = load_model("ur5")
    s = split_model(m)
    assert s.agents[0].nv == 0 and len(s.agents) == 2
    assert s.agents[1].nv == 6 + m.nv
    assert default_cuts(m) == [m.names[1]]


def test_cut_errors(biped):
    with pytest.raises(CutError, match="no such"):
        split_model(biped, ["left_hip_rol"])
    with pytest.raises(CutError, match="root"):
        split_model(biped, ["root_joint"])
    with pytest.raises(CutError, match="twice"):
        split_model(biped, ["left_knee", "left_knee"])
    with pytest.raises(CutError, match="fixed joint"):
        split_model(biped, ["left_ankle"])
    err = pytest.raises(CutError, split_model, biped, ["left_hip_rol"]).value
    assert "left_hip_roll" in str(err)  # near-match hint


@pytest.mark.parametrize(
    "fname,match",
    [("malformed.urdf", "malformed XML"), ("no_links.urdf", "no <link>"),
     ("loop.urdf", "two parents")],
)
def test_bad_urdfs(fname, match):
    with pytest.raises(UrdfError, match=match):
        load_model(DATA / fname)


def test_missing_file_and_name():
    with pytest.raises(RobotNotFoundError):
        load_model(DATA / "does_not_exist.urdf")
    with pytest.raises(RobotNotFoundError):
        load_model("no_such_robot_xyz")


def test_missing_mesh_only_warns():
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = load_robot(DATA / "missing_mesh.urdf")
    assert any(issubclass(x.category, MeshWarning) for x in w)
    assert r.model.nv == 12 and not r.fixed_base


def test_limits_copied_to_agents(humanoid):
    s = split_model(humanoid, NESTED)
    for a in s.agents:
        for name in a.joints:
            lj, aj = humanoid.joints[humanoid.getJointId(name)], a.model.joints[
                a.model.getJointId(name)]
            for attr in ("lowerPositionLimit", "upperPositionLimit"):
                np.testing.assert_array_equal(
                    getattr(a.model, attr)[aj.idx_q:aj.idx_q + aj.nq],
                    getattr(humanoid, attr)[lj.idx_q:lj.idx_q + lj.nq])
            np.testing.assert_array_equal(a.model.upperEffortLimit[aj.idx_v:aj.idx_v + aj.nv],
                                          humanoid.upperEffortLimit[lj.idx_v:lj.idx_v + lj.nv])
