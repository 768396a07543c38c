"""Report a benchmark result: a text table, JSON, PNG plots (cost vs DoF, lumped vs agents)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any


def fmt(x: Any, nd: int = 2) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        if not math.isfinite(x):
            return str(x)
        return f"{x:.{nd}f}" if abs(x) < 1e4 else f"{x:.3g}"
    return str(x)


def text_table(header: list[str], rows: list[list[Any]]) -> list[str]:
    cells = [header] + [[fmt(c) for c in r] for r in rows]
    w = [max(len(r[i]) for r in cells) for i in range(len(header))]
    line = lambda r: "  ".join(c.rjust(w[i]) if i else c.ljust(w[i]) for i, c in enumerate(r))  # noqa: E731
    return [line(header), "  ".join("-" * x for x in w)] + [line(r) for r in cells[1:]]


def _unavail(name: str, sec: Any) -> list[str]:
    return [f"{name}: unavailable ({sec['unavailable']})"]


def text_report(res: dict[str, Any]) -> str:
    """Every table of one run, as text."""
    m = res.get("machine", {})
    ov = res.get("overhead", {})
    out = [f"machine: {m.get('cpu_model')} ({m.get('nproc')} cores), load {m.get('loadavg')}",
           f"python call overhead {fmt(ov.get('python_call_us'), 3)} us; pinocchio dispatch "
           "(empty model) " + ", ".join(f"{k} {fmt(v, 3)}" for k, v in ov.get("dispatch_us",
                                                                              {}).items()) + " us",
           ""]
    if "robots" in res:
        out.append(f"EoM cost, lumped vs agents: M+C+G = crba + computeCoriolisMatrix + "
                   f"computeGeneralizedGravity, median of {res.get('config', {}).get('calls')} "
                   "calls [us]; instructions = CasADi n_instructions of M + C v + G")
    rows = []
    for name, r in res.get("robots", {}).items():
        if "unavailable" in r:
            out += _unavail(f"  {name}", r)
            continue
        rows.append([name, r["lumped_nv"], "+".join(map(str, r["agents_nv"])), r["lumped_us"],
                     r["agents_sum_us"], r["agents_max_us"], r["lumped_net_us"],
                     r["agents_max_net_us"], r["per_function"]["nonLinearEffects"]["lumped_us"],
                     r["per_function"]["nonLinearEffects"]["agents_max_us"],
                     r.get("lumped_instructions"), r.get("agents_max_instructions"),
                     r.get("agents_sum_instructions")])
    if rows:
        out += text_table(["robot", "nv", "agents nv", "lumped", "agt sum", "agt max", "net lumped",
                       "net max", "h lumped", "h max", "instr lumped", "instr max", "instr sum"],
                      rows)
    ch = res.get("chain", {})
    out.append("")
    if "unavailable" in ch:
        out += _unavail("chain", ch)
    elif ch:
        out.append("serial chain of n links in k agents (floating base; nv = 6 + n) [us]")
        out += text_table(["n", "k", "nv", "lumped", "agt sum", "agt max", "instr lumped",
                       "instr max", "instr sum"],
                      [[p["n"], p["k"], p["lumped_nv"], p["lumped_us"], p["agents_sum_us"],
                        p["agents_max_us"], p["lumped_instructions"],
                        p["agents_max_instructions"], p["agents_sum_instructions"]]
                       for p in ch.get("points", [])])
    out.append("")
    out += _coupled_lines(res.get("coupled", {}))
    for key in ("aslb_closed_loop", "walking", "wbc", "docking", "agents_parallel", "native"):
        sec = res.get(key)
        out.append("")
        if not sec:
            continue
        if "unavailable" in sec:
            out += _unavail(key, sec)
        else:
            out += sec.get("table", [f"{key}: {json.dumps(sec)[:300]}"])
    out.append("")
    out.append(f"total {fmt(res.get('elapsed_s'), 1)} s")
    return "\n".join(out)


def coupled_rows(sec: dict[str, Any]) -> list[list[Any]]:
    """Rows (robot, nv, aba, method, total, solve, max error) of the coupled-dynamics section."""
    return [[name, r["lumped_nv"], r["aba_us"], meth, x["total_us"], x["solve_us"],
             f"{x['max_accel_error']:.1e}"]
            for name, r in sec.items() if "unavailable" not in r
            for meth, x in r["methods"].items()]


def accuracy_notes(sec: dict[str, Any]) -> list[str]:
    """One line per method above the certificate's tolerance, with the accelerations' scale."""
    out = []
    for name, r in sec.items():
        for meth, x in r.get("methods", {}).items():
            tol = r.get("tolerance")
            if tol is not None and not x.get("within_tolerance", True):
                scale = r.get("max_abs_accel", float("nan"))
                out.append(f"  note: {name} {meth}: max |a - a_aba| {x['max_accel_error']:.1e} "
                           f"> certificate tolerance {tol:.0e}, with |a| up to {scale:.1e} "
                           f"(relative {x['max_accel_error'] / max(scale, 1.0):.1e})")
    return out


def kkt_rows(sec: dict[str, Any]) -> list[list[Any]]:
    """Rows (robot, size, nnz, bmat, splu+solve, spsolve, dense) of the KKT breakdown."""
    keys = ("size", "nnz", "bmat_us", "splu_solve_us", "spsolve_us", "dense_solve_us")
    return [[n, *(r["kkt_breakdown"][k] for k in keys)]
            for n, r in sec.items() if "kkt_breakdown" in r]


def _coupled_lines(sec: dict[str, Any]) -> list[str]:
    if not sec:
        return []
    if "unavailable" in sec:
        return _unavail("coupled dynamics", sec)
    out = ["coupled forward dynamics (split-core QP) vs pinocchio.aba: median whole solve / "
           "solver only [us], max |a - a_aba|"]
    for name, r in sec.items():
        if "unavailable" in r:
            out += _unavail(f"  {name}", r)
    rows = coupled_rows(sec)
    if rows:
        out += text_table(["robot", "nv", "aba", "method", "total", "solve", "max err"], rows)
    out += accuracy_notes(sec)
    kk = kkt_rows(sec)
    if kk:
        out += ["", "KKT linear algebra only, one state [us]"]
        out += text_table(["robot", "size", "nnz", "sp.bmat", "splu+solve", "spsolve",
                       "dense solve"], kk)
    return out


def write_plots(res: dict[str, Any], out_dir: Path) -> list[Path]:
    """PNGs: chain time and instructions vs DoF, robots lumped vs agents; returns the files."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files: list[Path] = []
    ch = res.get("chain", {})
    if ch and "unavailable" not in ch and ch.get("points"):
        for key, label, fname in (("us", "EoM time M+C+G [us]", "chain_time_vs_dof.png"),
                                  ("instructions", "CasADi instructions M + Cv + G",
                                   "chain_instructions_vs_dof.png")):
            fig, ax = plt.subplots(figsize=(6.4, 4.2))
            pts = ch["points"]
            k0 = [p for p in pts if p["k"] == ch["ks"][0]]
            ax.plot([p["lumped_nv"] for p in k0], [p[f"lumped_{key}"] for p in k0], "k-o",
                    label="lumped")
            for k in ch["ks"]:
                pk = [p for p in pts if p["k"] == k]
                ax.plot([p["lumped_nv"] for p in pk], [p[f"agents_max_{key}"] for p in pk], "-s",
                        label=f"{k} agents: max")
                ax.plot([p["lumped_nv"] for p in pk], [p[f"agents_sum_{key}"] for p in pk], "--^",
                        label=f"{k} agents: sum")
            ax.set_xlabel("lumped DoF (6 + n links)")
            ax.set_ylabel(label)
            ax.set_title("serial chain: lumped vs agents")
            ax.grid(alpha=0.3)
            ax.legend()
            fig.tight_layout()
            files.append(_save(fig, out_dir / fname))
    robots = {k: v for k, v in res.get("robots", {}).items() if "unavailable" not in v}
    if robots:
        fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
        names = list(robots)
        for ax, key, label in ((axes[0], "us", "EoM time M+C+G [us]"),
                               (axes[1], "instructions", "CasADi instructions")):
            for i, (what, col) in enumerate((("lumped", "k"), ("agents_sum", "tab:orange"),
                                             ("agents_max", "tab:blue"))):
                vals = [robots[n].get(f"{what}_{key}") or 0 for n in names]
                ax.bar([j + 0.27 * (i - 1) for j in range(len(names))], vals, 0.27, color=col,
                       label=what.replace("_", " "))
            ax.set_xticks(range(len(names)))
            ax.set_xticklabels([f"{n}\n(nv {robots[n]['lumped_nv']})" for n in names])
            ax.set_ylabel(label)
            ax.grid(alpha=0.3, axis="y")
        axes[0].legend()
        fig.suptitle("robots: lumped vs agents")
        fig.tight_layout()
        files.append(_save(fig, out_dir / "robots_lumped_vs_agents.png"))
    return files


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_outputs(res: dict[str, Any], out: str | Path, force: bool = False) -> list[str]:
    """``bench.json``, ``bench.txt`` and the PNGs into ``out``, all or nothing."""
    from coop_common.io import atomic_output_dir

    with atomic_output_dir(out, force=force) as tmp:
        (tmp / "bench.json").write_text(json.dumps(res, indent=1, default=float))
        (tmp / "bench.txt").write_text(text_report(res) + "\n")
        names = ["bench.json", "bench.txt"] + [p.name for p in write_plots(res, tmp)]
    return names
