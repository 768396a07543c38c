"""Dock the quadcopter on a moving rover in a scenario of your own, and write its 3D page.

Shows: ``uav_ugv.custom`` (quad start [m] NED z down, rover start [m, m, rad], rover speed
[m/s] and yaw rate [rad/s]), ``uav_ugv.SimConfig`` and ``uav_ugv.simulate`` (fast NMPC far from
the rover, LMPC near it, paper Sec. 7), an optional ``uav_ugv.FaultConfig`` (message delay,
loss, noise, gusts), ``uav_ugv.write_npz`` and ``uav_ugv.export_dock_html``.

Run (then open the page in a browser)::

    python examples/dock_custom.py [OUT_DIR] [DISTANCE_M]   # default: results/example_dock, 4
"""

from __future__ import annotations

import sys
from pathlib import Path

import uav_ugv


def _s(t: float | None) -> str:
    return "never" if t is None else f"{t:.2f} s"


def main(argv: list[str]) -> int:
    out = Path(argv[0] if argv else "results/example_dock")
    d = float(argv[1]) if len(argv) > 1 else 4.0
    scenario = uav_ugv.custom(quad_start=(-d, 1.0, -3.0), rover_start=(0.0, 0.0, 0.3),
                              rover_speed=0.6, rover_yaw_rate=0.05)
    faults = uav_ugv.FaultConfig(delay_s=0.02, loss_prob=0.05, seed=1)
    res = uav_ugv.simulate(scenario, uav_ugv.SimConfig(), faults=faults)

    err = res.final_error if res.final_error is not None else [float("nan")] * 3
    print(f"custom scenario ({d:g} m away, rover at 0.6 m/s): outcome {res.outcome}, "
          f"docked={res.docked} at {_s(res.dock_time)}, "
          f"NMPC->LMPC switch at {_s(res.switch_time)}, "
          f"final error [{err[0]:+.3f} {err[1]:+.3f} {err[2]:+.3f}] m, "
          f"packets lost {res.packets_lost}")

    out.mkdir(parents=True, exist_ok=True)
    uav_ugv.write_npz(res, out / "dock.npz")
    page = uav_ugv.export_dock_html(out / "dock.npz", out / "dock.html")
    print(f"page: {page} (open it in a browser)")
    return 0 if res.docked else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
