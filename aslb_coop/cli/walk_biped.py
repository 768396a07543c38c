"""``aslb-coop walk --robot NAME``: the closed-loop walk of a profiled point-foot biped.

There is no paper plan for a robot other than the ASLB, so it needs ``--simulate --control
wbc``: the online controller (:func:`aslb_coop.control.walk_closed_loop`) drives
:class:`~aslb_coop.control.split_walk_robot.SplitWalkRobot` with
:func:`~aslb_coop.control.split_walk_robot.biped_gait` at the command (``--vref VX,VY``
[m/s] in the heading frame, ``--yaw-rate W`` [rad/s]). Every flag, the robot, its profile
(with ``--contacts`` / ``--torque-limit``) and the engine are checked before anything is
written. Writes OUT/walk.npz (:func:`aslb_coop.control.walk_record.robot_walk_arrays`: the
``sim_*`` arrays of the closed loop, the robot, its feet and cuts, the command), the PNG plots,
and ``--json`` prints every metric of the result.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from typing import Any


@dataclass
class PreparedBipedWalk:
    """A checked walk: closed-loop config, engine, walking robot hook, command, profile."""

    config: Any
    engine: Any
    robot: Any
    command: Any
    profile: Any


def biped_walk_robot(prof):
    """The :class:`SplitWalkRobot` of profile ``prof`` (with its overrides)."""
    from aslb_coop.control.split_walk_robot import SplitWalkRobot

    return SplitWalkRobot(prof)


def checked_command(args: argparse.Namespace, name: str, limits=None, label: str | None = None):
    """The flags every closed-loop walk of a profiled robot shares, checked (InputError, one
    line): (command, closed-loop options, engine) of ``--steps``, ``--mu``, ``--vref`` and
    ``--yaw-rate`` within ``limits`` (default: a point-foot biped's; ``label`` names the robot
    in the message), ``--sim-dt``, the closed-loop flags and the engine with ``--terrain``."""
    from aslb_coop.cli.walk_args import parse_vref, robot_profile, vref_text, yaw_rate
    from aslb_coop.cli.walk_closed import closed_loop_options, engine_options
    from aslb_coop.control import ClosedLoopConfig
    from aslb_coop.control.commands import POINT_FOOT_BIPED_LIMITS, Command, check_command
    from aslb_coop.engines import make_engine
    from aslb_coop.errors import InputError

    if args.steps < 1:
        raise InputError(f"--steps must be >= 1, got {args.steps}")
    if not (math.isfinite(args.mu) and args.mu > 0):
        raise InputError(f"--mu must be a finite number > 0, got {args.mu}")
    u = parse_vref(vref_text(args))
    if abs(u[1]) > 0:
        raise InputError(f"--vref: the vertical component must be 0 for '{name}' (give VX,VY: "
                         "forward, left)")
    cmd = Command.from_u_ref(u, yaw_rate(args))
    check_command(cmd, limits or POINT_FOOT_BIPED_LIMITS, label or f"'{name}'")
    opts = closed_loop_options(args)
    period = 1.0 / ClosedLoopConfig.rate
    if not (math.isfinite(args.sim_dt) and 0 < args.sim_dt <= period + 1e-12):
        raise InputError(f"--sim-dt must be in (0, {period:g} s] (the control period), got "
                         f"{args.sim_dt}")
    engine = make_engine(args.engine or "pinocchio", robot=robot_profile(args),
                         mu=float(args.mu), h=float(args.sim_dt), **engine_options(args))
    return cmd, opts, engine


def prepare_biped_walk(args: argparse.Namespace) -> PreparedBipedWalk:
    """Check everything and build engine and robot (InputError, one line; nothing written)."""
    from aslb_coop.cli.walk_args import robot_profile
    from aslb_coop.cli.walk_closed import gait_options
    from aslb_coop.control import ClosedLoopConfig
    from aslb_coop.control.split_walk_robot import BIPED_LEGS, biped_gait
    from aslb_coop.engines.engine_robot import engine_robot
    from aslb_coop.errors import InputError

    name = str(args.robot)
    if not args.simulate or (args.control or "wbc") != "wbc":
        raise InputError(f"walk --robot {name} needs --simulate --control wbc (there is no "
                         "paper plan for it: the open-loop plan is the ASLB's)")
    if args.paper:
        raise InputError("--paper: the paper's setup is the ASLB's (--robot aslb)")
    prof = robot_profile(args)
    legs = engine_robot(prof).contacts  # no feet, a frame not in the model: InputError
    if sorted(legs) != sorted(BIPED_LEGS):
        raise InputError(f"walk needs a biped with feet 'right' and 'left'; robot '{name}' "
                         f"has {', '.join(legs)}")
    cmd, opts, engine = checked_command(args, name)
    robot = biped_walk_robot(prof)
    gait = gait_options(args, biped_gait(robot, u_ref=cmd.u_ref, yaw_rate=cmd.yaw_rate))
    cfg = ClosedLoopConfig(steps=int(args.steps), gait=gait, **opts)
    return PreparedBipedWalk(cfg, engine, robot, cmd, prof)


def write_walk(args: argparse.Namespace, res, prep: PreparedBipedWalk):
    """OUT/walk.npz and (unless ``--no-plots``) its plots, atomically; the npz path."""
    from pathlib import Path

    from aslb_coop.control.walk_record import robot_walk_arrays, write_walk_npz
    from coop_common.io import atomic_output_dir

    arrays = robot_walk_arrays(res, prep.config, prep.robot, prep.command, prep.profile)
    with atomic_output_dir(args.out, force=args.force) as tmp:
        with open(tmp / "walk.npz", "wb") as fh:
            write_walk_npz(fh, arrays)
        if not args.no_plots:
            from aslb_coop.views.robot_walk_plots import write_walk_plots

            write_walk_plots(arrays, tmp)
    return Path(args.out) / "walk.npz"


def fell_exit(res, args: argparse.Namespace) -> int:
    """1 with the fall on stderr if the robot fell, else 0."""
    import sys

    if not res.fell:
        return 0
    print(f"aslb-coop walk: {res.robot} fell at t = {res.fall_time:.3f} s in step "
          f"{res.steps_completed + 1}: {res.fall_reason} (outputs saved in {args.out})",
          file=sys.stderr)
    return 1


def json_clean(o):
    """NaN and infinities -> None, recursively (JSON has neither)."""
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if isinstance(o, dict):
        return {k: json_clean(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [json_clean(v) for v in o]
    return o


def biped_summary(res, prep: PreparedBipedWalk) -> dict:
    """``--json``: every metric of the result plus the command and the control."""
    from dataclasses import asdict

    return {**res.metrics(), "control": "wbc", "steps_requested": prep.config.steps,
            "command": asdict(prep.command),
            "vref_heading": [prep.command.forward, prep.command.left],
            "torque_source": prep.profile.torque_source}


def summary_line(res, prep: PreparedBipedWalk, npz, label: str = "wbc",
                 tail: str | None = None) -> str:
    """Steps, heading-frame velocity and yaw rate vs command, max torque vs limit, then
    ``tail`` (default: the feet's slip)."""
    v, c = res.simulated_mean_velocity_heading, prep.command
    lim = max(res.torque_limit_nm) if res.torque_limit_nm else float("nan")
    tail = f"slip {1e3 * res.max_foot_slip_m:.2g} mm" if tail is None else tail
    return (f"{res.robot} ({label}, {res.engine}): {res.steps_completed}/{prep.config.steps} "
            f"steps, mean v heading = ({v[0]:.3f}, {v[1]:.3f}) m/s for ({c.forward:g}, "
            f"{c.left:g}), yaw rate {res.simulated_mean_yaw_rate:.3f} rad/s for "
            f"{c.yaw_rate:g}, max |tau| {res.max_torque_nm:.2f} of {lim:g} N m, {tail} -> {npz}")


def run_biped_walk(args: argparse.Namespace) -> int:
    """``aslb-coop walk --robot NAME`` (not the ASLB): 0, 1 if it fell, 2 on bad input."""
    import json
    from collections.abc import Callable

    from aslb_coop.cli.progress import walk_progress
    from aslb_coop.control import walk_closed_loop
    from aslb_coop.errors import CoopError
    from coop_common.io import atomic_output_file, check_output_dir, check_output_file

    check_output_dir(args.out, force=args.force)
    if args.html:
        check_output_file(args.html)
    prep = prepare_biped_walk(args)
    html_export: Callable[..., object] | None = None
    if args.html:
        try:
            from aslb_coop.views.walk_view import export_walk_html as html_export
        except ImportError:
            raise CoopError("--html needs aslb_coop.views.walk_view (not available)") from None
    with walk_progress(prep.config.steps, quiet=args.json) as progress:
        res = walk_closed_loop(prep.config, prep.engine, prep.robot, progress)
    npz = write_walk(args, res, prep)
    if html_export is not None:
        with atomic_output_file(args.html) as tmp_html:
            html_export(npz, tmp_html)
    if args.json:
        print(json.dumps(json_clean(biped_summary(res, prep))))
    else:
        print(summary_line(res, prep, npz))
    return fell_exit(res, args)


__all__ = ["PreparedBipedWalk", "biped_summary", "checked_command", "fell_exit",
           "prepare_biped_walk", "run_biped_walk", "summary_line", "write_walk"]
