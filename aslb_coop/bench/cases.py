"""Benchmark cases: a lumped Pinocchio model and its agents, each with its URDF text.

The agents come from the project's split core: :func:`aslb_coop.core.split.split_model` cuts the
lumped model (Pinocchio times the agents' models as it builds them) and
:func:`aslb_coop.core.export.agent_robot` writes each agent's URDF text (what adam reads; the same
text ``aslb-coop split`` writes). The lumped URDF text is the split core's one-agent export of the
lumped model (no cut), so lumped and agents go through the same writer.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from aslb_coop.errors import UrdfError


@dataclass
class ModelCase:
    """One model to time: Pinocchio model plus URDF text and joint order (for adam)."""

    name: str
    model: Any  # pinocchio.Model
    urdf: str
    joints: list[str]
    floating: bool


@dataclass
class BenchCase:
    """A robot, lumped and split into agents."""

    robot: str
    lumped: ModelCase
    agents: list[ModelCase]
    cuts: list[str]
    source: str = "aslb_coop.core.split.split_model + aslb_coop.core.export.agent_robot"
    notes: list[str] = field(default_factory=list)


def build_model(xml: str, floating: bool, where: str = "<xml>"):
    """Pinocchio model from URDF text (free-flyer root when ``floating``)."""
    import pinocchio as pin

    try:
        if floating:
            return pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
        return pin.buildModelFromXML(xml)
    except (ValueError, RuntimeError) as err:
        msg = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise UrdfError(where, msg) from None


def default_cuts(model) -> list[str]:
    """Every subtree hanging from the root body is one agent: joints whose parent is joint 1.

    (For a fixed base this keeps the first joint in the root agent, unlike
    :func:`aslb_coop.core.split.default_cuts`, whose root agent would have no DoF.)
    """
    return [model.names[j] for j in range(2, model.njoints) if model.parents[j] == 1]


def agent_urdf_text(agent) -> str:
    """The URDF text :func:`aslb_coop.core.export.write_split` writes for ``agent`` (no visuals)."""
    import yourdfpy

    from aslb_coop.core.export import agent_robot

    urdf = yourdfpy.URDF(robot=agent_robot(agent), build_scene_graph=False, load_meshes=False)
    text = urdf.write_xml_string()
    return text.decode() if isinstance(text, bytes) else str(text)


def _agent_case(agent, floating: bool) -> ModelCase:
    from aslb_coop.bench.symbolic import movable_joint_names

    return ModelCase(agent.name, agent.model, agent_urdf_text(agent),
                     movable_joint_names(agent.model), floating)


def case_from_urdf(robot: str, xml: str, floating: bool = True,
                   cuts: list[str] | None = None) -> BenchCase:
    """Lumped model of ``xml`` and its agents cut at ``cuts`` (default: :func:`default_cuts`)."""
    from aslb_coop.core.split import split_model

    lumped = build_model(xml, floating, robot)
    lumped.name = robot
    if cuts is None:
        cuts = default_cuts(lumped)
    whole = split_model(lumped, [])  # one agent: the lumped model, exported by the split core
    lc = _agent_case(whole.agents[0], floating)
    lc.name, lc.model = "lumped", lumped
    split = split_model(lumped, list(cuts))
    # the root agent keeps the robot's base; agents below cuts float at their interface
    agents = [_agent_case(a, floating if not a.has_free_flyer_root else True)
              for a in split.agents]
    return BenchCase(robot, lc, agents, list(cuts))


def robot_case(name_or_path: str, cuts: list[str] | None = None) -> BenchCase:
    """A robot by name or URDF path (:func:`aslb_coop.robots.catalog.resolve_urdf`)."""
    from aslb_coop.robots.catalog import default_fixed_base, resolve_urdf

    path = resolve_urdf(name_or_path)
    try:
        xml = Path(path).read_text()
    except (OSError, UnicodeDecodeError) as err:
        raise UrdfError(str(path), str(err)) from None
    return case_from_urdf(str(name_or_path), xml, not default_fixed_base(name_or_path), cuts)


def chain_bench_case(n: int, k: int) -> BenchCase:
    """The serial chain of :mod:`aslb_coop.bench.chain` cut at its segment joints."""
    from aslb_coop.bench.chain import chain_cuts, chain_urdf

    return case_from_urdf(f"chain{n}", chain_urdf(n), True, chain_cuts(n, k))
