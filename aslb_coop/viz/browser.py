"""Headless Chromium screenshots of exported pages (software WebGL, virtual time).

``python -m aslb_coop.viz.browser PAGE.html OUT.png [--time-ms T] [--size WxH]`` renders
``PAGE.html`` from disk after ``T`` ms of *virtual* time (Chromium's
``--virtual-time-budget``: timers and animation frames run as fast as the machine allows, so
two budgets give two different instants of a meshcat animation, deterministically).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome")


def find_chromium() -> str | None:
    """Path of a Chromium-like browser: ``$CHROMIUM`` if set, else the first on ``PATH``."""
    env = os.environ.get("CHROMIUM")
    if env and Path(env).is_file():
        return env
    for name in CANDIDATES:
        path = shutil.which(name)
        if path:
            return path
    return None


def screenshot(page: str | Path, png: str | Path, time_ms: int = 3000, size: str = "800,600",
               browser: str | None = None, timeout_s: float = 120) -> Path:
    """Render ``page`` headless to ``png`` after ``time_ms`` of virtual time; return ``png``."""
    browser = browser or find_chromium()
    if browser is None:
        raise FileNotFoundError("no Chromium found (set $CHROMIUM or install chromium)")
    page, png = Path(page).resolve(), Path(png).resolve()
    with tempfile.TemporaryDirectory(prefix="chromium-profile-") as profile:
        cmd = [
            browser, "--headless", "--no-sandbox", "--enable-unsafe-swiftshader",
            "--use-angle=swiftshader", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", "--no-first-run",
            "--hide-scrollbars", f"--user-data-dir={profile}",
            f"--virtual-time-budget={int(time_ms)}", f"--screenshot={png}",
            f"--window-size={size}", page.as_uri(),
        ]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
    if not png.is_file():
        tail = (proc.stderr or "").strip().splitlines()[-1:] or ["no output"]
        raise RuntimeError(f"chromium wrote no screenshot (exit {proc.returncode}): {tail[0]}")
    return png


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="render_page", description=__doc__.splitlines()[0])
    ap.add_argument("page")
    ap.add_argument("png")
    ap.add_argument("--time-ms", type=int, default=3000, help="virtual time before the shot")
    ap.add_argument("--size", default="800,600", help="window W,H in pixels")
    a = ap.parse_args(argv)
    try:
        print(screenshot(a.page, a.png, a.time_ms, a.size))
    except (FileNotFoundError, RuntimeError, subprocess.TimeoutExpired) as err:
        print(f"render_page: error: {err}", file=__import__("sys").stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
