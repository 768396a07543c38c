"""Exceptions of the ``aslb_coop`` package: one base, subclasses that carry data."""

from __future__ import annotations

from collections.abc import Iterable
from difflib import get_close_matches

from coop_common.errors import InputError as ToolkitInputError
from coop_common.errors import SolverError as ToolkitSolverError
from coop_common.errors import ToolkitError


class CoopError(ToolkitError):
    """Base class of every error raised on purpose by ``aslb_coop``.

    The CLI prints ``str(err)`` on one line and exits with ``exit_code``.
    """


class RobotNotFoundError(CoopError):
    """A robot name or URDF path that resolves to nothing."""

    def __init__(self, name: str, choices: Iterable[str] = ()) -> None:
        self.name = name
        self.choices = sorted(choices)
        near = get_close_matches(name, self.choices, n=3)
        hint = f"; did you mean {', '.join(near)}?" if near else ""
        listing = f" (known robots: {', '.join(self.choices)})" if self.choices and not near else ""
        super().__init__(f"unknown robot or missing file '{name}'{hint}{listing}")


class UrdfError(CoopError):
    """A URDF that cannot be parsed or is not a valid kinematic tree."""

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"invalid URDF '{path}': {reason}")


class CutError(CoopError):
    """An invalid set of cut joints for a split."""

    def __init__(self, joint: str, reason: str, choices: Iterable[str] = ()) -> None:
        self.joint = joint
        self.reason = reason
        self.choices = sorted(choices)
        near = get_close_matches(joint, self.choices, n=3)
        hint = f" (near matches: {', '.join(near)})" if near else ""
        super().__init__(f"cut joint '{joint}': {reason}{hint}")


class UnreachableTargetError(CoopError):
    """A foot target outside a leg's workspace."""

    def __init__(self, leg: str, distance: float, detail: str = "") -> None:
        self.leg = leg
        self.distance = float(distance)
        extra = f" ({detail})" if detail else ""
        super().__init__(
            f"target unreachable for the {leg} leg: "
            f"{self.distance:.4g} m outside the workspace{extra}"
        )


class SolverError(CoopError, ToolkitSolverError):
    """A QP or NLP that failed; carries the solver status and the binding constraint family."""


class InputError(CoopError, ToolkitInputError):
    """Bad user input that is not one of the more specific cases (flags, files, formats)."""
