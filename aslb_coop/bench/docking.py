"""Docking MPC solve times vs the paper (Sec. 9.2, Fig. 25: 0.05-0.1 s per NMPC trigger, 13.91 s
in total, MATLAB on an i7-4720HQ).

Source of the figures, in order of preference: ``benchmarks/bench_docking.py`` (the docking
engineer's benchmark, reused not duplicated: ``bench(solvers, repeat)``, closed-loop long-range
runs per NMPC solver + proximity runs for the LMPC), else the documented
``uav-ugv dock --scenario NAME --json`` output (``nmpc_solve_ms`` {median, max, total, count},
``lmpc_solve_ms`` {median, max, count}, ``docked``), run in a subprocess.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

PAPER: dict[str, Any] = {"nmpc_per_trigger_s": [0.05, 0.1], "nmpc_total_s": 13.91,
         "machine": "Intel Core i7-4720HQ @ 2.60 GHz, MATLAB 2019b"}
SCENARIOS = ("proximity", "long-range")
BENCH_FILE = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_docking.py"


def _their_benchmark():
    """``bench`` of ``benchmarks/bench_docking.py``, or None."""
    if not BENCH_FILE.is_file():
        return None
    spec = importlib.util.spec_from_file_location("bench_docking", BENCH_FILE)
    if spec is None or spec.loader is None:
        return None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return getattr(mod, "bench", None)


def dock_cli(scenario: str, duration: float | None, solver: str | None = None,
             timeout: float = 900) -> dict[str, Any]:
    """``uav-ugv dock --scenario S --json [--solver X]`` in a subprocess; its JSON + wall time."""
    cmd = [sys.executable, "-m", "uav_ugv", "dock", "--scenario", scenario, "--json"]
    if solver is not None:
        cmd += ["--solver", solver]
    if duration is not None:
        cmd += ["--duration", str(duration)]
    import time

    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    wall = time.perf_counter() - t0
    if proc.returncode not in (0, 1):  # 1 = ran but did not dock: still timed
        last = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"uav-ugv dock exited {proc.returncode}: {last}")
    res = json.loads(proc.stdout)
    res["wall_s"] = wall
    return res


def summarise(name: str, res: dict[str, Any], solver: str | None = None) -> dict[str, Any]:
    """The figures compared with the paper, from one dock result."""
    n = res.get("nmpc_solve_ms") or {}
    lm = res.get("lmpc_solve_ms") or {}
    out = {
        "scenario": name,
        "solver": solver or "default",
        "switch_time_s": res.get("switch_time_s"),
        "docked": res.get("docked"),
        "dock_time_s": res.get("dock_time_s"),
        "nmpc_median_ms": n.get("median"),
        "nmpc_max_ms": n.get("max"),
        "nmpc_total_s": None if n.get("total") is None else n["total"] / 1e3,
        "nmpc_count": n.get("count"),
        "lmpc_median_ms": lm.get("median"),
        "lmpc_max_ms": lm.get("max"),
        "lmpc_count": lm.get("count"),
        "wall_s": res.get("wall_s"),
    }
    med = out["nmpc_median_ms"]
    if med:
        out["paper_over_ours_per_trigger"] = [1e3 * PAPER["nmpc_per_trigger_s"][0] / med,
                                              1e3 * PAPER["nmpc_per_trigger_s"][1] / med]
    if out["nmpc_total_s"]:
        out["paper_over_ours_total"] = PAPER["nmpc_total_s"] / out["nmpc_total_s"]
    return out


def from_theirs(raw: dict[str, Any]) -> list[dict[str, Any]]:
    """Rows of :func:`table` from ``bench_docking.bench`` output (long-range per solver; the
    LMPC figures pool long-range and proximity runs)."""
    rows = []
    lm = raw.get("lmpc", {})
    for solver, r in raw.get("nmpc", {}).items():
        row = {"scenario": "long-range", "solver": solver,
               "docked": r.get("dock_time_s") is not None,
               "dock_time_s": r.get("dock_time_s"), "switch_time_s": r.get("switch_time_s"),
               "nmpc_count": r.get("triggers_per_run"), "nmpc_median_ms": r.get("median_ms"),
               "nmpc_max_ms": r.get("max_ms"), "nmpc_p90_ms": r.get("p90_ms"),
               "nmpc_p99_ms": r.get("p99_ms"), "nmpc_cpu_median_ms": r.get("cpu_median_ms"),
               "nmpc_total_s": r["total_ms_per_run"] / 1e3 if "total_ms_per_run" in r else None,
               "lmpc_count": lm.get("count"), "lmpc_median_ms": lm.get("median_ms"),
               "lmpc_max_ms": lm.get("max_ms")}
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
    from .report import _table

    keys = ("scenario", "solver", "docked", "switch_time_s", "nmpc_count", "nmpc_median_ms",
            "nmpc_max_ms", "nmpc_total_s", "lmpc_count", "lmpc_median_ms", "lmpc_max_ms")
    rows = [[s.get(k) for k in keys] for s in sec["scenarios"] if "unavailable" not in s]
    out = ["docking MPC solve time (paper: NMPC 50-100 ms per trigger, 13.91 s total, MATLAB)"]
    if rows:
        out += _table(["scenario", "nlp solver", "docked", "switch s", "nmpc n", "nmpc med ms",
                       "nmpc max ms", "nmpc total s", "lmpc n", "lmpc med ms", "lmpc max ms"],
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
    """Docking section: both paper scenarios (``--quick`` shortens them)."""
    from .runner import guarded

    theirs = guarded(_their_benchmark)
    if callable(theirs):
        repeat = 1 if cfg.quick else 3
        raw = theirs(list(cfg.nmpc_solvers), repeat)
        sec = {"source": f"benchmarks/bench_docking.py bench(solvers, repeat={repeat})",
               "raw": raw, "scenarios": from_theirs(raw)}
    else:
        runs = [("proximity", None)] + [("long-range", s) for s in cfg.nmpc_solvers]
        sec = {"source": "uav-ugv dock --json", "scenarios": []}
        for scen, solver in runs:
            r = guarded(lambda a=scen, b=solver: summarise(
                a, dock_cli(a, cfg.docking_duration_s, b), b))
            r.setdefault("scenario", scen)
            r.setdefault("solver", solver or "default")
            sec["scenarios"].append(r)
    sec["paper"] = PAPER
    if "table" not in sec and "scenarios" in sec:
        sec["table"] = guarded(lambda: table(sec))
        if isinstance(sec["table"], dict):
            sec["table"] = [f"docking: {json.dumps(sec)[:300]}"]
    return sec
