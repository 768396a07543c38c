"""Bolt (example-robot-data, point feet, 6 motors) in both engines: the dynamics equal
Pinocchio's, torques and contacts as the profile declares them, external force, flight."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.engines import Engine, make_engine
from aslb_coop.engines.engine_robot import engine_robot
from aslb_coop.engines.mujoco_engine import MujocoEngine, full_mass_matrix
from aslb_coop.engines.pinocchio_engine import PinocchioEngine
from aslb_coop.robots.loading import load_robot
from aslb_coop.wbc.profile import actuated_joints, get_profile

G = 9.81
LIMIT = 2.7     # ODRI peak torque of the profile [N m]


@pytest.fixture(scope="module")
def bolt():
    return engine_robot("bolt")


@pytest.fixture(scope="module")
def mj() -> MujocoEngine:
    return make_engine("mujoco", robot="bolt", mu=0.7, h=1e-3)


def act_indices(model: pin.Model, joints) -> list[int]:
    return [model.joints[model.getJointId(j)].idx_v for j in joints]


def flying_state(rng, z: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """A random pose in the air, joints near the standing posture, a random velocity."""
    q0 = engine_robot("bolt").q_standing.copy()
    quat = pin.Quaternion(*rng.normal(size=4)).normalized()
    q = q0.copy()
    q[:3] = [rng.normal(), rng.normal(), z]
    q[3:7] = [quat.x, quat.y, quat.z, quat.w]
    q[7:] += rng.uniform(-0.3, 0.3, q0.size - 7)
    return q, rng.normal(size=12)


def test_bolt_mjcf_file_loads_with_its_meshes(mj, tmp_path):
    path = tmp_path / "bolt.xml"
    mj.write_mjcf(path)
    m = mujoco.MjModel.from_xml_path(str(path))
    assert (m.nq, m.nv, m.nu, m.nmesh) == (13, 12, 6, 8)


def test_bolt_in_both_engines_declares_the_profiles_torques_and_contacts(bolt, mj):
    model = load_robot("bolt").model
    prof = get_profile("bolt")
    assert list(bolt.actuated) == actuated_joints(prof, model)
    assert (bolt.model.nq, bolt.model.nv, bolt.nu) == (model.nq, model.nv, 6)
    assert np.allclose(bolt.torque_limit, LIMIT)
    pe = make_engine("pinocchio", robot="bolt", mu=0.7, h=1e-3, ground_z=0.0)
    for eng in (pe, mj):
        assert isinstance(eng, Engine)
        eng.reset(*flying_state(np.random.default_rng(0)))
        s = eng.state()
        assert list(s.contact) == ["right", "left"] == list(s.foot_force)
        assert s.q.shape == (13,) and s.v.shape == (12,)
        assert eng.closure_residual() == 0.0
        assert not any(s.contact.values())
    assert pe.stance_slips() == []
    m = mj.model
    assert [m.actuator(k).name for k in range(m.nu)] == list(bolt.actuated)
    assert np.allclose(m.actuator_ctrlrange, [[-LIMIT, LIMIT]] * 6)
    assert np.sum(m.body_mass) == pytest.approx(pin.computeTotalMass(model), rel=1e-12)
    colliding = [g for g in range(m.ngeom) if m.geom_contype[g] or m.geom_conaffinity[g]]
    named = {m.geom(g).name for g in colliding if m.geom(g).name}
    assert named == {"ground", "right", "left"}
    # the links' collision meshes (group 3) collide with the ground, for the fall check; the
    # lower legs carry the feet: their collision body is the foot sphere; visuals (group 2)
    links = [g for g in colliding if not m.geom(g).name]
    assert all(m.geom_group[g] == 3 and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH
               for g in links)
    assert {m.body(m.geom_bodyid[g]).name for g in links} == {
        "base_link", "FL_SHOULDER", "FL_UPPER_LEG", "FR_SHOULDER", "FR_UPPER_LEG"}
    assert all(m.geom_contype[g] and not m.geom_conaffinity[g] for g in links)  # no self
    assert m.nmesh == 8 and np.sum(m.geom_type == mujoco.mjtGeom.mjGEOM_MESH) == 9 + 5


@pytest.mark.parametrize("seed", range(4))
def test_mujoco_mass_matrix_and_bias_equal_pinocchio(mj, seed):
    q, v = flying_state(np.random.default_rng(seed))
    mj.reset(q, v)
    model = load_robot("bolt").model
    data = model.createData()
    m, d = mj.model, mj.data
    T = mj.coords.velocity_map(q)
    m_mj = full_mass_matrix(m, d)
    m_pin = pin.crba(model, data, q)
    m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
    assert np.abs(T.T @ m_mj @ T - m_pin).max() < 1e-9
    tdot_v = np.zeros(model.nv)
    tdot_v[:3] = T[:3, :3] @ np.cross(v[3:6], v[:3])   # v_mj = T v (free-joint convention)
    b_pin = pin.rnea(model, data, q, v, np.zeros(model.nv))
    assert np.abs(T.T @ (d.qfrc_bias + m_mj @ tdot_v) - b_pin).max() < 1e-9
    assert np.allclose(d.subtree_com[0], pin.centerOfMass(model, data, q), atol=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_pinocchio_engine_step_is_aba(seed):
    """In flight one step is v+ = v + h ABA(q, v, S' clip(tau)) (semi-implicit Euler)."""
    eng = PinocchioEngine(h=1e-3, robot="bolt")
    rng = np.random.default_rng(seed)
    q, v = flying_state(rng)
    eng.reset(q, v)
    tau = rng.uniform(-4.0, 4.0, 6)                    # some beyond the 2.7 N m limit
    eng.step(tau)
    model = load_robot("bolt").model
    gen = np.zeros(model.nv)
    gen[act_indices(model, engine_robot("bolt").actuated)] = np.clip(tau, -LIMIT, LIMIT)
    a = pin.aba(model, model.createData(), q, v, gen)
    s = eng.state()
    assert np.abs((s.v - v) / eng.h - a).max() < 1e-8
    assert np.abs(pin.difference(model, q, s.q) - eng.h * s.v).max() < 1e-12


def test_mujoco_torques_reach_the_profiles_joints_clamped(mj):
    q, v = flying_state(np.random.default_rng(4))
    mj.reset(q, v)
    tau = np.array([1.0, -2.0, 0.5, -0.25, 3.5, -9.0])
    mj.step(tau)
    model = load_robot("bolt").model
    gen = np.zeros(model.nv)
    gen[act_indices(model, engine_robot("bolt").actuated)] = np.clip(tau, -LIMIT, LIMIT)
    T = mj.coords.velocity_map(q)
    assert np.allclose(T.T @ mj.data.qfrc_actuator, gen, atol=1e-12)


def test_flight_agrees_between_the_engines():
    """Same torques for 0.3 s of flight: both integrators follow the same motion (O(h))."""
    def gap(h: float) -> float:
        q, v = flying_state(np.random.default_rng(2), z=10.0)
        v *= 0.1
        engines = [make_engine(n, robot="bolt", h=h) for n in ("pinocchio", "mujoco")]
        for eng in engines:
            eng.reset(q, v)
        for k in range(int(round(0.3 / h))):
            tau = 0.05 * np.sin(2 * np.pi * np.array([1.0, 2.0, 1.5, 1.2, 1.8, 1.1]) * k * h)
            for eng in engines:
                eng.step(tau)
        a, b = (eng.state() for eng in engines)
        assert np.abs(a.v[6:]).max() > 1.0                    # the legs moved
        return float(np.abs(pin.difference(engines[0].sim.model, a.q, b.q)).max())

    coarse, fine = gap(1e-3), gap(5e-4)
    assert coarse < 1e-3 and fine < coarse / 1.5


@pytest.mark.parametrize("name", ["pinocchio", "mujoco"])
def test_external_force_acts_at_the_base_origin(name):
    eng = make_engine(name, robot="bolt", h=1e-3)
    q, _ = flying_state(np.random.default_rng(5), z=10.0)
    eng.reset(q, np.zeros(12))
    f = np.array([3.0, -8.0, 5.0])
    eng.set_external_force(f)
    eng.step(np.zeros(6))
    model = load_robot("bolt").model
    data = model.createData()
    s = eng.state()
    hg = pin.computeCentroidalMomentum(model, data, s.q, s.v)
    com = pin.centerOfMass(model, data, q)
    gravity = np.array([0.0, 0.0, -pin.computeTotalMass(model) * G])
    # semi-implicit Euler: v+ = v + h a(q), measured at q+: O(h^2 alpha) ~ 1e-4 relative for
    # light Bolt, whose body spins up at ~40 rad/s^2 under this force
    assert np.allclose(hg.linear / eng.h, f + gravity, rtol=2e-4)
    assert np.allclose(hg.angular / eng.h, np.cross(q[:3] - com, f), rtol=1e-3, atol=1e-6)
