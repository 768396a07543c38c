"""Bolt standing: the state of ``standing_state``, its contact points at the bottom of the
foot spheres, and 1 s under joint PD in both engines with the contact forces = its weight;
the ASLB engines unchanged; bad robots."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.engines import make_engine
from aslb_coop.engines.aslb_mjcf import aslb_mjcf
from aslb_coop.engines.engine_robot import engine_robot
from aslb_coop.engines.standing import standing_state, static_torques
from aslb_coop.errors import InputError
from aslb_coop.simulate.rollout import aslb_sim_model
from aslb_coop.wbc.profile import get_profile, srdf_path, srdf_state

G = 9.81
RADIUS = 0.016      # bolt_foot.stl: a sphere of 16 mm radius centred on FR_FOOT / FL_FOOT


def world_points(q: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """CoM and the engines' contact points [m] of Bolt at q."""
    setup = engine_robot("bolt")
    model = setup.model
    data = model.createData()
    com = pin.centerOfMass(model, data, q)
    return com, {f.sphere.name: data.oMi[f.joint].act(f.point) for f in setup.feet}


@pytest.mark.parametrize("ground_z", [0.0, 0.3])
def test_standing_state_is_the_srdf_posture_balanced_on_the_ground(ground_z):
    q, v = standing_state("bolt", ground_z)
    model = engine_robot("bolt").model
    prof = get_profile("bolt")
    assert np.array_equal(q[7:], srdf_state(srdf_path(prof), model, "standing")[7:])
    assert np.all(v == 0.0) and v.shape == (12,)
    com, feet = world_points(q)
    for p in feet.values():
        assert p[2] == pytest.approx(ground_z, abs=1e-12)
    mid = (feet["right"] + feet["left"]) / 2
    assert np.allclose(com[:2], mid[:2], atol=1e-6)       # balanced over the support line
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    for name, frame in (("right", "FR_FOOT"), ("left", "FL_FOOT")):
        centre = data.oMf[model.getFrameId(frame)].translation
        assert np.allclose(centre - feet[name], [0.0, 0.0, RADIUS], atol=1e-9)
    tilt = np.degrees(np.arccos(pin.Quaternion(q[6], *q[3:6]).toRotationMatrix()[2, 2]))
    assert 3.0 < tilt < 5.0          # pitched ~4 deg: the SRDF's CoM is 19 mm behind the feet


def test_the_foot_spheres_come_from_the_urdf_collision():
    setup = engine_robot("bolt")
    for f in setup.feet:
        assert f.sphere.from_geometry and f.sphere.radius == pytest.approx(RADIUS, abs=1e-6)
        assert np.allclose(f.sphere.centre, 0.0)
    eng = make_engine("mujoco", robot="bolt", ground_z=0.25)
    m = eng.model
    assert m.geom("ground").pos[2] == pytest.approx(0.25)
    for name in ("right", "left"):
        assert m.geom(name).size[0] == pytest.approx(RADIUS, abs=1e-6)


@pytest.mark.parametrize("robot", ["bolt", "solo12"])
@pytest.mark.parametrize("name", ["pinocchio", "mujoco"])
def test_stands_one_second_under_joint_pd(name, robot):
    """Joint PD (5 N m/rad, 0.1 N m s/rad) on the SRDF posture with the static torques as
    feedforward: after 1 s the robot stands where it started, on all its feet, the contact
    forces summing to its weight."""
    eng = make_engine(name, robot=robot, mu=0.7, h=1e-3, ground_z=0.1)
    setup = engine_robot(robot)
    model = setup.model
    act_q = [model.joints[model.getJointId(j)].idx_q for j in setup.actuated]
    act_v = [model.joints[model.getJointId(j)].idx_v for j in setup.actuated]
    q0, v0 = standing_state(robot, eng)
    tau_ff = static_torques(robot, q0)
    assert np.abs(tau_ff).max() < 2.7
    eng.reset(q0, v0)
    weight = pin.computeTotalMass(model) * G
    fz = []
    for _ in range(1000):
        s = eng.state()
        eng.step(tau_ff + 5.0 * (q0[act_q] - s.q[act_q]) - 0.1 * s.v[act_v])
        assert all(s.contact.values()) or s.t < 0.005
        fz.append(sum(s.foot_force.values()))
    s = eng.state()
    assert s.t == pytest.approx(1.0)
    assert np.abs(s.q[:3] - q0[:3]).max() < 1e-4 and np.abs(s.v).max() < 1e-3
    assert np.abs(pin.difference(model, q0, s.q)).max() < 1e-3
    assert list(s.contact) == list(get_profile(robot).contact_names())
    f = np.array(fz[100:])
    assert np.all(np.abs(f[:, 2] / weight - 1.0) < 0.02)
    assert np.abs(f[:, :2]).max() < 0.02 * weight


