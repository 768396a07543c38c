#!/usr/bin/env python
"""The balance results table of docs/wbc.md: every row is one ``aslb-coop balance`` command,
run in-process with the CLI's own checks (:func:`aslb_coop.cli.balance.prepare`), and its
metrics; the key of a row (``talos.mu.stand``) is the command's arguments
(``aslb-coop balance {args} --json``, in the table's check annotation).

Usage: ``python scripts/balance_targets.py [--only talos|solo12] [--engines mujoco,pinocchio]
[--workers 2]``; prints a markdown table.
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor

#: (robot, what, CLI arguments after the robot name)
ROWS: list[tuple[str, str, str, list[str]]] = [
    ("talos", "stand", "stand 10 s", ["--duration", "10"]),
    ("talos", "push-x", "push forward 10 N s", ["--push", "100,0,0@1+0.1", "--duration", "3.5"]),
    ("talos", "push-y", "push lateral 10 N s", ["--push", "0,100,0@1+0.1", "--duration", "3.5"]),
    ("talos", "pose", "posture sinusoid (CoM z +-3 cm, chest roll/pitch/yaw +-10 deg, 0.5 Hz)",
     ["--pose", "z=0.03,roll=10,pitch=10,yaw=10", "--duration", "10"]),
    ("solo12", "stand", "stand 10 s", ["--duration", "10"]),
    ("solo12", "push-x", "push forward 0.3 m/s (0.75 N s)",
     ["--push", "7.5,0,0@1+0.1", "--duration", "3.5"]),
    ("solo12", "push-y", "push lateral 0.3 m/s (0.75 N s)",
     ["--push", "0,7.5,0@1+0.1", "--duration", "3.5"]),
    ("solo12", "z", "dance: height +-3 cm", ["--pose", "z=0.03", "--duration", "10"]),
    ("solo12", "roll", "dance: roll +-15 deg", ["--pose", "roll=15", "--duration", "10"]),
    ("solo12", "pitch", "dance: pitch +-15 deg", ["--pose", "pitch=15", "--duration", "10"]),
    ("solo12", "yaw", "dance: yaw +-15 deg", ["--pose", "yaw=15", "--duration", "10"]),
    ("solo12", "dance", "dance: all four at once, in phase",
     ["--pose", "z=0.03,roll=15,pitch=15,yaw=15", "--duration", "10"]),
]

#: column header -> JSON path of ``aslb-coop balance --json`` (scripts/check_docs.py)
COLS = {"CoM error rms / max [mm]": ["com_error_rms_m*1000", "com_error_max_m*1000"],
        "orientation rms [deg]": "orientation_error_rms_deg",
        "max tau / limit": "max_torque_ratio", "CoP margin min [mm]": "cop_margin_min_m*1000",
        "slip [mm]": "slip_max_m*1000", "lift [mm]": "corner_lift_max_m*1000",
        "QP failures": "qp_failures"}


def _one(case: tuple[str, str, str, list[str], str]) -> tuple[str, str, str, str, dict]:
    from aslb_coop.cli.balance import configure, prepare
    from aslb_coop.control.balance_loop import balance

    robot, key, what, args, engine = case
    p = argparse.ArgumentParser()
    configure(p)
    argv = [robot, "--engine", engine, *args]
    cfg, eng, rob = prepare(p.parse_args(argv))
    res = balance(cfg, eng, rob)
    return f"{robot}.{engine[:2]}.{key}", what, engine, " ".join(argv), res.metrics()


def _cell(m: dict) -> str:
    if m["fell"]:
        return f"fell at {m['fall_time']:.2f} s ({m['fall_reason']})"
    rec = [p["recovered"] for p in m["pushes"]]
    if rec:
        back = max(p["back_within_tol_after_s"] for p in m["pushes"])
        return ("recovered" if all(rec) else "not recovered") + f", back in {back:.2f} s"
    return "stood"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--only", default=None)
    ap.add_argument("--engines", default="mujoco,pinocchio")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    engines = [e for e in a.engines.split(",") if e]
    if not engines or not set(engines) <= {"mujoco", "pinocchio"} or not 1 <= a.workers <= 2:
        print("--engines: mujoco and/or pinocchio; --workers 1 or 2", file=sys.stderr)
        return 2
    cases = [(r, k, w, args, e) for e in engines for r, k, w, args in ROWS
             if a.only is None or r == a.only]
    with ProcessPoolExecutor(a.workers) as ex:
        rows = list(ex.map(_one, cases))
    spec = {"cmd": "aslb-coop balance {row} --json", "args": {k: c for k, _, _, c, _ in rows},
            "cols": COLS}
    print(f"<!-- check: {json.dumps(spec)} -->")
    print("| case | run | " + " | ".join(COLS) + " | result |")
    print("|---" * (len(COLS) + 3) + "|")
    for key, what, _, _, m in rows:
        cop = "-" if m["cop_margin_min_m"] is None else f"{1e3 * m['cop_margin_min_m']:.1f}"
        print(f"| {key} | {what} | {1e3 * m['com_error_rms_m']:.2f} / "
              f"{1e3 * m['com_error_max_m']:.2f} | {m['orientation_error_rms_deg']:.2f} | "
              f"{m['max_torque_ratio']:.2f} | {cop} | {1e3 * m['slip_max_m']:.2f} | "
              f"{1e3 * m['corner_lift_max_m']:.2f} | {m['qp_failures']} | {_cell(m)} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
