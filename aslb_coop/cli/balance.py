"""``aslb-coop balance ROBOT``: a profiled robot balancing on all its contacts under the
cooperative whole-body QP (:func:`aslb_coop.control.balance_loop.balance`), in MuJoCo or the
Pinocchio simulator, with base pushes (``--push FX,FY,FZ@T+D``, repeatable) and a pose
(``--pose SPEC``, :mod:`aslb_coop.control.balance_pose`); ``--html F`` the meshcat page
(:mod:`aslb_coop.views.balance_view`), ``--traces F`` the metrics and traces
(:mod:`aslb_coop.views.balance_page`). Everything is checked before the
run (one line, exit 2); a fall writes every output and exits 1 with its time and reason.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("robot", help="a profiled robot (talos, solo12, bolt, a1, ...)")
    p.add_argument("--engine", default="mujoco", help="mujoco (default) or pinocchio")
    p.add_argument("--push", action="append", default=[], metavar="FX,FY,FZ@T+D",
                   help="a world force [N] at the base from T [s] for D [s] (repeatable)")
    p.add_argument("--pose", default=None, metavar="SPEC",
                   help="z=M,roll=DEG,pitch=DEG,yaw=DEG,f=HZ sinusoids of the CoM height "
                        "and the chest orientation, and/or JOINT=RAD posture targets")
    p.add_argument("--duration", type=float, default=10.0, help="seconds (default 10)")
    p.add_argument("--rate", type=float, default=500.0, help="control rate [Hz] (500)")
    p.add_argument("--mu", type=float, default=0.7, help="friction coefficient (0.7)")
    p.add_argument("--json", action="store_true", help="print every metric as one JSON line")
    p.add_argument("--html", default=None, metavar="F",
                   help="also write the meshcat page: the robot in its agents' colours, contact "
                        "forces, CoM, support polygon")
    p.add_argument("--traces", default=None, metavar="F",
                   help="also write a page of the metrics and the error and torque traces")


def prepare(args: argparse.Namespace):
    """(config, engine, robot), every input checked (InputError, one line)."""
    from aslb_coop.control.balance_loop import BalanceConfig
    from aslb_coop.control.balance_pose import parse_pose
    from aslb_coop.control.balance_robot import BalanceRobot
    from aslb_coop.control.push import parse_push
    from aslb_coop.engines import make_engine
    from aslb_coop.errors import InputError
    from coop_common.io import check_output_file

    for flag, path in (("--html", args.html), ("--traces", args.traces)):
        if path:
            check_output_file(path, flag)
    if args.html and args.traces and Path(args.html).resolve() == Path(args.traces).resolve():
        raise InputError("--html and --traces must be two files")
    if not (math.isfinite(args.mu) and args.mu > 0):
        raise InputError(f"--mu must be a finite number > 0, got {args.mu}")
    pushes = tuple(parse_push(s) for s in args.push)
    robot = BalanceRobot(str(args.robot))    # no profile, no feet: InputError
    pose = parse_pose(args.pose, robot.model, list(robot.engine_robot.actuated))
    cfg = BalanceConfig(duration=float(args.duration), rate=float(args.rate), pushes=pushes,
                        pose=pose)
    engine = make_engine(str(args.engine), robot=robot.profile, mu=float(args.mu))
    return cfg, engine, robot


def summary_line(res) -> str:
    pushes = [p for p in res.pushes if p["recovered"] is not None]
    ok = sum(bool(p["recovered"]) for p in pushes)
    cop = ("" if res.cop_margin_min_m is None
           else f", CoP margin >= {1e3 * res.cop_margin_min_m:.1f} mm")
    return (f"{res.robot} ({res.engine}): {res.duration_s:.2f} s, CoM error rms "
            f"{1e3 * res.com_error_rms_m:.2f} mm (max {1e3 * res.com_error_max_m:.2f}), "
            f"orientation rms {res.orientation_error_rms_deg:.2f} deg, max |tau| "
            f"{100 * res.max_torque_ratio:.0f} % of its limit{cop}, slip "
            f"{1e3 * res.slip_max_m:.2f} mm, QP failures {res.qp_failures}, pushes recovered "
            f"{ok}/{len(pushes)}")


def run(args: argparse.Namespace) -> int:
    import json
    import sys

    from aslb_coop.cli.progress import balance_progress
    from aslb_coop.cli.walk_biped import json_clean
    from aslb_coop.control.balance_loop import balance
    from coop_common.io import atomic_output_file

    cfg, engine, robot = prepare(args)
    with balance_progress(cfg.duration, quiet=args.json) as progress:
        res = balance(cfg, engine, robot, progress)
    if args.traces:
        from aslb_coop.views.balance_page import balance_html

        with atomic_output_file(args.traces) as tmp:
            tmp.write_text(balance_html(res))
    if args.html:
        from aslb_coop.views.balance_view import build_balance_scene

        build_balance_scene(res, robot).save_html(args.html)
    if args.json:
        print(json.dumps(json_clean(res.metrics())))
    else:
        print(summary_line(res))
    if res.fell:
        print(f"aslb-coop balance: {res.robot} fell at t = {res.fall_time:.3f} s: "
              f"{res.fall_reason}", file=sys.stderr)
        return 1
    return 0


__all__ = ["configure", "prepare", "run", "summary_line"]
