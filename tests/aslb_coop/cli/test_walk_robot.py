"""``aslb-coop walk --robot NAME``: the closed-loop walk of a profiled biped (Bolt), its flags,
JSON, walk.npz, plots and page, and its bad inputs (exit 2, one line, nothing written)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tests.conftest import assert_one_line_error

#: every metric of ClosedLoopResult, the new ones included
RESULT_KEYS = ("engine", "u_ref", "steps_completed", "fell", "fall_reason", "fall_time",
               "simulated_mean_velocity_world", "heading_drift_deg", "lateral_drift_m",
               "max_foot_slip_m", "min_foot_separation_m", "max_torque_nm", "qp_failures",
               "planner_slack_max", "control_qp_ms", "duration_s", "velocity_error_m_s",
               "robot", "yaw_rate_ref", "simulated_mean_velocity_heading",
               "simulated_mean_yaw_rate", "torque_limit_nm")


def _finite(x) -> bool:
    if isinstance(x, dict):
        return all(_finite(v) for v in x.values())
    if isinstance(x, list):
        return all(_finite(v) for v in x)
    if x is None or isinstance(x, bool | str):
        return True
    return isinstance(x, int | float) and math.isfinite(x)


@pytest.mark.parametrize("engine", ["mujoco", "pinocchio"])
def test_bolt_walk_json_npz_plots_and_page(aslb_cli, tmp_path, engine):
    out, page = tmp_path / "w", tmp_path / "w.html"
    res = aslb_cli("walk", "--robot", "bolt", "--simulate", "--engine", engine, "--steps", 4,
                   "--vref", "0.1,0", "--yaw-rate", "0.2", "--json", "--out", out,
                   "--html", page)
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    for k in RESULT_KEYS:
        assert k in s and _finite(s[k]), k
    assert s["robot"] == "bolt" and s["engine"] == engine and s["control"] == "wbc"
    assert s["steps_completed"] == 4 and s["fell"] is False and s["qp_failures"] == 0
    assert s["u_ref"] == [0.1, 0.0, 0.0] and s["yaw_rate_ref"] == 0.2
    assert s["command"] == {"forward": 0.1, "left": 0.0, "yaw_rate": 0.2}
    assert s["torque_limit_nm"] == [2.7] * 6 and s["max_torque_nm"] <= 2.7 + 1e-9
    assert len(s["simulated_mean_velocity_heading"]) == 2
    with np.load(out / "walk.npz") as z:
        assert str(z["format"]) == "robot-walk/1" and str(z["robot"]) == "bolt"
        K = z["sim_t"].shape[0]
        assert z["sim_q_tree"].shape == (K, 13) and z["sim_tau"].shape == (K, 6)
        assert z["sim_force"].shape == (K, 2, 3) and str(z["sim_engine"]) == engine
        assert np.abs(z["sim_tau"]).max() == pytest.approx(s["max_torque_nm"])
        assert list(z["robot_contacts"]) == ["right=FR_FOOT", "left=FL_FOOT"]
    assert (out / "walk_path.png").is_file() and (out / "walk_tracking.png").is_file()
    html = page.read_text()
    assert "bolt walk (closed loop)" in html and f"wbc, {engine}" in html


def test_bolt_human_line_and_negative_vectors(aslb_cli, tmp_path):
    res = aslb_cli("walk", "--robot", "bolt", "--simulate", "--steps", 3, "--vref", "-0.1,0",
                   "--push", "-1,0,0@1.0+0.05", "--torque-limit", "2.5", "--no-plots",
                   "--out", tmp_path / "w")
    assert res.returncode == 0, res.stderr
    line = res.stdout.strip()
    assert len(line.splitlines()) == 1
    for part in ("bolt (wbc, pinocchio): 3/3 steps", "mean v heading = (", "for (-0.1, 0)",
                 "yaw rate", "rad/s for 0", "of 2.5 N m", "slip"):
        assert part in line, (part, line)
    with np.load(tmp_path / "w" / "walk.npz") as z:
        assert np.allclose(z["sim_u_ref"], [-0.1, 0.0, 0.0])
        assert np.allclose(z["sim_torque_limit"], 2.5) and np.abs(z["sim_tau"]).max() <= 2.5


def test_bolt_fall_writes_its_outputs_and_exits_1(aslb_cli, tmp_path):
    out, page = tmp_path / "w", tmp_path / "w.html"
    res = aslb_cli("walk", "--robot", "bolt", "--simulate", "--steps", 6, "--push",
                   "0,20,0@1.0+0.2", "--json", "--no-plots", "--out", out, "--html", page)
    assert res.returncode == 1, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "bolt fell at t =" in lines[0] and "outputs saved" in lines[0]
    s = json.loads(res.stdout)
    assert s["fell"] is True and s["steps_completed"] < 6 and s["fall_time"] >= 1.0
    with np.load(out / "walk.npz") as z:
        assert bool(z["sim_fell"]) and z["sim_t"][-1] == pytest.approx(s["fall_time"])
    assert "the robot fell at t =" in page.read_text()


@pytest.mark.parametrize("args,contains", [
    (["--robot", "bolt"], "needs --simulate --control wbc"),
    (["--robot", "bolt", "--simulate", "--control", "ff+pd"], "no paper plan"),
    (["--robot", "solo12", "--simulate"], "walk needs a biped with feet 'right' and 'left'"),
    (["--robot", "nosuch", "--simulate"], "'nosuch' is not a known robot"),
    (["--robot", "talos", "--simulate"], "point feet only"),
    (["--robot", "bolt", "--simulate", "--contacts", "right=NOPE,left=FL_FOOT"],
     "contact frame 'NOPE' does not exist in the model"),
    (["--robot", "bolt", "--simulate", "--contacts", "right"], "not NAME=FRAME"),
    (["--robot", "bolt", "--simulate", "--contacts", "front=FR_FOOT,left=FL_FOOT"],
     "needs a biped"),
    (["--robot", "bolt", "--simulate", "--torque-limit", "0"], "torque limit must be > 0"),
    (["--robot", "bolt", "--simulate", "--vref", "0.5,0"], "|VX| <= 0.4 m/s"),
    (["--robot", "bolt", "--simulate", "--vref", "0,-0.3"], "|VY| <= 0.2 m/s"),
    (["--robot", "bolt", "--simulate", "--yaw-rate", "-0.7"], "|W| <= 0.6 rad/s"),
    (["--robot", "bolt", "--simulate", "--yaw-rate", "nan"], "--yaw-rate"),
    (["--robot", "bolt", "--simulate", "--vref", "0.1,0.1,0"], "vertical component"),
    (["--robot", "bolt", "--simulate", "--vref", "1,2,3,4"], "two or three"),
    (["--robot", "bolt", "--simulate", "--paper"], "--paper"),
    (["--robot", "bolt", "--simulate", "--kp", "3"], "only for the open-loop"),
    (["--robot", "bolt", "--simulate", "--sim-dt", "0.01"], "--sim-dt"),
    (["--robot", "bolt", "--simulate", "--engine", "bullet"], "unknown engine"),
    (["--robot", "bolt", "--simulate", "--push", "1,2@3"], "--push '1,2@3'"),
    (["--robot", "bolt", "--simulate", "--steps", "0"], "--steps"),
    (["--contacts", "right=FR_FOOT,left=FL_FOOT"], "only for a profiled robot other"),
    (["--torque-limit", "3"], "only for a profiled robot other"),
    (["--yaw-rate", "0.2"], "closed loop only"),
    (["--simulate", "--yaw-rate", "0.8"], "|W| <= 0.6 rad/s"),
])
def test_bad_robot_walk_input_writes_nothing(aslb_cli, tmp_path, args, contains):
    out, page = tmp_path / "w", tmp_path / "w.html"
    res = aslb_cli("walk", "--out", out, "--html", page, *args)
    assert_one_line_error(res, 2, contains)
    assert not out.exists() and not page.exists()


def test_a_profile_without_feet_is_one_line(tmp_path, monkeypatch, capsys):
    from aslb_coop.__main__ import main
    from aslb_coop.wbc import profile

    monkeypatch.setitem(profile.PROFILES, "nofeet", profile.RobotProfile("nofeet", "bolt"))
    out = tmp_path / "w"
    rc = main(["walk", "--robot", "nofeet", "--simulate", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "declares no feet" in err[0]
    assert not out.exists()


def test_a_contacts_override_reaches_the_engines_check(tmp_path, capsys):
    """The profile's own feet given explicitly walk as without the flag."""
    from aslb_coop.__main__ import main

    rc = main(["walk", "--robot", "bolt", "--simulate", "--steps", "1", "--no-plots", "--json",
               "--contacts", "right=FR_FOOT,left=FL_FOOT", "--out", str(tmp_path / "w")])
    s = json.loads(capsys.readouterr().out)
    assert rc == 0 and s["steps_completed"] == 1 and s["robot"] == "bolt"


def test_aslb_heading_frame_vref_and_yaw_rate_cli(aslb_cli, tmp_path):
    """The ASLB takes VX,VY and --yaw-rate too (closed loop); its plan stays in walk.npz."""
    out = tmp_path / "w"
    res = aslb_cli("walk", "--simulate", "--steps", 3, "--vref", "0.1,0", "--yaw-rate", "0.3",
                   "--json", "--no-plots", "--out", out)
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    assert s["robot"] == "aslb" and s["u_ref"] == [0.1, 0.0, 0.0] and s["yaw_rate_ref"] == 0.3
    assert s["torque_limit_nm"] == [12.0] * 6 and _finite(s["simulated_mean_yaw_rate"])
    with np.load(out / "walk.npz") as z:
        assert str(z["format"]) == "aslb-walk/1" and "sim_q_tree" in z.files
