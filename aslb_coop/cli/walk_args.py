"""Flags of ``aslb-coop walk`` for any robot: ``--robot``, ``--gait``, the velocity command
(``--vref``, ``--yaw-rate``) and the profile overrides (``--contacts``, ``--torque-limit``).

``--vref`` takes two numbers ``VX,VY`` (forward, left) [m/s] in the heading frame, for every
robot, or the ASLB's three ``vx,vy,vz`` in F_B [m/s] (x forward, y up, z right); either way the
gait gets ``u_ref = (VX, 0.0, -VY)`` in F_I. This module imports nothing heavy at import time.
"""

from __future__ import annotations

import argparse

#: the robot of the paper: its open-loop plan, then the closed loop with --simulate
ASLB = "aslb"
DEFAULT_VREF = {ASLB: "0.1,0,0"}
DEFAULT_BIPED_VREF = "0.1,0"
#: ``--gait``: a biped walks (the default), a four-footed robot trots (its diagonal pairs)
GAITS = ("walk", "trot")


def add_robot_arguments(p: argparse.ArgumentParser) -> None:
    """Add --robot, --gait, --vref, --yaw-rate, --contacts and --torque-limit."""
    p.add_argument("--robot", default=ASLB, metavar="NAME",
                   help="robot with a whole-body profile: aslb (default: the paper's plan, "
                        "then the closed loop with --simulate) or a point-foot biped such as "
                        "bolt (closed loop only: needs --simulate --control wbc)")
    p.add_argument("--gait", default=None, choices=GAITS,
                   help="walk (default; a biped) or trot (a four-footed robot such as "
                        "solo12: its diagonal pairs step together; closed loop only)")
    p.add_argument("--vref", default=None, metavar="VX,VY",
                   help="velocity command: 'VX,VY' (forward, left) in the heading frame "
                        "[m/s], or the ASLB's 'vx,vy,vz' in F_B [m/s] (x forward, y up, "
                        "z right); default 0.1,0,0 (aslb), 0.1,0 (others)")
    p.add_argument("--yaw-rate", type=float, default=None, metavar="W",
                   help="commanded turning rate of the heading [rad/s] (positive: left; "
                        "closed loop only; default 0)")
    p.add_argument("--contacts", default=None, metavar="NAME=FRAME,...",
                   help="override the profile's feet, e.g. right=FR_FOOT,left=FL_FOOT")
    p.add_argument("--torque-limit", type=float, default=None, metavar="NM",
                   help="override the profile's torque limit of every joint [N m]")


def parse_vref(text: str):
    """'VX,VY' (heading frame: forward, left) or 'vx,vy,vz' (F_B) [m/s] -> the u_ref (3,)
    [m/s] in F_I (x forward, y up, z right); InputError if malformed or not finite."""
    import numpy as np

    from aslb_coop.errors import InputError

    parts = [s.strip() for s in str(text).split(",")]
    try:
        v = np.array([float(s) for s in parts])
    except ValueError:
        v = np.zeros(0)
    if v.shape not in ((2,), (3,)) or not np.all(np.isfinite(v)):
        raise InputError(f"--vref must be 'VX,VY' (forward, left) or 'vx,vy,vz' (F_B): two or "
                         f"three finite numbers in m/s, got '{text}'")
    if v.shape == (2,):
        v = np.array([v[0], 0.0, 0.0 - v[1]])  # never -0.0
    return v


def vref_text(args: argparse.Namespace) -> str:
    """The --vref given, or the robot's default."""
    if args.vref is not None:
        return str(args.vref)
    return DEFAULT_VREF.get(args.robot, DEFAULT_BIPED_VREF)


def yaw_rate(args: argparse.Namespace) -> float:
    """--yaw-rate [rad/s] (0 if not given); InputError if not finite."""
    import math

    from aslb_coop.errors import InputError

    w = 0.0 if args.yaw_rate is None else float(args.yaw_rate)
    if not math.isfinite(w):
        raise InputError(f"--yaw-rate must be a finite number [rad/s], got {args.yaw_rate}")
    return w


def gait_name(args: argparse.Namespace) -> str:
    """--gait (default 'walk'); InputError (one line) for a name not in :data:`GAITS`
    (argparse's choices check it on the command line)."""
    from aslb_coop.errors import InputError

    name = "walk" if getattr(args, "gait", None) is None else str(args.gait)
    if name not in GAITS:
        raise InputError(f"--gait must be one of {', '.join(GAITS)}, got '{name}'")
    return name


def override_flags(args: argparse.Namespace) -> list[str]:
    """The profile overrides given on the command line (their ``--flag`` spellings)."""
    return [f for f, v in (("--contacts", args.contacts), ("--torque-limit", args.torque_limit))
            if v is not None]


def robot_profile(args: argparse.Namespace):
    """The :class:`~aslb_coop.wbc.profile.RobotProfile` of --robot with --contacts and
    --torque-limit applied; InputError (one line) for an unknown robot."""
    from aslb_coop.engines.engine_robot import engine_robot
    from aslb_coop.wbc.profile import PROFILES, get_profile, with_overrides

    name = str(args.robot)
    if name not in PROFILES:
        engine_robot(name)  # raises the engines' message: unknown, or without a profile
    return with_overrides(get_profile(name), args.contacts, args.torque_limit)


__all__ = ["ASLB", "GAITS", "add_robot_arguments", "gait_name", "override_flags", "parse_vref",
           "robot_profile", "vref_text", "yaw_rate"]
