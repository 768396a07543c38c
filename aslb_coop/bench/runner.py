"""Run every benchmark section into ONE result dict (one run, one machine, every figure).

Sections: ``overhead``, ``robots`` (EoM time + symbolic size, lumped vs agents), ``chain``
(growth with DoF), ``coupled`` (split-core QP vs ``pinocchio.aba``), ``walking`` (ASLB QPs),
``docking`` (NMPC / LMPC). A section whose dependency is missing or fails is reported as
``{"unavailable": "<reason>"}`` instead of failing the run.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

DEFAULT_ROBOTS = ("aslb", "bolt", "solo12", "talos", "g1")
SECTIONS = ("robots", "chain", "aslb_closed_loop", "coupled", "walking", "wbc", "docking",
            "agents_parallel", "native")


@dataclass
class BenchConfig:
    """What to run and how hard [calls are per timed function]."""

    robots: list[str] = field(default_factory=lambda: list(DEFAULT_ROBOTS))
    quick: bool = False
    calls: int = 2000
    chain_ns: list[int] = field(default_factory=lambda: [6, 12, 18, 24, 36, 48, 60])
    chain_ks: list[int] = field(default_factory=lambda: [3, 6])
    qp_repeats: int = 200
    walking_steps: int = 10  # the first steps are the long ones (Nn 7-8): 4 are half start-up
    docking_duration_s: float | None = None  # None: the scenario's own duration
    nmpc_solvers: list[str] = field(
        default_factory=lambda: ["rti", "ipopt", "sqpmethod", "gn-proxqp"])
    seed: int = 0
    sections: list[str] = field(default_factory=lambda: list(SECTIONS))

    @classmethod
    def make(cls, robots: list[str] | None = None, quick: bool = False) -> BenchConfig:
        """Full or ``--quick`` settings (quick: small chains, few repeats; >= 1000 calls)."""
        c = cls(quick=quick)
        if robots:
            c.robots = list(robots)
        if quick:
            c.calls = 1000
            c.chain_ns = [6, 12, 24]
            c.chain_ks = [3]
            c.qp_repeats = 30
            c.walking_steps = 2
            c.nmpc_solvers = ["rti", "ipopt"]  # RTI beside its same-run IPOPT baseline
        return c


def unavailable(err: BaseException) -> dict[str, str]:
    """A section that could not run, with the reason (one line) and where it failed."""
    tb = traceback.extract_tb(err.__traceback__)
    where = f"{tb[-1].filename.split('/')[-1]}:{tb[-1].lineno}" if tb else ""
    msg = " ".join(str(err).split())[:300]
    return {"unavailable": f"{type(err).__name__}: {msg}", "where": where}


def guarded(fn: Callable[..., Any]) -> Any:
    """``fn()`` or :func:`unavailable` of what it raised."""
    try:
        return fn()
    except Exception as err:  # noqa: BLE001 - a broken section is reported, not fatal
        return unavailable(err)


def robot_entry(case, calls: int, seed: int, disp) -> dict[str, Any]:
    """EoM timings and symbolic sizes of one case (the per-robot JSON object)."""
    from aslb_coop.bench.eom import eom_cost
    from aslb_coop.bench.symbolic import case_size

    out = eom_cost(case, calls, seed, disp)
    out["cuts"] = case.cuts
    out["agent_names"] = [a.name for a in case.agents]
    try:
        lumped = case_size(case.lumped)
        agents = [case_size(a) for a in case.agents]
        out["symbolic"] = {"lumped": lumped.as_dict(), "agents": [a.as_dict() for a in agents]}
        out["lumped_instructions"] = lumped.total
        out["agents_max_instructions"] = max(a.total for a in agents)
        out["agents_sum_instructions"] = sum(a.total for a in agents)
        for term in ("M", "Cv", "G"):
            out[f"lumped_{term}_instructions"] = getattr(lumped, term)
            out[f"agents_max_{term}_instructions"] = max(getattr(a, term) for a in agents)
    except Exception as err:  # noqa: BLE001
        out["symbolic"] = unavailable(err)
        out["lumped_instructions"] = None
        out["agents_max_instructions"] = None
    out["symbolic_pinocchio"] = guarded(lambda: pinocchio_sizes(case))
    out["split_core"] = guarded(lambda: split_core_check(case))
    return out


def pinocchio_sizes(case) -> dict[str, Any]:
    """SX instruction counts of M, C v, G from the compiled CasADi-typed Pinocchio (beside
    adam's): the lumped model and every agent of the split core (Pinocchio's own conventions:
    quaternion free flyer, so counts differ from adam's homogeneous-transform input)."""
    from aslb_coop.symbolic import eom_functions

    def count(model) -> dict[str, int]:
        f = eom_functions(model)
        c = {k: int(f[k].n_instructions()) for k in ("M", "Cv", "G")}
        return {"nv": int(model.nv), **c, "total": sum(c.values())}

    lumped = count(case.lumped.model)
    agents = [count(a.model) for a in case.agents]
    return {"lumped": lumped, "agents": agents, "lumped_total": lumped["total"],
            "agents_max_total": max(a["total"] for a in agents),
            "agents_sum_total": sum(a["total"] for a in agents)}


def split_core_check(case, seed: int = 0) -> dict[str, Any]:
    """Do the agents' URDF texts (what adam reads) reload to the split core's agent models?

    Each agent's text is rebuilt by Pinocchio and its ``crba`` compared with the split core's
    model at a random state (joints matched by name) [max abs error of M].
    """
    import numpy as np
    import pinocchio as pin

    from aslb_coop.bench.cases import build_model
    from aslb_coop.bench.symbolic import pin_state_to_adam

    rng = np.random.default_rng(seed)
    nv, err = [], 0.0
    for mc in [case.lumped, *case.agents]:
        m = mc.model
        r = build_model(mc.urdf, mc.floating, mc.name)
        q = pin.integrate(m, pin.neutral(m), rng.standard_normal(m.nv))
        _, s = pin_state_to_adam(m, q)
        angle = dict(zip(mc.joints, s, strict=True))
        qr = pin.neutral(r)
        if mc.floating:
            qr[:7] = q[:7]
        for j in range(1, r.njoints):
            jm = r.joints[j]
            if jm.shortname() == "JointModelFreeFlyer":
                continue
            a = angle[r.names[j]]
            qr[jm.idx_q: jm.idx_q + jm.nq] = [np.cos(a), np.sin(a)] if jm.nq == 2 else [a]
        if r.nv != m.nv:
            err = float("inf")
        else:
            e = pin.crba(r, r.createData(), qr) - pin.crba(m, m.createData(), q)
            err = max(err, float(np.max(np.abs(np.triu(e)))))
        nv.append(int(r.nv))
    return {"agents_nv": nv[1:], "lumped_nv": nv[0], "max_M_error": err,
            "agrees": bool(err < 1e-8), "source": case.source}


def run_robots(cfg: BenchConfig, disp) -> dict[str, Any]:
    """Per-robot section; robots that fail to load are reported unavailable."""
    from aslb_coop.bench.cases import robot_case

    out: dict[str, Any] = {}
    for name in cfg.robots:
        try:
            case = robot_case(name)
        except Exception as err:  # noqa: BLE001
            out[name] = unavailable(err)
            continue
        out[name] = guarded(lambda c=case: robot_entry(c, cfg.calls, cfg.seed, disp))
    return out


def run_chain(cfg: BenchConfig, disp) -> dict[str, Any]:
    """Serial chains: time and instruction counts vs DoF, for each number of agents k."""
    from aslb_coop.bench.cases import chain_bench_case

    points = []
    for k in cfg.chain_ks:
        for n in cfg.chain_ns:
            if k > n:
                continue
            e = robot_entry(chain_bench_case(n, k), cfg.calls, cfg.seed, disp)
            keep = ("lumped_nv", "agents_nv", "lumped_us", "agents_sum_us", "agents_max_us",
                    "lumped_net_us", "agents_sum_net_us", "agents_max_net_us",
                    "lumped_instructions", "agents_max_instructions", "agents_sum_instructions",
                    "per_function", "symbolic")
            points.append({"n": n, "k": k, **{key: e.get(key) for key in keep}})
    return {"ks": cfg.chain_ks, "ns": cfg.chain_ns, "points": points}


def run_all(cfg: BenchConfig, command: str = "", progress: Callable[[str], None] | None = None
            ) -> dict[str, Any]:
    """Every section, in one run; ``progress`` gets a line per section (e.g. print to stderr)."""
    from aslb_coop.bench.eom import dispatch_overhead
    from aslb_coop.bench.timing import machine_info, python_overhead, versions

    say = progress or (lambda _m: None)
    t0 = time.perf_counter()
    result: dict[str, Any] = {
        "command": command,
        "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "machine": machine_info(),
        "versions": versions(),
        "config": asdict(cfg),
    }
    say("overhead")
    disp = dispatch_overhead(max(cfg.calls, 2000))
    result["overhead"] = {
        "python_call_us": python_overhead().median_us,
        "dispatch_us": {k: v.median_us for k, v in disp.items()},
    }
    if "robots" in cfg.sections:
        say("robots: EoM time and symbolic size")
        result["robots"] = run_robots(cfg, disp)
    if "chain" in cfg.sections:
        say("chain: growth with DoF")
        result["chain"] = guarded(lambda: run_chain(cfg, disp))
    for name, mod in (("aslb_closed_loop", "aslb_closed"), ("coupled", "qp"),
                      ("walking", "walking"), ("wbc", "wbc"), ("docking", "docking"),
                      ("agents_parallel", "parallel"), ("native", "native")):
        if name in cfg.sections:
            say(name)
            result[name] = guarded(lambda m=mod: _section(m).run(cfg))
    for name, r in result.get("agents_parallel", {}).get("robots", {}).items():
        if isinstance(result.get("robots", {}).get(name), dict):
            result["robots"][name]["agents_parallel_us"] = r.get("parallel_us")
    result["elapsed_s"] = time.perf_counter() - t0
    result["machine"]["loadavg_end"] = machine_info()["loadavg"]
    return result


def _section(mod: str):
    import importlib

    return importlib.import_module(f"aslb_coop.bench.{mod}")
