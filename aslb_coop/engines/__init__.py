"""Physics engines behind one interface (:class:`Engine`): Pinocchio and MuJoCo."""

from .base import Engine, EngineState
from .factory import ENGINES, make_engine

__all__ = ["ENGINES", "Engine", "EngineState", "make_engine"]
