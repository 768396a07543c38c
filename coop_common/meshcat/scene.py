"""A meshcat scene that is either recorded for a static page or served live on 127.0.0.1.

Conventions
-----------
* World frame: meshcat's, z up, metres.  Colours are ``0xRRGGBB`` ints.
* ``Scene.offline()`` records every meshcat command in memory (the same scene tree the meshcat
  ZMQ server keeps, no server and no port) and :meth:`Scene.html` turns it into ONE
  self-contained page: meshcat's ``main.min.js`` inlined, every command inlined as base64
  msgpack and decoded synchronously (meshcat's own ``static_html()`` uses ``fetch`` of
  ``data:`` URLs, which is asynchronous and needs the server), animations applied LAST so
  every animated node exists, and looping (``repetitions`` large) so the page keeps moving.
* ``Scene.live()`` starts :mod:`coop_common.meshcat.server` (meshcat's bridge, but listening on
  127.0.0.1 only: meshcat 0.3.2's ``app.listen(port)`` would bind all interfaces).
"""

from __future__ import annotations

import html as html_mod
import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from coop_common.meshcat.page import RecordingWindow, legend_html, static_page

LOOP_REPETITIONS = 1_000_000  # "forever" for THREE.LoopRepeat (msgpack has no Infinity int)


@dataclass
class LocalServer:
    """A meshcat server subprocess bound to 127.0.0.1 (see :mod:`coop_common.meshcat.server`)."""

    proc: subprocess.Popen
    zmq_url: str
    web_url: str

    @classmethod
    def start(cls, legend_file: str | None = None) -> LocalServer:
        extra = ["--legend", legend_file] if legend_file else []
        proc = subprocess.Popen(
            [sys.executable, "-u", "-m", "coop_common.meshcat.server",
             "--parent", str(os.getpid()), *extra],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, start_new_session=True,
        )
        urls: dict[str, str] = {}
        assert proc.stdout is not None
        while len(urls) < 2:
            line = proc.stdout.readline().decode("utf-8").strip()
            if not line and proc.poll() is not None:
                raise RuntimeError(f"the meshcat server exited with code {proc.returncode}")
            if "=" in line:
                k, v = line.split("=", 1)
                urls[k] = v
        return cls(proc, urls["zmq_url"], urls["web_url"])

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:  # pragma: no cover
                self.proc.kill()
                self.proc.wait()


@dataclass
class Scene:
    """A meshcat ``Visualizer`` plus page metadata (title, legend) and an optional server."""

    vis: Any
    title: str = "MeshCat"
    legend: list[tuple[str, int]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    server: LocalServer | None = None
    legend_file: str | None = None

    @classmethod
    def offline(cls, title: str = "MeshCat") -> Scene:
        import meshcat

        vis = meshcat.Visualizer(window=RecordingWindow())
        neutral_backdrop(vis)
        return cls(vis, title=title)

    @classmethod
    def live(cls, title: str = "MeshCat") -> Scene:
        import contextlib
        import io
        import tempfile

        import meshcat

        fd, legend_file = tempfile.mkstemp(prefix="meshcat-legend-", suffix=".html")
        os.close(fd)
        server = LocalServer.start(legend_file)
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL itself
            vis = meshcat.Visualizer(zmq_url=server.zmq_url)
        neutral_backdrop(vis)
        return cls(vis, title=title, server=server, legend_file=legend_file)

    @property
    def url(self) -> str:
        """The page to open: meshcat's viewer, with the legend box when live."""
        if self.server is None:
            return ""
        if self.legend_file:
            return self.server.web_url.split("/static")[0].rstrip("/") + "/viewer"
        return self.server.web_url

    def publish_legend(self) -> None:
        """Live scenes: show the title, legend and notes beside meshcat's viewer."""
        if self.legend_file:
            Path(self.legend_file).write_text(
                f"<b>{html_mod.escape(self.title)}</b><br>"
                + legend_html(self.legend, self.notes), "utf-8")

    def html(self) -> str:
        """The static page of everything sent so far (offline scenes only)."""
        win = self.vis.window
        if not isinstance(win, RecordingWindow):
            raise RuntimeError("html() needs an offline scene")
        return static_page(win.commands(), self.title, legend_html(self.legend, self.notes))

    def save_html(self, path: str | Path) -> Path:
        """Write :meth:`html` to ``path`` atomically; return the path."""
        from coop_common.io import atomic_output_file

        path = Path(path)
        with atomic_output_file(path) as tmp:
            tmp.write_text(self.html(), encoding="utf-8")
            tmp.chmod(0o644)
        return path

    def close(self) -> None:
        if self.server is not None:
            self.server.stop()
            self.server = None
        if self.legend_file:
            Path(self.legend_file).unlink(missing_ok=True)
            self.legend_file = None


GRID_SIZE_M = 10.0  # meshcat's default ground grid (10 m x 10 m, centred on the origin)
BACKDROP_TOP = [1.0, 1.0, 1.0]
BACKDROP_BOTTOM = [0.80, 0.81, 0.83]


def neutral_backdrop(vis: Any) -> None:
    """Light grey background and no RGB axes triad, so agent colours stand out (and can be
    found in screenshots without confusing them with meshcat's blue sky or its axes)."""
    vis["/Background"].set_property("top_color", BACKDROP_TOP)
    vis["/Background"].set_property("bottom_color", BACKDROP_BOTTOM)
    vis["/Axes"].set_property("visible", False)


def set_camera(vis: Any, eye: np.ndarray, zoom: float | None = None) -> None:
    """Put the default camera at ``eye`` [m] (world, z up), orbiting the world origin.

    meshcat's camera lives in ``/Cameras/default/rotated`` (Rx(+90 deg)): local (x, y, z) is
    world (x, -z, y), so local = (x_w, z_w, -y_w).
    """
    e = np.asarray(eye, float)
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(e[0]), float(e[2]), float(-e[1])]
    )
    if zoom is not None:
        vis["/Cameras/default/rotated/<object>"].set_property("zoom", float(zoom))


def frame_scene(vis: Any, lo: np.ndarray, hi: np.ndarray, root: str = "/meshcat") -> np.ndarray:
    """Centre the box [lo, hi] (world, m) at the origin and aim the camera at it.

    ``root`` is shifted by ``-centre`` and the ground grid by the same height (so it stays at
    world z = 0, under the content) and scaled to cover the box.  Returns the shift [m].
    """
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    shift = -0.5 * (lo + hi)
    T = np.eye(4)
    T[:3, 3] = shift
    vis[root].set_transform(T)
    size = float(max(np.max(hi - lo), 0.2))
    k = max(1.0, 1.2 * size / GRID_SIZE_M)  # ground grid under all the content
    G = np.diag([k, k, 1.0, 1.0])
    G[2, 3] = shift[2]
    vis["/Grid"].set_transform(G)
    d = 0.8 * size + 0.25
    set_camera(vis, np.array([0.9 * d, 0.9 * d, 0.45 * d]))
    return shift
