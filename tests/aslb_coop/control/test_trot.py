"""solo12 trots on the bipeds' walking controller (its diagonal pairs the virtual feet,
:mod:`aslb_coop.control.stance_sets`): the pairs and the virtual feet against the robot's
kinematics, the crossing measure against a closed form, and short MuJoCo trots that check what
the 20 s runs of docs/wbc.md ("Trot") measure at length (commanded velocity and yaw rate, the
ODRI torque limit, zero QP failures, feet that never cross)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.control import ClosedLoopConfig, walk_closed_loop
from aslb_coop.control.split_walk_robot import SplitWalkRobot, trot_gait
from aslb_coop.control.stance_sets import BIPED, StanceSets, order_margin
from aslb_coop.control.trot import max_slip, trot_metrics
from aslb_coop.control.virtual_feet import VirtualFeetEngine, virtual_state
from aslb_coop.engines import make_engine
from aslb_coop.engines.base import EngineState
from aslb_coop.engines.standing import standing_state
from aslb_coop.errors import InputError
from aslb_coop.wbc.profile import ODRI_PEAK_TORQUE
from aslb_coop.wbc.qp import WbcSettings

#: the 20-step runs' velocity tolerance: 10 % of the command + 5 mm/s (the targets' at 20 s)
REL, ABS = 0.1, 0.005


@pytest.fixture(scope="module")
def solo():
    return SplitWalkRobot("solo12", gait="trot")


def _trot(robot, vx=0.0, vy=0.0, w=0.0, steps=20, qp=None):
    gait = trot_gait(robot, u_ref=(vx, 0.0, -vy), yaw_rate=w)
    engine = VirtualFeetEngine(make_engine("mujoco", robot="solo12"), robot.stance_sets)
    return walk_closed_loop(ClosedLoopConfig(steps=steps, gait=gait, qp=qp), engine, robot)


def _check(res, robot, vx, vy, w, steps):
    m = res.metrics()
    assert not res.fell and res.steps_completed == steps
    v = np.asarray(m["simulated_mean_velocity_heading"])
    assert abs(v[0] - vx) <= REL * abs(vx) + ABS, v
    assert abs(v[1] - vy) <= REL * abs(vy) + ABS, v
    assert abs(m["simulated_mean_yaw_rate"] - w) <= REL * abs(w) + ABS
    assert m["qp_failures"] == 0
    assert m["max_torque_nm"] <= ODRI_PEAK_TORQUE + 1e-6
    assert m["torque_limit_nm"] == [ODRI_PEAK_TORQUE] * 12
    feet = trot_metrics(res, robot)
    assert not feet["feet_crossed"] and feet["min_feet_order_margin_m"] > 0.1
    return m, feet


def test_the_pairs_are_the_diagonals_and_their_offsets_the_half_diagonals(solo):
    """FL + HR step together ('left'), FR + HL ('right'); each offset is half its pair's
    diagonal in the base frame (Pinocchio's kinematics of the standing posture)."""
    sets = solo.stance_sets
    assert sets.members == {"left": ("lf_foot", "rh_foot"), "right": ("rf_foot", "lh_foot")}
    q, _ = standing_state("solo12", 0.0)
    m, d = solo.model, solo.data
    pin.framesForwardKinematics(m, d, q)
    p = {c: d.oMi[1].actInv(d.oMf[f].translation) for c, f in solo.foot_frame.items()}
    for a, b in sets.members.values():
        half = 0.5 * (p[a] - p[b])[:2]
        assert np.allclose(sets.offset(a), half, atol=1e-12)
        assert np.allclose(sets.offset(b), -half, atol=1e-12)
    assert sets.offset("lf_foot")[0] > 0.1 and sets.offset("lf_foot")[1] > 0.1
    assert not sets.trivial and BIPED.trivial


def test_a_virtual_foot_is_its_pair_midpoint_and_moves_with_it(solo, rng):
    """The virtual foot's position is its contacts' midpoint, and its velocity the finite
    difference of that midpoint along the motion."""
    q0, _ = standing_state("solo12", 0.0)
    v = rng.normal(0.0, 0.5, solo.model.nv)
    h = 1e-6
    me = solo.measure(q0, v)
    mid = {}
    for s, q in (("-", pin.integrate(solo.model, q0, -h * v)),
                 ("+", pin.integrate(solo.model, q0, h * v))):
        pin.framesForwardKinematics(solo.model, solo.data, q)
        mid[s] = {leg: np.mean([solo.data.oMf[solo.foot_frame[c]].translation
                                for c in mem], axis=0)
                  for leg, mem in solo.stance_sets.members.items()}
    for leg, mem in solo.stance_sets.members.items():
        foot = me.foot(leg)
        assert np.allclose(foot.p, np.mean([me.terms.contact(c).p for c in mem], axis=0))
        assert np.allclose(foot.vel, (mid["+"][leg] - mid["-"][leg]) / (2 * h), atol=1e-6)
    # a real contact answers as itself
    assert me.foot("lf_foot") is me.terms.contact("lf_foot")


def test_the_engine_reports_a_virtual_foot_as_any_contact_and_the_summed_force():
    sets = StanceSets({"left": ("a", "b"), "right": ("c", "d")})
    st = EngineState(0.0, np.zeros(7), np.zeros(6),
                     {"a": True, "b": False, "c": False, "d": False},
                     {"a": np.array([1.0, 0.0, 5.0]), "b": np.array([0.0, 2.0, 3.0]),
                      "c": np.zeros(3), "d": np.zeros(3)})
    out = virtual_state(st, sets)
    assert out.contact["left"] and not out.contact["right"] and out.contact["a"]
    assert np.array_equal(out.foot_force["left"], [1.0, 2.0, 8.0])
    assert np.array_equal(out.foot_force["right"], np.zeros(3))


def test_the_order_margin_is_the_smallest_signed_gap():
    """Four feet on a 0.4 x 0.3 m rectangle: margin 0.3 m (the lateral gaps); the front
    feet swapped: -0.3 m; turned by 90 deg with the robot: unchanged."""
    sets = StanceSets({"left": ("fl", "hr"), "right": ("fr", "hl")},
                      {"fl": (0.2, 0.15), "hr": (-0.2, -0.15), "fr": (0.2, -0.15),
                       "hl": (-0.2, 0.15)})
    feet = {c: np.r_[sets.offset(c), 0.0] for c in sets.offsets}
    assert order_margin(feet, sets, 0.0) == pytest.approx(0.3)
    crossed = dict(feet, fl=feet["fr"], fr=feet["fl"])
    assert order_margin(crossed, sets, 0.0) == pytest.approx(-0.3)
    Rz = pin.exp3(np.array([0.0, 0.0, np.pi / 2]))
    turned = {c: Rz @ p for c, p in feet.items()}
    assert order_margin(turned, sets, np.pi / 2) == pytest.approx(0.3)


def test_slip_counts_only_the_time_on_the_ground():
    track = np.array([[0, 0, 0], [0.001, 0, 0], [0.05, 0, 0.02], [0.1, 0, 0.0],
                      [0.103, 0.004, 0.0]])
    assert max_slip(track) == pytest.approx(0.005)


def test_a_trot_needs_four_feet():
    with pytest.raises(InputError, match="four feet"):
        SplitWalkRobot("bolt", gait="trot")
    with pytest.raises(InputError, match="unknown gait"):
        SplitWalkRobot("solo12", gait="gallop")


@pytest.mark.parametrize("cmd", [(0.2, 0.0, 0.0), (0.3, 0.1, 0.3)])
def test_solo12_trots_at_the_command_in_mujoco(solo, cmd):
    """20 steps (4.6 s): the mean velocity and yaw rate within 10 % + 5 mm/s, zero QP
    failures, |tau| within the ODRI peak, the feet never cross."""
    _check(_trot(solo, *cmd, steps=20), solo, *cmd, 20)


@pytest.mark.slow
@pytest.mark.parametrize("cmd", [(0.0, 0.0, 0.0), (0.4, 0.0, 0.0), (0.0, 0.2, 0.0),
                                 (0.0, -0.2, 0.0), (0.0, 0.0, 0.5), (0.0, 0.0, -0.5),
                                 (0.4, 0.2, 0.5), (0.4, -0.2, -0.5)])
def test_solo12_trots_for_20_s(solo, cmd):
    """The docs' table: 99 steps (20.4 s) at the corners of the command range."""
    res = _trot(solo, *cmd, steps=99)
    _check(res, solo, *cmd, 99)
    assert res.metrics()["duration_s"] >= 20.0


@pytest.mark.slow
def test_the_trot_is_robust_to_the_qp_tolerance(solo):
    """ProxSuite eps_abs 1e-8 (default) and 1e-10: the same steps, speeds within 2 mm/s."""
    a = _trot(solo, 0.3, 0.0, 0.0, steps=20).metrics()
    b = _trot(solo, 0.3, 0.0, 0.0, steps=20, qp=WbcSettings(mu=0.7, eps=1e-10,
                                                           tau_max=ODRI_PEAK_TORQUE)).metrics()
    assert a["steps_completed"] == b["steps_completed"] and b["qp_failures"] == 0
    va, vb = (np.asarray(x["simulated_mean_velocity_heading"]) for x in (a, b))
    assert np.abs(va - vb).max() <= 0.002


def test_without_the_trunk_velocity_task_the_trot_wanders(solo):
    """Why the trot has a horizontal trunk task (``w_velocity``): a diagonal pair pushes the
    trunk along its line, which the H-LIP steps alone leave to the QP's regularisation. At a
    zero command over 12 steps the CoM wanders by more than 5 cm without it, by less than
    5 mm with it."""
    from dataclasses import replace

    def excursion(gait):
        engine = VirtualFeetEngine(make_engine("mujoco", robot="solo12"), solo.stance_sets)
        res = walk_closed_loop(ClosedLoopConfig(steps=12, gait=gait), engine, solo)
        com = np.asarray(res.arrays["com"])[:, :2]
        return float(np.linalg.norm(com - com[0], axis=1).max())

    gait = trot_gait(solo, u_ref=(0.0, 0.0, 0.0))
    assert excursion(gait) < 0.005
    assert excursion(replace(gait, gains=replace(gait.gains, w_velocity=0.0))) > 0.05


def test_the_cli_offers_the_gaits_the_robot_hook_knows():
    from aslb_coop.cli.walk_args import GAITS as CLI_GAITS
    from aslb_coop.control.split_walk_robot import GAITS

    assert CLI_GAITS == GAITS
