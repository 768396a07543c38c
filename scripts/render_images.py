"""Regenerate the README pictures in docs/img/ from the commands' own outputs.

    python scripts/render_images.py [--out docs/img]

1. ``walk_bolt.png``: ``aslb-coop walk --robot bolt --simulate --engine mujoco --html PAGE``,
   the page rendered in headless Chromium (software WebGL, virtual time);
2. ``dock_long_range.png``: ``uav-ugv dock --scenario long-range --html PAGE``, rendered the same
   way near the end of the final approach (camera zoomed in on the rover);
3. ``dock_approach.png``: a matplotlib figure of that docking's dock.npz (top view of both paths
   and the quad's distance to the docking point over time).

Each page is a self-contained meshcat export, rendered offline with ``--virtual-time-budget``
(the instant of the animation), ``--window-size`` 1000x600.  One line per image on stdout; exit
2 with one line when no Chromium is found (``$CHROMIUM`` picks one), 1 when a command fails.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
SIZE = (1000, 600)  # [px]
WALK_STEPS = 8
WALK_TIME_MS = 2600  # the walk's page at 2.6 s: mid-stride, the footholds behind it
WALK_ZOOM = 1.4
DOCK_TIME_MS = 14500  # the long-range docking near touchdown (switch to LMPC at 12.7 s)
DOCK_ZOOM = 2.8  # the page frames the last 6 m of the approach: closer on the rover
#: appended to a page before the shot: no dat.gui "Open Controls" bar; optional camera zoom
HIDE_CONTROLS = "<style>.dg { display: none !important; }</style>\n"
ZOOM_JS = ("<script>viewer.camera.zoom = {zoom}; viewer.camera.updateProjectionMatrix();"
           "</script>\n")


class Failed(Exception):
    """A step failed: one line for the user."""


def run(module: str, *args: str | Path | int) -> None:
    """``python -m module args`` from the repository root; Failed (its last line) on error."""
    proc = subprocess.run([sys.executable, "-m", module, *map(str, args)], cwd=REPO,
                          capture_output=True, text=True)
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        raise Failed(f"{module} {args[0]} exited {proc.returncode}: {last}")


def shot(page: Path, png: Path, time_ms: int, zoom: float | None = None) -> Path:
    """Screenshot of ``page`` after ``time_ms`` of virtual time (a patched copy of the page)."""
    from coop_common.meshcat import screenshot

    html = page.read_text("utf-8")
    extra = HIDE_CONTROLS + (ZOOM_JS.format(zoom=zoom) if zoom else "")
    i = html.rfind("</body>")
    patched = page.with_name(page.stem + "_shot.html")
    patched.write_text(html[:i] + extra + html[i:], "utf-8")
    try:
        screenshot(patched, png, time_ms, f"{SIZE[0]},{SIZE[1]}")
    except RuntimeError as err:
        raise Failed(f"{page.name}: {err}") from None
    check_not_blank(png)
    return png


def check_not_blank(png: Path, min_fraction: float = 0.003) -> None:
    """Failed if the canvas (legend excluded) has almost no saturated pixel: nothing drawn."""
    from matplotlib.colors import rgb_to_hsv
    from PIL import Image

    hsv = rgb_to_hsv(np.asarray(Image.open(png).convert("RGB"), float) / 255.0)
    hsv[:280, :280] = 0.0  # the legend box has colour swatches of its own
    coloured = float(np.mean((hsv[..., 1] > 0.35) & (hsv[..., 2] > 0.2)))
    if coloured < min_fraction:
        raise Failed(f"{png.name}: the canvas is blank ({100 * coloured:.2f} % coloured pixels)")


def dock_figure(npz: Path, png: Path) -> Path:
    """Top view of the quad's and the rover's paths, and the quad's distance to the pad."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from uav_ugv import read_npz

    d = read_npz(npz)
    t, xq, xr = d["t"], d["quad_state"], d["rover_state"]
    dist = np.linalg.norm(d["error"], axis=1)
    lmpc = np.asarray(d["mode"]) == 1
    t_sw, t_dock = float(d["switch_time"]), float(d["dock_time"])
    fig, (a, b) = plt.subplots(1, 2, figsize=(SIZE[0] / 100, SIZE[1] / 100), dpi=100,
                               gridspec_kw={"width_ratios": [1.1, 1]})
    a.plot(xr[:, 1], xr[:, 0], color="C2", lw=2, label="rover")
    a.plot(xq[~lmpc, 1], xq[~lmpc, 0], ".", ms=2, color="C1", label="quad, NMPC + LMPC")
    a.plot(xq[lmpc, 1], xq[lmpc, 0], ".", ms=2, color="C4", label="quad, LMPC only")
    a.plot(xq[0, 1], xq[0, 0], "^", color="C0", ms=8, label="quad start")
    a.plot(xr[0, 1], xr[0, 0], "^", color="C2", ms=8, label="rover start")
    a.plot(xq[-1, 1], xq[-1, 0], "s", color="C3", ms=7, label=f"docked at {t_dock:.1f} s")
    a.set(xlabel="east y [m]", ylabel="north x [m]", title="top view", aspect="equal")
    a.legend(fontsize=8, loc="lower right")
    b.semilogy(t, np.maximum(dist, 1e-3), color="k", label="|quad - docking point|")
    b.plot(t, np.maximum(d["clearance"], 1e-3), color="C0", lw=1,
           label="gear clearance (1 mm floor)")
    b.axvline(t_sw, color="C4", ls="--", label=f"NMPC -> LMPC switch {t_sw:.1f} s")
    b.axvline(t_dock, color="C3", ls=":", label="docked")
    b.set(xlabel="t [s]", ylabel="[m]", title="approach")
    b.legend(fontsize=8, loc="lower left")
    for ax in (a, b):
        ax.grid(alpha=0.3)
    fig.suptitle("UAV-UGV docking, long-range scenario (uav-ugv dock --scenario long-range)")
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)
    return png


def describe(png: Path, what: str) -> str:
    from PIL import Image

    w, h = Image.open(png).size
    return f"{png.relative_to(REPO) if png.is_relative_to(REPO) else png}: {what} " \
           f"({w}x{h}, {png.stat().st_size // 1024} kB)"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "img", help="folder of the PNGs")
    args = ap.parse_args(argv)
    from coop_common.meshcat.browser import find_chromium

    if find_chromium() is None:
        print("render_images: error: no Chromium found (install chromium, or set $CHROMIUM)",
              file=sys.stderr)
        return 2
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    try:
        with tempfile.TemporaryDirectory(prefix="render-images-") as td:
            tmp = Path(td)
            run("aslb_coop", "walk", "--robot", "bolt", "--simulate", "--engine", "mujoco",
                "--steps", WALK_STEPS, "--out", tmp / "walk", "--html", tmp / "walk.html",
                "--no-plots")
            png = shot(tmp / "walk.html", out / "walk_bolt.png", WALK_TIME_MS, WALK_ZOOM)
            print(describe(png, f"Bolt walking {WALK_STEPS} steps in MuJoCo, split in 3 agents"))
            run("uav_ugv", "dock", "--scenario", "long-range", "--out", tmp / "dock",
                "--html", tmp / "dock.html", "--no-plots")
            png = shot(tmp / "dock.html", out / "dock_long_range.png", DOCK_TIME_MS, DOCK_ZOOM)
            print(describe(png, "the quad landing on the moving rover (long-range scenario)"))
            png = dock_figure(tmp / "dock" / "dock.npz", out / "dock_approach.png")
            print(describe(png, "docking paths (top view) and distance to the docking point"))
    except Failed as err:
        print(f"render_images: error: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
