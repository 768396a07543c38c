"""dock.npz (format "uav-ugv-dock/1") writer / reader and the JSON summary.

Keys: format, t (K,), quad_state (K,12), quad_input (K,4), rover_state (K,5), rover_input (K,2),
dock_point (K,3), mode (K,) (0 = NMPC+LMPC, 1 = LMPC only), switch_time (nan if none),
nmpc_trigger_t, nmpc_solve_ms, lmpc_solve_ms, frame = "NED z-down", summary_json (str), plus
error (K,3), clearance (K,), wind_force (K,3), dock_time (nan if none), nmpc_cpu_ms,
lmpc_cpu_ms (thread CPU times of the solves).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from uav_ugv.dock_result import DockResult
from uav_ugv.errors import ResultFormatError

FORMAT = "uav-ugv-dock/1"
REQUIRED = ("format", "t", "quad_state", "quad_input", "rover_state", "rover_input",
            "dock_point", "mode", "switch_time", "nmpc_trigger_t", "nmpc_solve_ms",
            "lmpc_solve_ms", "frame", "summary_json")


def _nan(v: float | None) -> float:
    return float("nan") if v is None else float(v)


def write_npz(res: DockResult, path: str | Path, summary: dict | None = None) -> None:
    """Write ``res`` to ``path`` (caller provides an atomic temp path)."""
    summary = summary if summary is not None else res.summary()
    with open(path, "wb") as fh:
        np.savez_compressed(
            fh, format=np.array(FORMAT), t=res.t, quad_state=res.quad_state,
            quad_input=res.quad_input, rover_state=res.rover_state, rover_input=res.rover_input,
            dock_point=res.dock_point, mode=res.mode, switch_time=_nan(res.switch_time),
            dock_time=_nan(res.dock_time), nmpc_trigger_t=res.nmpc_trigger_t,
            nmpc_solve_ms=res.nmpc_solve_ms, lmpc_solve_ms=res.lmpc_solve_ms,
            error=res.error, clearance=res.clearance, wind_force=res.wind_force,
            nmpc_cpu_ms=res.nmpc_cpu_ms, lmpc_cpu_ms=res.lmpc_cpu_ms,
            frame=np.array("NED z-down"), summary_json=np.array(json.dumps(summary)))


def read_npz(path: str | Path) -> dict:
    """Arrays of a dock.npz as a dict (``summary`` parsed); ResultFormatError if not ours."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            d = {k: z[k] for k in z.files}
    except (OSError, ValueError) as err:
        raise ResultFormatError(f"cannot read docking result {path}: {err}") from None
    missing = [k for k in REQUIRED if k not in d]
    if missing or str(d.get("format")) != FORMAT:
        raise ResultFormatError(
            f"{path} is not a '{FORMAT}' docking result (missing {missing or 'format'})")
    d["summary"] = json.loads(str(d["summary_json"]))
    return d


def write_summary(summary: dict, path: str | Path) -> None:
    """Pretty JSON summary file."""
    Path(path).write_text(json.dumps(summary, indent=2) + "\n")
