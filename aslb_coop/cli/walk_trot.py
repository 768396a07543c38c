"""``aslb-coop walk --robot NAME --gait trot``: the closed-loop trot of a four-footed robot.

The walking controller of the bipeds steps the robot's diagonal pairs as its two virtual feet
(:mod:`aslb_coop.control.stance_sets`, :mod:`aslb_coop.control.virtual_feet`; robot hook and gait:
:class:`~aslb_coop.control.split_walk_robot.SplitWalkRobot` with ``gait='trot'``,
:func:`~aslb_coop.control.split_walk_robot.trot_gait`). Needs ``--simulate`` (the wbc
control); every flag, the robot and the engine are checked before anything is written.
Writes what ``walk --robot`` writes (:mod:`.walk_biped`: walk.npz, its feet the virtual
ones, the plots); ``--json`` adds the real feet's order margin, crossing flag and slip
(:func:`aslb_coop.control.trot.trot_metrics`).
"""

from __future__ import annotations

import argparse
import math


def prepare_trot_walk(args: argparse.Namespace):
    """Check everything and build engine and robot (InputError, one line; nothing written):
    a :class:`~aslb_coop.cli.walk_biped.PreparedBipedWalk` whose engine reports the virtual
    feet."""
    from aslb_coop.cli.walk_args import parse_vref, robot_profile, vref_text, yaw_rate
    from aslb_coop.cli.walk_biped import PreparedBipedWalk
    from aslb_coop.cli.walk_closed import closed_loop_options
    from aslb_coop.control import ClosedLoopConfig
    from aslb_coop.control.commands import Command, check_command
    from aslb_coop.control.split_walk_robot import SplitWalkRobot, trot_gait
    from aslb_coop.control.trot import TROT_LIMITS
    from aslb_coop.control.virtual_feet import VirtualFeetEngine
    from aslb_coop.engines import make_engine
    from aslb_coop.engines.engine_robot import engine_robot
    from aslb_coop.errors import InputError

    name = str(args.robot)
    if not args.simulate or (args.control or "wbc") != "wbc":
        raise InputError(f"walk --robot {name} --gait trot needs --simulate --control wbc")
    if args.paper:
        raise InputError("--paper: the paper's setup is the ASLB's (--robot aslb)")
    prof = robot_profile(args)
    feet = engine_robot(prof).contacts  # no feet, a frame not in the model: InputError
    if len(feet) != 4:
        raise InputError(f"--gait trot needs a robot with four feet; robot '{name}' has "
                         f"{', '.join(feet)}")
    if getattr(args, "sensors", None) is not None:
        raise InputError("--sensors: the trot runs on the engine's state (no estimator for "
                         "four feet yet)")
    if args.steps < 1:
        raise InputError(f"--steps must be >= 1, got {args.steps}")
    if not (math.isfinite(args.mu) and args.mu > 0):
        raise InputError(f"--mu must be a finite number > 0, got {args.mu}")
    u = parse_vref(vref_text(args))
    if abs(u[1]) > 0:
        raise InputError(f"--vref: the vertical component must be 0 for '{name}' (give VX,VY: "
                         "forward, left)")
    cmd = Command.from_u_ref(u, yaw_rate(args))
    check_command(cmd, TROT_LIMITS, f"'{name}' trotting")
    opts = closed_loop_options(args)
    period = 1.0 / ClosedLoopConfig.rate
    if not (math.isfinite(args.sim_dt) and 0 < args.sim_dt <= period + 1e-12):
        raise InputError(f"--sim-dt must be in (0, {period:g} s] (the control period), got "
                         f"{args.sim_dt}")
    robot = SplitWalkRobot(prof, gait="trot")
    engine = VirtualFeetEngine(make_engine(args.engine or "pinocchio", robot=prof,
                                           mu=float(args.mu), h=float(args.sim_dt)),
                               robot.stance_sets)
    gait = trot_gait(robot, u_ref=cmd.u_ref, yaw_rate=cmd.yaw_rate)
    cfg = ClosedLoopConfig(steps=int(args.steps), gait=gait, **opts)
    return PreparedBipedWalk(cfg, engine, robot, cmd, prof)


def trot_line(res, prep, feet: dict, npz) -> str:
    """Steps, heading-frame velocity and yaw rate vs command, max torque vs limit, the real
    feet's slip and order margin."""
    v, c = res.simulated_mean_velocity_heading, prep.command
    lim = max(res.torque_limit_nm) if res.torque_limit_nm else float("nan")
    crossed = " (CROSSED)" if feet["feet_crossed"] else ""
    return (f"{res.robot} (trot, wbc, {res.engine}): {res.steps_completed}/"
            f"{prep.config.steps} steps, mean v heading = ({v[0]:.3f}, {v[1]:.3f}) m/s for "
            f"({c.forward:g}, {c.left:g}), yaw rate {res.simulated_mean_yaw_rate:.3f} rad/s "
            f"for {c.yaw_rate:g}, max |tau| {res.max_torque_nm:.2f} of {lim:g} N m, "
            f"QP failures {res.qp_failures}, feet slip {1e3 * feet['max_real_foot_slip_m']:.2g}"
            f" mm, feet order margin {1e3 * feet['min_feet_order_margin_m']:.0f} mm{crossed} "
            f"-> {npz}")


def run_trot_walk(args: argparse.Namespace) -> int:
    """``aslb-coop walk --robot NAME --gait trot``: 0, 1 if it fell, 2 on bad input."""
    import json
    import sys
    from pathlib import Path

    from aslb_coop.cli.progress import walk_progress
    from aslb_coop.cli.walk_biped import biped_summary, json_clean
    from aslb_coop.control import walk_closed_loop
    from aslb_coop.control.trot import trot_metrics
    from aslb_coop.control.walk_record import robot_walk_arrays, write_walk_npz
    from aslb_coop.errors import InputError
    from coop_common.io import atomic_output_dir, check_output_dir

    check_output_dir(args.out, force=args.force)
    if args.html:
        raise InputError("--html: the replay page draws two feet; not for a trot yet")
    prep = prepare_trot_walk(args)
    with walk_progress(prep.config.steps, quiet=args.json) as progress:
        res = walk_closed_loop(prep.config, prep.engine, prep.robot, progress)
    feet = trot_metrics(res, prep.robot, float(getattr(prep.engine, "ground_z", 0.0)))
    arrays = robot_walk_arrays(res, prep.config, prep.robot, prep.command, prep.profile)
    with atomic_output_dir(args.out, force=args.force) as tmp:
        with open(tmp / "walk.npz", "wb") as fh:
            write_walk_npz(fh, arrays)
        if not args.no_plots:
            from aslb_coop.views.robot_walk_plots import write_walk_plots

            write_walk_plots(arrays, tmp)
    npz = Path(args.out) / "walk.npz"
    if args.json:
        print(json.dumps(json_clean({**biped_summary(res, prep), **feet, "gait": "trot"})))
    else:
        print(trot_line(res, prep, feet, npz))
    if res.fell:
        print(f"aslb-coop walk: {res.robot} fell at t = {res.fall_time:.3f} s in step "
              f"{res.steps_completed + 1}: {res.fall_reason} (outputs saved in {args.out})",
              file=sys.stderr)
        return 1
    return 0


__all__ = ["prepare_trot_walk", "run_trot_walk", "trot_line"]
