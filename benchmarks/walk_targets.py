"""Closed-loop walking targets in both engines: one process per case (2 workers).

Usage: ``python benchmarks/walk_targets.py [--out DIR] [--engines pinocchio,mujoco]
[--cases NAME,...] [--workers 2]``. Writes ``walk_targets.json`` and ``walk_targets.md``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

#: name -> (u_ref F_I [m/s], mu, pushes "FX,FY,FZ@T+D", noise [m, rad])
CASES: dict[str, tuple[tuple[float, float, float], float, tuple[str, ...], float]] = {
    "fwd_0.05": ((0.05, 0.0, 0.0), 0.7, (), 0.0),
    "fwd_0.10": ((0.10, 0.0, 0.0), 0.7, (), 0.0),
    "fwd_0.15": ((0.15, 0.0, 0.0), 0.7, (), 0.0),
    "diag_+0.03": ((0.10, 0.0, 0.03), 0.7, (), 0.0),
    "diag_-0.03": ((0.10, 0.0, -0.03), 0.7, (), 0.0),
    "mu_0.4": ((0.10, 0.0, 0.0), 0.4, (), 0.0),
    "push_lateral_8N": ((0.10, 0.0, 0.0), 0.7, ("0,8,0@2.18+0.1",), 0.0),
    "push_forward_5N": ((0.10, 0.0, 0.0), 0.7, ("5,0,0@2.18+0.1",), 0.0),
    "noise_1mm": ((0.10, 0.0, 0.0), 0.7, (), 0.001),
}
#: angle noise [rad] where it differs from the position noise (the issue's 1 mm / 0.01 rad)
NOISE_ANGLE: dict[str, float] = {"noise_1mm": 0.01}
STEPS = 20


def run_case(engine: str, name: str) -> dict:
    from aslb_coop.control import ClosedLoopConfig, GaitConfig, parse_push, walk_closed_loop
    from aslb_coop.engines import make_engine

    u, mu, pushes, noise = CASES[name]
    cfg = ClosedLoopConfig(steps=STEPS, gait=GaitConfig(u_ref=u), noise=noise,
                           noise_angle=NOISE_ANGLE.get(name),
                           pushes=tuple(parse_push(p) for p in pushes))
    t0 = time.perf_counter()
    res = walk_closed_loop(cfg, make_engine(engine, mu=mu))
    out = res.metrics()
    out.update(case=name, wall_s=time.perf_counter() - t0, mu=mu, pushes=list(pushes),
               noise=noise, noise_angle=NOISE_ANGLE.get(name, noise))
    return out


def verdict(m: dict) -> dict[str, bool]:
    """Which targets a run meets (see the table in docs/simulation.md)."""
    u = np.asarray(m["u_ref"])
    v = np.asarray(m["simulated_mean_velocity_world"])
    ok = {"no_fall": not m["fell"] and m["steps_completed"] >= STEPS,
          "velocity": bool(np.linalg.norm(v - u) <= 0.1 * np.linalg.norm(u) + 0.005),
          "separation": m["min_foot_separation_m"] >= 0.04,
          "torque": m["max_torque_nm"] <= 12.0 + 1e-6,
          "qp_failures": m["qp_failures"] == 0}
    if m["engine"] == "pinocchio":
        ok["slip"] = m["max_foot_slip_m"] <= 0.002
    if abs(u[2]) < 1e-12:
        ok["heading"] = m["heading_drift_deg"] <= 10.0
        ok["lateral"] = m["lateral_drift_m"] <= 0.05
    return ok


def markdown(rows: list[dict]) -> str:
    head = ("| engine | case | steps | fell | v_sim [m/s] | |v-u| [m/s] | heading [deg] | "
            "lateral [m] | slip [mm] | sep [cm] | tau [N m] | QP fail | QP ms med/p99 | "
            "wall [s] | missed |")
    lines = [head, "|" + "---|" * 15]
    for m in rows:
        v = m["simulated_mean_velocity_world"]
        err = float(np.linalg.norm(np.asarray(v) - np.asarray(m["u_ref"])))
        missed = [k for k, ok in verdict(m).items() if not ok]
        lines.append(
            f"| {m['engine']} | {m['case']} | {m['steps_completed']} | {m['fell']} | "
            f"({v[0]:.3f}, {v[1]:.3f}, {v[2]:.3f}) | {err:.4f} | {m['heading_drift_deg']:.1f} | "
            f"{m['lateral_drift_m']:.3f} | {1e3 * m['max_foot_slip_m']:.1f} | "
            f"{1e2 * m['min_foot_separation_m']:.1f} | {m['max_torque_nm']:.1f} | "
            f"{m['qp_failures']} | {m['control_qp_ms']['median']:.2f}/"
            f"{m['control_qp_ms']['p99']:.2f} | {m['wall_s']:.1f} | "
            f"{', '.join(missed) or '-'} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="benchmarks/results")
    ap.add_argument("--engines", default="pinocchio,mujoco")
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    engines = [e for e in a.engines.split(",") if e]
    cases = [c for c in a.cases.split(",") if c]
    bad = [c for c in cases if c not in CASES]
    if bad:
        print(f"unknown case(s) {', '.join(bad)} (choose {', '.join(CASES)})", file=sys.stderr)
        return 2
    jobs = [(e, c) for e in engines for c in cases]
    with ProcessPoolExecutor(max_workers=max(1, min(a.workers, 2))) as pool:
        rows = list(pool.map(run_case, *zip(*jobs, strict=True)))
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "walk_targets.json").write_text(json.dumps(rows, indent=2))
    (out / "walk_targets.md").write_text(markdown(rows))
    print(markdown(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
