"""The walk's command flags (``--vref`` two or three components, ``--yaw-rate``), the command
range, and vectors with a leading minus sign in both CLIs (``coop_common.cli``)."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

from aslb_coop.cli.walk_args import parse_vref
from aslb_coop.control.commands import (
    POINT_FOOT_BIPED_LIMITS,
    Command,
    CommandLimits,
    check_command,
)
from aslb_coop.errors import InputError
from coop_common.cli import join_minus_values


def test_vref_two_components_are_heading_frame_three_are_f_b():
    assert np.array_equal(parse_vref("0.1,0.05"), [0.1, 0.0, -0.05])   # forward, left
    assert np.array_equal(parse_vref("0.1,0,0.02"), [0.1, 0.0, 0.02])  # the ASLB's F_B form
    assert np.array_equal(parse_vref("-0.1, 0"), [-0.1, 0.0, 0.0])
    assert not np.signbit(parse_vref("0.1,0")[2])                      # no -0.0 in the JSON
    for bad in ("0.1", "1,2,3,4", "a,b", "nan,0", "", "0.1,inf"):
        with pytest.raises(InputError, match="--vref"):
            parse_vref(bad)


def test_command_u_ref_round_trip():
    c = Command(0.2, -0.1, 0.4)
    assert c.u_ref == (0.2, 0.0, 0.1)
    assert Command.from_u_ref(c.u_ref, 0.4) == c
    assert not np.signbit(Command.from_u_ref((0.1, 0.0, 0.0)).left)


@pytest.mark.parametrize("cmd,ok", [
    (Command(0.3, 0.1, 0.4), True), (Command(-0.1, -0.1, -0.4), True), (Command(), True),
    (Command(0.4, 0.2, 0.6), True), (Command(0.41, 0, 0), False), (Command(0, -0.21, 0), False),
    (Command(0, 0, -0.61), False), (Command(float("nan"), 0, 0), False),
])
def test_point_foot_biped_range(cmd, ok):
    if ok:
        check_command(cmd)
    else:
        with pytest.raises(InputError):
            check_command(cmd)
    assert POINT_FOOT_BIPED_LIMITS == CommandLimits(0.4, 0.2, 0.6)


def _walk_parser() -> argparse.ArgumentParser:
    from aslb_coop.cli.walk import configure

    p = argparse.ArgumentParser()
    configure(p)
    return p


def test_join_minus_values_only_for_one_value_options():
    p = _walk_parser()
    argv = ["--vref", "-0.1,0", "--push", "-8,0,0@2+0.1", "--yaw-rate", "-0.4", "--simulate",
            "--json", "--steps", "3", "--push=-1,0,0@1+0.1", "--vr", "-0.2,0"]
    assert join_minus_values(p, argv) == [
        "--vref=-0.1,0", "--push=-8,0,0@2+0.1", "--yaw-rate=-0.4", "--simulate", "--json",
        "--steps", "3", "--push=-1,0,0@1+0.1", "--vr=-0.2,0"]
    assert join_minus_values(p, ["--simulate", "-0.1"]) == ["--simulate", "-0.1"]  # a flag
    assert join_minus_values(p, ["--", "--vref", "-1"]) == ["--", "--vref", "-1"]


def test_aslb_cli_reads_negative_vectors(monkeypatch):
    from aslb_coop import __main__ as aslb_main
    from aslb_coop.cli import walk

    seen = {}
    monkeypatch.setattr(walk, "run", lambda args: seen.update(vars(args)) or 0)
    assert aslb_main.main(["walk", "--robot", "bolt", "--vref", "-0.1,0", "--push",
                           "-8,0,0@2+0.1", "--push", "-1,-2,0@3+0.1", "--yaw-rate", "-0.4"]) == 0
    assert seen["vref"] == "-0.1,0" and seen["yaw_rate"] == -0.4
    assert seen["push"] == ["-8,0,0@2+0.1", "-1,-2,0@3+0.1"] and seen["robot"] == "bolt"


def test_uav_cli_reads_negative_vectors(monkeypatch):
    from uav_ugv import __main__ as uav_main
    from uav_ugv.cli import dock, sweep

    seen = {}
    monkeypatch.setattr(dock, "run", lambda args: seen.update(vars(args)) or 0)
    assert uav_main.main(["dock", "--quad-start", "-3,2,-1", "--rover-start", "-1,-2,0.5",
                          "--wind-steady", "-1,0,0", "--rover-yaw-rate", "-0.1"]) == 0
    assert seen["quad_start"] == "-3,2,-1" and seen["rover_start"] == "-1,-2,0.5"
    assert seen["wind_steady"] == "-1,0,0" and seen["rover_yaw_rate"] == -0.1
    monkeypatch.setattr(sweep, "run", lambda args: seen.update(vars(args)) or 0)
    assert uav_main.main(["sweep", "--out", "x", "--max-yaw-rate", "-0.1"]) == 0
    assert seen["max_yaw_rate"] == -0.1
