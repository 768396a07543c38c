"""meshcat toolkit: scene, page, markers, robot layer, .npz input, server, browser.

Pages are self-contained static HTML (``Scene.offline()`` + ``save_html``); the live viewer
listens on 127.0.0.1 only.  Heavy imports happen on first use.
"""

from __future__ import annotations

from coop_common.lazy import lazy_exports

_LAZY = {
    "Scene": "scene",
    "BrowserSession": "browser",
    "screenshot": "browser",
}

__all__ = sorted(_LAZY)

__getattr__, __dir__ = lazy_exports(__name__, _LAZY, __all__)
