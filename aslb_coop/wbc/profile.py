"""Robot profiles: what the whole-body controller must know of a robot beyond its URDF.

A :class:`RobotProfile` names the contacts (frame, point or rectangular sole), the actuated
joints, their torque limits, the nominal posture and the cuts of the split. It is filled from
the SRDF that example-robot-data ships (end effectors, the ``standing`` / ``half_sitting``
group state); :data:`PROFILES` holds what an SRDF does not say (contact kinds, sole sizes, a
real torque limit where the URDF's ``effort`` is a placeholder). :func:`with_overrides` takes
the CLI's flags. The ASLB is one more profile; its reduced split is its only hook.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from aslb_coop.errors import InputError
from aslb_coop.wbc.terms import ContactSpec
from coop_common.packages import erd_root

#: ODRI actuator peak torque [N m]: k_t 0.025 N m/A x gear 9 x 12 A (Grimminger et al. 2020,
#: "An Open Torque-Controlled Modular Robot Architecture for Legged Locomotion Research",
#: IEEE RA-L 5(2), Sec. III-A: 2.7 N m peak at the output of Solo's and Bolt's modules).
ODRI_PEAK_TORQUE = 2.7


@dataclass(frozen=True)
class RobotProfile:
    """``robot``: a catalog name or URDF path; ``contacts``; ``actuated`` joints (None: every
    joint below the root); ``torque_limit`` [N m] per actuated joint or one for all (None: the
    URDF's effort); ``srdf`` (path relative to example-robot-data's robots/, or absolute) and
    its group ``state``; ``cuts`` (None: the default ones); ``torque_source``: where the limit
    comes from; ``base_rotation``: the base frame's nominal orientation (world <- base);
    ``chest``: the frame whose orientation a balance pose commands (None: the base)."""

    name: str
    robot: str
    contacts: tuple[ContactSpec, ...] = ()
    actuated: tuple[str, ...] | None = None
    torque_limit: float | tuple[float, ...] | None = None
    srdf: str | None = None
    state: str | None = None
    cuts: tuple[str, ...] | None = None
    torque_source: str = "URDF effort"
    base_rotation: tuple[float, ...] = (1, 0, 0, 0, 1, 0, 0, 0, 1)
    chest: str | None = None

    def contact_names(self) -> list[str]:
        return [c.name for c in self.contacts]


PROFILES: dict[str, RobotProfile] = {
    "aslb": RobotProfile(
        "aslb", "aslb",
        (ContactSpec("right", "right_foot"), ContactSpec("left", "left_foot")),
        actuated=tuple(f"{leg}_theta{k}" for leg in ("right", "left") for k in (0, 1, 3)),
        torque_limit=12.0, torque_source="ASLB motor model (12 N m)",
        base_rotation=(1, 0, 0, 0, 0, -1, 0, 1, 0)),
    "bolt": RobotProfile(
        "bolt", "bolt",
        (ContactSpec("right", "FR_FOOT"), ContactSpec("left", "FL_FOOT")),
        torque_limit=ODRI_PEAK_TORQUE, srdf="bolt_description/srdf/bolt.srdf",
        state="standing", torque_source="ODRI actuator peak (Grimminger et al. 2020)"),
    "solo12": RobotProfile(
        "solo12", "solo12", (), torque_limit=ODRI_PEAK_TORQUE,
        srdf="solo_description/srdf/solo.srdf", state="standing",
        torque_source="ODRI actuator peak (Grimminger et al. 2020)"),
    "a1": RobotProfile("a1", "a1", srdf="a1_description/srdf/a1.srdf", state="standing"),
    "talos": RobotProfile(
        "talos", "talos",
        (ContactSpec("right", "right_sole_link", "surface", 0.10, 0.065),
         ContactSpec("left", "left_sole_link", "surface", 0.10, 0.065)),
        srdf="talos_data/srdf/talos.srdf", state="half_sitting", chest="torso_2_link"),
}


def srdf_path(profile: RobotProfile) -> Path | None:
    if profile.srdf is None:
        return None
    p = Path(profile.srdf)
    if not p.is_absolute():
        root = erd_root()
        if root is None:
            return None
        p = root / p
    return p if p.is_file() else None


def srdf_end_effectors(path: Path) -> list[ContactSpec]:
    """Point contacts at the SRDF's end effectors (named as there, at their parent link)."""
    root = ET.parse(path).getroot()
    return [ContactSpec(str(e.get("name")), str(e.get("parent_link")))
            for e in root.findall("end_effector")]


