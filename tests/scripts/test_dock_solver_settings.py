"""scripts/dock_solver_settings.py: docking outcomes do not hang on the LMPC's QP tolerance."""

from __future__ import annotations

import json

import pytest

from tests.conftest import load_script

dss = load_script("dock_solver_settings")


@pytest.mark.slow
def test_outcomes_are_the_same_at_qp_tolerances_1e6_and_1e9(capsys):
    """Two noisy, delayed, lossy, windy sweep scenarios: same outcome, final error within
    1 mm, dock time within one control period, at ProxSuite eps_abs 1e-6 and 1e-9."""
    faults = "delay=0.2 loss=0.3 noise=0.01 wind=1 wind-steady=3"
    assert dss.main(["--n", "2", "--faults", faults, "--workers", "2", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    ref, tight = res["settings"]
    assert (ref["eps_abs"], tight["eps_abs"]) == (1e-6, 1e-9)
    assert ref["docked"] == tight["docked"] == 2
    assert tight["changed_outcomes"] == [] and tight["errors"] == 0
    assert 0 < tight["final_error_change_max_m"] < 1e-3  # > 0: the tighter tolerance acted
    assert tight["dock_time_change_max_s"] < 0.02


@pytest.mark.parametrize(("args", "needle"), [
    (["--eps", "1e-6"], "--eps"), (["--eps", "a,b"], "--eps"), (["--eps", "1e-6,0"], "--eps"),
    (["--workers", "0"], "--workers"), (["--faults", "delay"], "--faults"),
    (["--n", "0"], "--n")])
def test_bad_inputs_exit_2_with_one_line(capsys, args, needle):
    assert dss.main(args) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1
