"""The ASLB's engine hook (:data:`aslb_coop.engines.engine_robot.HOOKS`): its tree model, its
simulator model with the two 5R loop closures (:func:`aslb_coop.simulate.rollout.aslb_sim_model`)
and the MJCF of :mod:`.aslb_mjcf`; torques unclamped in the Pinocchio engine (as before),
+-12 N m in MuJoCo (ctrlrange)."""

from __future__ import annotations

from aslb_coop.engines.aslb_mjcf import FOOT_RADIUS, aslb_actuated, aslb_mjcf
from aslb_coop.engines.engine_robot import EngineRobot
from aslb_coop.engines.mjcf import MjcfSettings
from aslb_coop.robots.aslb.closed_loop import tree_model
from aslb_coop.robots.aslb.params import LEGS
from aslb_coop.simulate.rollout import aslb_sim_model


def _mjcf(settings: MjcfSettings, ground_z: float, foot_radius: float | None) -> str:
    r = FOOT_RADIUS if foot_radius is None else float(foot_radius)
    return aslb_mjcf(settings.mu, settings.h, ground_z, r, settings)


def aslb_engine_robot() -> EngineRobot:
    """The ASLB for the engines (contacts 'right', 'left'; six active joints)."""
    return EngineRobot("aslb", tree_model(), tuple(aslb_actuated()), tuple(LEGS), "base_link",
                       aslb_sim_model, _mjcf)
