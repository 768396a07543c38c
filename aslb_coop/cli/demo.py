"""``aslb-coop demo [--out results] [--quick]``: the paper end to end into ONE results folder.

Runs, in-process through the CLIs: the ASLB split certificate (``aslb-coop check aslb``), the
ASLB agents page, a walk (``aslb-coop walk``), both docking scenarios (``uav-ugv dock``); writes
their plots, data and 3D pages, ``summary.json`` (every step's command, exit code, time and
JSON) and ``index.html`` linking everything; prints one line per step with its headline
number, and the page to open.  The folder is replaced
all at once at the end (nothing partial).  Exit 0 when every step succeeded, 1 otherwise
(the failed steps are named on stderr and in summary.json).
"""

from __future__ import annotations

import argparse


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="results", metavar="DIR",
                   help="results folder (default: results)")
    from coop_common.cli import add_force_argument

    add_force_argument(p)
    p.add_argument("--quick", action="store_true",
                   help="fewer certificate samples and walk steps")
    p.add_argument("--only", action="extend", nargs="+", metavar="STEP", default=None,
                   help="run only these steps (certificate agents_page walk dock_proximity "
                        "dock_long_range)")


def run(args: argparse.Namespace) -> int:
    import json
    import sys
    import time
    from pathlib import Path

    from aslb_coop.cli.demo_report import index_html, summary_lines
    from aslb_coop.cli.demo_steps import ensure_walk_page, plan_steps, run_step, walk_headline
    from aslb_coop.errors import InputError
    from coop_common.io import check_output_dir

    check_output_dir(args.out, force=args.force)
    from coop_common.io import atomic_output_dir

    out = Path(args.out)
    t0 = time.perf_counter()
    results = []
    with atomic_output_dir(out, force=args.force) as tmp:
        steps = plan_steps(tmp, args.quick)
        if args.only:
            names = [s[0] for s in steps]
            bad = [n for n in args.only if n not in names]
            if bad:
                raise InputError(f"unknown demo step(s) {', '.join(bad)} "
                                 f"(choose from {', '.join(names)})")
            steps = [s for s in steps if s[0] in args.only]
        from coop_common.progress import ProgressLine

        line = ProgressLine()
        print(f"aslb-coop demo{' --quick' if args.quick else ''}: {len(steps)} steps into {out}/",
              flush=True)
        for k, (name, prog, argv) in enumerate(steps, 1):
            line.update(f"[{k}/{len(steps)}] {name}: {prog} {argv[0]} ...")
            res = run_step(name, prog, argv, tmp, out)
            if name == "walk":
                ensure_walk_page(res, tmp)
            results.append(res)
            line.close()
            print(f"[{k}/{len(steps)}] {summary_lines([res])[0]} ({res.seconds:.0f} s)", flush=True)
        seconds = time.perf_counter() - t0
        walk_res = next((r for r in results if r.name == "walk"), None)
        summary = {
            "format": "aslb-coop-demo/1", "quick": bool(args.quick),
            "walk": None if walk_res is None else walk_headline(walk_res),
            "ok": all(r.ok for r in results), "seconds": round(seconds, 2),
            "steps": {r.name: r.to_json() for r in results},
        }
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        (tmp / "index.html").write_text(index_html(results, args.quick, seconds))
    failed = [r for r in results if not r.ok]
    for r in failed:
        print(f"aslb-coop demo: step '{r.name}' failed (exit {r.returncode}): "
              f"{r.error or 'see summary.json'}", file=sys.stderr)
    sys.stderr.flush()
    print(f"done in {time.perf_counter() - t0:.0f} s; every file is listed in "
          f"{out / 'summary.json'}")
    print(f"open {out / 'index.html'}")
    return 1 if failed else 0
