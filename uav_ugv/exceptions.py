"""Exceptions of the ``uav_ugv`` package."""

from __future__ import annotations


class UavUgvError(Exception):
    """Base class of every error raised on purpose by ``uav_ugv``; the CLI exits ``exit_code``."""

    exit_code: int = 2


class ScenarioError(UavUgvError):
    """A malformed or impossible scenario (flags, vectors, durations)."""


class MpcSolverError(UavUgvError):
    """An NMPC or LMPC solve that failed; carries the solver name and status."""

    exit_code = 1

    def __init__(self, controller: str, status: str) -> None:
        self.controller = controller
        self.status = status
        super().__init__(f"{controller} solve failed with status '{status}'")


class ResultFormatError(UavUgvError):
    """An ``.npz`` that is not a docking result of the current format."""
