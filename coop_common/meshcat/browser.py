"""Headless Chromium screenshots of exported pages (software WebGL, virtual time).

Two ways: :func:`screenshot` (one Chromium run per shot with ``--screenshot``), and
:class:`BrowserSession` (ONE Chromium driven over the DevTools protocol on a pipe,
``--remote-debugging-pipe``: load a page once, then advance its virtual time and capture
several instants; about 3x faster for the tests).

``python -m coop_common.meshcat.browser PAGE.html OUT.png [--time-ms T] [--size WxH]`` renders
``PAGE.html`` from disk after ``T`` ms of *virtual* time (Chromium's
``--virtual-time-budget``: timers and animation frames run as fast as the machine allows, so
two budgets give two different instants of a meshcat animation, deterministically).
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import cast

FLAGS = ("--headless", "--no-sandbox", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--no-first-run", "--hide-scrollbars")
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
            browser, *FLAGS, f"--user-data-dir={profile}",
            f"--virtual-time-budget={int(time_ms)}", f"--screenshot={png}",
            f"--window-size={size}", page.as_uri(),
        ]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
    if not png.is_file():
        tail = (proc.stderr or "").strip().splitlines()[-1:] or ["no output"]
        raise RuntimeError(f"chromium wrote no screenshot (exit {proc.returncode}): {tail[0]}")
    return png


class BrowserSession:
    """One headless Chromium, driven over the DevTools protocol on fds 3/4 (no port opened).

    ``with BrowserSession() as b: pngs = b.shots(page, [1000, 2500], out_dir)`` loads ``page``
    with virtual time paused, then advances it to each instant [ms] and captures the viewport.
    """

    def __init__(self, browser: str | None = None, size: tuple[int, int] = (800, 600),
                 timeout_s: float = 120) -> None:
        self.browser = browser or find_chromium()
        if self.browser is None:
            raise FileNotFoundError("no Chromium found (set $CHROMIUM or install chromium)")
        self.size = size
        self.timeout_s = timeout_s
        self._id = 0
        self._buf = b""
        self._events: list[dict] = []

    def __enter__(self) -> BrowserSession:
        self._profile = tempfile.TemporaryDirectory(prefix="chromium-profile-")
        to_browser_r, self._w = os.pipe()
        self._r, from_browser_w = os.pipe()

        def child_fds() -> None:  # the browser reads commands on fd 3, answers on fd 4
            os.dup2(to_browser_r, 3)
            os.dup2(from_browser_w, 4)

        self.proc = subprocess.Popen(
            [cast(str, self.browser), *FLAGS, f"--user-data-dir={self._profile.name}",
             "--remote-debugging-pipe", "about:blank"],
            pass_fds=(3, 4), preexec_fn=child_fds,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )
        os.close(to_browser_r)
        os.close(from_browser_w)
        return self

    def __exit__(self, *exc) -> None:
        try:
            if self.proc.poll() is None:
                self.call("Browser.close")
                self.proc.wait(timeout=10)
        except (OSError, RuntimeError, EOFError, subprocess.TimeoutExpired):
            self.proc.kill()
            self.proc.wait()
        finally:
            os.close(self._w)
            os.close(self._r)
            self._profile.cleanup()

    def _read(self) -> dict:
        import select

        while b"\0" not in self._buf:
            ready, _, _ = select.select([self._r], [], [], self.timeout_s)
            if not ready:
                raise RuntimeError(f"chromium did not answer within {self.timeout_s} s")
            chunk = os.read(self._r, 1 << 20)
            if not chunk:
                raise EOFError("chromium closed the DevTools pipe")
            self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method: str, params: dict | None = None, session: str | None = None) -> dict:
        """Send one DevTools command and return its result (events are queued)."""
        self._id += 1
        msg: dict = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        while True:
            m = self._read()
            if m.get("id") == self._id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error'].get('message', m['error'])}")
                return m.get("result", {})
            self._events.append(m)

    def wait_event(self, method: str) -> dict:
        for k, e in enumerate(self._events):
            if e.get("method") == method:
                return self._events.pop(k)
        while True:
            m = self._read()
            if m.get("method") == method:
                return m
            self._events.append(m)

    def shots(self, page: str | Path, times_ms: list[int], out_dir: str | Path) -> list[Path]:
        """PNG screenshots of ``page`` after each cumulative virtual time in ``times_ms``."""
        page, out_dir = Path(page).resolve(), Path(out_dir)
        tid = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        sid = self.call("Target.attachToTarget", {"targetId": tid, "flatten": True})["sessionId"]
        w, h = self.size
        self.call("Emulation.setDeviceMetricsOverride",
                  {"width": w, "height": h, "deviceScaleFactor": 1, "mobile": False}, sid)
        self.call("Page.enable", {}, sid)
        self.call("Emulation.setVirtualTimePolicy", {"policy": "pause"}, sid)
        self.call("Page.navigate", {"url": page.as_uri()}, sid)
        out, now = [], 0
        for t in sorted(times_ms):
            self.call("Emulation.setVirtualTimePolicy",
                      {"policy": "advance", "budget": max(int(t - now), 1)}, sid)
            self.wait_event("Emulation.virtualTimeBudgetExpired")
            now = t
            data = self.call("Page.captureScreenshot", {"format": "png"}, sid)["data"]
            png = out_dir / f"{page.stem}_{int(t)}ms.png"
            png.write_bytes(base64.b64decode(data))
            out.append(png)
        self.call("Target.closeTarget", {"targetId": tid})
        return out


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
