"""Docking MPC solve times vs the paper (Sec. 9.2, Fig. 25: 0.05-0.1 s per NMPC trigger, 13.91 s
in total, MATLAB on an i7-4720HQ).

The figures come from the docking package's own benchmark (``bench(solvers, repeat)``:
closed-loop long-range runs per NMPC solver + proximity runs for the LMPC), run in-process and
found through the ``coop_toolkit.benchmarks`` entry point ``docking``; without it the section is
reported unavailable.
"""

from __future__ import annotations

import json
from importlib.metadata import entry_points
from typing import Any

PAPER: dict[str, Any] = {"nmpc_per_trigger_s": [0.05, 0.1], "nmpc_total_s": 13.91,
         "machine": "Intel Core i7-4720HQ @ 2.60 GHz, MATLAB 2019b"}
ENTRY_POINT_GROUP = "coop_toolkit.benchmarks"


def docking_benchmark():
    """The registered docking benchmark ``bench(solvers, repeat) -> dict``."""
    found = entry_points(group=ENTRY_POINT_GROUP, name="docking")
    if not found:
        raise RuntimeError(f"no '{ENTRY_POINT_GROUP}' entry point 'docking' (install uav_ugv)")
    return next(iter(found)).load()


def from_theirs(raw: dict[str, Any]) -> list[dict[str, Any]]:
    """Rows of :func:`table` from the docking benchmark's output (long-range per solver; the
    LMPC figures pool long-range and proximity runs, per LMPC size: Mu = 1 and the fine
    Mu = 3 over the pad)."""
    rows = []
    lm, lmf = raw.get("lmpc", {}), raw.get("lmpc_fine", {})
    for solver, r in raw.get("nmpc", {}).items():
        row = {"scenario": "long-range", "solver": solver,
               "docked": r.get("dock_time_s") is not None,
               "dock_time_s": r.get("dock_time_s"), "switch_time_s": r.get("switch_time_s"),
               "nmpc_count": r.get("triggers_per_run"), "nmpc_median_ms": r.get("median_ms"),
               "nmpc_max_ms": r.get("max_ms"), "nmpc_p90_ms": r.get("p90_ms"),
               "nmpc_p99_ms": r.get("p99_ms"), "nmpc_cpu_median_ms": r.get("cpu_median_ms"),
               "nmpc_total_s": r["total_ms_per_run"] / 1e3 if "total_ms_per_run" in r else None,
               "lmpc_count": lm.get("count"), "lmpc_median_ms": lm.get("median_ms"),
               "lmpc_max_ms": lm.get("max_ms"), "lmpc_fine_count": lmf.get("count"),
               "lmpc_fine_median_ms": lmf.get("median_ms"), "lmpc_fine_max_ms": lmf.get("max_ms")}
        if row["nmpc_median_ms"]:
            row["paper_over_ours_per_trigger"] = [1e3 * x / row["nmpc_median_ms"]
                                                  for x in PAPER["nmpc_per_trigger_s"]]
        if row["nmpc_total_s"]:
            row["paper_over_ours_total"] = PAPER["nmpc_total_s"] / row["nmpc_total_s"]
        rows.append(row)
    base = raw.get("nmpc", {}).get("ipopt", {}).get("median_ms")
    for row in rows:  # same-run speed-up over the IPOPT reference
        if base and row["nmpc_median_ms"]:
            row["ipopt_over_this_median"] = base / row["nmpc_median_ms"]
    return rows


def table(sec: dict[str, Any]) -> list[str]:
    """Text table of the docking section."""
    from aslb_coop.bench.report import text_table

    keys = ("scenario", "solver", "docked", "switch_time_s", "nmpc_count", "nmpc_median_ms",
            "nmpc_max_ms", "nmpc_total_s", "lmpc_count", "lmpc_median_ms", "lmpc_max_ms",
            "lmpc_fine_count", "lmpc_fine_median_ms")
    rows = [[s.get(k) for k in keys] for s in sec["scenarios"] if "unavailable" not in s]
    out = ["docking MPC solve time (paper: NMPC 50-100 ms per trigger, 13.91 s total, MATLAB)"]
    if rows:
        out += text_table(["scenario", "nlp solver", "docked", "switch s", "nmpc n", "nmpc med ms",
                       "nmpc max ms", "nmpc total s", "lmpc n", "lmpc med ms", "lmpc max ms",
                       "lmpc3 n", "lmpc3 med ms"],
                      rows)
    for s in sec["scenarios"]:
        r = s.get("paper_over_ours_per_trigger")
        if r:
            tot = s.get("paper_over_ours_total")
            out.append(f"  {s['scenario']} / {s['solver']}: the paper's NMPC time per trigger is "
                       f"{r[0]:.1f}-{r[1]:.1f}x our median"
                       + (f"; its 13.91 s total is {tot:.0f}x ours" if tot else ""))
    out += [f"  {s['scenario']} ({s.get('solver')}): unavailable ({s['unavailable']})"
            for s in sec["scenarios"] if "unavailable" in s]
    return out


def run(cfg) -> dict[str, Any]:
    """Docking section: both paper scenarios (``--quick`` runs each once)."""
    from aslb_coop.bench.runner import guarded

    bench = guarded(docking_benchmark)
    if not callable(bench):
        return bench
    repeat = 1 if cfg.quick else 3
    raw = bench(list(cfg.nmpc_solvers), repeat)
    sec = {"source": f"uav_ugv.bench.bench(solvers, repeat={repeat})", "raw": raw,
           "scenarios": from_theirs(raw), "paper": PAPER}
    sec["table"] = guarded(lambda: table(sec))
    if isinstance(sec["table"], dict):
        sec["table"] = [f"docking: {json.dumps(sec)[:300]}"]
    return sec
