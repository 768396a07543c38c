#!/usr/bin/env python
"""The largest base push a profiled robot recovers from while balancing (``aslb-coop
balance``): forward (+x) and lateral (+y) pushes of D s (``--push-duration``, 0.1) at
t = 1 s, each impulse in its own run (to 2.5 s after the push); recovered = no fall and the
CoM back within 1 cm within 2 s of the push's end; clean = recovered with slip and
sole-corner lift under 1 mm.

Usage: ``python scripts/balance_push_limits.py ROBOT [--engine mujoco] [--impulses 10,20,30]
[--push-duration 0.1] [--workers 2]`` (impulses [N s]).
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor


def _one(args: tuple[str, str, str, float, float]) -> tuple[str, float, bool, bool, str]:
    from aslb_coop.control.balance_loop import BalanceConfig, balance
    from aslb_coop.control.balance_robot import BalanceRobot
    from aslb_coop.control.push import Push
    from aslb_coop.engines import make_engine

    robot, engine, axis, impulse, dur = args
    f = [0.0, 0.0, 0.0]
    f["xy".index(axis)] = impulse / dur
    r = BalanceRobot(robot)
    res = balance(BalanceConfig(duration=3.5 + dur, pushes=(Push((f[0], f[1], f[2]), 1.0, dur),)),
                  make_engine(engine, robot=robot), r)
    ok = not res.fell and bool(res.pushes[0]["recovered"])
    clean = ok and res.slip_max_m < 1e-3 and res.corner_lift_max_m < 1e-3
    note = (res.fall_reason if res.fell else
            f"CoM max {1e3 * res.com_error_max_m:.1f} mm, back in "
            f"{res.pushes[0]['back_within_tol_after_s']:.2f} s, slip {1e3 * res.slip_max_m:.2f} "
            f"mm, lift {1e3 * res.corner_lift_max_m:.2f} mm, tau {res.max_torque_ratio:.0%}")
    return axis, impulse, ok, clean, note


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("robot")
    ap.add_argument("--engine", default="mujoco")
    ap.add_argument("--impulses", default="10,20,30", help="N s, comma-separated")
    ap.add_argument("--push-duration", type=float, default=0.1, help="s")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    try:
        imp = [float(x) for x in a.impulses.split(",") if x.strip()]
    except ValueError:
        print(f"--impulses must be numbers, got '{a.impulses}'", file=sys.stderr)
        return 2
    if not imp or any(not x > 0 for x in imp) or not 1 <= a.workers <= 2 \
            or not 0 < a.push_duration <= 1:
        print("--impulses must be positive [N s], --push-duration in (0, 1] s and --workers "
              "1 or 2", file=sys.stderr)
        return 2
    cases = [(a.robot, a.engine, ax, i, a.push_duration) for ax in "xy" for i in imp]
    with ProcessPoolExecutor(a.workers) as ex:
        rows = list(ex.map(_one, cases))
    print(f"| {a.robot} ({a.engine}, {a.push_duration:g} s pushes) | impulse [N s] | "
          "recovered | clean | |\n"
          "|---|---|---|---|---|")
    for ax, i, ok, clean, note in rows:
        print(f"| {'forward' if ax == 'x' else 'lateral'} | {i:g} | {'yes' if ok else 'no'} "
              f"| {'yes' if clean else 'no'} | {note} |")
    for ax in "xy":
        good = [i for x, i, ok, _, _ in rows if x == ax and ok]
        neat = [i for x, i, _, c, _ in rows if x == ax and c]
        print(f"largest recovered {'forward' if ax == 'x' else 'lateral'}: "
              f"{max(good) if good else 0:g} N s (clean: {max(neat) if neat else 0:g} N s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
