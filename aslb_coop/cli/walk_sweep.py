"""``aslb-coop walk-sweep``: a Monte Carlo of randomised closed-loop walks.

Each run draws a speed command, a push (magnitude up to ``--push`` N s/kg, random horizontal
direction and start time), the ground's mu and the controller's model error
(:mod:`aslb_coop.control.walk_sweep`), and walks in the engine on the robot's sensors, on the
``--terrain`` (:mod:`aslb_coop.engines.terrain`; rough ground seeded per run), optionally
through motors with a delay and joint friction (``--motor-delay``, ``--friction``,
``--friction-compensation``). Writes
``DIR/results.csv`` (one row per run; ``results.partial.csv`` grows while running and is kept
if the sweep is killed), ``DIR/summary.json`` and ``DIR/success_vs_<factor>.png`` for each
factor that varies. On Ctrl-C the outputs are written from the finished runs (exit 130).
"""

from __future__ import annotations

import argparse


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robot", default="aslb", metavar="NAME",
                   help="aslb (default) or a profiled point-foot biped such as bolt")
    p.add_argument("--n", type=int, default=20, help="number of runs (20)")
    p.add_argument("--workers", type=int, default=1, help="worker processes (1: in-process)")
    p.add_argument("--scheduler", metavar="ADDR",
                   help="a Dask scheduler address, or 'local' for a LocalCluster")
    p.add_argument("--seed", type=int, default=0, help="the sweep's seed (0)")
    p.add_argument("--steps", type=int, default=20, help="steps per walk (20)")
    p.add_argument("--engine", default="mujoco", choices=("mujoco", "pinocchio"))
    p.add_argument("--speed", default="0.05:0.15", metavar="LO:HI",
                   help="forward speed command range [m/s] (0.05:0.15)")
    p.add_argument("--push", type=float, default=0.0, metavar="MAX",
                   help="largest push impulse [N s/kg], 0.1 s, random direction (0: none)")
    p.add_argument("--mass-error", type=float, default=0.0, metavar="E",
                   help="controller's masses +-E, CoMs +-E/10 m, seeded per run (0)")
    p.add_argument("--ground-mu", default="0.7", metavar="MU|LO:HI",
                   help="the ground's friction coefficient or its range (0.7)")
    p.add_argument("--sensors", default="default", choices=("default", "ideal"),
                   help="the robot's sensors and estimator (default) or the engine's state")
    p.add_argument("--terrain", default="flat", metavar="SPEC",
                   help="the ground: flat (default), rough:AMP[:SEED[:LENGTH]] [m], "
                        "slope:DEG[:HEADING_DEG] or step:DZ@D [m] (rough without SEED: each "
                        "run's seed)")
    p.add_argument("--motor-delay", type=int, default=0, metavar="TICKS",
                   help="torque commands applied TICKS control ticks late (0)")
    p.add_argument("--friction", default="0,0", metavar="COULOMB,VISCOUS",
                   help="joint friction in the engine [N m, N m s/rad] (0,0), e.g. 0.05,0.02")
    p.add_argument("--friction-compensation", type=float, default=0.0, metavar="F",
                   help="the controller adds F x the friction model at its joint rates (0)")
    p.add_argument("--trunk-path", action="store_true",
                   help="the gait with the horizontal trunk task and the per-step speed "
                        "integral at half its critical gain (aslb_coop.control.trunk_path)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    from coop_common.cli import add_force_argument

    add_force_argument(p)


def _range(text: str, flag: str) -> tuple[float, float]:
    import math

    from aslb_coop.errors import InputError

    try:
        parts = [float(x) for x in str(text).split(":")]
    except ValueError:
        parts = []
    if len(parts) == 1:
        parts *= 2
    if len(parts) != 2 or not all(math.isfinite(x) and x >= 0 for x in parts) or \
            parts[0] > parts[1]:
        raise InputError(f"{flag} '{text}': expected a number or LO:HI with 0 <= LO <= HI")
    return parts[0], parts[1]


def plot_success(summary: dict, out_dir) -> None:
    """``success_vs_<factor>.png``: the success rate per level of each varying factor."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = {"push_per_kg": "push [N s/kg]", "vx": "speed command [m/s]",
              "ground_mu": "ground friction coefficient"}
    for f, label in labels.items():
        stats = summary.get(f"by_{f}")
        if not stats:
            continue
        fig, ax = plt.subplots(figsize=(6, 3.5))
        x = [s[f] for s in stats]
        ax.plot(x, [100 * s["success_rate"] for s in stats], "o-")
        for xi, s in zip(x, stats, strict=True):
            ax.annotate(f"n={s['n']}", (xi, 100 * s["success_rate"]), fontsize=7,
                        textcoords="offset points", xytext=(0, -12), ha="center")
        ax.set(xlabel=label, ylabel="success [%]", ylim=(-5, 105),
               title=f"walk-sweep: {summary['robot']}, n = {summary['n']}")
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        fig.savefig(f"{out_dir}/success_vs_{f}.png", dpi=100)
        plt.close(fig)


def run(args: argparse.Namespace) -> int:
    import json
    import sys
    from pathlib import Path

    from aslb_coop.cli.walk_closed import parse_friction
    from aslb_coop.control.split_walk_robot import SplitWalkRobot
    from aslb_coop.control.walk_sweep import (
        COLUMNS,
        run_walk,
        sample_walk_specs,
        summarise_walks,
        walk_failed,
    )
    from coop_common.io import atomic_output_dir, check_output_dir
    from coop_common.pool import run_pool
    from coop_common.progress import ProgressLine
    from coop_common.rows import journaled, write_csv

    if args.robot != "aslb":
        SplitWalkRobot(args.robot)  # a point-foot biped with a profile, or one line, exit 2
    specs = sample_walk_specs(args.n, args.seed, args.robot, args.engine, args.steps,
                              _range(args.speed, "--speed"), args.push, args.mass_error,
                              args.sensors, _range(args.ground_mu, "--ground-mu"),
                              args.terrain, (args.motor_delay, *parse_friction(args.friction),
                                             args.friction_compensation), args.trunk_path)
    out = check_output_dir(Path(args.out), force=args.force)
    line = ProgressLine(total=len(specs), quiet=args.json)
    done: list[bool] = []

    def progress(on_row):
        def row_done(row: dict) -> None:
            on_row(row)
            done.append(bool(row.get("success")))
            line.update(f"walks, {sum(done)} succeeded", advance=True)
        return row_done

    with line:
        res = journaled(out, COLUMNS, lambda on_row: run_pool(
            specs, run_walk, walk_failed, args.workers, args.scheduler, progress(on_row)))
    summary = {**summarise_walks(res.rows), "robot": args.robot, "engine": args.engine,
               "n_planned": len(specs), "seed": args.seed, "interrupted": res.interrupted,
               "backend": res.backend, "sweep_wall_time_s": res.wall_time_s,
               "command": "aslb-coop walk-sweep " + " ".join(sys.argv[2:])}
    with atomic_output_dir(out, force=True) as tmp:  # checked above; the journal is ours
        write_csv(tmp / "results.csv", res.rows, COLUMNS)
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
        plot_success(summary, tmp)
    (out / "results.partial.csv").unlink(missing_ok=True)
    if args.json:
        print(json.dumps(summary, default=float))
    else:
        print(f"{summary['success']}/{summary['n']} walks succeeded "
              f"({100 * summary['success_rate']:.1f} %), {summary['falls']} falls, "
              f"{summary['errors']} errors; wrote {out}/")
    if res.interrupted:
        print("aslb-coop walk-sweep: interrupted; kept the finished runs", file=sys.stderr)
        return 130
    return 0
