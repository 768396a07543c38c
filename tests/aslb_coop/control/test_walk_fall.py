"""The walking loop's fall check: every non-foot link against the ground (and a terrain)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.control.closed_loop_walk import ClosedLoopConfig, fall_reason, walk_closed_loop
from aslb_coop.control.link_clearance import engine_link_clearance
from aslb_coop.control.push import Push
from aslb_coop.control.split_walk_robot import SplitWalkRobot, biped_gait
from aslb_coop.engines.engine_robot import engine_robot
from aslb_coop.engines.factory import make_engine
from aslb_coop.engines.terrain import EDGE, parse_terrain


def test_the_aslb_without_collision_geometry_is_checked_on_its_link_frames():
    er = engine_robot("aslb")
    links = engine_link_clearance(er)
    m = er.model
    sim = er.sim_model(0.0)
    feet = {int(sim.model.frames[f].parentJoint) for f in sim.feet.values()}
    assert links.count == m.njoints - 1 - len(feet)          # every other joint's link
    q = pin.neutral(m)
    q[2] = 0.3
    d = m.createData()
    pin.forwardKinematics(m, d, q)
    ends = [d.oMi[j].translation[2] for j in range(1, m.njoints) if j not in feet]
    ends += [d.oMi[c].translation[2] for c in range(1, m.njoints)
             if int(m.parents[c]) not in feet and int(m.parents[c]) > 0]
    assert links.lowest(q)[0] == pytest.approx(min(ends), abs=1e-12)


def test_clearance_is_measured_against_the_terrain():
    er = engine_robot("bolt")
    links = engine_link_clearance(er)
    q = np.array(er.q_standing, dtype=float)
    z, name = links.lowest(q)
    assert links.clearance(q, 0.01) == (pytest.approx(z - 0.01), name)
    step = parse_terrain("step:-0.02@0.3")
    q[0] += 0.3 + EDGE + 0.5                                 # all of the robot past the edge
    assert links.clearance(q, 0.0, step)[0] == pytest.approx(z + 0.02, abs=1e-12)
    q[0] -= 2.0                                              # all of it before the edge
    assert links.clearance(q, 0.0, step)[0] == pytest.approx(z, abs=1e-12)


def test_a_lowered_body_is_a_link_fall_before_the_base_height_check():
    eng = make_engine("mujoco", robot="bolt")
    links = engine_link_clearance(eng.robot)
    q = np.array(eng.robot.q_standing, dtype=float)
    cfg = ClosedLoopConfig()
    assert fall_reason(cfg, eng, links, q, q[2], 0.0) == ""
    z, _ = links.lowest(q)
    q[2] -= z + 0.001                                        # its lowest link 1 mm deep
    assert fall_reason(cfg, eng, links, q, 10.0, 0.0).startswith("link ")


@pytest.mark.parametrize("robot", ["bolt", "aslb"])
def test_a_walk_forced_down_falls_on_a_link(robot):
    """A downward force of 3 weights on the base from 1 s: with the base height and tilt
    checks off, the walk still ends in a fall, reported on a non-foot link."""
    kw = {} if robot == "aslb" else {"robot": robot}
    eng = make_engine("mujoco", **kw)
    rb = None if robot == "aslb" else SplitWalkRobot(robot)
    mass = pin.computeTotalMass(eng.robot.model)
    push = Push((0.0, 0.0, -3.0 * 9.81 * mass), 1.0, 1.0)
    gait = {} if rb is None else {"gait": biped_gait(rb)}
    cfg = ClosedLoopConfig(steps=4, pushes=(push,), fall_height_ratio=0.0, fall_tilt_deg=180.0,
                           **gait)
    res = walk_closed_loop(cfg, eng, rb)
    assert res.fell and res.fall_reason.startswith("link "), res.fall_reason
    assert 1.0 <= res.fall_time < 2.0
