"""The ASLB in MuJoCo: MJCF dynamics equal Pinocchio's, loops stay closed, contacts, forces."""

from __future__ import annotations

import sys

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from aslb_coop import kinematics as kin
from aslb_coop.aslb_params import INITIAL_FEET, LEGS, PARAMS, foot_frame, nominal_base_rotation
from aslb_coop.closed_loop import tree_model, tree_to_active, tree_torque, velocity_map
from aslb_coop.engines import Engine, make_engine
from aslb_coop.engines.aslb_mjcf import aslb_mjcf
from aslb_coop.engines.mujoco_engine import MujocoEngine, full_mass_matrix
from aslb_coop.exceptions import InputError, SolverError

G = 9.81


@pytest.fixture(scope="module")
def engine() -> MujocoEngine:
    return MujocoEngine(mu=0.7, h=1e-3)


def random_state(rng) -> tuple[np.ndarray, np.ndarray]:
    """A closed-loop tree state in the air: random base pose, active angles near the stance,
    and a tree velocity consistent with the loops (v = T v_active)."""
    quat = pin.Quaternion(*rng.normal(size=4)).normalized()
    base = np.r_[rng.normal(size=2), 2.0 + rng.uniform(), quat.x, quat.y, quat.z, quat.w]
    th = {leg: kin.inverse_kinematics(INITIAL_FEET[leg], leg) + rng.uniform(-0.2, 0.2, 3)
          for leg in LEGS}
    q = kin.tree_configuration(base, th["right"], th["left"])
    return q, velocity_map(tree_to_active(q)) @ rng.normal(size=12)


def standing_state(drop: float) -> np.ndarray:
    """Feet side by side 0.2 m apart under the CoM, ``drop`` [m] above the ground."""
    model, data = tree_model(), tree_model().createData()
    xf = 0.0
    for _ in range(4):
        th = {leg: kin.inverse_kinematics(np.array([xf, -0.344, 0.1 if leg == "right" else -0.1]),
                                          leg) for leg in LEGS}
        place = pin.SE3(nominal_base_rotation(), np.array([0.0, 0.0, 0.344 + drop]))
        q = kin.tree_configuration(place, th["right"], th["left"])
        xf = pin.centerOfMass(model, data, q)[0]
    return q


def pd_step(eng: MujocoEngine, q_ref: np.ndarray) -> None:
    """One step under joint PD (40 N m/rad, 1 N m s/rad) towards the active angles of q_ref."""
    model = tree_model()
    act_v = [model.joints[model.getJointId(f"{leg}_theta{k}")].idx_v
             for leg in LEGS for k in (0, 1, 3)]
    s = eng.state()
    err = tree_to_active(q_ref)[7:] - tree_to_active(s.q)[7:]
    eng.step(40.0 * err - 1.0 * s.v[act_v])


def feet_world(q: np.ndarray) -> dict[str, np.ndarray]:
    model = tree_model()
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return {leg: data.oMf[model.getFrameId(foot_frame(leg))].translation.copy() for leg in LEGS}


def test_mjcf_compiles_with_the_urdf_inertias(tmp_path):
    text = aslb_mjcf(mu=0.5, h=5e-4)
    m = mujoco.MjModel.from_xml_string(text)
    assert (m.nq, m.nv, m.nu, m.neq) == (17, 16, 6, 2)
    assert m.opt.timestep == 5e-4 and m.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    assert np.sum(m.body_mass) == pytest.approx(PARAMS.total_mass, rel=1e-12)
    assert np.allclose(m.actuator_ctrlrange, [[-12.0, 12.0]] * 6)
    assert np.all(m.dof_armature == 0) and np.all(m.dof_damping == 0)
    feet = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, leg) for leg in LEGS]
    assert np.all(m.geom_condim[feet] == 3) and np.allclose(m.geom_friction[feet, 0], 0.5)
    colliding = [g for g in range(m.ngeom) if m.geom_contype[g] or m.geom_conaffinity[g]]
    assert len(colliding) == 3      # the two feet and the ground only
    path = tmp_path / "aslb.xml"
    MujocoEngine(mu=0.5, h=5e-4).write_mjcf(path)
    assert mujoco.MjModel.from_xml_path(str(path)).nq == 17


