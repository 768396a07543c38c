"""Robots: names -> URDF (:mod:`.catalog`), URDF -> Pinocchio (:mod:`.loading`); the ASLB biped
in :mod:`.aslb`.
"""

from __future__ import annotations

from coop_common.lazy import lazy_exports

_LAZY = {
    "available_robots": "catalog", "resolve_urdf": "catalog", "RobotEntry": "catalog",
    "load_robot": "loading", "load_model": "loading", "LoadedRobot": "loading",
    "MeshWarning": "loading",
}

__all__ = sorted(_LAZY)

__getattr__, __dir__ = lazy_exports(__name__, _LAZY, __all__)
