"""Physics engines behind one interface (:class:`Engine`): Pinocchio and MuJoCo."""

from .base import Engine, EngineState

__all__ = ["Engine", "EngineState"]
