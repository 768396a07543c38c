"""The cooperative whole-body controller of any split robot: one QP over the agents'
accelerations, the interface wrenches, the contact forces and the torques (eqs. 26, 28),
its per-robot terms, tasks and robot profiles."""

from aslb_coop.wbc.layout import WbcLayout
from aslb_coop.wbc.profile import PROFILES, RobotProfile, get_profile
from aslb_coop.wbc.qp import CooperativeWbc, Task, WbcSettings, WbcSolution
from aslb_coop.wbc.terms import ContactSpec, ContactTerms, ModelTerms

__all__ = ["PROFILES", "ContactSpec", "ContactTerms", "CooperativeWbc", "ModelTerms",
           "RobotProfile", "Task", "WbcLayout", "WbcSettings", "WbcSolution", "get_profile"]
