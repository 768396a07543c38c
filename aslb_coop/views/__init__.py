"""meshcat views of the robots split into agents and of ASLB walks.

Pages are self-contained static HTML; the toolkit they are built with is
:mod:`coop_common.meshcat`.  The docking replay is ``uav_ugv.views.export_dock_html``.
"""

from __future__ import annotations

from coop_common.lazy import lazy_exports

_LAZY = {
    "build_agents_view": "agents_view",
    "export_walk_html": "walk_view",
    "build_walk_scene": "walk_view",
}

__all__ = sorted(_LAZY)

__getattr__, __dir__ = lazy_exports(__name__, _LAZY, __all__)
