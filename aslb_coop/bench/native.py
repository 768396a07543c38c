"""Compiled like for like (section ``native`` of ``aslb-coop bench``): the toolkit's C++ against
Pinocchio's own compiled ABA, and compiled agents against the compiled lumped robot.

* ``distributed``: per case, ``pinocchio.aba`` and the compiled distributed solve
  (:class:`aslb_coop.core.distributed_native.NativeDistributedSolver`), each called once per
  solve from Python, and both timed inside C++ with the same compiler flags (``*_cpp_us``);
  ratios to ABA, and the largest error against ABA [rad/s^2] at the timed state.
* ``eom``: the EoM of eq. (28) (``crba + computeCoriolisMatrix + computeGeneralizedGravity``)
  inside C++: the lumped robot, the agents one after the other, the agents on the persistent
  pool (``worker_share``: the share of agents the workers ran; 0 when no core was free for
  them), each agent alone; the pool's hand-off cost (a round trip through every worker, over
  the round trips where every worker came within 200 us; ``handoff_timeouts`` the rest); for
  the chain of n links in ``k`` agents, the crossover where agents beat the lumped robot.
* ``plan``: the wall clock on 2, 8 and 64 cores estimated from the measured per-agent costs and
  the run's fastest complete hand-off (``plan_handoff_us``, the least ``handoff_min_us``: the
  uncontended cost; on a loaded machine the median is the OS scheduler's latency), see
  :func:`core_plan`.

All medians [us] from one run; the machine and its load are in the result's ``machine``.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

DISTRIBUTED_CASES = ("bolt", "talos", "g1", "chain60")
EOM_ROBOTS = ("talos", "g1")
CHAIN_NS = (12, 24, 36, 48, 60, 90, 120)


def _split(name: str):
    from aslb_coop.bench.chain import chain_split
    from aslb_coop.core.split import split_model
    from aslb_coop.robots.loading import load_model

    if name.startswith("chain"):
        return chain_split(int(name[5:]), 6)
    return split_model(load_model(name))


def _state(model, rng: np.random.Generator):
    import pinocchio as pin

    q = pin.integrate(model, pin.neutral(model), rng.standard_normal(model.nv))
    return q, rng.standard_normal(model.nv), rng.standard_normal(model.nv)


def distributed_entry(name: str, calls: int, threads: int, seed: int = 0) -> dict[str, Any]:
    """Compiled distributed solve vs ``pinocchio.aba`` on one case (see module doc)."""
    import pinocchio as pin

    from aslb_coop.bench.timing import time_calls
    from aslb_coop.core.distributed_native import NativeDistributedSolver, time_aba_native

    split = _split(name)
    m = split.model
    d = m.createData()
    q, v, tau = _state(m, np.random.default_rng(seed))
    solvers = {t: NativeDistributedSolver(split, t) for t in sorted({1, threads})}
    aba = time_calls(pin.aba, (m, d, q, v, tau), n=calls).median_us
    aba_cpp = time_aba_native(m, q, v, tau, calls)
    out: dict[str, Any] = {"nv": int(m.nv), "agents": len(split.agents), "aba_us": aba,
                           "aba_cpp_us": aba_cpp}
    a_ref = pin.aba(m, d, q, v, tau)
    for t, s in solvers.items():
        us = time_calls(s.solve, (q, v, tau), n=calls).median_us
        cpp = s.time_solve(q, v, tau, calls)
        out[f"threads{t}"] = {
            "solve_us": us, "ratio": us / aba, "solve_cpp_us": cpp, "ratio_cpp": cpp / aba_cpp,
            "max_error": float(np.max(np.abs(s.solve(q, v, tau) - a_ref)))}
    return out


def eom_entry(split, calls: int, threads: int, seed: int = 0) -> dict[str, Any]:
    """Compiled EoM: lumped, agents serial, agents on the pool, per agent, hand-off [us]."""
    from coop_common.native import extension

    ext = extension()
    models = [split.model] + [a.model for a in split.agents]
    eom = ext.EomNative([str(mm.saveToString()) for mm in models], threads)
    rng = np.random.default_rng(seed)
    q, v, _ = _state(split.model, rng)
    eom.set_state(0, q, v)
    for k, (qa, va) in enumerate(split.lumped_to_agents(q, v), start=1):
        eom.set_state(k, qa, va)
    per_agent = [eom.time_model(k, calls) * 1e-3 for k in range(1, len(models))]
    out = {
        "lumped_nv": int(split.model.nv), "agents_nv": [int(a.nv) for a in split.agents],
        "threads": int(eom.threads),
        "lumped_us": eom.time_model(0, calls) * 1e-3,
        "agents_serial_us": eom.time_agents(calls, False) * 1e-3,
        "agents_parallel_us": eom.time_agents(calls, True) * 1e-3,
        "worker_share": float(eom.worker_share()),
        "agents_us": per_agent, "agents_max_us": max(per_agent),
    }
    h = eom.time_handoff(calls)
    out["handoff_us"] = h * 1e-3 if h >= 0 else None
    out["handoff_timeouts"] = float(eom.handoff_timeouts())
    hm = eom.handoff_min()
    out["handoff_min_us"] = hm * 1e-3 if hm >= 0 else None
    out["parallel_speedup_vs_lumped"] = out["lumped_us"] / out["agents_parallel_us"]
    out["serial_speedup_vs_lumped"] = out["lumped_us"] / out["agents_serial_us"]
    return out


def core_plan(per_agent_us: list[float], handoff_us: float | None, cores: int) -> float | None:
    """Estimated wall clock [us] of the agents on ``cores`` cores: the agents dealt costliest
    first to the least loaded core (list scheduling), the busiest core's sum, plus one
    hand-off scaled by log2(cores) / log2(2) (a tree barrier; assumption, not measured)."""
    if handoff_us is None:
        return None
    loads = [0.0] * max(cores, 1)
    for t in sorted(per_agent_us, reverse=True):
        i = int(np.argmin(loads))
        loads[i] += t
    scale = max(np.log2(max(cores, 2)), 1.0)
    return float(max(loads) + handoff_us * scale)


def chain_sweep(ns, ks, calls: int, threads: int) -> list[dict[str, Any]]:
    """:func:`eom_entry` of the chain of ``n`` links in ``k`` agents, for every (n, k)."""
    from aslb_coop.bench.chain import chain_split

    pts = []
    for k in ks:
        for n in ns:
            if k <= n:
                pts.append({"n": n, "k": k, **eom_entry(chain_split(n, k), calls, threads)})
    return pts


def crossover(points: list[dict[str, Any]], key: str = "agents_parallel_us") -> dict[int, Any]:
    """Per k, the smallest n of the sweep where ``key`` beats the lumped EoM (None: never)."""
    out: dict[int, Any] = {}
    for k in sorted({p["k"] for p in points}):
        wins = [p["n"] for p in points if p["k"] == k and p[key] < p["lumped_us"]]
        out[k] = min(wins) if wins else None
    return out


def run(cfg) -> dict[str, Any]:
    """The ``native`` section for a :class:`aslb_coop.bench.runner.BenchConfig`."""
    threads = max(2, min(os.cpu_count() or 2, 8))
    calls = max(int(cfg.calls), 1000)
    ns = CHAIN_NS[:3] if cfg.quick else CHAIN_NS
    ks = (2, 6) if cfg.quick else (2, 4, 6, 12)
    dist = {n: distributed_entry(n, calls, threads, cfg.seed) for n in DISTRIBUTED_CASES}
    eom = {r: eom_entry(_split(r), calls, threads, cfg.seed) for r in EOM_ROBOTS}
    chain = chain_sweep(ns, ks, calls, threads)
    entries = [*eom.items(), *[(f"chain{p['n']}/{p['k']}", p) for p in chain]]
    mins = [e["handoff_min_us"] for _, e in entries if e["handoff_min_us"] is not None]
    handoff = min(mins) if mins else None  # the uncontended round trip of this run
    plan = {}
    for name, e in entries:
        plan[name] = {"lumped_us": e["lumped_us"],
                      **{f"cores{c}_us": core_plan(e["agents_us"], handoff, c)
                         for c in (2, 8, 64)}}
    out: dict[str, Any] = {"threads": threads, "cpu_count": os.cpu_count(), "distributed": dist,
           "eom": eom, "plan_handoff_us": handoff,
           "chain": chain, "crossover_parallel": crossover(chain),
           "crossover_serial": crossover(chain, "agents_serial_us"), "plan": plan}
    out["table"] = table(out)
    return out


def table(sec: dict[str, Any]) -> list[str]:
    """The section as text lines (for ``aslb-coop bench``'s report)."""
    from aslb_coop.bench.report import text_table

    lines = ["compiled distributed solve vs pinocchio.aba (one call per solve from Python; "
             "cpp: both timed inside C++) [us]"]
    rows = []
    for name, e in sec["distributed"].items():
        for t in sorted(k for k in e if k.startswith("threads")):
            x = e[t]
            rows.append([name, e["nv"], e["agents"], t[7:], e["aba_us"], x["solve_us"],
                         x["ratio"], e["aba_cpp_us"], x["solve_cpp_us"], x["ratio_cpp"],
                         f"{x['max_error']:.1e}"])
    lines += text_table(["case", "nv", "agents", "thr", "aba", "solve", "ratio", "aba cpp",
                         "solve cpp", "ratio cpp", "max err"], rows)
    lines += ["", f"compiled EoM (crba + Coriolis + gravity), lumped vs agents, {sec['threads']} "
              "threads, inside C++ [us]; plan: list-scheduled agents + hand-off "
              f"{sec['plan_handoff_us']} us x log2(N) on N cores"]
    rows = []
    plan = sec["plan"]
    named = [(n, e) for n, e in sec["eom"].items()]
    named += [(f"chain{p['n']}/{p['k']}", p) for p in sec["chain"]]
    for name, e in named:
        pl = plan.get(name, {})
        rows.append([name, e["lumped_nv"], "+".join(map(str, e["agents_nv"])), e["lumped_us"],
                     e["agents_serial_us"], e["agents_parallel_us"], e["agents_max_us"],
                     e["worker_share"], e["handoff_us"], e["handoff_min_us"],
                     e["handoff_timeouts"],
                     pl.get("cores8_us"), pl.get("cores64_us")])
    lines += text_table(["case", "nv", "agents nv", "lumped", "agt serial", "agt pool",
                         "agt max", "wrk share", "hand-off", "h-o min", "missed", "plan 8c",
                         "plan 64c"],
                        rows)
    lines.append(f"crossover (smallest chain n where agents beat lumped), per k: pool "
                 f"{sec['crossover_parallel']}, serial {sec['crossover_serial']}")
    return lines
