"""``uav-ugv dock``: simulate the quadcopter docking on the moving rover (NMPC + LMPC).

Writes DIR/dock.npz, DIR/summary.json and the PNGs of Figures 19-25; ``--json`` prints the
summary.  Exit 0 when docked, 1 when not, 2 on bad input.  Vectors starting with a minus sign
are read as written (``--quad-start -3,2,-1``, or ``--quad-start=-3,2,-1``).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import cast


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenario", default="proximity",
                   help="proximity | long-range | custom (default proximity)")
    p.add_argument("--quad-start", metavar="X,Y,Z", help="quad start [m] (NED, z down)")
    p.add_argument("--rover-start", metavar="X,Y,PSI", help="rover start [m, m, rad]")
    p.add_argument("--rover-speed", type=float, metavar="V", help="rover speed [m/s]")
    p.add_argument("--rover-yaw-rate", type=float, metavar="W", help="rover yaw rate [rad/s]")
    p.add_argument("--duration", type=float, metavar="T", help="simulated time [s]")
    p.add_argument("--solver", default="rti",
                   help="NMPC solver: rti (default) | ipopt | sqpmethod | gn-proxqp")
    p.add_argument("--out", metavar="DIR", help="output folder (dock.npz, summary.json, PNGs)")
    from coop_common.cli import add_force_argument

    add_force_argument(p)
    p.add_argument("--no-plots", action="store_true", help="skip the PNGs")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument("--html", metavar="FILE", help="also export a self-contained 3D replay")
    f = p.add_argument_group("faults")
    f.add_argument("--delay", type=float, default=0.0, metavar="SECONDS",
                   help="latency of the rover -> quad state messages [s]")
    f.add_argument("--loss", type=float, default=0.0, metavar="P", help="packet loss prob.")
    f.add_argument("--noise", type=float, default=0.0, metavar="SIGMA",
                   help="state-estimate noise std [m] (scaled per component)")
    f.add_argument("--wind", type=float, default=0.0, metavar="N", help="gust force bound [N]")
    f.add_argument("--rover-accel", type=float, default=0.0, metavar="A",
                   help="rover speed changes [m/s^2]")
    f.add_argument("--rover-turns", type=float, default=0.0, metavar="W",
                   help="rover random turns of this yaw rate [rad/s]")
    f.add_argument("--wind-steady", metavar="FX,FY,FZ",
                   help="steady wind force on the quad [N] (NED), added to the gusts")
    f.add_argument("--terrain", default="flat", metavar="SPEC",
                   help="flat | rough:AMPLITUDE:WAVELENGTH [m] (seeded by --seed)")
    f.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the fault streams")
    from uav_ugv.cli.setup_flags import add_setup_arguments

    add_setup_arguments(p)


def run(args: argparse.Namespace) -> int:
    import json
    import math
    import tempfile
    from pathlib import Path

    from coop_common.io import atomic_output_dir, check_output_dir, check_output_file
    from uav_ugv.cli.setup_flags import parse_setup
    from uav_ugv.errors import ScenarioError
    from uav_ugv.vehicles.params import QuadParams
    from uav_ugv.world.faults import FaultConfig
    from uav_ugv.world.scenarios import make_scenario, parse_vector
    from uav_ugv.world.terrain import parse_terrain
    from uav_ugv.world.wind import check_wind_holdable

    if args.out:
        check_output_dir(args.out, force=args.force)
    if args.html:
        check_output_file(args.html)
    for name in ("rover_speed", "rover_yaw_rate", "duration"):
        v = getattr(args, name)
        if v is not None and not math.isfinite(v):
            raise ScenarioError(f"--{name.replace('_', '-')} must be finite, got {v}")
    if args.duration is not None and args.duration <= 0:
        raise ScenarioError(f"--duration must be > 0 s, got {args.duration}")
    viz_export: Callable[..., object] | None = None
    if args.html:
        try:
            from uav_ugv.views import export_dock_html as viz_export
        except ImportError as err:
            raise ScenarioError(f"--html needs uav_ugv.views.export_dock_html ({err})") from None
    qs = parse_vector(args.quad_start, 3, "--quad-start") if args.quad_start else None
    rs = parse_vector(args.rover_start, 3, "--rover-start") if args.rover_start else None
    scenario = make_scenario(args.scenario, qs, rs, args.rover_speed, args.rover_yaw_rate,
                             args.duration)
    ws = cast("tuple[float, float, float]", parse_vector(args.wind_steady, 3, "--wind-steady")
              if args.wind_steady else (0.0, 0.0, 0.0))
    faults = FaultConfig(delay_s=args.delay, loss_prob=args.loss, noise_sigma=args.noise,
                         wind_n=args.wind, rover_accel=args.rover_accel,
                         rover_yaw_rate=args.rover_turns, seed=args.seed, wind_steady=ws,
                         terrain=args.terrain)
    parse_terrain(faults.terrain, faults.seed)
    setup = parse_setup(args)
    qpar = QuadParams.from_urdf()
    check_wind_holdable(faults, qpar.mass, qpar.g, qpar.f_max, qpar.tilt_max)
    from uav_ugv.control.governor import (
        GovernorConfig,  # heavy imports (CasADi, ProxSuite) after validation
    )
    from uav_ugv.control.nmpc import SOLVERS, NmpcConfig
    from uav_ugv.sim import SimConfig, simulate

    if args.solver not in SOLVERS:
        raise ScenarioError(f"unknown --solver '{args.solver}' (choose {', '.join(SOLVERS)})")
    cfg = SimConfig(governor=GovernorConfig(nmpc=NmpcConfig(solver=args.solver)),
                    camera=setup.camera, ground_effect=setup.ground_effect,
                    cooperative_rover=setup.cooperative_rover)
    res = simulate(scenario, cfg, faults)
    summary = res.summary()
    from coop_common.codegen import builds

    summary["codegen"] = builds()  # compiled-code builds / cache hits, apart from solve times
    if args.out:
        from uav_ugv.results import read_npz, write_npz, write_summary

        with atomic_output_dir(args.out, force=args.force) as tmp:
            write_npz(res, tmp / "dock.npz", summary)
            write_summary(summary, tmp / "summary.json")
            if not args.no_plots:
                from uav_ugv.plots import plot_all

                plot_all(read_npz(tmp / "dock.npz"), tmp)
    if viz_export is not None:
        if args.out:
            viz_export(Path(args.out) / "dock.npz", args.html)
        else:
            from uav_ugv.results import write_npz

            with tempfile.TemporaryDirectory(prefix="uav-ugv-dock-") as td:
                write_npz(res, Path(td) / "dock.npz", summary)
                viz_export(Path(td) / "dock.npz", args.html)
    if args.json:
        print(json.dumps(summary))
    else:
        e = summary["final_position_error"]
        st = summary["switch_time_s"]
        print(f"{scenario.name}: {'docked' if res.docked else 'NOT docked'}"
              f"{f' at {res.dock_time:.2f} s' if res.docked else ''}; switch "
              f"{'never' if st is None else f'{st:.2f} s'}; final error "
              f"[{e[0]:+.4f}, {e[1]:+.4f}, {e[2]:+.4f}] m; min clearance "
              f"{summary['min_clearance_m']:.4f} m; {_touchdown_text(summary)}; NMPC median "
              f"{summary['nmpc_solve_ms']['median'] or 0:.2f} ms x "
              f"{summary['nmpc_solve_ms']['count']}; LMPC median "
              f"{summary['lmpc_solve_ms']['median']:.3f} ms"
              + (f"; wrote {args.out}/" if args.out else ""))
    return 0 if res.docked else 1


def _touchdown_text(summary: dict) -> str:
    td = summary["touchdown"]
    if td is None:
        return "no touchdown"
    return (f"touchdown at {td['time_s']:.2f} s, {td['vertical_speed_mps']:.3f} m/s vertical, "
            f"{td['horizontal_speed_mps']:.3f} m/s horizontal"
            + (", slid off" if summary["slid_off"] else "")
            + f", go-arounds {summary['go_arounds']}"
            + (f" ({summary['relaunches']} lift-offs after landing off the centre, "
               f"{len(summary['touchdowns'])} touchdowns)" if summary["relaunches"] else ""))
