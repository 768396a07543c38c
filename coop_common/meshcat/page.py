"""One self-contained meshcat page: the viewer inlined, a recorded scene replayed offline.

:class:`RecordingWindow` stands in for meshcat's ``ViewerWindow`` and keeps the scene tree in
memory (the same tree the ZMQ server keeps); :func:`static_page` replays its commands as
base64 msgpack decoded synchronously (meshcat's own ``static_html()`` fetches ``data:`` URLs,
which is asynchronous and needs the server), animations last so every animated node exists.
"""

from __future__ import annotations

import base64
import html as html_mod
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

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
