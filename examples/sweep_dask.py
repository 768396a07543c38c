"""A Monte Carlo docking sweep on a Dask ``LocalCluster`` (2 worker processes on this machine).

Shows: ``uav_ugv.sample_specs`` (N random starts and fault levels from one seed;
``uav_ugv.FaultSpace.parse`` takes the CLI's level syntax: a number, LO:HI or A,B,C), then
``uav_ugv.run_sweep(specs, scheduler=ADDRESS)``: any Dask scheduler address works, so the same
call runs on a cluster of machines (``uav-ugv sweep --scheduler tcp://HOST:8786``).  Each row is
one run: its inputs, outcome, dock time, final error and solver timings.

Run::

    python examples/sweep_dask.py [N] [MAX_RANGE_M]     # default: 6 runs within 8 m
"""

from __future__ import annotations

import sys

from dask.distributed import LocalCluster

import uav_ugv


def main(argv: list[str]) -> int:
    n = int(argv[0]) if argv else 6
    max_range = float(argv[1]) if len(argv) > 1 else 8.0
    faults = uav_ugv.FaultSpace.parse({"delay": "0:0.05", "loss": "0,0.1"})
    sampling = uav_ugv.SamplingConfig(max_range_m=max_range, max_rover_speed=0.6)
    specs = uav_ugv.sample_specs(n, seed=0, faults=faults, cfg=sampling)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      host="127.0.0.1", dashboard_address=None) as cluster:
        print(f"Dask scheduler {cluster.scheduler_address}, 2 workers, {n} runs")
        run = uav_ugv.run_sweep(specs, workers=2, scheduler=cluster.scheduler_address)
    rows = sorted(run.rows, key=lambda r: r["index"])
    for r in rows:
        print(f"  run {r['index']}: {r['status']:8s} docked={bool(r['docked'])!s:5s} "
              f"dock time {r['dock_time_s']:6.2f} s, final error {r['final_error_m']:.3f} m, "
              f"delay {r['delay_s']:.3f} s, loss {r['loss_prob']:.1f}, on {r['worker']}")
    docked = sum(bool(r["docked"]) for r in rows)
    print(f"docked {docked}/{len(rows)} in {run.wall_time_s:.1f} s ({run.backend})")
    return 0 if len(rows) == n and not any(r["status"] == "error" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
