"""Agents' EoM measured in parallel: compiled CasADi M, C v, G per agent, run concurrently.

Each model (the lumped one and every agent of a :class:`~aslb_coop.bench.cases.BenchCase`) gets
ONE function ``x -> y`` built by adam-robotics in Pinocchio's conventions
(:func:`aslb_coop.bench.symbolic.eom_functions`: body-fixed base velocity, gravity
``[0, 0, -9.81]``), with ``x = [vec(H), s, v_b, sd]`` (``H``, ``v_b`` only for a floating
base) and ``y = [vec(M), C v, G]``; all are compiled together
(:mod:`coop_common.codegen`, the project's compile cache).

Timed at one random state, median over ``calls`` [us], inputs already ``casadi.DM``:

* ``sequential_us``: the agents one after the other from Python (the sum of the calls);
* ``serial_map_us``: one call of ``switch.map(k, "serial")`` (the agents one after the other
  in C++, no Python between them), ``switch = Function.conditional`` over the agents'
  functions padded to one size;
* ``parallel_us``: one call of ``switch.map(k, "thread", threads)``: the agents really run
  concurrently on ``threads`` OS threads; this is the measured wall-clock critical path;
* ``agents_max_us``: the slowest agent alone (the ideal critical path); ``lumped_us``: the
  lumped model's function;
* ``parallel_cpu_per_wall``: process CPU time / wall time over the threaded calls (about 2
  when two threads really overlapped, below 1 when the machine did not give us a core).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from aslb_coop.bench.timing import time_calls
from coop_common.codegen import compile_functions


@dataclass
class ModelEom:
    """One model's packed EoM function and its sizes."""

    name: str
    nv: int
    n_in: int
    n_out: int
    floating: bool
    njoints: int


def model_function(mc, name: str):
    """SX function ``x -> [vec(M); C v; G]`` of a ModelCase, and its :class:`ModelEom`."""
    import casadi as cs

    from aslb_coop.bench.symbolic import eom_functions

    inertia = None if mc.joints else np.asarray(mc.model.inertias[1].matrix())
    f = eom_functions(mc.urdf, mc.joints, mc.floating, inertia)
    n = len(mc.joints)
    nv = n + (6 if mc.floating else 0)
    H, s = cs.SX.sym("H", 4, 4), cs.SX.sym("s", n)
    vb, sd = cs.SX.sym("vb", 6), cs.SX.sym("sd", n)
    if mc.floating and n:
        parts, m, cv, g = [cs.vec(H), s, vb, sd], f["M"](H, s), f["Cv"](H, s, vb, sd), f["G"](H, s)
    elif mc.floating:
        parts, m, cv, g = [cs.vec(H), vb], f["M"](H), f["Cv"](H, vb), f["G"](H)
    else:
        parts, m, cv, g = [s, sd], f["M"](s), f["Cv"](s, sd), f["G"](s)
    x = cs.vertcat(*parts)
    y = cs.vertcat(cs.vec(cs.densify(m)), cv, g)
    fn = cs.Function(name, [x], [y], {"cse": True})
    return fn, ModelEom(name, nv, int(x.numel()), int(y.numel()), mc.floating, n)


