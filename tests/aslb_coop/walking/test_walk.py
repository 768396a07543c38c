"""Walking loop, walk.npz round trip and the CLI's bad-input handling."""

from __future__ import annotations

import numpy as np
import pytest

from aslb_coop.errors import InputError
from aslb_coop.walking.config import WalkConfig, check_vref
from aslb_coop.walking.results import FORMAT, read_npz, write_npz
from aslb_coop.walking.walk import walk
from coop_common.qp import SOLVED_STATUSES
from tests.conftest import assert_one_line_error


@pytest.fixture(scope="module")
def short_walk():
    return walk(WalkConfig(), steps=2)


def test_walk_two_steps(short_walk, tmp_path):
    res = short_walk
    assert len(res.steps) >= 1
    assert [s.contact_leg for s in res.steps] == [2, 3][: len(res.steps)]
    for s in res.steps:
        assert set(s.qp_status.values()) <= SOLVED_STATUSES
        assert s.dynamics_residual <= 1e-6
    k = len(res.t)
    assert k == int(res.step_Nn.sum())
    np.testing.assert_allclose(np.diff(res.t), res.dt)
    assert res.body_position.shape == (k, 3) and res.q_tree.shape[0] == k
    # footholds on the ground plane (F_I y = 0) and no stance slip beyond the linearisation
    assert np.abs(res.footholds[:, 1]).max() <= 5e-3
    assert max(s.stance_slip for s in res.steps) <= 5e-3
    # friction pyramid and dynamics on every executed sample
    assert max(s.friction_violation for s in res.steps) <= 1e-9
    path = write_npz(res, tmp_path / "walk.npz")
    back = read_npz(path)
    assert str(np.load(path)["format"]) == FORMAT
    np.testing.assert_array_equal(back.step_Nn, res.step_Nn)
    np.testing.assert_allclose(back.contact_force, res.contact_force)
    for key in ("base_pose", "q_active", "v_active", "foot_right", "foot_left", "torques",
                "wrenches", "contact_force_nominal", "footholds", "contact_leg", "step_index"):
        assert key in np.load(path).files


def test_reachable_range_refused():
    cfg = WalkConfig()
    with pytest.raises(InputError, match="reachable"):
        check_vref(cfg, np.array([5.0, 0.0, 0.0]))
    with pytest.raises(InputError, match="vy"):
        check_vref(cfg, np.array([0.1, 0.2, 0.0]))
    check_vref(cfg, np.array([0.15, 0.0, 0.05]))


def test_cli_malformed_vref(aslb_cli, tmp_path):
    res = aslb_cli("walk", "--vref", "0.1,zero", "--out", tmp_path / "o")
    assert_one_line_error(res, 2, "vref")
    assert not (tmp_path / "o").exists()


def test_cli_unreachable_vref(aslb_cli, tmp_path):
    res = aslb_cli("walk", "--vref", "3,0,0", "--out", tmp_path / "o")
    assert_one_line_error(res, 2, "reachable")
    assert not (tmp_path / "o").exists()


def test_cli_bad_mu_and_steps(aslb_cli, tmp_path):
    assert_one_line_error(aslb_cli("walk", "--mu", "-1", "--out", tmp_path / "o"), 2, "mu")
    assert_one_line_error(aslb_cli("walk", "--steps", "0", "--out", tmp_path / "o"), 2, "steps")


def test_infeasible_contact_qp_stops_with_binding_family():
    cfg = WalkConfig(box_center_right=(0.25, -0.315, 0.115))  # initial stance foot outside
    res = walk(cfg, steps=2)
    assert res.status == "stopped"
    assert "contact-phase QP" in res.message and "binding" in res.message
    assert "PROXQP" in res.message
    assert len(res.steps) == 0 and len(res.t) == 0  # nothing invented, no zeros


def test_cli_failing_walk_saves_and_exits_1(aslb_cli, tmp_path):
    out = tmp_path / "o"
    res = aslb_cli("walk", "--steps", "4", "--mu", "0.05", "--out", out, "--no-plots")
    assert_one_line_error(res, 1, "saved")
    back = read_npz(out / "walk.npz")
    assert back.status == "stopped" and len(back.steps) >= 1


def test_cli_walk_simulate_adds_rollout_keys(aslb_cli, tmp_path):
    """``walk --simulate``: the roll-out joins the JSON and the sim_* arrays join walk.npz."""
    import json

    import numpy as np

    res = aslb_cli("walk", "--steps", "2", "--out", tmp_path, "--no-plots", "--json",
                   "--simulate", "--control", "ff+pd")
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    for key in ("simulated_mean_body_velocity", "velocity_error_rms", "max_foot_slip_m",
                "fell", "min_normal_force_n"):
        assert key in summary
    with np.load(tmp_path / "walk.npz") as z:
        assert z["sim_q"].shape[1] == z["q_tree"].shape[1]
        assert np.all(np.isfinite(z["sim_q"]))


def test_cli_walk_bad_sim_dt_refused_before_planning(aslb_cli, tmp_path):
    from tests.conftest import assert_one_line_error

    out = tmp_path / "w"
    res = aslb_cli("walk", "--steps", "2", "--out", out, "--simulate", "--sim-dt", "0.5")
    assert_one_line_error(res, 2, "--sim-dt")
    assert not out.exists()


def test_low_friction_walk_keeps_the_pyramid(aslb_cli, tmp_path):
    """mu = 0.2: every solved force QP stays inside the friction pyramid (1e-9)."""
    import json

    res = aslb_cli("walk", "--mu", "0.2", "--steps", "3", "--out", tmp_path, "--no-plots",
                   "--json")
    summary = json.loads(res.stdout)
    assert len(summary["steps"]) >= 1
    assert summary["max_friction_violation"] <= 1e-9
