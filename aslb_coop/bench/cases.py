"""Benchmark cases: a lumped Pinocchio model and its agents, each with its URDF text."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..exceptions import UrdfError
from .urdf_agents import dynamics_only, split_urdf


@dataclass
class ModelCase:
    """One model to time: Pinocchio model plus URDF text and joint order (for adam)."""

    name: str
    model: object  # pinocchio.Model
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
    source: str = "aslb_coop.bench.urdf_agents"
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
    """Every subtree hanging from the root body is one agent: joints whose parent is joint 1."""
    return [model.names[j] for j in range(2, model.njoints) if model.parents[j] == 1]


def case_from_urdf(robot: str, xml: str, floating: bool = True,
                   cuts: list[str] | None = None) -> BenchCase:
    """Lumped model of ``xml`` and its agents cut at ``cuts`` (default: :func:`default_cuts`)."""
    from .symbolic import movable_joint_names

    xml = dynamics_only(xml)
    lumped = build_model(xml, floating, robot)
    if cuts is None:
        cuts = default_cuts(lumped)
    lc = ModelCase("lumped", lumped, xml, movable_joint_names(lumped), floating)
    agents = []
    for a in split_urdf(xml, cuts, robot):
        # the root agent keeps the robot's base; agents below cuts float at their interface
        fl = floating if a.cut_joint is None else True
        m = build_model(a.xml, fl, f"{robot}:{a.name}")
        agents.append(ModelCase(a.name, m, a.xml, movable_joint_names(m), fl))
    return BenchCase(robot, lc, agents, list(cuts))


def robot_case(name_or_path: str, cuts: list[str] | None = None) -> BenchCase:
    """A robot by name or URDF path (:func:`aslb_coop.robots.resolve_urdf`)."""
    from ..robots import default_fixed_base, resolve_urdf

    path = resolve_urdf(name_or_path)
    try:
        xml = Path(path).read_text()
    except (OSError, UnicodeDecodeError) as err:
        raise UrdfError(str(path), str(err)) from None
    return case_from_urdf(str(name_or_path), xml, not default_fixed_base(name_or_path), cuts)


def chain_bench_case(n: int, k: int) -> BenchCase:
    """The serial chain of :mod:`aslb_coop.bench.chain` as a BenchCase."""
    from .chain import chain_cuts, chain_urdf

    return case_from_urdf(f"chain{n}", chain_urdf(n), True, chain_cuts(n, k))
