"""The steps of ``aslb-coop demo``: each one a CLI call run in-process, its JSON collected.

A step is ``(name, prog, argv)`` with ``prog`` "aslb-coop" or "uav-ugv"; it runs through
``aslb_coop.__main__.main(argv)`` / ``uav_ugv.__main__.main(argv)`` exactly as a user would,
with stdout/stderr captured.  Flags another command does not offer (yet) are left out, found
by asking that command's own ``configure(parser)``.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import io
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from coop_common.cli import parse_json


@dataclass
class StepResult:
    """Outcome of one step (paths relative to the results folder)."""

    name: str
    command: str
    returncode: int
    seconds: float
    result: dict[str, Any] | None = None
    stdout_tail: list[str] = field(default_factory=list)
    error: str = ""
    files: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.returncode == 0

    def to_json(self) -> dict[str, Any]:
        return {"command": self.command, "returncode": self.returncode, "ok": self.ok,
                "seconds": round(self.seconds, 3), "result": self.result, "error": self.error,
                "stdout_tail": self.stdout_tail, "files": self.files}


def command_options(prog: str, command: str) -> set[str]:
    """Option strings (e.g. ``--html``) that ``prog command`` accepts."""
    pkg = "aslb_coop" if prog == "aslb-coop" else "uav_ugv"
    registry = importlib.import_module(f"{pkg}.__main__").COMMANDS
    mod = importlib.import_module(registry[command][0])
    p = argparse.ArgumentParser()
    mod.configure(p)
    return {s for a in p._actions for s in a.option_strings}


@contextlib.contextmanager
def native_output_captured():
    """Send file descriptors 1 and 2 to a temp file (C libraries such as IPOPT print there,
    past ``sys.stdout``); yields a list that receives the captured text."""
    import os
    import sys
    import tempfile

    got: list[str] = []
    for s in (sys.stdout, sys.stderr):
        s.flush()
    saved = [os.dup(1), os.dup(2)]
    with tempfile.TemporaryFile() as f:
        try:
            os.dup2(f.fileno(), 1)
            os.dup2(f.fileno(), 2)
            yield got
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
            f.seek(0)
            got.append(f.read().decode("utf-8", "replace"))


def run_step(name: str, prog: str, argv: list[str], out_tmp: Path, out_final: Path
             ) -> StepResult:
    """Run ``prog argv`` in-process; paths under ``out_tmp`` are reported under ``out_final``."""
    main = importlib.import_module("aslb_coop.__main__" if prog == "aslb-coop"
                                   else "uav_ugv.__main__").main
    shown = " ".join([prog] + [a.replace(str(out_tmp), str(out_final)) for a in argv])
    before = {p for p in out_tmp.rglob("*") if p.is_file()}
    out, err = io.StringIO(), io.StringIO()
    t0 = time.perf_counter()
    try:
        with native_output_captured(), contextlib.redirect_stdout(out), \
                contextlib.redirect_stderr(err):
            rc = int(main(argv) or 0)
        error = " ".join(err.getvalue().split())[:400]
    except KeyboardInterrupt:
        raise
    except SystemExit as ex:  # argparse usage errors
        rc = int(ex.code) if isinstance(ex.code, int) else 2
        error = " ".join(err.getvalue().split())[:400] or f"exited with {ex.code}"
    except Exception as ex:  # a bug in a step must not lose the other steps' results
        rc = 1
        error = f"{type(ex).__name__}: {' '.join(str(ex).split())[:300]}"
    seconds = time.perf_counter() - t0
    error = error.replace(str(out_tmp), str(out_final))
    files = sorted(str(p.relative_to(out_tmp)) for p in out_tmp.rglob("*")
                   if p.is_file() and p not in before and not p.name.startswith("."))
    text = out.getvalue().replace(str(out_tmp), str(out_final))
    return StepResult(name, shown, rc, seconds, parse_json(text),
                      [ln for ln in text.strip().splitlines() if ln.strip()][-3:], error, files)


def plan_steps(tmp: Path, quick: bool) -> list[tuple[str, str, list[str]]]:
    """The paper end to end: certificate, agents page, a walk, both docking scenarios."""
    steps: list[tuple[str, str, list[str]]] = [
        ("certificate", "aslb-coop",
         ["check", "aslb", "--json", "--samples", "5" if quick else "50"]),
        ("agents_page", "aslb-coop", ["view", "aslb", "--html", str(tmp / "aslb_agents.html")]),
    ]
    walk_opts = command_options("aslb-coop", "walk")
    walk = ["walk", "--out", str(tmp / "walk")]
    for flag, value in (("--json", None), ("--steps", "4" if quick else "10"),
                        ("--html", str(tmp / "walk.html"))):
        if flag in walk_opts:
            walk += [flag] if value is None else [flag, value]
    if "--simulate" in walk_opts:
        walk += ["--simulate"]
        if "--control" in walk_opts:
            walk += ["--control", "wbc"]  # the closed-loop controller (docs/simulation.md)
    steps.append(("walk", "aslb-coop", walk))
    for scen in ("proximity", "long-range"):
        key = scen.replace("-", "_")
        steps.append((f"dock_{key}", "uav-ugv",
                      ["dock", "--scenario", scen, "--out", str(tmp / f"dock_{key}"), "--json",
                       "--html", str(tmp / f"dock_{key}.html")]))
    return steps


def walk_headline(res: StepResult) -> str:
    """One line: the simulated speed against u_ref, and whether the robot fell."""
    r = res.result or {}
    v, u = r.get("simulated_mean_velocity_world"), r.get("u_ref")
    if not v or not u:
        return "no simulation"
    fmt = ", ".join
    fall = (f"fell at t = {r['fall_time']:.2f} s ({r.get('fall_reason', '')})" if r.get("fell")
            else "no fall")
    return (f"simulated v = ({fmt(f'{x:.3f}' for x in v)}) m/s for u_ref = "
            f"({fmt(f'{x:.3f}' for x in u)}) m/s, {r.get('steps_completed')} steps, {fall}")


def ensure_walk_page(res: StepResult, tmp: Path) -> None:
    """If ``walk`` wrote walk.npz but no page (no ``--html`` flag yet), export it here."""
    npz, page = tmp / "walk" / "walk.npz", tmp / "walk.html"
    if npz.is_file() and not page.is_file():
        from aslb_coop.views.walk_view import export_walk_html

        try:
            export_walk_html(npz, page)
            res.files.append("walk.html")
        except Exception as ex:  # the walk itself succeeded; report the page failure
            res.error = (res.error + f"; walk page: {type(ex).__name__}: {ex}").strip("; ")