def test_engine_satisfies_the_protocol(engine):
    assert isinstance(engine, Engine) and engine.name == "mujoco" and engine.h == 1e-3


@pytest.mark.parametrize("seed", range(5))
def test_mass_matrix_bias_and_com_equal_pinocchio(engine, seed):
    rng = np.random.default_rng(seed)
    q, v = random_state(rng)
    engine.reset(q, v)
    model = tree_model()
    data = model.createData()
    m, d = engine.model, engine.data
    T = engine.coords.velocity_map(q)
    m_mj = full_mass_matrix(m, d)
    m_pin = pin.crba(model, data, q)
    m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
    assert np.abs(T.T @ m_mj @ T - m_pin).max() < 1e-6
    # v_mj = T v: b_pin = T' (b_mj + M_mj Tdot v), Tdot v = [R (w x v_lin), 0]
    tdot_v = np.zeros(model.nv)
    tdot_v[:3] = T[:3, :3] @ np.cross(v[3:6], v[:3])
    b_pin = pin.rnea(model, data, q, v, np.zeros(model.nv))
    assert np.abs(T.T @ (d.qfrc_bias + m_mj @ tdot_v) - b_pin).max() < 1e-6
    assert np.allclose(d.subtree_com[0], pin.centerOfMass(model, data, q), atol=1e-12)
    assert np.sum(m.body_mass) == pytest.approx(data.mass[0], rel=1e-12)


def test_state_round_trip(engine):
    q, v = random_state(np.random.default_rng(7))
    engine.reset(q, v)
    s = engine.state()
    assert s.t == 0.0 and engine.closure_residual() < 1e-12
    assert np.allclose(s.q, q, atol=1e-12) and np.allclose(s.v, v, atol=1e-10)
    assert not any(s.contact.values())


def test_reset_rejects_an_open_loop(engine):
    q, v = random_state(np.random.default_rng(3))
    q[tree_model().joints[tree_model().getJointId("left_theta2")].idx_q] += 0.05
    with pytest.raises(InputError, match="loop closure open"):
        engine.reset(q, v)


def test_torques_reach_the_active_joints(engine):
    q, v = random_state(np.random.default_rng(4))
    engine.reset(q, v)
    tau = np.array([1.0, -2.0, 3.0, -4.0, 5.0, 20.0])
    engine.step(tau)
    T = engine.coords.velocity_map(q)
    clamped = np.clip(tau, -12.0, 12.0)
    assert np.allclose(T.T @ engine.data.qfrc_actuator, tree_torque(clamped), atol=1e-12)


def test_flight_keeps_loops_closed_and_momentum_follows_gravity():
    eng = MujocoEngine(h=1e-3)
    q, v = random_state(np.random.default_rng(11))
    q[2] = 10.0
    eng.reset(q, 0.1 * v)
    model = tree_model()
    data = model.createData()
    act_v = [model.joints[model.getJointId(f"{leg}_theta{k}")].idx_v
             for leg in LEGS for k in (0, 1, 3)]
    q_ref = tree_to_active(q)[7:]
    p0 = pin.computeCentroidalMomentum(model, data, q, 0.1 * v).linear.copy()
    worst, fastest = 0.0, 0.0
    for _ in range(1000):
        s = eng.state()
        target = q_ref + 0.3 * np.sin(2 * np.pi * np.array([1.0, 2.0, 1.5, 1.2, 1.8, 1.1]) * s.t)
        eng.step(2.0 * (target - tree_to_active(s.q)[7:]) - 0.05 * s.v[act_v])
        worst = max(worst, eng.closure_residual())
        fastest = max(fastest, np.abs(s.v[6:]).max())
    s = eng.state()
    assert s.t == pytest.approx(1.0)
    assert fastest > 1.0          # the legs moved
    assert worst < 1e-4
    p1 = pin.computeCentroidalMomentum(model, data, s.q, s.v).linear
    # only gravity changes the linear momentum (loop forces are internal); semi-implicit Euler
    # in joint coordinates conserves it to O(h): 1e-3 N s of 36.5 N s
    assert np.allclose(p1 - p0, [0.0, 0.0, -PARAMS.total_mass * G * 1.0], atol=1e-3)


