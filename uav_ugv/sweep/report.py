"""Sweep outputs: the incremental CSV journal, the summary statistics and the robustness plots."""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from coop_common import rows
from coop_common.rows import groups
from uav_ugv.dock_result import OUTCOMES
from uav_ugv.sweep.run import RESULT_COLUMNS
from uav_ugv.vehicles.params import ContactParams

INPUT_COLUMNS = [
    "index", "quad_x0", "quad_y0", "quad_z0", "rover_x0", "rover_y0", "rover_psi0",
    "rover_speed", "rover_yaw_rate", "start_distance_m", "duration_s", "delay_s", "loss_prob",
    "noise_sigma", "wind_n", "rover_accel", "rover_turn_rate", "fault_seed", "predict",
    "wind_steady_n", "terrain", "camera", "camera_dropout", "ground_effect", "cooperative_rover",
]
COLUMNS = INPUT_COLUMNS + RESULT_COLUMNS
#: fault columns that get a ``by_<name>`` table (and plot) when they vary over the sweep
GROUPS = {"delay": ("delay_s", "neighbour delay [s]", 1.0),
          "loss": ("loss_prob", "packet loss [%]", 100.0)}
EXTRA_GROUPS = {"noise": ("noise_sigma", "estimate noise sigma [mm]", 1000.0),
                "wind": ("wind_n", "wind gust bound [N]", 1.0),
                "wind_steady": ("wind_steady_n", "steady wind [N]", 1.0),
                "rover_accel": ("rover_accel", "rover acceleration [m/s^2]", 1.0),
                "rover_turn": ("rover_turn_rate", "rover turn rate [rad/s]", 1.0)}
#: docking tolerance: |ex|, |ey| <= 2 cm, |ez| <= 1 cm
TOL_XY_M, TOL_Z_M = 0.02, 0.01
#: a landing gear deeper than this below the platform surface is a penetration (hard landing)
PENETRATION_TOL_M = ContactParams().penetration_tol


def _num0(v, default: float = 0.0) -> float:
    """v as a float; None, NaN or non-numbers -> ``default``."""
    try:
        f = float(v)
    except (TypeError, ValueError):
        return default
    return f if math.isfinite(f) else default


class CsvJournal(rows.CsvJournal):
    """The sweep's CSV journal (:class:`coop_common.rows.CsvJournal`) with its columns."""

    def __init__(self, path: str | Path, columns: Sequence[str] = COLUMNS) -> None:
        super().__init__(path, columns)


def write_csv(path: str | Path, rows_: Sequence[dict], columns: Sequence[str] = COLUMNS) -> None:
    """All rows sorted by scenario index."""
    rows.write_csv(path, rows_, columns)


def read_csv(path: str | Path) -> list[dict]:
    """Rows of a results CSV with numbers and booleans parsed back (empty cells are NaN)."""
    out = []
    with open(path, newline="") as fh:
        for rec in csv.DictReader(fh):
            row: dict = {}
            for k, v in rec.items():
                if v in ("true", "false"):
                    row[k] = v == "true"
                elif k in ("status", "worker", "error", "terrain", "outcome", "camera"):
                    row[k] = v
                elif v == "":
                    row[k] = math.nan
                else:
                    try:
                        row[k] = int(v) if v.lstrip("-").isdigit() else float(v)
                    except ValueError:
                        row[k] = v
            out.append(row)
    return out


def _pct(values, qs=(50, 90, 95)) -> dict:
    a = np.array([v for v in values if isinstance(v, (int, float)) and math.isfinite(v)], float)
    if a.size == 0:
        return {f"p{q}": None for q in qs} | {"max": None, "count": 0}
    return {f"p{q}": float(np.percentile(a, q)) for q in qs} | {"max": float(a.max()),
                                                               "count": int(a.size)}


def _group_stats(rows: Sequence[dict], key: str) -> list[dict]:
    out = []
    for level, grp in groups(rows, key):
        docked = sum(bool(r["docked"]) for r in grp)
        out.append({key: level, "n": len(grp), "docked": docked,
                    "success_rate": docked / len(grp),
                    "final_error_p95_m": _pct([r["final_error_m"] for r in grp])["p95"],
                    "dock_time_p50_s": _pct([r["dock_time_s"] for r in grp if r["docked"]])["p50"],
                    "solver_failures": int(sum(r["solver_failures"] or 0 for r in grp))})
    return out


