"""uav-ugv: fast-slow cooperative MPC docking of a quadcopter on a moving rover."""

from __future__ import annotations

from collections.abc import Sequence

#: command lines shown at the end of ``uav-ugv --help``
EXAMPLES = (
    "uav-ugv dock --scenario proximity --html dock.html   # one docking, its page",
    "uav-ugv dock --noise 0.05 --camera default --json    # on the pad camera",
    "uav-ugv sweep --n 50 --workers 2 --out runs/sweep     # a Monte Carlo sweep",
)

COMMANDS: dict[str, tuple[str, str]] = {
    "dock": ("uav_ugv.cli.dock",
             "the quadcopter docks on the moving rover (NMPC + LMPC)"),
    "view": ("uav_ugv.cli.view", "replay a dock.npz in meshcat"),
    "sweep": ("uav_ugv.cli.sweep",
              "Monte Carlo sweep of randomised dockings with faults"),
}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``uav-ugv`` console script."""
    from coop_common.cli import run_cli
    from coop_common.errors import ToolkitError

    return run_cli("uav-ugv", __doc__ or "", COMMANDS, (ToolkitError,), argv,
                   EXAMPLES)


if __name__ == "__main__":
    raise SystemExit(main())
