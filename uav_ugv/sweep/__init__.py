"""Monte Carlo sweeps of randomised docking scenarios with faults: :mod:`.space` (what is
drawn), :mod:`.run` (runs, in parallel), :mod:`.report` (CSV, summary, markdown, plot).
"""

from __future__ import annotations

from coop_common.lazy import lazy_exports

_LAZY = {"run_one": "run", "run_sweep": "run", "summarise": "report"}

__all__ = sorted(_LAZY)

__getattr__, __dir__ = lazy_exports(__name__, _LAZY, __all__)
