"""``aslb-coop robots``."""

from __future__ import annotations

import argparse
import json


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print a JSON list")


def run(args: argparse.Namespace) -> int:
    from aslb_coop.robots.catalog import available_robots

    entries = available_robots()
    if args.json:
        print(json.dumps([{"name": e.name, "path": str(e.path), "source": e.source,
                           "fixed_base": e.fixed_base} for e in entries]))
    else:
        for e in entries:
            base = "fixed" if e.fixed_base else "floating"
            print(f"{e.name:16s} {base:8s} {e.source:18s} {e.path}")
    return 0
