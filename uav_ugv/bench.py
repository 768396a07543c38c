"""NMPC / LMPC solve times of the docking controller (targets: NMPC median <= 5 ms per
trigger, LMPC median <= 0.5 ms).

``python -m uav_ugv.bench [--solvers rti,ipopt] [--repeat 3] [--json]``; ``aslb-coop bench``
runs :func:`bench` in-process through the ``coop_toolkit.benchmarks`` entry point ``docking``.

Closed-loop timings: the long-range scenario (NMPC triggers + LMPC) and proximity (LMPC only)
are simulated ``--repeat`` times per NMPC solver; the medians of the per-call times are reported
(first NMPC trigger, a cold start, included), as wall time and as thread CPU time (the latter is
what an idle core would see; on a shared machine wall time includes waiting for the CPU).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np


def bench(solvers: list[str], repeat: int) -> dict:
    """Closed-loop NMPC timings per solver (long-range) and LMPC timings (all runs) [ms]."""
    from uav_ugv.control.governor import GovernorConfig
    from uav_ugv.control.nmpc import NmpcConfig
    from uav_ugv.sim import SimConfig, simulate
    from uav_ugv.world.scenarios import make_scenario

    out: dict = {"machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                             "processor": platform.processor() or platform.machine()},
                 "nmpc": {}, "lmpc": {}}
    lm_all, lmc_all, mv_all = [], [], []
    for solver in solvers:
        nm, nmc, sw, dt = [], [], [], []
        for _ in range(repeat):
            cfg = SimConfig(governor=GovernorConfig(nmpc=NmpcConfig(solver=solver)))
            t0 = time.perf_counter()
            res = simulate(make_scenario("long-range"), cfg)
            wall = time.perf_counter() - t0
            nm.append(res.nmpc_solve_ms)
            nmc.append(res.nmpc_cpu_ms)
            lm_all.append(res.lmpc_solve_ms)
            lmc_all.append(res.lmpc_cpu_ms)
            mv_all.append(res.lmpc_moves)
            sw.append(res.switch_time)
            dt.append(res.dock_time)
        allnm = np.concatenate(nm)
        allc = np.concatenate(nmc)
        out["nmpc"][solver] = {
            "median_ms": float(np.median(allnm)), "p90_ms": float(np.percentile(allnm, 90)),
            "p99_ms": float(np.percentile(allnm, 99)),
            "max_ms": float(allnm.max()), "total_ms_per_run": float(allnm.sum() / repeat),
            "cpu_median_ms": float(np.median(allc)), "cpu_p90_ms": float(np.percentile(allc, 90)),
            "cpu_total_ms_per_run": float(allc.sum() / repeat),
            "triggers_per_run": int(allnm.size // repeat), "switch_time_s": sw[0],
            "dock_time_s": dt[0], "sim_wall_s_last_run": wall}
    for _ in range(repeat):
        res = simulate(make_scenario("proximity"))
        lm_all.append(res.lmpc_solve_ms)
        lmc_all.append(res.lmpc_cpu_ms)
        mv_all.append(res.lmpc_moves)
    lm, lmc, mv = (np.concatenate(a) for a in (lm_all, lmc_all, mv_all))
    # per LMPC size: the paper's Mu (far phase and approach) and the fine one over the pad;
    # samples without an LMPC solve (fallbacks, idle after touchdown: moves 0) are left out
    mu = GovernorConfig().lmpc.control_horizon
    for key, sel in (("lmpc", mv == mu), ("lmpc_fine", (mv > 0) & (mv != mu))):
        a, c = lm[sel], lmc[sel]
        out[key] = ({"median_ms": float(np.median(a)), "p90_ms": float(np.percentile(a, 90)),
                     "max_ms": float(a.max()), "count": int(a.size),
                     "cpu_median_ms": float(np.median(c)),
                     "cpu_p90_ms": float(np.percentile(c, 90)),
                     "moves": int(mv[sel][0])} if a.size else {"count": 0})
    out["load_average"] = os.getloadavg()
    from coop_common.codegen import builds

    out["codegen"] = builds()  # compiled-code builds and cache hits (not in the solve times)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solvers", default="rti,ipopt,sqpmethod,gn-proxqp")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    res = bench([s for s in a.solvers.split(",") if s], a.repeat)
    if a.json:
        print(json.dumps(res, indent=2))
    else:
        for s, r in res["nmpc"].items():
            print(f"NMPC {s:>10}: median {r['median_ms']:.2f} ms, p90 {r['p90_ms']:.2f} ms, "
                  f"max {r['max_ms']:.2f} ms, {r['triggers_per_run']} triggers, total "
                  f"{r['total_ms_per_run']:.0f} ms per run | CPU median {r['cpu_median_ms']:.2f}"
                  f" ms, p90 {r['cpu_p90_ms']:.2f} ms, total {r['cpu_total_ms_per_run']:.0f} ms")
        for key in ("lmpc", "lmpc_fine"):
            r = res[key]
            if r["count"]:
                print(f"LMPC Mu = {r['moves']}: median {r['median_ms']:.3f} ms, p90 "
                      f"{r['p90_ms']:.3f} ms, max {r['max_ms']:.2f} ms over {r['count']} solves"
                      f" | CPU median {r['cpu_median_ms']:.3f} ms, p90 {r['cpu_p90_ms']:.3f} ms")
        print(f"load average during the run: {res['load_average']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
