#!/usr/bin/env python
"""Rerun the commands behind the tables of README.md and docs/*.md; report stale numbers.

A table is checked when an HTML comment right above it names its commands and which JSON value
each cell quotes, in one of two shapes (JSON inside ``<!-- check: ... -->``):

* row-wise: one command per row, ``{row}`` replaced by the row's key (the first word of its
  first cell, or ``"args"`` maps row labels to keys), ``"cols"`` maps column headers to paths::

    <!-- check: {"cmd": "aslb-coop check {row} --json", "rows": ["bolt", "g1"],
                 "cols": {"lumped nv": "lumped_nv", "max accel error": "max_accel_error"}} -->

* column-wise: one command per column (``"cmds"``: header -> command), ``"rows"`` maps row
  labels (prefixes) to paths::

    <!-- check: {"cmds": {"ours, proximity": "uav-ugv dock --scenario proximity --json"},
                 "rows": {"docked at": "dock_time_s", "max thrust": "max_thrust_n"}} -->

A path is ``key.sub[0]``, ``key[0:2]`` or ``list[*].key``, optionally scaled (``x*1000``); a
list of paths stands for a cell quoting several values.
Every number printed in a cell is compared, in order, with the value(s) of its path: a
difference beyond the cell's printed precision (half a unit of its last digit) is reported.  A
cell without numbers must match a null value.  ``"quick": [labels]`` names the rows (row-wise)
or columns (column-wise) that ``--quick`` reruns; tables without it are skipped by ``--quick``.
Commands are ``aslb-coop ...``, ``uav-ugv ...`` or ``python scripts/NAME.py ...``; ``{tmp}`` in a
command is a scratch folder.  Timings are never annotated (not deterministic).

Exit 0 when every checked number matches, 1 when some differ, 2 on a malformed annotation.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from coop_common.cli import parse_json

REPO = Path(__file__).resolve().parents[1]
MODULES = {"aslb-coop": "aslb_coop", "uav-ugv": "uav_ugv"}
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
ANNOTATION = re.compile(r"<!--\s*check:\s*(\{.*?\})\s*-->", re.S)


class AnnotationError(ValueError):
    """A check comment that cannot be read."""


@dataclass
class Table:
    """A markdown table with its check annotation."""

    path: Path
    line: int  # 1-based line of the header row
    spec: dict[str, Any]
    header: list[str]
    rows: list[tuple[int, list[str]]]  # (line, cells)


@dataclass
class Mismatch:
    where: str
    cell: str
    quoted: str
    got: Any
    command: str

    def __str__(self) -> str:
        return (f"{self.where} {self.cell}: the docs say {self.quoted!r}, the command gives "
                f"{_show(self.got)}  ({self.command})")


@dataclass
class Report:
    checked: int = 0
    mismatches: list[Mismatch] = field(default_factory=list)


def _show(v: Any) -> str:
    if isinstance(v, list):
        return "[" + ", ".join(_show(x) for x in v) + "]"
    if isinstance(v, float):
        return f"{v:.4g}"
    return repr(v)


def _cells(line: str) -> list[str]:
    """Cells of a table row (``\\|`` is a literal bar inside a cell)."""
    inner = line.strip()
    inner = inner[1:] if inner.startswith("|") else inner
    inner = inner[:-1] if inner.endswith("|") and not inner.endswith("\\|") else inner
    return [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", inner)]


def _clean(text: str) -> str:
    return text.replace("**", "").replace("`", "").strip()


def find_tables(path: Path) -> list[Table]:
    """Every annotated table of a markdown file."""
    text = path.read_text("utf-8")
    lines = text.splitlines()
    out = []
    for m in ANNOTATION.finditer(text):
        try:
            spec = json.loads(m.group(1))
        except json.JSONDecodeError as err:
            raise AnnotationError(f"{path}: bad check annotation: {err}") from None
        start = text.count("\n", 0, m.end())
        k = start + 1
        while k < len(lines) and not lines[k].lstrip().startswith("|"):
            if lines[k].strip():
                raise AnnotationError(f"{path}:{start + 1}: a check annotation must be "
                                      "followed by its table")
            k += 1
        if k >= len(lines):
            raise AnnotationError(f"{path}:{start + 1}: check annotation without a table")
        header = [_clean(c) for c in _cells(lines[k])]
        rows = []
        j = k + 2
        while j < len(lines) and lines[j].lstrip().startswith("|"):
            rows.append((j + 1, _cells(lines[j])))
            j += 1
        out.append(Table(path, k + 1, spec, header, rows))
    return out


_TOKEN = re.compile(r"\.?([A-Za-z_]\w*)|\[(\*|\d+:\d+|\d+)\]")


def lookup(obj: Any, path: str) -> Any:
    """The value at ``path`` in a JSON object (None when absent)."""
    scale = 1.0
    if "*" in path and path.rsplit("*", 1)[1].replace(".", "", 1).isdigit():
        path, factor = path.rsplit("*", 1)
        scale = float(factor)
    values: list[Any] = [obj]
    many = False
    pos = 0
    while pos < len(path):
        m = _TOKEN.match(path, pos)
        if m is None:
            raise AnnotationError(f"bad path '{path}'")
        pos = m.end()
        key, idx = m.group(1), m.group(2)
        nxt: list[Any] = []
        for v in values:
            if v is None:
                nxt.append(None)
            elif key is not None:
                nxt.append(v.get(key) if isinstance(v, dict) else None)
            elif idx == "*":
                nxt.extend(v)
                many = True
            elif ":" in idx:
                a, b = (int(x) for x in idx.split(":"))
                nxt.extend(v[a:b])
                many = True
            else:
                i = int(idx)
                nxt.append(v[i] if isinstance(v, list) and i < len(v) else None)
        values = nxt
    flat: list[Any] = []
    for v in values:
        flat.extend(v if isinstance(v, list) else [v])
    flat = [x * scale if isinstance(x, int | float) and not isinstance(x, bool) else x
            for x in flat]
    return flat if many or len(flat) != 1 else flat[0]


def tolerance(number: str) -> float:
    """Half a unit of the last printed digit of ``number``."""
    mant, _, exp = number.lower().partition("e")
    decimals = len(mant.split(".")[1]) if "." in mant else 0
    return 0.5 * 10.0 ** ((int(exp) if exp else 0) - decimals)


def compare(cell: str, value: Any) -> bool:
    """Whether the numbers printed in ``cell`` equal ``value`` to their printed precision."""
    numbers = NUMBER.findall(_clean(cell))
    values = value if isinstance(value, list) else [value]
    if not numbers:
        return all(v is None or v is False for v in values)
    if any(isinstance(v, bool) for v in values):
        return False
    values = [v for v in values if v is not None]
    if len(values) > len(numbers) or not values:
        return False
    for text, v in zip(numbers, values, strict=False):
        q = float(text)
        if abs(q - float(v)) > tolerance(text) * (1 + 1e-9) + 1e-15:
            return False
    return True


class Runner:
    """Runs each command once (in a scratch folder) and keeps its JSON."""

    def __init__(self, scratch: Path) -> None:
        self.scratch = scratch
        self.cache: dict[str, dict[str, Any]] = {}

    def __call__(self, command: str) -> dict[str, Any]:
        command = command.replace("{tmp}", str(self.scratch))
        if command not in self.cache:
            prog, *args = command.split()
            if prog in MODULES:
                argv = [sys.executable, "-m", MODULES[prog], *args]
            elif prog == "python" and args and args[0].startswith("scripts/"):
                argv = [sys.executable, str(REPO / args[0]), *args[1:]]
            else:
                raise AnnotationError(f"unknown program in '{command}'")
            env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep
                   + os.environ.get("PYTHONPATH", "")}
            proc = subprocess.run(argv, cwd=self.scratch, capture_output=True, text=True,
                                  env=env, timeout=3600)
            self.cache[command] = parse_json(proc.stdout) or {
                "_error": f"exit {proc.returncode}: {proc.stderr.strip()[-300:]}"}
        return self.cache[command]


def _col(table: Table, name: str) -> int:
    for i, h in enumerate(table.header):
        if h == name or h.startswith(name):
            return i
    raise AnnotationError(f"{table.path}:{table.line}: no column '{name}'")


def _rows(table: Table, label: str) -> list[tuple[int, list[str]]]:
    got = [(ln, c) for ln, c in table.rows if _clean(c[0]).startswith(label)]
    if not got:
        raise AnnotationError(f"{table.path}:{table.line}: no row '{label}'")
    return got


def check_table(table: Table, run: Runner, quick: bool, report: Report) -> None:
    spec = table.spec
    chosen = spec.get("quick") if quick else None
    if quick and chosen is None:
        return
    rel = table.path.relative_to(REPO) if table.path.is_relative_to(REPO) else table.path
    if "cmd" in spec:  # row-wise
        args = spec.get("args", {})
        labels = spec.get("rows") or list(dict.fromkeys(_clean(c[0]).split()[0]
                                                        for _, c in table.rows))
        for label in labels:
            if chosen is not None and label not in chosen:
                continue
            command = spec["cmd"].replace("{row}", args.get(label, label))
            out = run(command)
            for ln, cells in _rows(table, label):
                for col, path in spec["cols"].items():
                    _check_cell(report, f"{rel}:{ln}", f"{label} / {col}",
                                cells[_col(table, col)], out, path, command)
    elif "cmds" in spec:  # column-wise
        for col, command in spec["cmds"].items():
            if chosen is not None and col not in chosen:
                continue
            out = run(command)
            for label, path in spec["rows"].items():
                for ln, cells in _rows(table, label):
                    _check_cell(report, f"{rel}:{ln}", f"{label} / {col}",
                                cells[_col(table, col)], out, path, command)
    else:
        raise AnnotationError(f"{table.path}:{table.line}: annotation needs 'cmd' or 'cmds'")


def _check_cell(report: Report, where: str, name: str, cell: str, out: dict[str, Any],
                path: str | list[str], command: str) -> None:
    report.checked += 1
    if "_error" in out:
        report.mismatches.append(Mismatch(where, name, cell, out["_error"], command))
        return
    if isinstance(path, list):  # several values quoted in one cell, in order
        value = []
        for p in path:
            v = lookup(out, p)
            value.extend(v if isinstance(v, list) else [v])
    else:
        value = lookup(out, path)
    if not compare(cell, value):
        report.mismatches.append(Mismatch(where, name, _clean(cell), value, command))


def default_files() -> list[Path]:
    return [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]


def check_docs(files: list[Path], quick: bool = False) -> Report:
    """Check every annotated table of ``files``."""
    report = Report()
    with tempfile.TemporaryDirectory(prefix="check-docs-") as scratch:
        run = Runner(Path(scratch))
        for path in files:
            for table in find_tables(path):
                check_table(table, run, quick, report)
    return report


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="scripts/check_docs.py", description=__doc__.split("\n")[0])
    ap.add_argument("files", nargs="*", type=Path, help="markdown files (default: README, docs)")
    ap.add_argument("--quick", action="store_true", help="only the tables' quick subsets")
    args = ap.parse_args(argv)
    try:
        report = check_docs([f.resolve() for f in args.files] or default_files(), args.quick)
    except AnnotationError as err:
        print(f"check_docs: error: {err}", file=sys.stderr)
        return 2
    for m in report.mismatches:
        print(m)
    print(f"check_docs: {report.checked} numbers checked, {len(report.mismatches)} differ",
          file=sys.stderr)
    return 1 if report.mismatches else 0


if __name__ == "__main__":
    sys.exit(main())
