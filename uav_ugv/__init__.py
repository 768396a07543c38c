"""Fast-slow cooperative MPC: a quadcopter docks on a moving rover, with task prioritisation.

Public API re-exported lazily (CasADi and ProxSuite load on first use).
"""

from __future__ import annotations

from coop_common.lazy import lazy_exports
from uav_ugv.errors import MpcSolverError, ResultFormatError, ScenarioError, UavUgvError

__version__ = "0.1.0"

_LAZY: dict[str, str] = {
    "QuadParams": "params", "RoverParams": "params",
    "Nmpc": "nmpc", "NmpcConfig": "nmpc",
    "Lmpc": "lmpc", "LmpcConfig": "lmpc",
    "Governor": "governor", "GovernorConfig": "governor",
    "Scenario": "scenarios", "SCENARIOS": "scenarios", "make_scenario": "scenarios",
    "custom": "scenarios",
    "simulate": "sim", "SimConfig": "sim", "DockResult": "dock_result",
    "read_npz": "results", "write_npz": "results",
    "FaultConfig": "faults", "NeighbourChannel": "faults", "WindGust": "wind",
    "RoverManoeuvre": "manoeuvre",
    "run_one": "sweep.run", "run_sweep": "sweep.run",
    "sample_specs": "sweep.space", "FaultSpace": "sweep.space", "SamplingConfig": "sweep.space",
    "ScenarioSpec": "sweep.space",
    "export_dock_html": "views",
    "ContactParams": "params", "PlatformState": "contact",
    "Terrain": "terrain", "parse_terrain": "terrain",
    "QuadForceKF": "estimation", "RoverKF": "estimation", "PadKF": "estimation",
    "FinalApproach": "landing", "LandingConfig": "landing", "LandingAux": "landing",
    "CameraConfig": "vision", "Camera": "vision", "CameraFusion": "camera_fusion",
    "GroundEffect": "ground_effect", "CooperativeRover": "cooperation",
}

__all__ = [
    "Camera",
    "CameraConfig",
    "CameraFusion",
    "ContactParams",
    "CooperativeRover",
    "DockResult",
    "FaultConfig",
    "FaultSpace",
    "FinalApproach",
    "Governor",
    "GovernorConfig",
    "GroundEffect",
    "LandingAux",
    "LandingConfig",
    "Lmpc",
    "LmpcConfig",
    "MpcSolverError",
    "NeighbourChannel",
    "Nmpc",
    "NmpcConfig",
    "PadKF",
    "PlatformState",
    "QuadForceKF",
    "QuadParams",
    "ResultFormatError",
    "RoverKF",
    "RoverManoeuvre",
    "RoverParams",
    "SCENARIOS",
    "SamplingConfig",
    "Scenario",
    "ScenarioError",
    "ScenarioSpec",
    "SimConfig",
    "Terrain",
    "UavUgvError",
    "WindGust",
    "custom",
    "export_dock_html",
    "make_scenario",
    "parse_terrain",
    "read_npz",
    "run_one",
    "run_sweep",
    "sample_specs",
    "simulate",
    "write_npz",
]


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, __all__)
