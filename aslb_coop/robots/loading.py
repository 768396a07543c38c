"""Load a ``pin.Model`` from a robot name or URDF path; every failure becomes a package error.

Checks done before Pinocchio sees the file (so that messages are one clear line):
missing file -> RobotNotFoundError; malformed XML, no ``<robot>``/no links, joints naming unknown
links, a link with two parents (kinematic loop), several roots -> UrdfError.  Unresolvable mesh
files only warn: the dynamics need no geometry.
"""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

from aslb_coop.errors import RobotNotFoundError, UrdfError
from aslb_coop.robots.catalog import default_fixed_base, resolve_urdf
from coop_common.packages import package_dirs


class MeshWarning(UserWarning):
    """A mesh file referenced by a URDF could not be found (dynamics are unaffected)."""


@dataclass
class LoadedRobot:
    """A lumped Pinocchio model and where it came from."""

    name: str
    path: Path
    fixed_base: bool
    model: Any  # pin.Model (kept untyped so this module imports without Pinocchio)


def check_urdf_tree(text: str, path: str = "<string>") -> ET.Element:
    """Parse URDF XML and check it is one kinematic tree; return the ``<robot>`` element."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise UrdfError(path, f"malformed XML ({err})") from None
    if root.tag != "robot":
        raise UrdfError(path, f"root element is <{root.tag}>, expected <robot>")
    links = cast("list[str]", [ln.get("name") for ln in root.findall("link")])
    if not links:
        raise UrdfError(path, "no <link> elements")
    if None in links:
        raise UrdfError(path, "a <link> has no name")
    if len(set(links)) != len(links):
        dup = sorted({n for n in links if links.count(n) > 1})
        raise UrdfError(path, f"duplicate link names: {', '.join(dup)}")
    parent_of: dict[str, str] = {}
    jnames: list[str] = []
    for j in root.findall("joint"):
        name = j.get("name") or "?"
        jnames.append(name)
        par, chi = j.find("parent"), j.find("child")
        if par is None or chi is None or par.get("link") is None or chi.get("link") is None:
            raise UrdfError(path, f"joint '{name}' lacks a <parent link> or <child link>")
        p, c = cast(str, par.get("link")), cast(str, chi.get("link"))
        for ln in (p, c):
            if ln not in links:
                raise UrdfError(path, f"joint '{name}' refers to unknown link '{ln}'")
        if c in parent_of:
            raise UrdfError(
                path, f"kinematic loop: link '{c}' has two parents ('{parent_of[c]}' and '{p}')"
            )
        parent_of[c] = p
    if len(set(jnames)) != len(jnames):
        dup = sorted({n for n in jnames if jnames.count(n) > 1})
        raise UrdfError(path, f"duplicate joint names: {', '.join(dup)}")
    roots = [ln for ln in links if ln not in parent_of]
    if len(roots) != 1:
        what = "no root link (cycle)" if not roots else f"several root links: {', '.join(roots)}"
        raise UrdfError(path, f"not a single kinematic tree: {what}")
    for ln in links:  # cycle detection along parent pointers
        seen = set()
        while ln in parent_of:
            if ln in seen:
                raise UrdfError(path, f"kinematic loop through link '{ln}'")
            seen.add(ln)
            ln = parent_of[ln]
    return root


def _warn_missing_meshes(root: ET.Element, path: Path) -> None:
    base = [Path(d) for d in package_dirs(path)]
    dirs = base + [d.parent for d in base]
    missing = []
    for mesh in root.iter("mesh"):
        fn = mesh.get("filename") or ""
        if fn.startswith("package://"):
            rel = fn[len("package://"):]
            tail = rel.split("/", 1)[-1]
            ok = any((d / rel).is_file() or (d / tail).is_file() for d in dirs)
        else:
            f = Path(fn[len("file://"):] if fn.startswith("file://") else fn)
            ok = (f if f.is_absolute() else path.parent / f).is_file()
        if not ok:
            missing.append(fn)
    if missing:
        warnings.warn(
            f"{path.name}: {len(missing)} mesh file(s) not found (e.g. {missing[0]}); "
            "geometry is ignored, dynamics are unaffected",
            MeshWarning,
            stacklevel=3,
        )


def model_from_urdf_string(text: str, fixed_base: bool = False, path: str = "<string>"):
    """A ``pin.Model`` from URDF text (free-flyer root unless ``fixed_base``)."""
    import pinocchio as pin

    check_urdf_tree(text, path)
    try:
        if fixed_base:
            model = pin.buildModelFromXML(text)
        else:
            model = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
    except Exception as err:  # Pinocchio raises RuntimeError/ValueError with long texts
        msg = " ".join(str(err).split())[:200]
        raise UrdfError(path, f"Pinocchio could not build the model ({msg})") from None
    return model


def load_robot(name_or_path: str | Path, fixed_base: bool | None = None) -> LoadedRobot:
    """Resolve ``name_or_path`` (repo/example-robot-data name or URDF file) and build the model.

    ``fixed_base=None`` uses :func:`aslb_coop.robots.catalog.default_fixed_base` (arms are fixed).
    """
    path = resolve_urdf(name_or_path)
    if fixed_base is None:
        fixed_base = default_fixed_base(name_or_path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise RobotNotFoundError(str(name_or_path)) from None
    except (OSError, UnicodeDecodeError) as err:
        raise UrdfError(str(path), f"cannot read file ({err})") from None
    root = check_urdf_tree(text, str(path))
    _warn_missing_meshes(root, path)
    model = model_from_urdf_string(text, fixed_base=bool(fixed_base), path=str(path))
    name = str(name_or_path) if not Path(str(name_or_path)).suffix else path.stem
    model.name = name
    return LoadedRobot(name=name, path=path, fixed_base=bool(fixed_base), model=model)


def load_model(name_or_path: str | Path, fixed_base: bool | None = None):
    """Just the ``pin.Model`` of :func:`load_robot`."""
    return load_robot(name_or_path, fixed_base).model
