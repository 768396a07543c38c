#!/usr/bin/env python
"""Render docs/performance.md from one ``bench.json``: ``python benchmarks/performance_md.py
RESULTS/bench.json docs/performance.md [NOTE [PLOTS_DIR_RELATIVE_TO_THE_MD]]``."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from aslb_coop.bench.markdown import performance_md
from coop_common.io import atomic_output_file

if __name__ == "__main__":
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    res = json.loads(Path(sys.argv[1]).read_text())
    note = sys.argv[3] if len(sys.argv) > 3 else ""
    plots = sys.argv[4] if len(sys.argv) > 4 else None
    with atomic_output_file(sys.argv[2]) as tmp:
        tmp.write_text(performance_md(res, note, plots) + "\n")
