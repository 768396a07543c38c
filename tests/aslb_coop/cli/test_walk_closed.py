"""``aslb-coop walk --simulate`` with the closed-loop controller: flags, exit codes, JSON, npz.

The walk's numbers are checked against the simulator's own logged state (CoM recomputed from
``sim_q_tree`` with Pinocchio), not against the controller's bookkeeping.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tests.conftest import assert_one_line_error

NEW_KEYS = ("engine", "steps_completed", "fell", "fall_reason", "simulated_mean_velocity_world",
            "heading_drift_deg", "lateral_drift_m", "max_foot_slip_m", "min_foot_separation_m",
            "max_torque_nm", "qp_failures", "planner_slack_max", "control_qp_ms")
OLD_KEYS = ("status", "mean_body_velocity", "max_dynamics_residual", "duration_s",
            "simulated_mean_body_velocity", "velocity_error_rms", "min_normal_force_n",
            "loop_closure_residual_max", "forward_speed_ratio", "simulation")


def _finite(x) -> bool:
    if isinstance(x, dict):
        return all(_finite(v) for k, v in x.items() if k != "fall_time")  # None: no fall
    if isinstance(x, list):
        return all(_finite(v) for v in x)
    if isinstance(x, bool | str):
        return True
    return isinstance(x, int | float) and math.isfinite(x)


def _sim_velocity_from_state(z) -> np.ndarray:
    """Mean CoM velocity in F_I (x fwd, y up, z right) over steps 3..end (between the
    touchdowns that end step 2 and the last step), from the logged tree configurations alone
    (Pinocchio's CoM of urdf/aslb.urdf)."""
    import pinocchio as pin

    from aslb_coop.robots.aslb.closed_loop import tree_model

    model = tree_model()
    data = model.createData()
    td = z["sim_touchdowns"]
    i, j = td[1], td[-1]
    c = z["sim_contact"]
    # a touchdown in the engine's own contacts: double support is entered when the landing
    # foot is predicted to touch within 1.5 control periods, so contact follows a few samples on
    i = next(k for k in range(i, i + 6) if c[k].all())
    assert not c[td[1] - 1].all()
    com = [pin.centerOfMass(model, data, z["sim_q_tree"][k]) for k in (i, j)]
    d = (com[1] - com[0]) / (z["sim_t"][j] - z["sim_t"][i])
    return np.array([d[0], d[2], -d[1]])


@pytest.mark.parametrize("engine", ["pinocchio", "mujoco"])
def test_closed_loop_walk_cli(aslb_cli, tmp_path, engine):
    out, page = tmp_path / "w", tmp_path / "w.html"
    res = aslb_cli("walk", "--steps", "4", "--simulate", "--engine", engine, "--json",
                   "--no-plots", "--out", out, "--html", page)
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    for k in NEW_KEYS + OLD_KEYS:
        assert k in s, k
        assert _finite(s[k]), (k, s[k])
    assert s["engine"] == engine and s["control"] == "wbc"
    assert s["steps_completed"] == 4 and s["fell"] is False and s["fall_reason"] == ""
    assert s["qp_failures"] == 0 and s["max_torque_nm"] <= 12.0 + 1e-9
    assert s["min_foot_separation_m"] >= 0.04
    assert set(s["control_qp_ms"]) == {"median", "p99", "max", "count"}
    with np.load(out / "walk.npz") as z:
        assert str(z["sim_engine"]) == engine and str(z["sim_control"]) == "wbc"
        K = z["sim_t"].shape[0]
        assert s["control_qp_ms"]["count"] == K
        assert z["sim_q_tree"].shape == (K, 17) and z["sim_tau"].shape == (K, 6)
        assert np.abs(z["sim_tau"]).max() == pytest.approx(s["max_torque_nm"])
        v = _sim_velocity_from_state(z)
        np.testing.assert_allclose(s["simulated_mean_velocity_world"], v, atol=2e-3)
        assert np.linalg.norm(v - np.array([0.1, 0.0, 0.0])) < 0.03  # walks at u_ref
        assert z["t"].shape[0] > 0 and "q_tree" in z.files          # the plan is kept
    html = page.read_text()
    assert f"solid robot: the simulation (wbc, {engine})" in html


def test_a_fall_writes_its_outputs_and_exits_1(aslb_cli, tmp_path):
    out = tmp_path / "w"
    res = aslb_cli("walk", "--steps", "4", "--simulate", "--push", "0,200,0@1.0+0.2", "--json",
                   "--no-plots", "--out", out)
    assert res.returncode == 1, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "fell at t =" in lines[0] and "tilt" in lines[0]
    s = json.loads(res.stdout)
    assert s["fell"] is True and s["fall_reason"] and s["steps_completed"] < 4
    assert 1.0 <= s["fall_time"] < 3.0
    with np.load(out / "walk.npz") as z:
        assert bool(z["sim_fell"]) and z["sim_t"][-1] == pytest.approx(s["fall_time"])
        # the push really acts on the simulated body: it moves towards +y (world)
        k0, k1 = np.searchsorted(z["sim_t"], [1.0, s["fall_time"]])
        assert z["sim_com"][min(k1, len(z["sim_t"]) - 1), 1] > z["sim_com"][k0, 1] + 0.01


@pytest.mark.parametrize("args,contains", [
    (["--simulate", "--push", "1,2@3"], "--push '1,2@3'"),
    (["--simulate", "--push", "0,1,0@-1+0.1"], "start must be >= 0"),
    (["--simulate", "--engine", "bullet"], "unknown engine 'bullet'"),
    (["--simulate", "--noise", "-0.1"], "--noise"),
    (["--simulate", "--noise", "nan"], "--noise"),
    (["--simulate", "--kp", "3"], "only for the open-loop"),
    (["--simulate", "--control", "ff+pd", "--push", "0,1,0@1+1"], "only for --control wbc"),
    (["--simulate", "--control", "ff", "--engine", "mujoco"], "only for --control wbc"),
    (["--engine", "mujoco"], "needs --simulate"),
    (["--push", "0,1,0@1+1"], "needs --simulate"),
    (["--noise", "0.001"], "needs --simulate"),
    (["--seed", "3"], "needs --simulate"),
])
def test_bad_closed_loop_input_writes_nothing(aslb_cli, tmp_path, args, contains):
    out, page = tmp_path / "w", tmp_path / "w.html"
    res = aslb_cli("walk", "--steps", "2", "--out", out, "--html", page, *args)
    assert_one_line_error(res, 2, contains)
    assert not out.exists() and not page.exists()


def test_mujoco_missing_is_one_line_and_writes_nothing(tmp_path, monkeypatch, capsys):
    import sys

    from aslb_coop.__main__ import main

    monkeypatch.setitem(sys.modules, "mujoco", None)  # "import mujoco" now raises ImportError
    out = tmp_path / "w"
    rc = main(["walk", "--steps", "2", "--simulate", "--engine", "mujoco", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "mujoco" in err[0] and "Traceback" not in err[0]
    assert not out.exists()


def test_noise_is_applied_and_seeded(aslb_cli, tmp_path):
    runs = {}
    for name, seed in (("a", 1), ("b", 1), ("c", 2)):
        res = aslb_cli("walk", "--steps", "2", "--simulate", "--noise", "0.001", "--seed", seed,
                       "--json", "--no-plots", "--out", tmp_path / name)
        assert res.returncode in (0, 1), res.stderr
        with np.load(tmp_path / name / "walk.npz") as z:
            runs[name] = z["sim_tau"].copy()
    assert np.array_equal(runs["a"], runs["b"])             # same seed: the same walk
    n = min(len(runs["a"]), len(runs["c"]))
    assert np.abs(runs["a"][:n] - runs["c"][:n]).max() > 1e-3  # another seed: other torques
