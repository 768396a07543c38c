"""Docking outcomes against the LMPC's QP tolerance: the first ``--n`` scenarios of a sweep
(``uav_ugv.sweep.space.sample_specs``, the sweep's own draws) run once per ProxSuite
``eps_abs``; reports each setting's outcomes and, against the first, the runs whose outcome
changed and the largest change of the final error [m] and of the dock time [s].  Usage:

    python scripts/dock_solver_settings.py [--n 20] [--seed 0] [--eps 1e-6,1e-9]
        [--faults "delay=0.2 loss=0.3 noise=0.01 wind=1 wind-steady=3 terrain=rough:0.02:1"]
        [--workers 2] [--json]

``--faults`` takes the sweep's ``--faults`` text (``uav-ugv sweep --help``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from functools import partial

from uav_ugv.errors import UavUgvError
from uav_ugv.sim import SimConfig
from uav_ugv.sweep.run import run_one, simulate_spec
from uav_ugv.sweep.space import FaultSpace, ScenarioSpec, sample_specs


def run_case(job: tuple[ScenarioSpec, float]) -> dict:
    """One sweep row of ``spec`` with the LMPC's ProxSuite ``eps_abs`` replaced."""
    spec, eps = job
    cfg = SimConfig()
    cfg.governor.lmpc = replace(cfg.governor.lmpc, eps_abs=eps)
    return run_one(spec, simulate=partial(simulate_spec, config=cfg))


def _gap(a: dict, b: dict, key: str) -> float:
    x, y = float(a[key]), float(b[key])
    if math.isnan(x) or math.isnan(y):  # NaN: not docked / not measured
        return 0.0 if math.isnan(x) and math.isnan(y) else math.inf
    return abs(x - y)


def compare(rows: dict[float, list[dict]]) -> list[dict]:
    """Per setting: docked count, outcomes and the changes against the first setting."""
    out = []
    ref = next(iter(rows.values()))
    for eps, rs in rows.items():
        pairs = list(zip(rs, ref, strict=True))
        outcomes: dict[str, int] = {}
        for r in rs:
            outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
        out.append({
            "eps_abs": eps, "n": len(rs), "docked": sum(bool(r["docked"]) for r in rs),
            "outcomes": outcomes, "errors": sum(r["status"] == "error" for r in rs),
            "changed_outcomes": [r["index"] for r, q in pairs if r["outcome"] != q["outcome"]],
            "final_error_change_max_m": max(_gap(r, q, "final_error_m") for r, q in pairs),
            "dock_time_change_max_s": max(_gap(r, q, "dock_time_s") for r, q in pairs),
        })
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=20)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--eps", default="1e-6,1e-9", help="ProxSuite eps_abs values, comma-separated")
    p.add_argument("--faults", default="", help="the sweep's --faults text")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    try:
        eps = [float(e) for e in a.eps.split(",")]
        if len(eps) < 2 or not all(0 < e < 1 for e in eps):
            raise ValueError
    except ValueError:
        print(f"dock_solver_settings: --eps needs two or more values in (0, 1), got '{a.eps}'",
              file=sys.stderr)
        return 2
    if a.workers < 1:
        print(f"dock_solver_settings: --workers must be >= 1, got {a.workers}", file=sys.stderr)
        return 2
    try:
        specs = sample_specs(a.n, a.seed, FaultSpace.parse({}, a.faults))
    except UavUgvError as exc:
        print(f"dock_solver_settings: {exc}", file=sys.stderr)
        return 2
    jobs = [(s, e) for e in eps for s in specs]
    if a.workers == 1:
        flat = [run_case(j) for j in jobs]
    else:
        with ProcessPoolExecutor(a.workers) as pool:
            flat = list(pool.map(run_case, jobs))
    rows = {e: flat[i * len(specs):(i + 1) * len(specs)] for i, e in enumerate(eps)}
    res = {"n": a.n, "seed": a.seed, "faults": a.faults, "settings": compare(rows)}
    if a.json:
        print(json.dumps(res, indent=1))
    else:
        for s in res["settings"]:
            print(f"eps_abs {s['eps_abs']:.0e}: {s['docked']}/{s['n']} docked {s['outcomes']}, "
                  f"{len(s['changed_outcomes'])} outcomes changed, final error "
                  f"+-{s['final_error_change_max_m'] * 1e3:.3g} mm, dock time "
                  f"+-{s['dock_time_change_max_s']:.3g} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