def pack_state(eom: ModelEom, model, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``x`` of :func:`model_function` from a Pinocchio state of ``model``."""
    from aslb_coop.bench.symbolic import pin_state_to_adam

    H, s = pin_state_to_adam(model, q)
    if eom.floating:
        return np.concatenate([H.reshape(-1, order="F"), s, v[:6], v[6:]])
    return np.concatenate([s, v])


def unpack(eom: ModelEom, y) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(M, C v, G)`` from ``y``."""
    y = np.asarray(y, dtype=float).reshape(-1)
    nv = eom.nv
    return (y[:nv * nv].reshape(nv, nv, order="F"), y[nv * nv:nv * nv + nv],
            y[nv * nv + nv:nv * nv + 2 * nv])


def _padded(fn, eom: ModelEom, n_in: int, n_out: int):
    import casadi as cs

    x = cs.SX.sym("x", n_in)
    y = fn(x[:eom.n_in])
    return cs.Function(f"{eom.name}_pad", [x], [cs.vertcat(y, cs.SX.zeros(n_out - eom.n_out))],
                       {"cse": True})


class ParallelEom:
    """The lumped and agent EoM functions of one case, compiled, with the three evaluations."""

    def __init__(self, case, threads: int = 2, compiler: str | None = None) -> None:
        import casadi as cs

        self.case = case
        lumped, self.lumped_eom = model_function(case.lumped, "lumped")
        built = [model_function(a, f"agent{k}") for k, a in enumerate(case.agents)]
        self.eoms = [e for _, e in built]
        self.n_in = max(e.n_in for e in self.eoms)
        self.n_out = max(e.n_out for e in self.eoms)
        pads = [_padded(f, e, self.n_in, self.n_out) for f, e in built]
        cset = compile_functions([lumped, *(f for f, _ in built), *pads],
                                 f"eom_{case.robot}", compiler=compiler)
        self.compiled = cset
        fn = cset.functions
        self.lumped = fn["lumped"]
        self.agents = [fn[e.name] for e in self.eoms]
        k = len(self.eoms)
        switch = cs.Function.conditional("agents", [fn[f"{e.name}_pad"] for e in self.eoms],
                                         fn[f"{self.eoms[0].name}_pad"])
        self.threads = int(threads)
        self.serial_map = switch.map(k, "serial")
        self.thread_map = switch.map(k, "thread", self.threads)
        self.index = cs.DM(np.arange(k, dtype=float)).T

    def inputs(self, q: np.ndarray, v: np.ndarray, rng: np.random.Generator | None = None):
        """``(x_lumped, [x_agent], X)`` as DM at the lumped state (q, v); agents get random
        states of their own models when ``rng`` is given (timing only needs valid inputs)."""
        import casadi as cs

        from aslb_coop.bench.eom import random_state

        xl = pack_state(self.lumped_eom, self.case.lumped.model, q, v)
        xs = []
        for e, mc in zip(self.eoms, self.case.agents, strict=True):
            qa, va = random_state(mc.model, rng or np.random.default_rng(0))
            xs.append(pack_state(e, mc.model, qa, va))
        big = np.zeros((self.n_in, len(xs)))
        for j, x in enumerate(xs):
            big[:len(x), j] = x
        return cs.DM(xl), [cs.DM(x) for x in xs], cs.DM(big)

    def sequential(self, xs) -> list:
        """Each agent's ``y``, one call after the other."""
        return [f(x) for f, x in zip(self.agents, xs, strict=True)]

    def parallel(self, big):
        """All agents' padded ``y`` (n_out x k) from one threaded map call."""
        return self.thread_map(self.index, big)

    def serial(self, big):
        """Same as :meth:`parallel`, one thread."""
        return self.serial_map(self.index, big)


def cpu_per_wall(fn, calls: int) -> float:
    """Process CPU time over wall time of ``calls`` calls: > 1 only if threads overlapped, < 1
    when the process did not get a whole core (a shared, loaded machine)."""
    c0, w0 = time.process_time(), time.perf_counter()
    for _ in range(calls):
        fn()
    return (time.process_time() - c0) / max(time.perf_counter() - w0, 1e-12)


def parallel_entry(case, calls: int = 1000, threads: int = 2, seed: int = 0) -> dict[str, Any]:
    """Timings [us] of the lumped, sequential, serial-map and threaded evaluations of a case."""
    from aslb_coop.bench.eom import random_state

    rng = np.random.default_rng(seed)
    pe = ParallelEom(case, threads)
    q, v = random_state(case.lumped.model, rng)
    xl, xs, big = pe.inputs(q, v, rng)
    seq = np.column_stack([np.asarray(y).reshape(-1).tolist() + [0.0] * (pe.n_out - y.numel())
                           for y in pe.sequential(xs)])
    err = float(np.max(np.abs(np.asarray(pe.parallel(big)) - seq)))
    agents = [time_calls(f, (x,), n=calls).median_us for f, x in zip(pe.agents, xs, strict=True)]
    out = {
        "agents_nv": [e.nv for e in pe.eoms],
        "lumped_nv": pe.lumped_eom.nv,
        "threads": pe.threads,
        "compiled": pe.compiled.compiled,
        "cached": pe.compiled.cache_hit,
        "build_s": pe.compiled.build_s,
        "lumped_us": time_calls(pe.lumped, (xl,), n=calls).median_us,
        "sequential_us": time_calls(pe.sequential, (xs,), n=calls).median_us,
        "serial_map_us": time_calls(pe.serial, (big,), n=calls).median_us,
        "parallel_us": time_calls(pe.parallel, (big,), n=calls).median_us,
        "agents_us": agents,
        "agents_max_us": max(agents),
        "agents_sum_us": sum(agents),
        "parallel_vs_sequential_max_abs": err,
    }
    out["parallel_cpu_per_wall"] = cpu_per_wall(lambda: pe.parallel(big), calls)
    out["loadavg"] = list(os.getloadavg())
    out["speedup_vs_sequential"] = out["sequential_us"] / out["parallel_us"]
    out["speedup_vs_lumped"] = out["lumped_us"] / out["parallel_us"]
    return out


def chain_sweep(ns: list[int], k: int = 2, calls: int = 1000, threads: int = 2
                ) -> dict[str, Any]:
    """:func:`parallel_entry` of the serial chain of ``n`` links in ``k`` agents, per ``n``;
    ``pays_from_n``: the smallest ``n`` whose threaded critical path beats the sequential sum
    (resp. the lumped model), None if none does."""
    from aslb_coop.bench.cases import chain_bench_case

    points = [{"n": n, "k": k, **parallel_entry(chain_bench_case(n, k), calls, threads)}
              for n in ns if k <= n]
    first = lambda key: next((p["n"] for p in points if p["parallel_us"] < p[key]),  # noqa: E731
                             None)
    return {"k": k, "points": points, "pays_from_n": {"vs_sequential": first("sequential_us"),
                                                      "vs_lumped": first("lumped_us")}}


def table(sec: dict[str, Any]) -> list[str]:
    """Text lines of the section (robots, then the chain sweep)."""
    head = ["agents' EoM (compiled CasADi M, C v, G) evaluated in parallel: median [us]; "
            "parallel = one threaded map call (wall clock)",
            f"  {'case':<10} {'nv':>4} {'agents nv':<14} {'lumped':>8} {'sequential':>10} "
            f"{'serial map':>10} {'parallel':>8} {'agent max':>9}"]
    rows = [(name, r) for name, r in sec.get("robots", {}).items()]
    rows += [(f"chain{p['n']}", p) for p in sec.get("chain", {}).get("points", [])]
    for name, r in rows:
        if "unavailable" in r:
            head.append(f"  {name:<10} unavailable ({r['unavailable']})")
            continue
        head.append(f"  {name:<10} {r['lumped_nv']:>4} {'+'.join(map(str, r['agents_nv'])):<14} "
                    f"{r['lumped_us']:>8.1f} {r['sequential_us']:>10.1f} "
                    f"{r['serial_map_us']:>10.1f} {r['parallel_us']:>8.1f} "
                    f"{r['agents_max_us']:>9.1f}")
    pays = sec.get("chain", {}).get("pays_from_n")
    if pays:
        head.append(f"  chain: threads beat the sequential sum from n = {pays['vs_sequential']}, "
                    f"the lumped model from n = {pays['vs_lumped']} (None: not in the sweep)")
    return head


def run(cfg) -> dict[str, Any]:
    """Section ``agents_parallel``: the robots of ``cfg`` and the chain sweep."""
    from aslb_coop.bench.cases import robot_case
    from aslb_coop.bench.runner import guarded

    out: dict[str, Any] = {"robots": {}}
    for name in cfg.robots:
        out["robots"][name] = guarded(lambda n=name: parallel_entry(robot_case(n), cfg.calls))
    ns = sorted(set(cfg.chain_ns) | {60})
    out["chain"] = guarded(lambda: chain_sweep(ns, 2, cfg.calls))
    out["table"] = table(out)
    return out
