"""meshcat views: robots split into agents, ASLB walk and UAV-UGV docking replays.

Pages are self-contained static HTML (``Scene.offline()`` + ``save_html``); the live viewer
listens on 127.0.0.1 only.  Public entry points (imported lazily, no heavy imports here):
``build_agents_view``, ``export_walk_html``, ``Scene``, ``BrowserSession``; the docking replay
is ``uav_ugv.viz.export_dock_html``.
"""

from __future__ import annotations

from typing import Any

_EXPORTS = {
    "build_agents_view": "agents_view",
    "export_walk_html": "walk_view",
    "build_walk_scene": "walk_view",
    "Scene": "scene",
    "BrowserSession": "browser",
    "screenshot": "browser",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
