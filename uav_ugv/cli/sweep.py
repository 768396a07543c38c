"""``uav-ugv sweep``: Monte Carlo sweep of randomised docking scenarios with faults.

Writes ``DIR/results.csv`` (one row per scenario), ``DIR/summary.json``, ``DIR/summary.md``,
``DIR/specs.json`` and ``DIR/success_vs_delay.png`` / ``DIR/success_vs_loss.png`` (plus
``success_vs_<fault>.png`` for noise, wind or rover manoeuvres when they vary).  While running,
every finished row is appended to ``DIR/results.partial.csv``, so an interrupted (Ctrl-C,
killed) sweep keeps them; on Ctrl-C the outputs are written from the rows finished so far and
the exit code is 130.
"""

from __future__ import annotations

import argparse

FAULT_FLAGS = (
    ("delay", "neighbour-state delay [s]"),
    ("loss", "packet-loss probability in [0, 1)"),
    ("noise", "state-estimate noise sigma [m] (angles 0.1 rad per m)"),
    ("wind", "gust force bound [N]"),
    ("rover-accel", "rover speed-change rate [m/s^2]"),
    ("rover-turns", "rover turn-manoeuvre yaw rate [rad/s]"),
    ("wind-steady", "steady wind magnitude [N], random horizontal direction per scenario"),
)


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got '{text}'") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {v}")
    return v


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--n", type=_positive_int, default=20, help="number of scenarios (20)")
    p.add_argument("--workers", type=_positive_int, default=2,
                   help="local worker processes, or LocalCluster workers (--scheduler local) (2)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="Dask scheduler address (tcp://host:8786), or 'local' for a LocalCluster")
    p.add_argument("--seed", type=int, default=0, help="seed of the scenario draws (0)")
    g = p.add_argument_group("fault levels: SPEC is V, LO:HI (uniform) or A,B,C (choice)")
    for name, help_ in FAULT_FLAGS:
        g.add_argument(f"--{name}", metavar="SPEC", help=help_)
    g.add_argument("--faults", metavar="'NAME=SPEC ...'",
                   help="all levels in one string, e.g. 'delay=0,0.1,0.2,0.3 loss=0:0.5'")
    g.add_argument("--terrain", metavar="SPECS",
                   help="flat | rough:AMPLITUDE:WAVELENGTH, or a comma list to choose from")
    g.add_argument("--no-predict", action="store_true",
                   help="hold the newest rover message instead of predicting it forward")
    s = p.add_argument_group("random starts")
    s.add_argument("--max-range", type=float, default=20.0, help="max start distance [m] (20)")
    s.add_argument("--max-speed", type=float, default=1.0, help="max rover speed [m/s] (1)")
    s.add_argument("--max-yaw-rate", type=float, default=0.2,
                   help="max constant rover yaw rate [rad/s] (0.2)")
    s.add_argument("--duration", type=float, help="fixed simulated time [s] (default: by range)")
    from uav_ugv.cli.setup_flags import add_setup_arguments

    add_setup_arguments(p)
    p.add_argument("--min-success", type=float,
                   help="exit 1 when the success rate is below this fraction")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    from coop_common.cli import add_force_argument

    add_force_argument(p)


def run(args: argparse.Namespace) -> int:
    import json
    import sys
    from pathlib import Path

    from coop_common.io import atomic_output_dir, check_output_dir
    from coop_common.rows import journaled
    from uav_ugv.cli.setup_flags import parse_setup, split_setup_items
    from uav_ugv.errors import ScenarioError
    from uav_ugv.sweep.report import COLUMNS, markdown, plot_success, summarise, write_csv
    from uav_ugv.sweep.run import Progress, run_sweep
    from uav_ugv.sweep.space import FaultSpace, SamplingConfig, sample_specs
    from uav_ugv.vehicles.params import QuadParams
    from uav_ugv.world.faults import FaultConfig
    from uav_ugv.world.wind import check_wind_holdable

    for name in ("max_range", "max_speed", "max_yaw_rate"):
        v = getattr(args, name)
        if not (v >= 0 and v < float("inf")):
            raise ScenarioError(f"--{name.replace('_', '-')} must be finite and >= 0, got {v}")
    if args.duration is not None and not (0 < args.duration < float("inf")):
        raise ScenarioError(f"--duration must be > 0, got {args.duration}")
    if args.min_success is not None and not 0 <= args.min_success <= 1:
        raise ScenarioError(f"--min-success must be in [0, 1], got {args.min_success}")
    if args.max_range < 1.0:
        raise ScenarioError(f"--max-range must be >= 1 m, got {args.max_range}")
    levels = {n: getattr(args, n.replace("-", "_")) for n, _ in FAULT_FLAGS}
    levels["terrain"] = args.terrain
    faults_text, setup_items = split_setup_items(args.faults)
    setup = parse_setup(args, setup_items)
    space = FaultSpace.parse(levels, faults_text, predict=not args.no_predict)
    worst = FaultConfig(
        wind_n=space.levels["wind_n"].extremes[1] if "wind_n" in space.levels else 0.0,
        wind_steady=(space.wind_steady.extremes[1] if space.wind_steady else 0.0, 0.0, 0.0))
    qpar = QuadParams.from_urdf()
    check_wind_holdable(worst, qpar.mass, qpar.g, qpar.f_max, qpar.tilt_max)
    cfg = SamplingConfig(max_range_m=args.max_range, max_rover_speed=args.max_speed,
                         max_rover_yaw_rate=args.max_yaw_rate, duration_s=args.duration,
                         altitude_m=(1.0, min(4.0, args.max_range)))
    specs = sample_specs(args.n, args.seed, space, cfg, setup)

    out = check_output_dir(Path(args.out), force=args.force)
    res = journaled(out, COLUMNS, lambda on_row: run_sweep(
        specs, workers=args.workers, scheduler=args.scheduler, on_row=on_row,
        progress=Progress(len(specs), enabled=False if args.json else None)))
    journal_path = out / "results.partial.csv"

    meta = {
        "interrupted": res.interrupted, "backend": res.backend, "seed": args.seed,
        "faults": space.describe(), "setup": setup.describe(),
        "sweep_wall_time_s": res.wall_time_s,
        "sampling": {"max_range_m": cfg.max_range_m, "max_rover_speed": cfg.max_rover_speed,
                     "max_rover_yaw_rate": cfg.max_rover_yaw_rate,
                     "duration_s": cfg.duration_s, "altitude_m": list(cfg.altitude_m)},
        "command": "uav-ugv sweep " + " ".join(sys.argv[2:] if len(sys.argv) > 2 else []),
    }
    summary = summarise(res.rows, n_planned=len(specs), **meta)
    with atomic_output_dir(out, force=True) as tmp:  # checked above; the journal is ours
        write_csv(tmp / "results.csv", res.rows)
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        (tmp / "specs.json").write_text(json.dumps([s.to_dict() for s in specs]) + "\n")
        (tmp / "summary.md").write_text(markdown(summary) + "\n")
        plot_success(summary, tmp)
    journal_path.unlink(missing_ok=True)

    if args.json:
        print(json.dumps(summary))
    else:
        fe = summary["final_error_p95_m"]
        print(f"{summary['docked']}/{summary['n']} docked ({100 * summary['success_rate']:.1f} %),"
              f" {summary['errors']} errors, final error p95 "
              f"{'n/a' if fe is None else f'{100 * fe:.2f} cm'}, solver failures "
              f"{summary['solver_failures']['total']}; wrote {out}/")
    if res.interrupted:
        print("uav-ugv sweep: interrupted; kept the finished rows", file=sys.stderr)
        return 130
    if args.min_success is not None and summary["success_rate"] < args.min_success:
        return 1
    return 0
