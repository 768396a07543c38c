"""Cooperative online trajectory generation for the ASLB (paper Sec. 5-6).

A chain of ProxSuite QPs per step: contact phase (LIPM, 5.1) -> swing phase (Bezier, 5.2)
-> cooperative force optimisation over the three agents (5.3), run step after step by
:func:`aslb_coop.walking.walk.walk`.
"""

from aslb_coop.walking.config import WalkConfig

__all__ = ["WalkConfig"]