def flight_gap(h: float, duration: float = 0.3) -> float:
    """Largest configuration gap [rad or m] between MuJoCo and the Pinocchio simulator
    (aslb_coop.simulate.integrator) after ``duration`` s of flight under the same torques."""
    from aslb_coop.simulate.contact import FootContact
    from aslb_coop.simulate.integrator import SimSettings, step
    from aslb_coop.simulate.rollout import aslb_sim_model

    q, v = random_state(np.random.default_rng(2))
    q[2], v = 10.0, 0.1 * v
    eng = MujocoEngine(h=h)
    eng.reset(q, v)
    sim, settings = aslb_sim_model(), SimSettings(h=h)
    free = {leg: FootContact() for leg in LEGS}
    qp, vp = q.copy(), v.copy()
    for k in range(int(round(duration / h))):
        tau = 0.05 * np.sin(2 * np.pi * np.array([1.0, 2.0, 1.5, 1.2, 1.8, 1.1]) * k * h)
        eng.step(tau)
        qp, vp, *_ = step(sim, qp, vp, tree_torque(tau), free, settings)
    assert np.abs(vp[6:]).max() > 5.0        # the legs moved
    return float(np.abs(pin.difference(sim.model, qp, eng.state().q)).max())


def test_flight_agrees_with_the_pinocchio_simulator():
    coarse, fine = flight_gap(1e-3), flight_gap(5e-4)
    assert coarse < 1e-3
    assert fine < coarse / 1.5          # both integrators converge to the same motion, O(h)


@pytest.mark.parametrize("ground_z", [0.0, 0.25])
def test_dropped_robot_comes_to_rest_on_its_feet(ground_z):
    eng = MujocoEngine(mu=0.7, h=1e-3, ground_z=ground_z)
    q0 = standing_state(0.01)
    q0[2] += ground_z
    eng.reset(q0, np.zeros(16))
    weight = PARAMS.total_mass * G
    worst, feet_mid = 0.0, None
    for k in range(1000):
        s = eng.state()
        pd_step(eng, q0)
        worst = max(worst, eng.closure_residual())
        if k == 400:
            feet_mid = feet_world(s.q)
        if k == 600:
            f = sum(s.foot_force[leg] for leg in LEGS)
            assert all(s.contact.values())
            assert f[2] == pytest.approx(weight, rel=0.01)
            assert np.hypot(f[0], f[1]) < 0.01 * weight
            assert np.abs(s.v).max() < 0.05
            feet = feet_world(s.q)
            for leg in LEGS:
                assert abs(feet[leg][2] - ground_z) < 1e-4       # penetration [m]
                assert np.linalg.norm(feet[leg][:2] - feet_mid[leg][:2]) < 1e-5  # no creep
    assert worst < 1e-4


def test_foot_forces_are_the_contact_rows_generalized_force():
    """Each foot's world force, mapped through the Jacobian of its contact point, equals the
    generalized force of that contact's constraint rows (MuJoCo's efc_J' efc_force)."""
    eng = MujocoEngine(mu=0.7, h=1e-3)
    eng.reset(standing_state(0.002), np.zeros(16))
    eng.set_external_force(np.array([6.0, 3.0, 0.0]))   # loads the feet tangentially
    q0 = standing_state(0.002)
    for _ in range(60):
        pd_step(eng, q0)
    s = eng.state()
    m, d = eng.model, eng.data
    assert d.ncon == 2 and all(s.contact.values())
    for i in range(d.ncon):
        con = d.contact[i]
        leg = next(leg for leg in LEGS if eng.model.geom(leg).id in (con.geom1, con.geom2))
        rows = np.zeros(d.nefc)
        adr = con.efc_address
        rows[adr:adr + 4] = d.efc_force[adr:adr + 4]        # 4 pyramid edges (condim 3)
        qfrc = np.zeros(m.nv)
        mujoco.mj_mulJacTVec(m, d, qfrc, rows)
        jacp = np.zeros((3, m.nv))
        mujoco.mj_jac(m, d, jacp, None, con.pos, m.geom_bodyid[m.geom(leg).id])
        assert np.linalg.norm(s.foot_force[leg][:2]) > 0.5        # tangential load [N]
        assert np.allclose(jacp.T @ s.foot_force[leg], qfrc, atol=1e-9)
        f = s.foot_force[leg]
        assert abs(f[0]) + abs(f[1]) <= 0.7 * f[2] + 1e-9       # MuJoCo's pyramid


