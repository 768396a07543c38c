"""``aslb-coop``: split URDF robots into cooperative agents, check, walk, view, benchmark."""

from __future__ import annotations

from collections.abc import Sequence

#: subcommand -> (module defining configure/run, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "robots": ("aslb_coop.cli.robots", "list the robot names that resolve on this machine"),
    "split": ("aslb_coop.cli.split",
              "split a URDF robot into cooperative agents (URDFs + graph.json)"),
    "check": ("aslb_coop.cli.check",
              "certify that the coupled agents reproduce the lumped dynamics"),
    "walk": ("aslb_coop.cli.walk",
             "plan an ASLB walk (chain of QPs); --simulate walks it in closed loop; "
             "--robot NAME: any profiled point-foot biped, closed loop"),
    "balance": ("aslb_coop.cli.balance",
                "keep a profiled robot (talos, solo12, ...) standing under the cooperative QP"),
    "view": ("aslb_coop.cli.view", "show a robot split into agents, or a walk, in meshcat"),
    "bench": ("aslb_coop.cli.bench", "benchmark lumped vs distributed EoM, QPs and MPCs"),
    "demo": ("aslb_coop.cli.demo", "run the paper end to end into one results folder"),
}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``aslb-coop`` console script."""
    from coop_common.cli import run_cli
    from coop_common.errors import ToolkitError

    return run_cli("aslb-coop", __doc__ or "", COMMANDS, (ToolkitError,), argv)


if __name__ == "__main__":
    raise SystemExit(main())
