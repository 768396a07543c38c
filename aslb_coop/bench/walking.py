"""ASLB walking QPs (paper Sec. 5-6): solve time of each QP and of a whole step; ProxSuite vs OSQP.

A walk of ``cfg.walking_steps`` steps runs with the planner's own solver while every
``solve_qp`` call is recorded (:func:`aslb_coop.bench.qp_backends.record_qps`) and every
``plan_step`` call is timed (the whole step: the contact-horizon search, swing and force QPs
and their assembly). Each recorded QP type (named by the planner function that posed it) then
gets its planner solve times, and a sample of its problems is re-solved by ProxSuite dense,
ProxSuite sparse and OSQP (setup + solve each) to compare time and accuracy on the SAME problems
(the planner's own backend is ProxSuite, and DAQP for the force QP).
The issue's target: planning one step in less than one sample period (50 ms).
"""

from __future__ import annotations

import inspect
import time
from typing import Any

import numpy as np

from aslb_coop.bench.qp_backends import BACKENDS, compare, record_qps, unpack
from coop_common.qp import SOLVED_STATUSES

SAMPLE_PERIOD_MS = 50.0


def _walk_callable():
    """``aslb_coop.walking.walk.walk`` and its module."""
    from aslb_coop.walking import walk as walk_mod

    return walk_mod.walk, walk_mod


def _run_walk(steps: int):
    """Run the walk; per-``plan_step`` wall times [ms] and the recorded QPs."""
    walk, mod = _walk_callable()
    from aslb_coop.walking.config import WalkConfig

    step_ms: list[float] = []
    original = getattr(mod, "plan_step", None)

    def timed(*a, **k):
        t0 = time.perf_counter()
        try:
            return original(*a, **k)
        finally:
            step_ms.append(1e3 * (time.perf_counter() - t0))

    params = inspect.signature(walk).parameters
    kwargs = {"steps": steps} if "steps" in params else {}
    args = (WalkConfig(),) if params and next(iter(params)) in ("cfg", "config") else ()
    from aslb_coop.errors import CoopError

    if original is not None:
        mod.plan_step = timed
    failure = None
    try:
        with record_qps() as rec:
            t0 = time.perf_counter()
            try:
                walk(*args, **kwargs)
            except CoopError as err:  # a failed step: keep the timings of what ran
                failure = f"{type(err).__name__}: {err}"
            total_ms = 1e3 * (time.perf_counter() - t0)
    finally:
        if original is not None:
            mod.plan_step = original
    return step_ms, total_ms, rec.qps, failure


def run(cfg) -> dict[str, Any]:
    """Walking section."""
    step_ms, total_ms, qps, failure = _run_walk(cfg.walking_steps)
    by_type: dict[str, list] = {}
    for q in qps:
        by_type.setdefault(q.name, []).append(q)
    per_sample = 3 if cfg.quick else 6
    budget_s = 20.0 if cfg.quick else 150.0  # re-solving stops when this is spent
    t_start = time.perf_counter()
    types: dict[str, Any] = {}
    for name, lst in by_type.items():
        solved = [q for q in lst if q.status in SOLVED_STATUSES]
        pick = (solved or lst)
        idx = np.linspace(0, len(pick) - 1, min(per_sample, len(pick))).round().astype(int)
        comps = []
        for i in sorted(set(idx)):
            if time.perf_counter() - t_start > budget_s:
                break
            n = pick[i].problem.n
            if cfg.quick and n > 500:
                break  # --quick: large QPs keep their planner timings only
            repeats = 1 if n > 500 else (3 if cfg.quick else 7)
            comps.append(compare(pick[i], repeats))
        p0 = unpack(lst[0])
        entry: dict[str, Any] = {
            "count": len(lst),
            "solved": len(solved),
            "n": int(p0["g"].shape[0]),
            "n_eq": 0 if p0["A"] is None else int(p0["A"].shape[0]),
            "n_in": 0 if p0["C"] is None else int(p0["C"].shape[0]),
            "planner_solve_ms_median": float(np.median([q.solve_ms for q in lst])),
            "planner_solve_ms_max": float(np.max([q.solve_ms for q in lst])),
            "planner_solve_ms_total": float(np.sum([q.solve_ms for q in lst])),
            "compared": len(comps),
        }
        if not comps:
            entry["re_solve"] = ("skipped (--quick: n > 500)" if cfg.quick else
                                 f"skipped: the {budget_s:.0f} s re-solve budget was spent")
        for b in (BACKENDS if comps else ()):
            entry[b] = {
                "us_median": float(np.median([c[b]["us"] for c in comps])),
                "statuses": sorted({c[b]["status"] for c in comps}),
                "max_dx": _max([c[b]["max_dx"] for c in comps]),
                "max_violation": _max([c[b]["violation"] for c in comps]),
                "max_objective_rel_err": _max([c[b]["objective_rel_err"] for c in comps]),
            }
        types[name] = entry
    out = {
        "steps": cfg.walking_steps,
        "plan_step_ms": step_ms,
        "step_ms_median": float(np.median(step_ms)) if step_ms else None,
        "step_ms_max": float(np.max(step_ms)) if step_ms else None,
        "walk_total_ms": total_ms,
        "qp_calls": len(qps),
        "sample_period_ms": SAMPLE_PERIOD_MS,
        "qp_types": types,
        "walk_failure": failure,
    }
    out["table"] = table(out)
    return out


def _max(xs) -> float | None:
    xs = [x for x in xs if x is not None]
    return float(max(xs)) if xs else None


def table(sec: dict[str, Any]) -> list[str]:
    """Text table of the walking section."""
    from aslb_coop.bench.report import fmt, text_table

    out = [f"ASLB walking: {sec['steps']} steps, {sec['qp_calls']} QPs; whole step (plan_step) "
           f"median {fmt(sec['step_ms_median'])} ms, max {fmt(sec['step_ms_max'])} ms "
           f"(target < {sec['sample_period_ms']:.0f} ms); "
           f"walk total {fmt(sec['walk_total_ms'])} ms",
           "per QP type: planner's solve [ms] (ProxSuite; the force QP: DAQP, its consensus "
           "rows in closed form); re-solve of the same problems (setup + solve) [us], "
           "max |x - x_planner|"]
    if sec.get("walk_failure"):
        out.insert(1, f"  the walk stopped early: {sec['walk_failure']}")
    rows = []
    for name, e in sec["qp_types"].items():
        if "osqp" not in e:
            rows.append([name, e["count"], e["solved"], f"{e['n']}/{e['n_eq']}/{e['n_in']}",
                         e["planner_solve_ms_median"], e["planner_solve_ms_max"]] + ["-"] * 7)
            continue
        rows.append([name, e["count"], e["solved"], f"{e['n']}/{e['n_eq']}/{e['n_in']}",
                     e["planner_solve_ms_median"], e["planner_solve_ms_max"],
                     e["proxqp_dense"]["us_median"], e["proxqp_sparse"]["us_median"],
                     e["osqp"]["us_median"], _e(e["osqp"]["max_dx"]),
                     e["osqp_1e-5"]["us_median"], _e(e["osqp_1e-5"]["max_dx"]),
                     ",".join(e["osqp"]["statuses"])])
    out += text_table(["QP", "calls", "solved", "n/eq/in", "med ms", "max ms", "dense us",
                   "sparse us", "osqp us", "osqp dx", "osqp5 us", "osqp5 dx", "osqp status"],
                  rows)
    return out


def _e(x: float | None) -> str:
    return "-" if x is None else f"{x:.1e}"
