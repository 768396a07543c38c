#!/usr/bin/env python
"""Run every benchmark once: ``python benchmarks/run_all.py [aslb-coop bench flags]``.

Same as ``aslb-coop bench``; the code lives in :mod:`aslb_coop.bench`. Without flags it runs
the full benchmark and writes ``benchmarks/results/`` (bench.json, bench.txt, PNGs).
"""

from __future__ import annotations

import sys
from pathlib import Path

from aslb_coop.__main__ import main

if __name__ == "__main__":
    args = sys.argv[1:] or ["--out", str(Path(__file__).resolve().parent / "results")]
    raise SystemExit(main(["bench", *args]))
