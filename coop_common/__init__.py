"""Shared toolkit of the two packages, no robotics: CLI, atomic outputs, lazy exports, errors,
the QP layer and the meshcat toolkit.
"""

from __future__ import annotations

from coop_common.errors import InputError, SolverError, ToolkitError

__all__ = ["InputError", "SolverError", "ToolkitError"]
