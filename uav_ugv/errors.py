"""Exceptions of the ``uav_ugv`` package."""

from __future__ import annotations

from coop_common.errors import InputError, SolverError, ToolkitError


class UavUgvError(ToolkitError):
    """Base class of every error raised on purpose by ``uav_ugv``; the CLI exits ``exit_code``."""


class ScenarioError(UavUgvError, InputError):
    """A malformed or impossible scenario (flags, vectors, durations)."""


class MpcSolverError(UavUgvError, SolverError):
    """An NMPC or LMPC solve that failed; carries the solver name and status."""

    def __init__(self, controller: str, status: str) -> None:
        self.controller = controller
        super().__init__(f"{controller} solve", status)


class ResultFormatError(UavUgvError, InputError):
    """An ``.npz`` that is not a docking result of the current format."""
