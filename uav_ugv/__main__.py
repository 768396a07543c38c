"""``uav-ugv``: fast-slow cooperative MPC docking of a quadcopter on a moving rover."""

from __future__ import annotations

from collections.abc import Sequence

COMMANDS: dict[str, tuple[str, str]] = {
    "dock": ("uav_ugv.commands.dock",
             "simulate the quadcopter docking on the rover (NMPC + LMPC)"),
    "view": ("uav_ugv.commands.view", "replay a dock.npz in meshcat"),
    "sweep": ("uav_ugv.commands.sweep",
              "Monte Carlo sweep of randomised docking scenarios with faults"),
}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``uav-ugv`` console script."""
    from aslb_coop.cli import run_cli
    from aslb_coop.exceptions import CoopError

    from .exceptions import UavUgvError

    return run_cli("uav-ugv", __doc__ or "", COMMANDS, (UavUgvError, CoopError), argv)


if __name__ == "__main__":
    raise SystemExit(main())
