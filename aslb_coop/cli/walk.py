"""``aslb-coop walk``: cooperative online trajectory generation for the ASLB (paper Sec. 5-6);
``--robot NAME``: the closed-loop walk of any profiled point-foot biped (:mod:`.walk_biped`);
``--robot NAME --gait trot``: a four-footed robot's trot (:mod:`.walk_trot`)."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import cast


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--steps", type=int, default=10, help="number of steps (default 10)")
    from aslb_coop.cli.walk_args import add_robot_arguments

    add_robot_arguments(p)  # --robot, --vref, --yaw-rate, --contacts, --torque-limit
    p.add_argument("--mu", type=float, default=0.7, help="friction coefficient (default 0.7)")
    p.add_argument("--out", default="results/walk",
                   help="output folder for walk.npz + PNG plots (default results/walk)")
    from coop_common.cli import add_force_argument

    add_force_argument(p)
    p.add_argument("--json", action="store_true", help="print one JSON summary on stdout")
    p.add_argument("--html", default=None, help="also export a meshcat replay HTML file")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--paper", action="store_true",
                   help="the paper's literal setup (later phases at Nn = 20, no feedback terms)")
    from aslb_coop.cli.walk_simulate import (
        add_simulate_arguments,  # argparse only, no heavy imports
    )

    add_simulate_arguments(p)


def run(args: argparse.Namespace) -> int:
    from aslb_coop.cli.walk_args import ASLB, gait_name
    from aslb_coop.errors import InputError

    gait = gait_name(args)
    if gait == "trot":
        if args.robot == ASLB:
            raise InputError("--gait trot: robot 'aslb' is a biped (a trot needs four feet)")
        from aslb_coop.cli.walk_trot import run_trot_walk

        return run_trot_walk(args)
    if args.robot != ASLB:
        from aslb_coop.cli.walk_biped import run_biped_walk

        return run_biped_walk(args)
    return run_aslb(args)


def run_aslb(args: argparse.Namespace) -> int:
    """The ASLB: the paper's open-loop plan, then (--simulate) the closed loop or a replay."""
    import json
    import math
    import sys
    from pathlib import Path

    from aslb_coop.cli.walk_args import override_flags, parse_vref, vref_text, yaw_rate
    from aslb_coop.errors import CoopError, InputError
    from aslb_coop.walking.config import WalkConfig, check_vref
    from coop_common.io import (
        atomic_output_dir,
        atomic_output_file,
        check_output_dir,
        check_output_file,
    )

    check_output_dir(args.out, force=args.force)
    if args.html:
        check_output_file(args.html)
    vref = parse_vref(vref_text(args))
    if override_flags(args):
        raise InputError(f"{', '.join(override_flags(args))}: only for a profiled robot other "
                         "than the ASLB (--robot NAME)")
    if yaw_rate(args) and not (args.simulate and (args.control or "wbc") == "wbc"):
        raise InputError("--yaw-rate: the ASLB turns in the closed loop only (--simulate "
                         "--control wbc); the paper's plan walks straight")
    if args.steps < 1:
        raise InputError(f"--steps must be >= 1, got {args.steps}")
    if not (math.isfinite(args.mu) and args.mu > 0):
        raise InputError(f"--mu must be a finite number > 0, got {args.mu}")
    make = WalkConfig.paper if args.paper else WalkConfig
    cfg = make(u_ref=cast("tuple[float, float, float]", tuple(float(x) for x in vref)),
               mu=float(args.mu))
    check_vref(cfg, vref)
    from aslb_coop.cli.walk_simulate import check_simulate_arguments

    check_simulate_arguments(args, cfg.dt)  # refuse bad simulation flags before planning
    closed = None
    if args.simulate and (args.control or "wbc") == "wbc":
        from aslb_coop.cli.walk_closed import prepare_closed_loop

        closed = prepare_closed_loop(args, vref)  # builds the engine: nothing written yet
    html_export: Callable[..., object] | None = None
    if args.html:
        try:
            from aslb_coop.views.walk_view import export_walk_html as html_export
        except ImportError:
            raise CoopError("--html needs aslb_coop.views.walk_view (not available)") from None
    from aslb_coop.walking.results import write_npz
    from aslb_coop.walking.walk import walk

    res = walk(cfg, steps=args.steps)
    from aslb_coop.cli.walk_simulate import simulate_walk, write_sim_arrays, write_sim_figure

    sim: dict = {}
    cl = None
    with atomic_output_dir(args.out, force=args.force) as tmp:
        write_npz(res, tmp / "walk.npz")
        if closed is not None and len(res.t):
            from aslb_coop.cli.walk_closed import closed_loop_summary, closed_loop_walk
            from aslb_coop.control.walk_record import closed_loop_arrays

            cl = closed_loop_walk(closed, quiet=args.json)
            write_sim_arrays(tmp / "walk.npz", closed_loop_arrays(cl))
            sim = closed_loop_summary(cl, res.summary())
        elif len(res.t):
            sim = simulate_walk(args, tmp / "walk.npz")  # {} without --simulate
        if not args.no_plots and len(res.t):
            from aslb_coop.walking.plots import write_plots

            write_plots(res, tmp)
            if sim:
                write_sim_figure(tmp / "walk.npz", sim, tmp / "plan_vs_simulation.png")
    npz = Path(args.out) / "walk.npz"
    if html_export is not None:
        with atomic_output_file(args.html) as tmp_html:
            html_export(npz, tmp_html)
    if args.json:
        from aslb_coop.cli.walk_biped import json_clean

        print(json.dumps(json_clean({**res.summary(), **sim})))
    else:
        s = res.summary()
        u = ", ".join(f"{x:.3f}" for x in s["mean_body_velocity"])
        print(f"{len(res.steps)} steps, mean u_B = [{u}] m/s, "
              f"lateral drift {s['lateral_drift_m']:.3g} m -> {npz}")
        if cl is not None:
            v = ", ".join(f"{x:.3f}" for x in sim["simulated_mean_velocity_world"])
            print(f"simulated (wbc, {cl.engine}): {cl.steps_completed}/{args.steps} steps, "
                  f"mean v F_I = ({v}) m/s for u_ref = {tuple(float(x) for x in vref)}, "
                  f"heading drift {cl.heading_drift_deg:.2g} deg, "
                  f"slip {1e3 * cl.max_foot_slip_m:.2g} mm"
                  + (f", yaw rate {cl.simulated_mean_yaw_rate:.3f} rad/s for "
                     f"{cl.yaw_rate_ref:g}" if cl.yaw_rate_ref else ""))
        elif sim:
            from aslb_coop.cli.walk_simulate import summary_line

            print(summary_line(sim, args.control or "ff+pd"))
    if res.status != "complete":
        print(f"aslb-coop walk: error: {res.message} (saved {len(res.steps)} steps to {npz})",
              file=sys.stderr)
        return 1
    if cl is not None and cl.fell:
        print(f"aslb-coop walk: the robot fell at t = {cl.fall_time:.3f} s in step "
              f"{cl.steps_completed + 1}: {cl.fall_reason} (outputs saved in {args.out})",
              file=sys.stderr)
        return 1
    if cl is None and sim.get("fell"):
        reason = sim["simulation"].get("fall_reason") or "fell"
        print(f"aslb-coop walk: the robot fell ({args.control or 'ff+pd'}, open loop): {reason} "
              f"(outputs saved in {args.out})", file=sys.stderr)
        return 1
    return 0
