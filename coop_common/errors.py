"""Errors shared by the packages: one base class, subclasses that carry data.

The CLI (:func:`coop_common.cli.run_cli`) prints ``str(err)`` on one line and exits with
``err.exit_code``.
"""

from __future__ import annotations


class ToolkitError(Exception):
    """Base class of every error raised on purpose by the toolkit."""

    exit_code: int = 2


class InputError(ToolkitError):
    """Bad user input (flags, files, formats)."""


class SolverError(ToolkitError):
    """A QP or NLP that failed; carries the problem name, the solver status and a detail."""

    exit_code = 1

    def __init__(self, problem: str, status: str, detail: str = "") -> None:
        self.problem = problem
        self.status = status
        self.detail = detail
        extra = f": {detail}" if detail else ""
        super().__init__(f"{problem} failed with status '{status}'{extra}")