def srdf_state(path: Path, model: pin.Model, state: str) -> np.ndarray:
    """The configuration of a SRDF group state (joints not listed: neutral)."""
    root = ET.parse(path).getroot()
    q = pin.neutral(model)
    for gs in root.findall("group_state"):
        if gs.get("name") != state:
            continue
        for j in gs.findall("joint"):
            name = str(j.get("name"))
            if not model.existJointName(name):
                continue
            jm = model.joints[model.getJointId(name)]
            vals = np.array([float(x) for x in str(j.get("value")).split()])
            if vals.size == jm.nq:
                q[jm.idx_q:jm.idx_q + jm.nq] = vals
        return q
    raise InputError(f"SRDF '{path.name}' has no group state '{state}'")


def get_profile(name: str) -> RobotProfile:
    """A built-in profile, its contacts filled from the SRDF when it lists none."""
    if name not in PROFILES:
        raise InputError(f"no whole-body profile for robot '{name}' "
                         f"(profiles: {', '.join(sorted(PROFILES))})")
    prof = PROFILES[name]
    path = srdf_path(prof)
    if not prof.contacts and path is not None:
        prof = replace(prof, contacts=tuple(srdf_end_effectors(path)))
    return prof


def with_overrides(prof: RobotProfile, contacts: str | None = None,
                   torque_limit: float | None = None) -> RobotProfile:
    """CLI overrides: ``contacts`` 'NAME=FRAME,...' (point contacts), one torque limit."""
    if contacts is not None:
        specs = []
        for item in contacts.split(","):
            name, sep, frame = item.partition("=")
            if not sep or not name or not frame:
                raise InputError(f"contact spec '{item}' is not NAME=FRAME")
            specs.append(ContactSpec(name.strip(), frame.strip()))
        prof = replace(prof, contacts=tuple(specs))
    if torque_limit is not None:
        if not (np.isfinite(torque_limit) and torque_limit > 0):
            raise InputError(f"torque limit must be > 0 N m, got {torque_limit}")
        prof = replace(prof, torque_limit=float(torque_limit), torque_source="command line")
    return prof


def check_profile(prof: RobotProfile, model: pin.Model) -> None:
    """InputError naming the problem: no contacts, a frame or joint not in the model."""
    if not prof.contacts:
        raise InputError(f"robot '{prof.name}': the profile declares no feet (contacts)")
    for c in prof.contacts:
        if not model.existFrame(c.frame):
            raise InputError(f"robot '{prof.name}': contact frame '{c.frame}' does not exist "
                             "in the model")
    for j in prof.actuated or ():
        if not model.existJointName(j):
            raise InputError(f"robot '{prof.name}': actuated joint '{j}' does not exist in "
                             "the model")


def actuated_joints(prof: RobotProfile, model: pin.Model) -> list[str]:
    """The profile's actuated joints, or every one-dof joint of the model."""
    if prof.actuated is not None:
        return list(prof.actuated)
    return [model.names[j] for j in range(1, model.njoints) if model.joints[j].nv == 1]


def torque_limits(prof: RobotProfile, model: pin.Model, joints: list[str]) -> np.ndarray:
    """Per actuated joint [N m]: the profile's value, else the URDF's effort."""
    if prof.torque_limit is not None:
        return np.broadcast_to(np.asarray(prof.torque_limit, float), (len(joints),)).copy()
    eff = np.asarray(model.effortLimit, dtype=float)
    out = np.array([eff[model.joints[model.getJointId(j)].idx_v] for j in joints])
    if not np.all(np.isfinite(out) & (out > 0)):
        raise InputError(f"robot '{prof.name}': the URDF has no finite effort limit; give one")
    return out


__all__ = ["ODRI_PEAK_TORQUE", "PROFILES", "RobotProfile", "actuated_joints", "check_profile",
           "get_profile", "srdf_end_effectors", "srdf_state", "torque_limits",
           "with_overrides"]
