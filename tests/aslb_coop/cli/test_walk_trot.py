"""``aslb-coop walk --robot solo12 --gait trot``: its JSON, walk.npz and plots, and its bad
inputs (exit 2, one line, nothing written)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.conftest import assert_one_line_error


def test_solo12_trot_json_npz_and_plots(aslb_cli, tmp_path):
    out = tmp_path / "t"
    res = aslb_cli("walk", "--robot", "solo12", "--gait", "trot", "--simulate", "--engine",
                   "mujoco", "--steps", 8, "--vref", "0.2,0.05", "--yaw-rate", "0.2",
                   "--json", "--out", out)
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    assert s["gait"] == "trot" and s["robot"] == "solo12" and s["steps_completed"] == 8
    assert s["qp_failures"] == 0 and not s["fell"] and not s["feet_crossed"]
    assert s["max_torque_nm"] <= 2.7 + 1e-6 and s["min_feet_order_margin_m"] > 0.1
    assert s["vref_heading"] == [0.2, 0.05] and s["command"]["yaw_rate"] == 0.2
    with np.load(out / "walk.npz") as z:
        assert z["sim_feet"].shape[1:] == (2, 3)     # the virtual feet
        assert int(z["sim_touchdowns"].size) == 8
        assert len(z["robot_contacts"]) == 4
    assert (out / "walk_path.png").is_file() and (out / "walk_tracking.png").is_file()


@pytest.mark.parametrize("args, needle", [
    (("--robot", "solo12", "--gait", "gallop", "--simulate"), "invalid choice"),
    (("--robot", "bolt", "--gait", "trot", "--simulate"), "four feet"),
    (("--gait", "trot", "--simulate"), "biped"),
    (("--robot", "solo12", "--gait", "trot"), "--simulate"),
    (("--robot", "solo12", "--gait", "trot", "--simulate", "--vref", "0.5,0"), "|VX| <= 0.4"),
    (("--robot", "solo12", "--gait", "trot", "--simulate", "--yaw-rate", "0.8"), "|W| <= 0.5"),
    (("--robot", "solo12", "--gait", "trot", "--simulate", "--sensors", "default"),
     "--sensors"),
    (("--robot", "solo12", "--simulate"), "biped"),
    (("--robot", "solo12", "--gait", "trot", "--simulate", "--trunk-path"), "--trunk-path"),
])
def test_bad_trot_input_is_one_line_and_writes_nothing(aslb_cli, tmp_path, args, needle):
    out = tmp_path / "never"
    res = aslb_cli("walk", *args, "--steps", 2, "--out", out)
    assert_one_line_error(res, 2, needle)
    assert not out.exists() and res.stdout == ""
