"""``aslb-coop balance``: bad input is one line and exit 2, nothing written; a run writes its
JSON and page."""

from __future__ import annotations

import json

import pytest

from aslb_coop.cli.balance import configure, prepare
from aslb_coop.errors import InputError
from aslb_coop.wbc.profile import PROFILES, RobotProfile
from tests.conftest import assert_one_line_error


@pytest.mark.parametrize("args, words", [
    (["talos", "--push", "1,2@3"], "--push"),
    (["talos", "--push", "100,0,0@-1+0.1"], "start"),
    (["talos", "--pose", "arm_left_1_joint=5"], "outside the limits"),
    (["talos", "--pose", "nojoint=0.1"], "not an actuated joint"),
    (["talos", "--pose", "roll"], "KEY=NUMBER"),
    (["talos", "--duration", "-1"], "duration"),
    (["talos", "--engine", "bullet"], "unknown engine"),
    (["nosuchrobot"], "no whole-body profile"),
    (["aslb"], "own engine model"),
])
def test_bad_input_is_one_line_and_exit_2(aslb_cli, tmp_path, args, words):
    page = tmp_path / "b.html"
    res = aslb_cli("balance", *args, "--html", page)
    assert_one_line_error(res, 2, words)
    assert not page.exists() and res.stdout == ""


def test_a_robot_without_feet_is_refused(monkeypatch):
    import argparse

    monkeypatch.setitem(PROFILES, "nofeet", RobotProfile("nofeet", "talos"))
    p = argparse.ArgumentParser()
    configure(p)
    with pytest.raises(InputError, match="no feet"):
        prepare(p.parse_args(["nofeet"]))


def test_a_short_run_prints_its_metrics_and_writes_its_pages(aslb_cli, tmp_path):
    page, traces = tmp_path / "b.html", tmp_path / "t.html"
    res = aslb_cli("balance", "solo12", "--duration", "0.3", "--json", "--html", page,
                   "--traces", traces)
    assert res.returncode == 0, res.stderr
    m = json.loads(res.stdout)
    assert not m["fell"] and m["qp_failures"] == 0 and m["com_error_max_m"] < 1e-3
    assert traces.read_text().count("<svg") == 3
    text = page.read_text()
    assert "support polygon" in text and "agent 4" in text   # solo12: body and four legs


def test_a_fall_writes_every_output_and_exits_1(aslb_cli, tmp_path):
    page = tmp_path / "b.html"
    res = aslb_cli("balance", "solo12", "--duration", "1.5", "--push", "0,60,0@0.1+0.3",
                   "--json", "--html", page)
    assert res.returncode == 1
    assert "fell at t =" in res.stderr and len(res.stderr.strip().splitlines()) == 1
    m = json.loads(res.stdout)
    assert m["fell"] and m["fall_reason"] and page.exists()
