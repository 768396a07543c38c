"""Same behaviour: the JSON of the main commands equals snapshots taken before a refactor
(floats to their last bits, see ``LAST_BITS``).

Timing fields (keys ending in ``_ms``) are excluded; a ``count`` inside them is kept.  So is
the compiled-code build record (``codegen``: cache paths and hits depend on the machine).
Regenerate with ``SNAPSHOT_UPDATE=1 python -m pytest tests/test_behaviour_snapshots.py``.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

SNAPSHOTS = Path(__file__).resolve().parent / "data" / "snapshots"
UPDATE = os.environ.get("SNAPSHOT_UPDATE") == "1"

JSON_COMMANDS = {
    "check_bolt": ("aslb_coop", ["check", "bolt", "--json"]),
    "check_aslb": ("aslb_coop", ["check", "aslb", "--json"]),
    "walk_steps4": ("aslb_coop", ["walk", "--steps", "4", "--json"]),
    "dock_long_range": ("uav_ugv", ["dock", "--scenario", "long-range", "--json"]),
}


def strip_timings(value):
    """``value`` without timing entries: keys ending in ``_ms`` (their ``count`` kept), and
    without the ``codegen`` build record."""
    if isinstance(value, dict):
        out = {}
        for key, item in value.items():
            if key == "codegen":
                continue
            if key.endswith("_ms"):
                if isinstance(item, dict) and "count" in item:
                    out[key] = {"count": item["count"]}
                continue
            out[key] = strip_timings(item)
        return out
    if isinstance(value, list):
        return [strip_timings(v) for v in value]
    return value


def _run(module: str, args: list[str], cwd: Path) -> str:
    proc = subprocess.run([sys.executable, "-m", module, *args], capture_output=True,
                          text=True, cwd=cwd, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


#: fields that are themselves round-off measures, and whose algorithm changed after the snapshot
#: (the ASLB's coupled QP now runs in the generic CoupledSolver): compared to ``ROUNDOFF`` [abs]
ROUNDOFF_FIELDS = {"check_aslb": ("max_accel_error", "max_wrench_error", "max_consensus_residual")}
ROUNDOFF = 1e-11
#: floats vary in their last bits from one process or CPU to the next (dense ProxSuite solves
#: take SIMD paths that depend on the buffers' alignment and the CPU; seen on the walk and the
#: docking): floats are compared to this relative tolerance, everything else (flags, counts,
#: strings) exactly
LAST_BITS = 1e-9


def _assert_close(observed, expected, rel: float, where: str = "") -> None:
    """``observed`` equals ``expected``, floats to ``rel`` (relative, with an abs floor)."""
    if isinstance(expected, dict):
        assert isinstance(observed, dict) and observed.keys() == expected.keys(), where
        for key in expected:
            _assert_close(observed[key], expected[key], rel, f"{where}.{key}")
    elif isinstance(expected, list):
        assert isinstance(observed, list) and len(observed) == len(expected), where
        for i, (o, e) in enumerate(zip(observed, expected, strict=True)):
            _assert_close(o, e, rel, f"{where}[{i}]")
    elif isinstance(expected, float) and not isinstance(observed, bool):
        assert observed == pytest.approx(expected, rel=rel, abs=1e-12), where
    else:
        assert observed == expected, where


def _compare(name: str, observed) -> None:
    path = SNAPSHOTS / f"{name}.json"
    if UPDATE:
        path.write_text(json.dumps(observed, indent=2, sort_keys=True) + "\n")
    expected = json.loads(path.read_text())
    for key in ROUNDOFF_FIELDS.get(name, ()):
        assert abs(observed.pop(key) - expected.pop(key)) <= ROUNDOFF, f"{name}: {key}"
    _assert_close(observed, expected, LAST_BITS, name)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(JSON_COMMANDS))
def test_command_json_matches_snapshot(name, tmp_path):
    module, args = JSON_COMMANDS[name]
    if name.startswith("walk"):
        args = [*args, "--out", str(tmp_path / "walk")]
    observed = strip_timings(json.loads(_run(module, args, tmp_path)))
    _compare(name, observed)


@pytest.mark.slow
def test_split_go2_matches_snapshot(tmp_path):
    out = tmp_path / "go2"
    _run("aslb_coop", ["split", "go2", "--out", str(out)], tmp_path)
    files = sorted(p.name for p in out.iterdir())
    digests = {f: hashlib.sha256((out / f).read_bytes()).hexdigest()
               for f in files if f.endswith(".urdf")}
    observed = {"files": files, "urdf_sha256": digests,
                "graph": json.loads((out / "graph.json").read_text())}
    _compare("split_go2", observed)
