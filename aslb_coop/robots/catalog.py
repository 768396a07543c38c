"""Robot names: the repo's own URDFs and example-robot-data, resolved offline."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from aslb_coop.errors import InputError, RobotNotFoundError
from coop_common.packages import erd_root

REPO_URDF_DIR = Path(__file__).resolve().parents[2] / "urdf"

#: example-robot-data names -> path relative to the data's ``robots/`` folder.
ERD_ROBOTS: dict[str, str] = {
    "a1": "a1_description/urdf/a1.urdf",
    "anymal": "anymal_b_simple_description/robots/anymal.urdf",
    "anymal_c": "anymal_c_simple_description/urdf/anymal.urdf",
    "b1": "b1_description/urdf/b1.urdf",
    "baxter": "baxter_description/urdf/baxter.urdf",
    "bolt": "bolt_description/robots/bolt.urdf",
    "cassie": "cassie_description/robots/cassie.urdf",
    "double_pendulum": "double_pendulum_description/urdf/double_pendulum.urdf",
    "g1": "g1_description/urdf/g1_29dof_rev_1_0.urdf",
    "go1": "go1_description/urdf/go1.urdf",
    "go2": "go2_description/urdf/go2.urdf",
    "hyq": "hyq_description/robots/hyq_no_sensors.urdf",
    "icub": "icub_description/robots/icub_reduced.urdf",
    "laikago": "laikago_description/urdf/laikago.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "romeo": "romeo_description/urdf/romeo.urdf",
    "solo": "solo_description/robots/solo.urdf",
    "solo12": "solo_description/robots/solo12.urdf",
    "talos": "talos_data/robots/talos_reduced.urdf",
    "talos_full": "talos_data/robots/talos_full_v2.urdf",
    "tiago": "tiago_description/robots/tiago.urdf",
    "ur3": "ur_description/urdf/ur3_robot.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "ur10": "ur_description/urdf/ur10_robot.urdf",
    "xarm7": "xarm_description/urdf/xarm7.urdf",
    "z1": "z1_description/urdf/z1.urdf",
}

#: Fixed-base robots: arms and the like (everything else gets a free-flyer root by default).
FIXED_BASE_ROBOTS = frozenset(
    {"panda", "ur3", "ur5", "ur10", "xarm7", "z1", "double_pendulum", "baxter"})


def repo_robots() -> dict[str, Path]:
    """URDFs shipped in the repo's ``urdf/`` folder, by file stem."""
    if not REPO_URDF_DIR.is_dir():
        return {}
    return {p.stem: p for p in sorted(REPO_URDF_DIR.glob("*.urdf"))}


@dataclass(frozen=True)
class RobotEntry:
    """One resolvable robot."""

    name: str
    path: Path
    source: str  # "repo" or "example-robot-data"
    fixed_base: bool


def available_robots() -> list[RobotEntry]:
    """Every robot name that resolves on this machine."""
    out = [RobotEntry(k, p, "repo", k in FIXED_BASE_ROBOTS) for k, p in repo_robots().items()]
    root = erd_root()
    if root is not None:
        for name, rel in sorted(ERD_ROBOTS.items()):
            if (root / rel).is_file():
                out.append(RobotEntry(name, root / rel, "example-robot-data",
                                      name in FIXED_BASE_ROBOTS))
    return out


def resolve_urdf(name_or_path: str | Path) -> Path:
    """A URDF path from a robot name (repo or example-robot-data) or a file path."""
    s = str(name_or_path)
    p = Path(s).expanduser()
    names = {e.name for e in available_robots()}
    if p.is_dir() and (s not in names or "/" in s):  # a folder is not a URDF (nor a name)
        raise InputError(f"'{s}' is a folder, not a URDF file"
                         + (" (a folder written by `split` can be shown with `view`)"
                            if (p / "graph.json").is_file() else ""))
    if p.suffix.lower() in {".urdf", ".xml"} or p.is_file() or "/" in s:
        if p.is_file():
            return p.resolve()
        raise RobotNotFoundError(s)
    for entry in available_robots():
        if entry.name == s:
            return entry.path
    raise RobotNotFoundError(s, [e.name for e in available_robots()])


def default_fixed_base(name_or_path: str | Path) -> bool:
    """Whether a robot name is a fixed-base one (arms); paths default to floating."""
    return str(name_or_path) in FIXED_BASE_ROBOTS
