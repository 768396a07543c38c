"""aslb-coop: split URDF robots into cooperative agents, check, walk, view, benchmark."""

from __future__ import annotations

from collections.abc import Sequence

#: command lines shown at the end of ``aslb-coop --help``
EXAMPLES = (
    "aslb-coop demo --quick    # the paper end to end, into results/",
    "aslb-coop check talos     # certify a split against the lumped model",
    "aslb-coop walk --robot bolt --simulate --vref 0.2,0 --html bolt.html  # Bolt walks",
)

#: subcommand -> (module defining configure/run, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "robots": ("aslb_coop.cli.robots", "list the robot names that resolve on this machine"),
    "split": ("aslb_coop.cli.split",
              "split a URDF robot into agents (URDFs + graph.json)"),
    "check": ("aslb_coop.cli.check",
              "certify the coupled agents against the lumped dynamics"),
    "walk": ("aslb_coop.cli.walk",
             "walk the ASLB (QP chain) or any biped (--robot NAME)"),
    "walk-sweep": ("aslb_coop.cli.walk_sweep",
                   "Monte Carlo of randomised walks (pushes, model error)"),
    "balance": ("aslb_coop.cli.balance", "keep a robot standing on its feet (talos, solo12)"),
    "view": ("aslb_coop.cli.view", "show a split robot or a walk in meshcat"),
    "bench": ("aslb_coop.cli.bench", "benchmark lumped vs distributed EoM, QPs and MPCs"),
    "demo": ("aslb_coop.cli.demo", "run the paper end to end into one results folder"),
}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``aslb-coop`` console script."""
    from coop_common.cli import run_cli
    from coop_common.errors import ToolkitError

    return run_cli("aslb-coop", __doc__ or "", COMMANDS, (ToolkitError,), argv,
                   EXAMPLES)


if __name__ == "__main__":
    raise SystemExit(main())
