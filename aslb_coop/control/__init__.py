"""Online closed-loop walking control of the ASLB: H-LIP step planner, cooperative whole-body
QP over the paper's three agents, and the closed-loop runner on an :class:`~aslb_coop.engines.
Engine`."""

from aslb_coop.control.closed_loop_walk import (
           ClosedLoopConfig,
           ClosedLoopResult,
           standing_state,
           walk_closed_loop,
)
from aslb_coop.control.gait import GaitConfig, TaskGains
from aslb_coop.control.push import Push, parse_push
from aslb_coop.wbc.qp import CooperativeWbc, WbcSettings

__all__ = ["ClosedLoopConfig", "ClosedLoopResult", "CooperativeWbc", "GaitConfig", "Push",
           "TaskGains", "WbcSettings", "parse_push", "standing_state", "walk_closed_loop"]
