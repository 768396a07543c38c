"""Fast-slow cooperative MPC: a quadcopter docks on a moving rover, with task prioritisation."""

from .exceptions import MpcSolverError, ResultFormatError, ScenarioError, UavUgvError

__version__ = "0.1.0"

__all__ = ["MpcSolverError", "ResultFormatError", "ScenarioError", "UavUgvError"]
