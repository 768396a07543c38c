"""Agent URDFs cut out of a lumped URDF, for the benchmarks (Pinocchio and adam read the same text).

Convention (the split of the paper, Sec. 4.3): the root agent keeps the root link and every
joint not below a cut. The agent below a cut joint ``J`` gets a new massless root link
``<J>_interface`` placed at ``J``'s parent frame; a floating base on that link duplicates the
coordinates of the interface frame (6 DoF), then ``J`` itself and the links below it (stopping at
nested cuts). So an agent below a cut has ``6 + (its joints)`` DoF, e.g. 9 for a 3-joint leg.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

from ..exceptions import CutError, UrdfError


@dataclass
class AgentUrdf:
    """One agent as URDF text."""

    name: str
    xml: str
    cut_joint: str | None
    joints: list[str] = field(default_factory=list)  # movable joints, in tree order


def _parse(xml: str) -> ET.Element:
    try:
        return ET.fromstring(xml)
    except ET.ParseError as err:
        raise UrdfError("<xml>", f"malformed XML: {err}") from None


def root_link(robot: ET.Element) -> str:
    """The link that is no joint's child."""
    links = [ln.get("name") for ln in robot.findall("link")]
    children = {j.find("child").get("link") for j in robot.findall("joint")}
    roots = [ln for ln in links if ln not in children]
    if len(roots) != 1:
        raise UrdfError("<xml>", f"expected one root link, found {len(roots)}")
    return str(roots[0])


def split_urdf(xml: str, cuts: list[str], robot_name: str = "robot") -> list[AgentUrdf]:
    """Cut ``xml`` at the joints ``cuts``: one URDF per agent, the root agent first."""
    robot = _parse(xml)
    links = {ln.get("name"): ln for ln in robot.findall("link")}
    joints = {j.get("name"): j for j in robot.findall("joint")}
    for c in cuts:
        if c not in joints:
            raise CutError(c, "no such joint", joints)
    if len(set(cuts)) != len(cuts):
        raise CutError(cuts[0], "the same cut twice", joints)
    by_parent: dict[str, list[ET.Element]] = {}
    for j in robot.findall("joint"):
        by_parent.setdefault(j.find("parent").get("link"), []).append(j)

    agents: list[AgentUrdf] = []

    def build(name: str, cut: ET.Element | None, top: str) -> None:
        out = ET.Element("robot", {"name": f"{robot_name}_{name}"})
        movable: list[str] = []
        if cut is not None:
            ET.SubElement(out, "link", {"name": f"{cut.get('name')}_interface"})
            jc = _copy(cut)
            jc.find("parent").set("link", f"{cut.get('name')}_interface")
            out.append(jc)
            if cut.get("type") != "fixed":
                movable.append(str(cut.get("name")))
        stack = [top]
        while stack:
            ln = stack.pop(0)
            out.append(_copy(links[ln]))
            for j in by_parent.get(ln, []):
                child = j.find("child").get("link")
                if j.get("name") in cuts:
                    build(str(j.get("name")), j, child)
                    continue
                out.append(_copy(j))
                if j.get("type") != "fixed":
                    movable.append(str(j.get("name")))
                stack.append(child)
        agents.append(AgentUrdf(name, ET.tostring(out, encoding="unicode"),
                                None if cut is None else str(cut.get("name")), movable))

    build("root", None, root_link(robot))
    agents.sort(key=lambda a: (a.cut_joint is not None, cuts.index(a.cut_joint)
                               if a.cut_joint else 0))
    return agents


#: the children of ``<link>`` / ``<joint>`` that matter to the dynamics
_KEEP = {"link": {"inertial"}, "joint": {"parent", "child", "origin", "axis", "limit"}}


def _copy(el: ET.Element) -> ET.Element:
    """Deep copy keeping only what the dynamics read (no geometry, no ``mimic``: agents' joints
    are independent)."""
    c = ET.fromstring(ET.tostring(el))
    for attr in [a for a in c.attrib if a not in ("name", "type")]:
        del c.attrib[attr]
    keep = _KEEP.get(c.tag, set())
    for child in list(c):
        if child.tag not in keep:
            c.remove(child)
    # URDF defaults made explicit (adam needs them written out)
    holders = c.findall("inertial") if c.tag == "link" else [c]
    for h in holders:
        if h.find("origin") is None:
            h.insert(0, ET.Element("origin", {"xyz": "0 0 0", "rpy": "0 0 0"}))
    if c.tag == "joint" and c.get("type") != "fixed" and c.find("axis") is None:
        c.append(ET.Element("axis", {"xyz": "1 0 0"}))
    return c


def dynamics_only(xml: str) -> str:
    """The URDF's links and joints with only their dynamics data (what Pinocchio and adam share)."""
    robot = _parse(xml)
    out = ET.Element("robot", {"name": robot.get("name", "robot")})
    for el in robot:
        if el.tag in ("link", "joint"):
            out.append(_copy(el))
    return ET.tostring(out, encoding="unicode")
