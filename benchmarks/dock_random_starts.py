#!/usr/bin/env python
"""Random nominal docking starts (target): quad within 20 m of the rover, rover speed up
to 1 m/s, random headings, some turning (|wz| <= 0.2 rad/s), no faults.

``python benchmarks/dock_random_starts.py [--n 30] [--seed 2]``: one line per run and a tally of
runs meeting |ex|, |ey| <= 2 cm, |ez| <= 1 cm, clearance >= 0.  (``uav-ugv sweep`` is
the parallel, fault-aware version of this.)
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main() -> int:
    from uav_ugv.sim import simulate
    from uav_ugv.world.scenarios import custom

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=30)
    ap.add_argument("--seed", type=int, default=2)
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    good, worst = 0, np.zeros(3)
    for i in range(a.n):
        r, th = rng.uniform(0, 20), rng.uniform(0, 2 * np.pi)
        qs = (0.0, 0.0, -rng.uniform(0.5, 3.0))
        rs = (r * np.cos(th), r * np.sin(th), rng.uniform(-np.pi, np.pi))
        v = rng.uniform(0, 1)
        w = float(rng.choice([0.0, rng.uniform(-0.2, 0.2)]))
        t0 = time.perf_counter()
        s = simulate(custom(qs, rs, v, w)).summary()
        e = np.array(s["final_position_error"])
        ok = (s["docked"] and abs(e[0]) <= 0.02 and abs(e[1]) <= 0.02 and abs(e[2]) <= 0.01
              and s["min_clearance_m"] >= 0)
        good += ok
        worst = np.maximum(worst, np.abs(e))
        print(f"{i:3d} {'OK ' if ok else 'BAD'} range {r:5.1f} m v {v:.2f} w {w:+.2f} "
              f"z0 {qs[2]:+.1f}: dock {s['dock_time_s']} s, error {np.round(e, 4)}, "
              f"clearance {s['min_clearance_m']:.4f}, failures {s['solver_failures']}, "
              f"wall {time.perf_counter() - t0:.1f} s", flush=True)
    print(f"{good}/{a.n} docked within tolerance; worst |e| = {np.round(worst, 4)} m")
    return 0 if good == a.n else 1


if __name__ == "__main__":
    raise SystemExit(main())
