"""``aslb-coop bench``: lumped vs distributed EoM, coupled dynamics, walking QPs, docking MPCs."""

from __future__ import annotations

import argparse


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--robots", metavar="NAMES", default=None,
                   help="comma-separated robot names or URDF paths "
                        "(default: aslb,bolt,solo12,talos,g1)")
    p.add_argument("--quick", action="store_true",
                   help="smaller chains and fewer repeats: finishes within a minute")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object with every figure instead of the table")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="also write bench.json, bench.txt and PNG plots into DIR")
    from coop_common.cli import add_force_argument

    add_force_argument(p)
    p.add_argument("--only", metavar="SECTIONS", default=None,
                   help="comma-separated subset of robots, chain, aslb_closed_loop, coupled, "
                        "walking, wbc, docking, agents_parallel, native")
    p.add_argument("--calls", type=int, default=None,
                   help="calls per timed function (median; at least 1000)")


def run(args: argparse.Namespace) -> int:
    import json
    import shlex
    import sys

    from aslb_coop.bench.runner import SECTIONS, BenchConfig, run_all
    from aslb_coop.errors import InputError
    from aslb_coop.robots.catalog import resolve_urdf

    if getattr(args, "out", None):
        from coop_common.io import check_output_dir

        check_output_dir(args.out, force=args.force)
    robots = None
    if args.robots is not None:
        robots = [r.strip() for r in args.robots.split(",") if r.strip()]
        if not robots:
            raise InputError("--robots needs at least one robot name or URDF path")
        for r in robots:  # bad names fail up front, before minutes of benchmarking
            resolve_urdf(r)
    cfg = BenchConfig.make(robots, args.quick)
    if args.calls is not None:
        if args.calls < 1000:
            raise InputError(f"--calls must be at least 1000 (got {args.calls})")
        cfg.calls = args.calls
    if args.only is not None:
        only = [x.strip() for x in args.only.split(",") if x.strip()]
        bad = [x for x in only if x not in SECTIONS]
        if bad or not only:
            raise InputError(f"--only: unknown section(s) {', '.join(bad) or '(none)'}; "
                             f"choose from {', '.join(SECTIONS)}")
        cfg.sections = only
    command = "aslb-coop bench " + " ".join(shlex.quote(a) for a in sys.argv[2:])

    from coop_common.progress import ProgressLine

    line = ProgressLine(quiet=args.json)

    def say(msg: str) -> None:
        line.update(f"bench: {msg}")

    import os

    # Anything a section prints (C libraries included) goes to stderr: stdout is the report.
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        res = run_all(cfg, command=command.strip(), progress=say)
    finally:
        line.close()
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
    from aslb_coop.bench.report import text_report, write_outputs

    if args.out is not None:
        files = write_outputs(res, args.out, force=args.force)
        if not args.json:
            print(f"wrote {', '.join(files)} to {args.out}", file=sys.stderr)
    if args.json:
        print(json.dumps(res, default=float))
    else:
        print(text_report(res))
    return 0
