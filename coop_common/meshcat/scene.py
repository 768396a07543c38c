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

import base64
import html as html_mod
import json
import os
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

LOOP_REPETITIONS = 1_000_000  # "forever" for THREE.LoopRepeat (msgpack has no Infinity int)
LEGEND_WIDTH_PX = 240  # the legend box sits top-left, at most this wide (tests crop it out)


class RecordingWindow:
    """Stand-in for ``meshcat.visualizer.ViewerWindow`` that keeps the scene in memory."""

    def __init__(self) -> None:
        from meshcat.servers.tree import SceneTree

        self._new_tree = SceneTree
        self.tree = SceneTree()
        self.web_url = ""
        self.zmq_url = ""

    def send(self, command: Any) -> None:
        """Apply one meshcat command (anything with ``lower()``) like the ZMQ server does."""
        import umsgpack
        from meshcat.servers.tree import find_node

        data = command.lower()
        packed = umsgpack.packb(data)
        kind = data["type"]
        path = [p for p in str(data.get("path", "")).split("/") if p]
        if kind == "set_transform":
            find_node(self.tree, path).transform = packed
        elif kind == "set_object":
            node = find_node(self.tree, path)
            node.object = packed
            node.properties = []
        elif kind == "set_property":
            find_node(self.tree, path).properties.append(packed)
        elif kind == "set_animation":
            find_node(self.tree, path).animation = packed
        elif kind == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = self._new_tree()

    def commands(self) -> list[bytes]:
        """Recorded commands: objects, properties and transforms first, animations last."""
        from meshcat.servers.tree import walk

        static: list[bytes] = []
        anims: list[bytes] = []
        for node in walk(self.tree):
            if node.object is not None:
                static.append(node.object)
            static.extend(node.properties)
            if node.transform is not None:
                static.append(node.transform)
            if node.animation is not None:
                anims.append(node.animation)
        return static + anims

    def get_scene(self) -> str:
        return static_page(self.commands())

    def open(self) -> RecordingWindow:
        return self

    def wait(self) -> str:
        return ""

    def get_image(self):  # pragma: no cover - no browser attached
        raise RuntimeError("an offline scene has no browser to capture an image from")


def meshcat_js() -> str:
    """meshcat's bundled viewer (three.js included), to inline into a page."""
    import meshcat

    return (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text("utf-8")


_PAGE = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ margin: 0; font-family: sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#legend {{ position: absolute; top: 8px; left: 8px; max-width: {legend_w}px; padding: 6px 8px;
  background: rgba(255,255,255,0.85); border-radius: 4px; font-size: 12px; line-height: 1.4; }}
#legend .sw {{ display: inline-block; width: 10px; height: 10px; margin-right: 5px; }}
</style></head>
<body>
<div id="meshcat-pane"></div>
<div id="legend"><b>{title}</b><br>{legend}</div>
<script>
{js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var commands = {commands};
function b64bytes(s) {{
  var b = atob(s), u = new Uint8Array(b.length);
  for (var i = 0; i < b.length; i++) u[i] = b.charCodeAt(i);
  return u;
}}
for (var k = 0; k < commands.length; k++) viewer.handle_command_bytearray(b64bytes(commands[k]));
document.body.setAttribute("data-meshcat-commands", String(commands.length));
</script>
</body></html>
"""


def static_page(commands: list[bytes], title: str = "MeshCat", legend: str = "") -> str:
    """One self-contained HTML page replaying ``commands`` (msgpack bytes) with no server."""
    enc = [base64.b64encode(c).decode("ascii") for c in commands]
    return _PAGE.format(
        title=html_mod.escape(title),
        legend=legend,
        legend_w=LEGEND_WIDTH_PX,
        js=meshcat_js().replace("</script", "<\\/script"),
        commands=json.dumps(enc),
    )


def legend_html(entries: list[tuple[str, int]], notes: Sequence[str] = ()) -> str:
    """Legend lines: a colour swatch and a label per entry, then plain notes."""
    lines = [
        f'<span class="sw" style="background:#{c:06x}"></span>{html_mod.escape(lbl)}'
        for lbl, c in entries
    ]
    lines += [html_mod.escape(n) for n in notes]
    return "<br>".join(lines)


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
