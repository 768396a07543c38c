"""Cooperative multibody modelling on Pinocchio: URDF robots split into agents coupled by a graph."""

from .exceptions import (
    CoopError,
    CutError,
    InputError,
    RobotNotFoundError,
    SolverError,
    UnreachableTargetError,
    UrdfError,
)
from .robots import available_robots, resolve_urdf

__version__ = "0.1.0"

__all__ = [
    "CoopError",
    "CutError",
    "InputError",
    "RobotNotFoundError",
    "SolverError",
    "UnreachableTargetError",
    "UrdfError",
    "available_robots",
    "resolve_urdf",
]
