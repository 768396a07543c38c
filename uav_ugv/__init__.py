"""Fast-slow cooperative MPC: a quadcopter docks on a moving rover, with task prioritisation.

Public API re-exported lazily (CasADi and ProxSuite load on first use).
"""

from __future__ import annotations

from coop_common.lazy import lazy_exports
from uav_ugv.errors import MpcSolverError, ResultFormatError, ScenarioError, UavUgvError

__version__ = "0.1.0"

_LAZY: dict[str, str] = { "QuadParams": "vehicles.params", "RoverParams": "vehicles.params",
"ContactParams": "vehicles.params", "Nmpc": "control.nmpc", "NmpcConfig": "control.nmpc", "Lmpc":
"control.lmpc", "LmpcConfig": "control.lmpc", "Governor": "control.governor", "GovernorConfig":
"control.governor", "Scenario": "world.scenarios", "SCENARIOS": "world.scenarios", "make_scenario":
"world.scenarios", "custom": "world.scenarios", "simulate": "sim", "SimConfig": "sim", "DockResult":
"dock_result", "read_npz": "results", "write_npz": "results", "FaultConfig": "world.faults",
"NeighbourChannel": "world.faults", "WindGust": "world.wind", "RoverManoeuvre": "world.manoeuvre",
"run_one": "sweep.run", "run_sweep": "sweep.run", "sample_specs": "sweep.space", "FaultSpace":
"sweep.space", "SamplingConfig": "sweep.space", "ScenarioSpec": "sweep.space", "export_dock_html":
"views", "PlatformState": "vehicles.contact", "Terrain": "world.terrain", "parse_terrain":
"world.terrain", "QuadForceKF": "estimation.kalman", "RoverKF": "estimation.kalman", "PadKF":
"estimation.kalman", "FinalApproach": "landing.final_approach", "LandingConfig":
"landing.final_approach", "LandingAux": "landing.final_approach", "CameraConfig":
"estimation.vision", "Camera": "estimation.vision", "CameraFusion": "estimation.camera_fusion",
"GroundEffect": "world.ground_effect", "CooperativeRover": "control.cooperation", }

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