def test_external_force_acts_at_the_base_origin():
    eng = MujocoEngine(h=1e-3)
    q, _ = random_state(np.random.default_rng(5))
    q[2] = 10.0
    v = np.zeros(16)
    eng.reset(q, v)
    f = np.array([3.0, -8.0, 5.0])
    eng.set_external_force(f)
    eng.step(np.zeros(6))
    model = tree_model()
    data = model.createData()
    s = eng.state()
    hg = pin.computeCentroidalMomentum(model, data, s.q, s.v)
    com = pin.centerOfMass(model, data, q)
    gravity = np.array([0.0, 0.0, -PARAMS.total_mass * G])
    assert np.allclose(hg.linear / eng.h, f + gravity, atol=1e-8)
    assert np.allclose(hg.angular / eng.h, np.cross(q[:3] - com, f), rtol=1e-3, atol=1e-6)
    eng.set_external_force(np.zeros(3))
    p0 = hg.linear.copy()
    eng.step(np.zeros(6))
    s = eng.state()
    hg = pin.computeCentroidalMomentum(model, data, s.q, s.v)
    assert np.allclose((hg.linear - p0) / eng.h, gravity, atol=1e-8)


def test_make_engine():
    eng = make_engine("mujoco", mu=0.4, h=5e-4, ground_z=0.1)
    assert isinstance(eng, MujocoEngine) and eng.h == 5e-4 and eng.mu == 0.4
    with pytest.raises(InputError, match="unknown engine 'nope'"):
        make_engine("nope")


def test_make_engine_without_mujoco(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)   # import mujoco -> ImportError
    with pytest.raises(InputError, match="needs the mujoco package"):
        make_engine("mujoco")


def test_divergence_raises(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)     # MuJoCo logs its warning to ./MUJOCO_LOG.TXT
    eng = MujocoEngine(h=1e-3)
    q, v = random_state(np.random.default_rng(11))
    eng.reset(q, 1e6 * v)      # absurd joint rates: accelerations beyond MuJoCo's bound
    with pytest.raises(SolverError, match="unstable"):
        eng.step(np.zeros(6), 10)


def test_bad_inputs(engine):
    with pytest.raises(InputError):
        engine.step(np.zeros(5))
    with pytest.raises(InputError):
        engine.step(np.zeros(6), 0)
    with pytest.raises(InputError):
        engine.set_external_force([np.nan, 0.0, 0.0])
    with pytest.raises(InputError):
        MujocoEngine(h=0.0)


GENERIC_URDF = """<?xml version="1.0"?>
<robot name="generic">
  <link name="base"><inertial><origin xyz="0.01 -0.02 0.03" rpy="0.1 0.2 0.3"/><mass value="1.5"/>
    <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.025"/>
  </inertial></link>
  <link name="arm"><inertial><origin xyz="0.1 0.01 0" rpy="0 0.4 0"/><mass value="0.4"/>
    <inertia ixx="0.001" ixy="0.0001" ixz="0" iyy="0.004" iyz="-0.0002" izz="0.0045"/>
  </inertial></link>
  <link name="slider"><inertial><origin xyz="0 0.05 0.02"/><mass value="0.2"/>
    <inertia ixx="0.0003" ixy="0" ixz="0.00002" iyy="0.0002" iyz="0" izz="0.0004"/>
  </inertial></link>
  <link name="tip"/>
  <joint name="hinge" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0.05 0.1 -0.02" rpy="0.3 -0.2 0.5"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-2" upper="2" effort="5" velocity="10"/><dynamics damping="0.01"/></joint>
  <joint name="slide" type="prismatic"><parent link="arm"/><child link="slider"/>
    <origin xyz="0.2 0 0" rpy="-0.4 0.1 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="0.1" effort="20" velocity="1"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="slider"/><child link="tip"/>
    <origin xyz="0 0.1 0"/></joint>
</robot>
"""