def within_tolerance(row: dict) -> bool:
    """Docked with |ex|, |ey| <= 2 cm and |ez| <= 1 cm."""
    try:
        return (bool(row["docked"]) and abs(row["final_ex"]) <= TOL_XY_M
                and abs(row["final_ey"]) <= TOL_XY_M and abs(row["final_ez"]) <= TOL_Z_M)
    except TypeError:
        return False


def summarise(rows: Sequence[dict], n_planned: int | None = None, **meta) -> dict:
    """Summary JSON: success rate, percentiles of dock time and final error, solver failures."""
    n = len(rows)
    docked = sum(bool(r["docked"]) for r in rows)
    errors = [r for r in rows if r["status"] == "error"]
    ran = [r for r in rows if r["status"] != "error"]
    fe = _pct([r["final_error_m"] for r in ran])
    clear = [r["min_clearance_m"] for r in ran if math.isfinite(r["min_clearance_m"])]
    fails = {
        "nmpc": int(sum(r["nmpc_failures"] for r in ran)),
        "lmpc": int(sum(r["lmpc_failures"] for r in ran)),
        "total": int(sum(r["solver_failures"] for r in ran)),
        "scenarios_with_failures": int(sum(r["solver_failures"] > 0 for r in ran)),
        "nonfinite_commands": int(sum(r["nonfinite_commands"] for r in ran)),
        "nonfinite_inputs": int(sum(_num0(r.get("nonfinite_inputs")) for r in ran)),
    }
    summary = {
        "n": n, "n_planned": n if n_planned is None else n_planned,
        "docked": docked, "not_docked": len(ran) - docked, "errors": len(errors),
        "success_rate": docked / n if n else 0.0,
        "within_tolerance": sum(within_tolerance(r) for r in rows),
        "final_error_p95_m": fe["p95"],
        "final_error_m": fe,
        "final_abs_error_p95_m": {
            ax: _pct([abs(r[f"final_e{ax}"]) for r in ran])["p95"] for ax in "xyz"},
        "dock_time_s": _pct([r["dock_time_s"] for r in ran if r["docked"]]),
        "switch_time_s": _pct([r["switch_time_s"] for r in ran]),
        "min_clearance_m": min(clear) if clear else None,
        "penetrations": sum(_num0(r.get("penetration_max_m")) > PENETRATION_TOL_M for r in ran),
        "crashes": sum(bool(r.get("crashed")) for r in ran),
        "penetration_max_m": max([_num0(r.get("penetration_max_m")) for r in ran], default=None),
        "touchdown_vz_mps": _pct([r.get("touchdown_vz_mps", math.nan) for r in ran]),
        "touchdown_vh_mps": _pct([r.get("touchdown_vh_mps", math.nan) for r in ran]),
        "touchdown_speed_p95_mps": _pct([r.get("touchdown_vz_mps", math.nan) for r in ran])["p95"],
        "touched_down": sum(math.isfinite(_num0(r.get("touchdown_vz_mps"), math.nan))
                            for r in ran),
        "slid_off": sum(bool(r.get("slid_off")) for r in ran),
        "go_arounds": int(sum(_num0(r.get("go_arounds")) for r in ran)),
        "runs_with_go_around": sum(_num0(r.get("go_arounds")) > 0 for r in ran),
        "relaunches": int(sum(_num0(r.get("relaunches")) for r in ran)),
        "outcomes": {o: sum(r.get("outcome") == o for r in ran) for o in OUTCOMES},
        "approach_violation_max_mps": max(
            [_num0(r.get("approach_violation_mps")) for r in ran], default=None),
        "disturbance_rms_error_n": _pct([r.get("disturbance_rms_error_n", math.nan)
                                         for r in ran], (50, 95)),
        "solver_failures": fails,
        "nmpc_ms_median": _pct([r["nmpc_ms_median"] for r in ran], (50,))["p50"],
        "lmpc_ms_median": _pct([r["lmpc_ms_median"] for r in ran], (50,))["p50"],
        "scenario_wall_time_s": _pct([r["wall_time_s"] for r in rows], (50, 95)),
        "by_delay": _group_stats(rows, "delay_s") if rows else [],
        "by_loss": _group_stats(rows, "loss_prob") if rows else [],
        **{f"by_{name}": _group_stats(rows, col) for name, (col, *_rest) in EXTRA_GROUPS.items()
           if rows and len({r[col] for r in rows}) > 1},
        "error_messages": sorted({r["error"] for r in errors})[:20],
    }
    summary.update(meta)
    return _clean(summary)


