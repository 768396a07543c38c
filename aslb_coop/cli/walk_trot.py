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


def prepare_trot_walk(args: argparse.Namespace):
    """Check everything and build engine and robot (InputError, one line; nothing written):
    a :class:`~aslb_coop.cli.walk_biped.PreparedBipedWalk` whose engine reports the virtual
    feet."""
    from aslb_coop.cli.walk_args import robot_profile
    from aslb_coop.cli.walk_biped import PreparedBipedWalk, checked_command
    from aslb_coop.control import ClosedLoopConfig
    from aslb_coop.control.split_walk_robot import SplitWalkRobot, trot_gait
    from aslb_coop.control.trot import TROT_LIMITS
    from aslb_coop.control.virtual_feet import VirtualFeetEngine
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
    if getattr(args, "trunk_path", None):
        raise InputError("--trunk-path: the trot's gait has its trunk task already")
    if getattr(args, "sensors", None) is not None:
        raise InputError("--sensors: the trot runs on the engine's state (no estimator for "
                         "four feet yet)")
    cmd, opts, engine = checked_command(args, name, TROT_LIMITS, f"'{name}' trotting")
    robot = SplitWalkRobot(prof, gait="trot")
    engine = VirtualFeetEngine(engine, robot.stance_sets)
    gait = trot_gait(robot, u_ref=cmd.u_ref, yaw_rate=cmd.yaw_rate)
    cfg = ClosedLoopConfig(steps=int(args.steps), gait=gait, **opts)
    return PreparedBipedWalk(cfg, engine, robot, cmd, prof)


def trot_line(res, prep, feet: dict, npz) -> str:
    """The walk's summary line with the QP failures and the real feet's slip and order
    margin."""
    from aslb_coop.cli.walk_biped import summary_line

    crossed = " (CROSSED)" if feet["feet_crossed"] else ""
    return summary_line(res, prep, npz, "trot, wbc",
                        f"QP failures {res.qp_failures}, feet slip "
                        f"{1e3 * feet['max_real_foot_slip_m']:.2g} mm, feet order margin "
                        f"{1e3 * feet['min_feet_order_margin_m']:.0f} mm{crossed}")


def run_trot_walk(args: argparse.Namespace) -> int:
    """``aslb-coop walk --robot NAME --gait trot``: 0, 1 if it fell, 2 on bad input."""
    import json

    from aslb_coop.cli.progress import walk_progress
    from aslb_coop.cli.walk_biped import biped_summary, fell_exit, json_clean, write_walk
    from aslb_coop.control import walk_closed_loop
    from aslb_coop.control.trot import trot_metrics
    from aslb_coop.errors import InputError
    from coop_common.io import check_output_dir

    check_output_dir(args.out, force=args.force)
    if args.html:
        raise InputError("--html: the replay page draws two feet; not for a trot yet")
    prep = prepare_trot_walk(args)
    with walk_progress(prep.config.steps, quiet=args.json) as progress:
        res = walk_closed_loop(prep.config, prep.engine, prep.robot, progress)
    feet = trot_metrics(res, prep.robot, float(getattr(prep.engine, "ground_z", 0.0)))
    npz = write_walk(args, res, prep)
    if args.json:
        print(json.dumps(json_clean({**biped_summary(res, prep), **feet, "gait": "trot"})))
    else:
        print(trot_line(res, prep, feet, npz))
    return fell_exit(res, args)


__all__ = ["prepare_trot_walk", "run_trot_walk", "trot_line"]
