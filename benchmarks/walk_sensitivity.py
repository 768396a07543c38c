"""Sensitivity sweep of the closed-loop walk (sampling period, phase durations, friction model,
leg asymmetry, sensor noise) in both engines, at most 2 worker processes.

Usage: ``python benchmarks/walk_sensitivity.py [--out DIR] [--engines pinocchio,mujoco]
[--steps 8] [--workers 2]``. Writes ``walk_sensitivity.json`` and ``walk_sensitivity.md``.
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from aslb_coop.control.sensitivity import markdown, run_variant, variants


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="benchmarks/results")
    ap.add_argument("--engines", default="pinocchio,mujoco")
    ap.add_argument("--steps", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    engines = tuple(e for e in a.engines.split(",") if e)
    bad = [e for e in engines if e not in ("pinocchio", "mujoco")]
    if bad or a.steps < 1:
        print(f"need engines among pinocchio,mujoco and --steps >= 1 (got {a.engines}, "
              f"{a.steps})", file=sys.stderr)
        return 2
    jobs = variants(engines, a.steps)
    with ProcessPoolExecutor(max_workers=max(1, min(a.workers, 2))) as pool:
        rows = list(pool.map(run_variant, jobs))
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "walk_sensitivity.json").write_text(json.dumps(rows, indent=2, default=float))
    (out / "walk_sensitivity.md").write_text(markdown(rows))
    print(markdown(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