def _clean(obj):
    """NaN / inf -> None recursively, so that the summary is strict JSON."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, np.generic):
        return _clean(obj.item())
    return obj


def plot_success(summary: dict, out_dir: str | Path) -> list[Path]:
    """``success_vs_delay.png`` and ``success_vs_loss.png``: success rate and p95 final error."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for name, (col, label, scale) in (GROUPS | EXTRA_GROUPS).items():
        key = f"by_{name}"
        if name in EXTRA_GROUPS and key not in summary:
            continue
        stats = summary.get(key) or []
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
        x = [s[col] * scale for s in stats]
        a1.plot(x, [100 * s["success_rate"] for s in stats], "o-", label="docked (n per level)")
        for xi, s in zip(x, stats, strict=True):
            a1.annotate(f"n={s['n']}", (xi, 100 * s["success_rate"]), fontsize=7,
                        textcoords="offset points", xytext=(0, -12), ha="center")
        a1.set_ylabel("docked [%]")
        a1.set_ylim(-5, 105)
        a1.grid(True, alpha=0.3)
        a1.legend(fontsize=7, loc="lower left")
        err = [100 * s["final_error_p95_m"] if s["final_error_p95_m"] is not None else np.nan
               for s in stats]
        a2.plot(x, err, "s-", color="C1", label="95th percentile of the final error")
        a2.set_ylabel("final error p95 [cm]")
        a2.legend(fontsize=7, loc="upper left")
        if np.any(np.isfinite(err)):
            a2.set_ylim(bottom=0.0)
        a2.set_xlabel(label)
        a2.grid(True, alpha=0.3)
        fig.suptitle(f"Docking robustness against {label.split(' [')[0]}, "
                     f"n = {summary['n']} random scenarios")
        fig.tight_layout()
        p = Path(out_dir) / f"success_vs_{name}.png"
        fig.savefig(p, dpi=100)
        plt.close(fig)
        paths.append(p)
    return paths


def _mps(p: dict, keys=("p50", "p95", "max")) -> str:
    return " / ".join("-" if p.get(k) is None else f"{p[k]:.3f}" for k in keys)


def markdown(summary: dict) -> str:
    """The summary as Markdown: headline numbers and one table per fault level."""
    fe, dt = summary["final_error_m"], summary["dock_time_s"]
    sf = summary["solver_failures"]

    def cm(v):
        return "-" if v is None else f"{100 * v:.2f}"

    def sec(v):
        return "-" if v is None else f"{v:.1f}"

    lines = [f"`{summary.get('command', 'uav-ugv sweep')}`", "",
             f"- docked {summary['docked']}/{summary['n']} "
             f"({100 * summary['success_rate']:.1f} %), errors {summary['errors']}, "
             f"within tolerance {summary['within_tolerance']}",
             f"- final error p50 / p95 / max: {cm(fe['p50'])} / {cm(fe['p95'])} / "
             f"{cm(fe['max'])} cm; dock time p50 / p95: {sec(dt['p50'])} / {sec(dt['p95'])} s",
             f"- solver failures: NMPC {sf['nmpc']}, LMPC {sf['lmpc']} "
             f"(in {sf['scenarios_with_failures']} scenarios), non-finite commands caught "
             f"{sf['nonfinite_commands']}; min clearance "
             f"{cm(summary['min_clearance_m'])} cm; {summary['penetrations']} hard landings "
             f"(gear deeper than {100 * PENETRATION_TOL_M:g} cm below the platform surface)",
             f"- touchdown vertical speed p50 / p95 / max: {_mps(summary['touchdown_vz_mps'])} "
             f"m/s; horizontal p95 {_mps(summary['touchdown_vh_mps'], ('p95',))} m/s; "
             f"go-arounds {summary['go_arounds']} (in {summary['runs_with_go_around']} runs); "
             f"slid off {summary['slid_off']}; crashes (below the ground) {summary['crashes']}",
             "- outcomes: " + ", ".join(f"{k} {v}" for k, v in summary["outcomes"].items())
             + f"; lift-offs after a landing off the centre {summary['relaunches']}",
             ""]
    for name, (col, label, scale) in (GROUPS | EXTRA_GROUPS).items():
        stats = summary.get(f"by_{name}") or []
        if len(stats) < 2:
            continue
        lines += [f"| {label} | n | docked [%] | final error p95 [cm] | dock time p50 [s] |",
                  "|---|---|---|---|---|"]
        for g in stats:
            lines.append(f"| {g[col] * scale:.3g} | {g['n']} | {100 * g['success_rate']:.1f} | "
                         f"{cm(g['final_error_p95_m'])} | {sec(g['dock_time_p50_s'])} |")
        lines.append("")
    return "\n".join(lines)