def test_generic_urdf_rotated_frames_and_full_inertias():
    from aslb_coop.engines.mj_coordinates import MjCoordinates
    from aslb_coop.engines.mjcf import PointFoot, mjcf_from_urdf

    text = mjcf_from_urdf(GENERIC_URDF, [], [PointFoot("tip", "tip", 0.01)], ["hinge", "slide"])
    m = mujoco.MjModel.from_xml_string(text)
    d = mujoco.MjData(m)
    model = pin.buildModelFromXML(GENERIC_URDF, pin.JointModelFreeFlyer())
    data = model.createData()
    coords = MjCoordinates.match(model, m)
    assert np.allclose(m.actuator_ctrlrange, [[-5, 5], [-20, 20]])
    hinge = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "hinge")
    assert m.dof_damping[m.jnt_dofadr[hinge]] == pytest.approx(0.01)
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        v = rng.normal(size=model.nv)
        d.qpos[:], d.qvel[:] = coords.to_mj(q, v)
        mujoco.mj_forward(m, d)
        T = coords.velocity_map(q)
        m_mj = full_mass_matrix(m, d)
        m_pin = pin.crba(model, data, q)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        assert np.abs(T.T @ m_mj @ T - m_pin).max() < 1e-9
        tdot_v = np.zeros(model.nv)
        tdot_v[:3] = T[:3, :3] @ np.cross(v[3:6], v[:3])
        b_mj = d.qfrc_bias + m_mj @ tdot_v - d.qfrc_passive    # MuJoCo's damping is passive
        b_pin = pin.rnea(model, data, q, v, np.zeros(model.nv)) + model.damping * v
        assert np.abs(T.T @ b_mj - b_pin).max() < 1e-9
        pin.framesForwardKinematics(model, data, q)
        tip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "tip")
        assert np.allclose(d.geom_xpos[tip], data.oMf[model.getFrameId("tip")].translation)


BOX_URDF = """<?xml version="1.0"?>
<robot name="box">
  <link name="box"><inertial><mass value="2.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.025"/></inertial></link>
""" + "".join(f"""  <link name="c{i}"/>
  <joint name="j{i}" type="fixed"><parent link="box"/><child link="c{i}"/>
    <origin xyz="{sx * 0.1} {sy * 0.05} -0.02"/></joint>
""" for i, (sx, sy) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])) + "</robot>\n"


@pytest.mark.parametrize("push", [0.5, 1.5])
def test_pyramidal_friction_sticks_below_and_slides_at_mu(push):
    """A box on four point feet pushed along x by push * mu m g: it sticks below the limit,
    above it accelerates at F/m - mu g (the pyramid touches the Coulomb cone on its axes;
    3 %: the soft contacts rock a little while sliding)."""
    from aslb_coop.engines.mjcf import MjcfSettings, PointFoot, mjcf_from_urdf

    mu, mass, h = 0.5, 2.0, 1e-3
    feet = [PointFoot(f"c{i}", f"c{i}", 0.002) for i in range(4)]
    text = mjcf_from_urdf(BOX_URDF, [], feet, [], MjcfSettings(mu=mu, h=h, ground_z=-0.022))
    m = mujoco.MjModel.from_xml_string(text)
    d = mujoco.MjData(m)
    mujoco.mj_step(m, d, nstep=200)                     # settle
    force = push * mu * mass * G
    d.xfrc_applied[m.body("box").id, 0] = force
    x0, v0 = d.qpos[0], d.qvel[0]
    mujoco.mj_step(m, d, nstep=300)
    if push < 1:
        assert abs(d.qpos[0] - x0) < 1e-5 and abs(d.qvel[0]) < 1e-5
    else:
        accel = (d.qvel[0] - v0) / (300 * h)
        assert (force / mass - accel) / G == pytest.approx(mu, rel=0.03)
