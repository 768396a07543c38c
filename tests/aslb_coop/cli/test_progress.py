"""Progress of the long simulations: the loops call their callback every tick with increasing
times (and steps), the callback changes nothing in the run, the line is redrawn at most ten
times per second on a terminal, and ``--json`` prints its one line with no progress."""

from __future__ import annotations

import io
import json
import sys

import numpy as np
import pytest

from aslb_coop.__main__ import main
from aslb_coop.cli.progress import ThrottledProgress, balance_progress, walk_progress
from aslb_coop.control import ClosedLoopConfig, walk_closed_loop
from aslb_coop.control.balance_loop import BalanceConfig, balance
from aslb_coop.control.balance_robot import BalanceRobot
from aslb_coop.control.split_walk_robot import SplitWalkRobot, biped_gait
from aslb_coop.engines import make_engine


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_redrawn_at_most_ten_times_per_second_and_cleared():
    clock = iter([0.0, 0.05, 0.09, 0.1, 0.15, 0.31, 0.32])
    tty = _Tty()
    with ThrottledProgress(lambda k: f"item {k}", stream=tty, clock=lambda: next(clock)) as p:
        for k in range(7):
            p(k)
    drawn = [s.split("  ")[0] for s in tty.getvalue().split("\r") if s.strip()]
    assert drawn == ["item 0", "item 3", "item 5"]      # at 0, 0.1 and 0.31 s
    assert tty.getvalue().endswith("\r") and "\n" not in tty.getvalue()


def test_silent_under_json_or_a_pipe():
    streams = [_Tty(), io.StringIO(), _Tty()]
    with walk_progress(4, quiet=True, stream=streams[0]) as p:
        p(1, 0.5)
    with walk_progress(4, stream=streams[1]) as p:
        p(1, 0.5)
    with balance_progress(1.0, quiet=True, stream=streams[2]) as p:
        p(0.5)
    assert [s.getvalue() for s in streams] == ["", "", ""]
    tty = _Tty()
    with balance_progress(1.0, stream=tty) as p:
        p(0.5)
    assert tty.getvalue().startswith("\rsim t = 0.50 / 1 s")


def _bolt_walk(progress=None):
    robot = SplitWalkRobot("bolt")
    cfg = ClosedLoopConfig(steps=2, gait=biped_gait(robot, u_ref=(0.1, 0.0, 0.0)))
    return walk_closed_loop(cfg, make_engine("pinocchio", robot="bolt", mu=0.7), robot,
                            progress)


def test_walk_reports_every_tick_and_the_progress_changes_nothing():
    calls: list[tuple[int, float]] = []
    res = _bolt_walk(lambda k, t: calls.append((k, t)))
    k, t = np.array(calls).T
    assert len(calls) == len(res.arrays["t"])             # once per control tick
    np.testing.assert_array_equal(t, res.arrays["t"])     # the simulated time, increasing
    assert np.all(np.diff(t) > 0) and np.all(np.diff(k) >= 0)
    assert k[0] == 0 and k[-1] == res.steps_completed == 2
    np.testing.assert_array_equal(_bolt_walk().arrays["q"], res.arrays["q"])


def test_balance_reports_every_tick():
    calls: list[float] = []
    res = balance(BalanceConfig(duration=0.05), make_engine("mujoco", robot="solo12"),
                  BalanceRobot("solo12"), calls.append)
    assert not res.fell and len(calls) == len(res.arrays["t"]) > 10
    np.testing.assert_array_equal(calls, res.arrays["t"])


@pytest.mark.slow
@pytest.mark.parametrize("as_json", [True, False])
def test_walk_command_progress_on_a_terminal_only_without_json(monkeypatch, capsys, tmp_path,
                                                               as_json):
    tty = _Tty()
    monkeypatch.setattr(sys, "stderr", tty)
    argv = ["walk", "--robot", "bolt", "--simulate", "--steps", "2", "--no-plots",
            "--out", str(tmp_path / "w")] + (["--json"] if as_json else [])
    assert main(argv) == 0
    out = capsys.readouterr().out
    if as_json:
        assert tty.getvalue() == ""
        assert len(out.splitlines()) == 1 and json.loads(out)["steps_completed"] == 2
    else:
        assert tty.getvalue().startswith("\rstep 0/2, sim t = 0.00 s")
        assert tty.getvalue().endswith("\r") and "\n" not in tty.getvalue()
        assert out.startswith("bolt")
