#!/usr/bin/env python
"""Bolt's push recovery against the impulse: forward and lateral pushes at six phases of the
gait cycle, in both engines, at each impulse per kg (the push cases of
``benchmarks/walk_targets.py``, ``run_bolt_case``).

Usage: ``python scripts/bolt_push_limits.py [--impulses 0.25,0.35,0.5] [--workers 2] [--json]``
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

from walk_targets import run_bolt_case  # noqa: E402


def _one(args: tuple[str, str, float]) -> tuple[str, str, float, bool]:
    engine, case, impulse = args
    m = run_bolt_case(engine, case, impulse)
    return engine, case, impulse, bool(not m["fell"] and m["steps_completed"] >= 20)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--impulses", default="0.25,0.35,0.5", help="N s per kg, comma-separated")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    try:
        impulses = [float(x) for x in a.impulses.split(",") if x.strip()]
    except ValueError:
        print(f"--impulses must be numbers, got '{a.impulses}'", file=sys.stderr)
        return 2
    if not impulses or any(not x > 0 for x in impulses):
        print("--impulses must be positive numbers [N s/kg]", file=sys.stderr)
        return 2
    jobs = [(e, f"push_{d}_{k}", x) for x in impulses for e in ("pinocchio", "mujoco")
            for d in ("forward", "lateral") for k in range(6)]
    with ProcessPoolExecutor(max(1, min(a.workers, 2))) as pool:
        res = list(pool.map(_one, jobs))
    out = []
    for x in impulses:
        for e in ("pinocchio", "mujoco"):
            for d in ("forward", "lateral"):
                ok = [r[3] for r in res if r[0] == e and r[2] == x and f"_{d}_" in r[1]]
                out.append({"impulse_per_kg": x, "engine": e, "direction": d,
                            "recovered": sum(ok), "phases": len(ok)})
    if a.json:
        print(json.dumps(out, indent=2))
    else:
        print("| impulse [N s/kg] | engine | direction | recovered of 6 phases |")
        print("|---|---|---|---|")
        for r in out:
            print(f"| {r['impulse_per_kg']:.2f} | {r['engine']} | {r['direction']} | "
                  f"{r['recovered']} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
