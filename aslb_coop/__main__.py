"""``aslb-coop``: split URDF robots into cooperative agents, check, walk, view, benchmark."""

from __future__ import annotations

from collections.abc import Sequence

#: subcommand -> (module defining configure/run, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "robots": ("aslb_coop.commands.robots", "list the robot names that resolve on this machine"),
    "split": ("aslb_coop.commands.split",
              "split a URDF robot into cooperative agents (URDFs + graph.json)"),
    "check": ("aslb_coop.commands.check",
              "certify that the coupled agents reproduce the lumped dynamics"),
    "walk": ("aslb_coop.commands.walk", "plan an ASLB walk with the chain of cooperative QPs"),
    "view": ("aslb_coop.commands.view", "show a robot split into agents, or a walk, in meshcat"),
    "bench": ("aslb_coop.commands.bench", "benchmark lumped vs distributed EoM, QPs and MPCs"),
    "demo": ("aslb_coop.commands.demo", "run the paper end to end into one results folder"),
}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``aslb-coop`` console script."""
    from .cli import run_cli
    from .exceptions import CoopError

    errors: tuple[type[BaseException], ...] = (CoopError,)
    try:  # docking errors can surface through ``demo``
        from uav_ugv.exceptions import UavUgvError

        errors = (CoopError, UavUgvError)
    except ImportError:  # pragma: no cover
        pass
    return run_cli("aslb-coop", __doc__ or "", COMMANDS, errors, argv)


if __name__ == "__main__":
    raise SystemExit(main())
