"""``docs/performance.md`` from ONE benchmark result (every figure of a table from the same run)."""

from __future__ import annotations

from typing import Any

from aslb_coop.bench.report import accuracy_notes, coupled_rows, fmt, kkt_rows


def _md(header: list[str], rows: list[list[Any]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(fmt(c) for c in r) + " |" for r in rows]
    return out + [""]


def _ratio(a: float | None, b: float | None) -> str:
    return "-" if not a or not b else f"{a / b:.2f}"


def performance_md(res: dict[str, Any], note: str = "", plots: str | None = None) -> str:
    """The README Performance section, rendered from ``res`` (the JSON of ``aslb-coop bench``).

    ``plots``: folder of the run's PNGs relative to the markdown file (embedded when given).
    """
    m, cfg, ov = res["machine"], res["config"], res["overhead"]
    out = ["# Performance", "",
           f"Produced by `{res.get('command') or 'aslb-coop bench'}` (started "
           f"{res['started_utc']}, {res['elapsed_s']:.0f} s), on **{m['cpu_model']}**, "
           f"`nproc` = {m['nproc']}, Python {m['python']}, pin {res['versions'].get('pinocchio')}, "
           f"casadi {res['versions'].get('casadi')}, proxsuite {res['versions'].get('proxsuite')}, "
           f"osqp {res['versions'].get('osqp')}. Load average at start / end: "
           f"{', '.join(f'{x:.2f}' for x in m['loadavg'])} / "
           f"{', '.join(f'{x:.2f}' for x in m.get('loadavg_end', []))}.", ""]
    if note:
        out += [note, ""]
    out += ["Timings are medians of individually timed calls "
            f"({cfg['calls']} calls per function per model). The Python call overhead (an empty "
            f"Python function in the same loop) is {ov['python_call_us']:.3f} us; Pinocchio's "
            "dispatch overhead (the same function on an empty model, nv = 0) is "
            + ", ".join(f"`{k}` {v:.3f} us" for k, v in ov["dispatch_us"].items())
            + ". *net* columns subtract it (an estimate of the C++ cost).", ""]
    out += summary_lines(res)
    out += ["## EoM: lumped robot vs cooperative agents", "",
            "EoM = `crba` (M) + `computeCoriolisMatrix` (C) + `computeGeneralizedGravity` (G) "
            "[us]. *sum* = all agents one after the other; *max* = the slowest agent (critical "
            "path if the agents run in parallel). *instr* = CasADi `n_instructions()` of M, C v "
            "and G built by adam-robotics (CasADi backend) from the URDF text the split core "
            "writes (`aslb_coop.core.export`, as `aslb-coop split`) for each agent and for the "
            "lumped model (checked equal to Pinocchio's crba / nle in `tests/test_bench.py`). "
            "Agents: `aslb_coop.core.split.split_model`; Pinocchio times the models it builds. "
            "Default split: the root body is one agent, every subtree hanging from it is one "
            "agent (each with a 6-DoF interface root).", ""]
    rows = []
    for name, r in res.get("robots", {}).items():
        if "unavailable" in r:
            rows.append([name, "unavailable: " + r["unavailable"]] + ["-"] * 9)
            continue
        rows.append([name, r["lumped_nv"], " + ".join(map(str, r["agents_nv"])), r["lumped_us"],
                     r["agents_sum_us"], r["agents_max_us"],
                     _ratio(r["lumped_us"], r["agents_max_us"]), r["lumped_net_us"],
                     r["agents_max_net_us"], r.get("lumped_instructions"),
                     r.get("agents_max_instructions"), r.get("agents_sum_instructions")])
    img = (lambda name, alt: [f"![{alt}]({plots.rstrip('/')}/{name})", ""]) if plots else (
        lambda name, alt: [])
    out += _md(["robot", "nv", "agents nv", "lumped us", "agents sum us", "agents max us",
                "lumped / max", "net lumped", "net max", "instr lumped", "instr max",
                "instr sum"], [r[:12] for r in rows])
    out += img("robots_lumped_vs_agents.png", "robots: lumped vs agents")
    ch = res.get("chain", {})
    if ch and "unavailable" not in ch:
        out += ["## Growth with DoF: a floating serial chain of n links in k agents", "",
                "nv = 6 + n; agents are consecutive segments, each with a 6-DoF root. Plots: "
                "`chain_time_vs_dof.png`, `chain_instructions_vs_dof.png`.", ""]
        out += _md(["n", "k", "nv", "lumped us", "agents sum us", "agents max us",
                    "instr lumped", "instr max", "instr sum", "instr lumped / max"],
                   [[p["n"], p["k"], p["lumped_nv"], p["lumped_us"], p["agents_sum_us"],
                     p["agents_max_us"], p["lumped_instructions"], p["agents_max_instructions"],
                     p["agents_sum_instructions"],
                     _ratio(p["lumped_instructions"], p["agents_max_instructions"])]
                    for p in ch["points"]])
        out += img("chain_time_vs_dof.png", "chain: EoM time vs DoF")
        out += img("chain_instructions_vs_dof.png", "chain: instructions vs DoF")
    if "coupled" in res:
        out += _coupled_md(res["coupled"])
    for key, title in (("aslb_closed_loop", "The paper's case: closed-loop ASLB, lumped vs agents"),
                       ("walking", "ASLB walking QPs"), ("docking", "Docking MPC"),
                       ("agents_parallel", "Agents' EoM evaluated in parallel (measured)")):
        if key not in res:
            continue
        sec = res[key] or {}
        out += [f"## {title}", ""]
        if "unavailable" in sec:
            out += [f"Unavailable in this run: {sec['unavailable']}", ""]
        else:
            out += ["```"] + list(sec.get("table", [])) + ["```", ""]
            if key == "docking" and str(sec.get("source", "")).startswith("uav_ugv.bench"):
                out += [f"Source: `{sec['source']}`; the LMPC columns pool the LMPC calls of "
                        "all its runs (long-range and proximity), hence the same figures on "
                        "every row. Paper: MATLAB 2019b on an Intel Core i7-4720HQ.", ""]
            if key == "agents_parallel":
                out += ["Compiled CasADi functions of each agent's M, C v, G (adam-robotics, "
                        "checked equal to Pinocchio), cached in the user compile cache. "
                        "*sequential* = the agents one Python call after the other; *serial map* "
                        "= one call that evaluates them in turn in C; *parallel* = one "
                        "`Function.map(k, 'thread')` call, wall clock, the measured critical "
                        "path; *agent max* = the slowest agent alone (the ideal critical path).",
                        ""]
            if key == "aslb_closed_loop":
                out += ["Both sides are the toolkit's Python functions (`closed_loop."
                        "lumped_dynamics` vs `AslbAgents.agent_dynamics`: Pinocchio's CRBA, "
                        "Coriolis matrix and gravity on the tree, then the projection through the "
                        "passive Jacobian and the contact Jacobians), so numpy overhead is "
                        "included on both sides.", ""]
            if key == "walking":
                out += ["*med/max ms*: the planner's own ProxSuite solves during the walk; "
                        "*dense/sparse/osqp us*: setup + solve of the same recorded problems "
                        "(OSQP at eps 1e-8 and 1e-5, polishing on); *dx*: max |x - x_planner|.",
                        ""]
    return "\n".join(out)


def _rng(vals: list[float]) -> str:
    return f"{min(vals):.2f}-{max(vals):.2f}x" if vals else "-"


def summary_lines(res: dict[str, Any]) -> list[str]:
    """The paper's claim (agents have simpler EoM) against this run, in numbers."""
    rob = {k: v for k, v in res.get("robots", {}).items() if "unavailable" not in v}
    if not rob:
        return []
    t_max = [r["lumped_us"] / r["agents_max_us"] for r in rob.values()]
    t_sum = [r["agents_sum_us"] / r["lumped_us"] for r in rob.values()]
    sym = [r for r in rob.values() if r.get("lumped_instructions")]
    i_max = [r["lumped_instructions"] / r["agents_max_instructions"] for r in sym]
    i_sum = [r["agents_sum_instructions"] / r["lumped_instructions"] for r in sym]
    out = ["## Summary: is the paper's claim (agents have simpler EoM) true?", "",
           f"* Over {', '.join(rob)}: the largest agent's EoM is {_rng(t_max)} cheaper to "
           f"evaluate than the lumped robot's (time), and {_rng(i_max)} smaller symbolically "
           "(CasADi instructions of M, C v, G). So each agent's dynamics constraint is simpler, "
           "and agents evaluated in parallel finish sooner.",
           f"* Evaluated one after the other, all agents together take {_rng(t_sum)} the lumped "
           "time: every agent below a cut carries a 6-DoF interface root and pays its own call "
           "overhead, so splitting does not save sequential numeric work on these robots. "
           f"Symbolically the agents together are {_rng(i_sum)} the lumped size."]
    ch = res.get("chain", {})
    if ch and "unavailable" not in ch and ch.get("points"):
        pts = ch["points"]
        big = max(pts, key=lambda p: (p["n"], p["k"]))
        small = min(pts, key=lambda p: (p["n"], -p["k"]))
        cheaper = ", ".join(f"(n {p['n']}, k {p['k']})" for p in pts
                            if p["agents_sum_us"] < p["lumped_us"])
        grow = big["lumped_instructions"] / small["lumped_instructions"]
        dof = big["lumped_nv"] / small["lumped_nv"]
        seq = (f"Even the agents' sequential sum is faster than the lumped chain at "
               f"{cheaper}." if cheaper else
               "The agents' sequential sum stays above the lumped time at every n.")
        out.append(f"* Serial chain, n = {big['n']} links in k = {big['k']} agents: lumped "
                   f"{big['lumped_us']:.1f} us vs agents max {big['agents_max_us']:.1f} us / "
                   f"sum {big['agents_sum_us']:.1f} us; instructions "
                   f"{big['lumped_instructions']} vs max {big['agents_max_instructions']} / sum "
                   f"{big['agents_sum_instructions']}. From nv {small['lumped_nv']} to "
                   f"{big['lumped_nv']} ({dof:.1f}x the DoF) the lumped instruction count grows "
                   f"{grow:.1f}x (M is dense along a chain); an agent's grows with its own "
                   f"segment (n/k links) only. {seq}")
    return out + [""]


def _coupled_md(sec: dict[str, Any]) -> list[str]:
    out = ["## Coupled forward dynamics (the split core's QP) vs `pinocchio.aba`", ""]
    if "unavailable" in sec:
        return out + [f"Unavailable in this run: {sec['unavailable']}", ""]
    out += ["Whole `CoupledSolver.solve` (agents' M_i, h_i, consensus rows, solve) and the solver "
            "call alone, median over random states within the joint limits (the certificate's) "
            "[us]; accuracy max |a - a_aba|.", ""]
    out += _md(["robot", "nv", "aba us", "method", "total us", "solve us", "max error"],
               coupled_rows(sec))
    notes = accuracy_notes(sec)
    if notes:
        out += [f"- {n.strip()}" for n in notes] + [""]
    kk = kkt_rows(sec)
    if kk:
        out += ["KKT linear algebra alone, one state [us]:", ""]
        out += _md(["robot", "KKT size", "nnz", "sp.bmat", "splu + solve", "spsolve",
                    "dense solve"], kk)
    return out