def test_the_aslb_engines_are_unchanged():
    pe = make_engine("pinocchio", mu=0.7, h=1e-3, ground_z=0.05)
    ref = aslb_sim_model(0.05)
    assert pe.sim.feet == ref.feet and np.array_equal(pe.sim.act_v, ref.act_v)
    assert pe.sim.closures == ref.closures and pe.robot.torque_limit is None
    mj = make_engine("mujoco", mu=0.5, h=5e-4, ground_z=0.05)
    assert mj.mjcf == aslb_mjcf(0.5, 5e-4, 0.05, settings=mj.settings)
    assert list(mj.state().contact) == ["right", "left"] and mj.model.nu == 6


@pytest.mark.parametrize("robot, match", [
    ("nope", "robot 'nope' is not a known robot"),
    ("solo", "robot 'solo' has no whole-body profile"),
])
@pytest.mark.parametrize("name", ["pinocchio", "mujoco"])
def test_bad_robots_are_one_line_input_errors(name, robot, match):
    with pytest.raises(InputError, match=match) as err:
        make_engine(name, robot=robot)
    assert "\n" not in str(err.value)


def test_bad_inputs_of_a_profiled_robot():
    pe = make_engine("pinocchio", robot="bolt")
    with pytest.raises(InputError, match="6 actuated torques"):
        pe.step(np.zeros(4))
    with pytest.raises(InputError, match="13 and 12"):
        pe.reset(np.zeros(12), np.zeros(12))
    with pytest.raises(InputError, match="foot radius from its URDF"):
        make_engine("mujoco", robot="bolt", foot_radius=0.01)
    with pytest.raises(InputError, match="own standing state"):
        standing_state("aslb", 0.0)
    with pytest.raises(InputError, match="ground height"):
        standing_state("bolt", object())


def test_a_controller_model_gets_the_engines_contact_points():
    from aslb_coop.engines.engine_robot import add_contact_frames
    from aslb_coop.robots.loading import load_robot

    model = load_robot("bolt").model
    ids = add_contact_frames(model, engine_robot("bolt").feet)
    assert [model.frames[i].name for i in ids.values()] == ["contact_right", "contact_left"]
    q, _ = standing_state("bolt", 0.2)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    eng = make_engine("pinocchio", robot="bolt", ground_z=0.2)
    sd = eng.sim.data
    pin.framesForwardKinematics(eng.sim.model, sd, q)
    for name, i in ids.items():
        assert data.oMf[i].translation[2] == pytest.approx(0.2, abs=1e-12)
        assert np.allclose(data.oMf[i].translation, sd.oMf[eng.sim.feet[name]].translation)


def test_a_profile_with_overrides_builds_the_engines():
    from aslb_coop.wbc.profile import with_overrides

    prof = with_overrides(get_profile("bolt"), torque_limit=2.0)
    mj = make_engine("mujoco", robot=prof)
    pe = make_engine("pinocchio", robot=prof)
    assert mj.model.actuator_ctrlrange.max() == 2.0 and pe.robot.torque_limit.max() == 2.0
    q, v = standing_state(prof, pe)
    assert np.array_equal(q, standing_state("bolt", 0.0)[0])


def test_talos_soles_are_boxes_in_mujoco_and_corners_in_the_simulator():
    """Both engines see the profile's 0.20 x 0.13 m soles, flat on the ground when standing."""
    from aslb_coop.engines.sole import sole_corners_world

    mj = make_engine("mujoco", robot="talos")
    m = mj.model
    prof = get_profile("talos")
    for c in prof.contacts:
        g = m.geom(c.name)
        assert g.type[0] == mujoco.mjtGeom.mjGEOM_BOX
        assert np.allclose(g.size[:2], [c.half_length, c.half_width])
    pe = make_engine("pinocchio", robot="talos")
    assert sorted(pe.sim.feet) == sorted(f"{c.name}/{k}" for c in prof.contacts
                                         for k in range(4))
    er = pe.robot
    data = er.model.createData()
    pin.forwardKinematics(er.model, data, er.q_standing)
    corners = np.vstack([sole_corners_world(er.model, data, so) for so in er.soles])
    assert np.abs(corners[:, 2]).max() < 1e-9            # all eight corners on z = 0
    q, v = standing_state("talos", mj)
    mj.reset(q, v)
    mj.step(np.zeros(mj.model.nu))
    loads = {n: 0 for n in prof.contact_names()}
    for name, _, f in mj.contact_points():
        loads[name] += 1
        assert f[2] > 0.0
    assert loads == {"right": 4, "left": 4}              # box on plane: its four corners
