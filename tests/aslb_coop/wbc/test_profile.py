"""Robot profiles: SRDF contents, torque limits, overrides and the one-line errors."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.core.split import split_model
from aslb_coop.errors import InputError
from aslb_coop.robots.loading import load_robot
from aslb_coop.wbc.profile import (
    ODRI_PEAK_TORQUE,
    actuated_joints,
    check_profile,
    get_profile,
    srdf_path,
    srdf_state,
    torque_limits,
    with_overrides,
)
from aslb_coop.wbc.split_terms import SplitRobot


def test_solo12_contacts_and_standing_state_come_from_its_srdf():
    prof = get_profile("solo12")
    assert [c.frame for c in prof.contacts] == ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]
    model = load_robot("solo12").model
    q = srdf_state(srdf_path(prof), model, "standing")
    d = model.createData()
    pin.framesForwardKinematics(model, d, q)
    feet_z = [d.oMf[model.getFrameId(c.frame)].translation[2] for c in prof.contacts]
    assert np.ptp(feet_z) < 1e-6  # the four feet level in the SRDF's standing posture
    assert not np.allclose(q[7:], pin.neutral(model)[7:])


def test_torque_limits_bolt_placeholder_replaced_talos_from_urdf():
    bolt = get_profile("bolt")
    m = load_robot("bolt").model
    assert np.all(np.asarray(m.effortLimit)[6:] == 1000.0)  # the URDF's placeholder
    assert np.all(torque_limits(bolt, m, actuated_joints(bolt, m)) == ODRI_PEAK_TORQUE)
    talos = get_profile("talos")
    mt = load_robot("talos").model
    joints = actuated_joints(talos, mt)
    lim = torque_limits(talos, mt, joints)
    ref = [mt.effortLimit[mt.joints[mt.getJointId(j)].idx_v] for j in joints]
    assert len(joints) == mt.nv - 6 and np.array_equal(lim, ref) and lim.min() > 0


def test_overrides_and_bad_profiles_raise_one_line():
    bolt = get_profile("bolt")
    model = load_robot("bolt").model
    with pytest.raises(InputError, match="declares no feet"):
        check_profile(replace(bolt, contacts=()), model)
    with pytest.raises(InputError, match="'NOPE' does not exist"):
        check_profile(with_overrides(bolt, contacts="right=NOPE,left=FL_FOOT"), model)
    with pytest.raises(InputError, match="not NAME=FRAME"):
        with_overrides(bolt, contacts="right")
    with pytest.raises(InputError, match="> 0"):
        with_overrides(bolt, torque_limit=-1.0)
    with pytest.raises(InputError, match="no whole-body profile"):
        get_profile("r2d2")
    with pytest.raises(InputError, match="declares no contacts"):
        SplitRobot(split_model(model), [], actuated_joints(bolt, model))
    over = with_overrides(bolt, torque_limit=2.0)
    assert np.all(torque_limits(over, model, actuated_joints(over, model)) == 2.0)
