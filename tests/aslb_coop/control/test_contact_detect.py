"""Contact detection: the quasi-static foot force against Pinocchio's lumped model, and the
detector's gating by the gait phase."""

import numpy as np
import pinocchio as pin

from aslb_coop.control.contact_detect import ContactDetector, DetectorParams, foot_forces
from aslb_coop.control.split_walk_robot import SplitWalkRobot
from aslb_coop.engines.standing import standing_state


def test_foot_force_from_the_torques_matches_the_lumped_model():
    rb = SplitWalkRobot("bolt")
    q, _ = standing_state(rb.profile, 0.0)
    q = np.array(q, float)
    q[7:] += np.random.default_rng(0).normal(0.0, 0.1, q.size - 7)   # a generic posture
    v = np.zeros(rb.model.nv)
    m, d = rb.model, rb.data
    g = pin.computeGeneralizedGravity(m, d, q)
    pin.computeJointJacobians(m, d, q)
    pin.updateFramePlacements(m, d)
    f = {"right": np.array([1.0, -2.0, 9.0]), "left": np.array([-0.5, 1.5, 4.0])}
    tau_lumped = g.copy()
    for leg, fid in rb.foot_frame.items():
        J = pin.getFrameJacobian(m, d, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
        tau_lumped -= J.T @ f[leg]              # M a + g = tau + J^T f at rest, a = 0
    tau = tau_lumped[6:]                        # Bolt: every joint actuated, model order
    est = foot_forces(rb.robot.measure(q, v), rb.layout, tau)
    for leg in f:
        np.testing.assert_allclose(est[leg], f[leg], atol=1e-9)


def test_detector_gates_by_phase_with_hysteresis():
    det = ContactDetector(10.0, ("right", "left"), DetectorParams(on=0.4, off=0.05,
                                                                  min_swing=0.7))
    ss = {"right": True, "left": False}
    # the stance foot stays while loaded above 5 % of the weight, the swing one is ignored
    assert det(ss, 0.2, {"right": 8.0, "left": 9.0}) == {"right": True, "left": False}
    assert det(ss, 0.3, {"right": 0.6, "left": 0.0})["right"]
    assert not det(ss, 0.3, {"right": 0.4, "left": 0.0})["right"]
    assert not det(ss, 0.3, {"right": 3.0, "left": 0.0})["right"]     # back needs 40 %
    assert det(ss, 0.3, {"right": 4.5, "left": 0.0})["right"]
    # the swing foot: loaded late in the swing, or landed (low and no longer descending)
    assert not det(ss, 0.69, {"right": 8.0, "left": 6.0})["left"]
    assert det(ss, 0.75, {"right": 8.0, "left": 6.0})["left"]
    det2 = ContactDetector(10.0, ("right", "left"))
    det2.state["left"] = False
    low = {"right": 0.0, "left": 0.002}
    assert not det2(ss, 0.95, {"right": 8.0, "left": 0.0}, None, low, {"left": -0.1})["left"]
    assert det2(ss, 0.95, {"right": 8.0, "left": 0.0}, None, low, {"left": -0.01})["left"]
    assert det2(ss, 0.5, {"right": 8.0, "left": 0.0}, {"left": True})["left"] is False


def test_a_swing_foot_stopped_on_a_bump_is_landed_one_still_descending_is_not():
    """Late in the swing, 1.5 cm above the stance foot, no load yet (a soft landing on a bump):
    stopped, it is in contact; descending at the swing's 0.15 m/s landing speed, it is not;
    stopped 4 cm up (above ``gap``), it is not; with a 4 mm gap (flat ground) the bump is
    never ground."""
    ss = {"right": True, "left": False}
    forces = {"right": 8.0, "left": 0.0}

    def landed(params, h, vz):
        det = ContactDetector(10.0, ("right", "left"), params)
        det.state["left"] = False
        return det(ss, 0.95, forces, None, {"right": 0.0, "left": h}, {"left": vz})["left"]

    assert landed(DetectorParams(), 0.015, -0.005)
    assert not landed(DetectorParams(), 0.015, -0.15)
    assert not landed(DetectorParams(), 0.04, 0.0)
    assert not landed(DetectorParams(gap=0.004), 0.015, -0.005)
