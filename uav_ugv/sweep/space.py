"""Scenario and fault-level sampling for Monte Carlo docking sweeps.

A fault level is given as ``SPEC``: a number (``0.1``), a uniform range ``lo:hi`` (``0:0.3``) or a
choice list ``a,b,c`` (``0,0.1,0.2,0.3``, each value equally likely).  ``FaultSpace`` holds one
``SPEC`` per ``FaultConfig`` field; ``sample_specs`` draws N ``ScenarioSpec`` (random start within
``max_range_m`` of the rover, heading, speed, turn rate and fault levels) from one seed.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any, cast

import numpy as np

from uav_ugv.errors import ScenarioError
from uav_ugv.estimation.vision import CameraConfig
from uav_ugv.world.faults import FaultConfig
from uav_ugv.world.terrain import parse_terrain

#: flag / key names of the fault levels -> FaultConfig field
FAULT_KEYS = {
    "delay": "delay_s", "loss": "loss_prob", "noise": "noise_sigma", "wind": "wind_n",
    "rover-accel": "rover_accel", "rover-turns": "rover_yaw_rate",
}


@dataclass(frozen=True)
class LevelSpec:
    """One fault level: ``kind`` "fixed" (values[0]), "uniform" (values = (lo, hi)) or "choice"."""

    kind: str
    values: tuple[float, ...]

    @classmethod
    def parse(cls, text: str, name: str = "level") -> LevelSpec:
        """Parse ``v``, ``lo:hi`` or ``a,b,c`` (one-line ``ScenarioError`` when malformed)."""
        s = str(text).strip()
        try:
            if ":" in s:
                lo, hi = (float(p) for p in s.split(":"))
                if not (math.isfinite(lo) and math.isfinite(hi)) or hi < lo:
                    raise ValueError
                return cls("uniform", (lo, hi))
            vals = tuple(float(p) for p in s.split(","))
            if not all(math.isfinite(v) for v in vals):
                raise ValueError
        except ValueError:
            raise ScenarioError(
                f"malformed {name} '{text}': expected a number, LO:HI or A,B,C") from None
        return cls("fixed", vals) if len(vals) == 1 else cls("choice", vals)

    def sample(self, rng: np.random.Generator) -> float:
        if self.kind == "fixed":
            return self.values[0]
        if self.kind == "uniform":
            return float(rng.uniform(*cast("tuple[float, float]", self.values)))
        return float(self.values[int(rng.integers(len(self.values)))])

    @property
    def extremes(self) -> tuple[float, float]:
        return min(self.values), max(self.values)

    def __str__(self) -> str:
        sep = ":" if self.kind == "uniform" else ","
        return sep.join(f"{v:g}" for v in self.values)


@dataclass(frozen=True)
class FaultSpace:
    """Distribution of the fault levels over a sweep (default: all zero, the nominal sweep)."""

    levels: dict[str, LevelSpec] = field(default_factory=dict)  # FaultConfig field -> spec
    predict: bool = True  # FaultConfig.predict of every scenario
    wind_steady: LevelSpec | None = None  # steady wind magnitude [N], random azimuth
    terrains: tuple[str, ...] = ("flat",)  # terrain specs, each equally likely

    @classmethod
    def parse(cls, items: dict[str, str | None], faults_text: str | None = None,
              predict: bool = True) -> FaultSpace:
        """From flag values {"delay": "0:0.3", ...} plus ``--faults "delay=0:0.3 loss=0,0.5"``."""
        merged: dict[str, str] = {}
        for tok in (faults_text or "").replace(";", " ").split():
            key, sep, val = tok.partition("=")
            if not sep or not val:
                raise ScenarioError(f"malformed --faults item '{tok}': expected NAME=SPEC")
            merged[key.strip().replace("_", "-")] = val
        merged.update({k: v for k, v in items.items() if v is not None})
        wind_steady = (LevelSpec.parse(merged.pop("wind-steady"), "--wind-steady")
                       if "wind-steady" in merged else None)
        if wind_steady is not None and wind_steady.extremes[0] < 0:
            raise ScenarioError(f"--wind-steady must be >= 0 N, got {wind_steady}")
        terrains = tuple(t.strip() for t in merged.pop("terrain", "flat").split(","))
        for spec_t in terrains:
            parse_terrain(spec_t)
        levels = {}
        for key, text in merged.items():
            name = FAULT_KEYS.get(key, key.replace("-", "_"))
            if name not in FaultConfig.__dataclass_fields__ or name in ("seed", "predict"):
                raise ScenarioError(f"unknown fault '{key}' (choices: {', '.join(FAULT_KEYS)})")
            spec = LevelSpec.parse(text, f"--{key}")
            lo, hi = cast("tuple[Any, Any]", spec.extremes)  # float, int or bool field
            FaultConfig(**{name: lo}), FaultConfig(**{name: hi})  # validates the range
            levels[name] = spec
        return cls(levels, bool(predict), wind_steady, terrains)

    def sample(self, rng: np.random.Generator, seed: int) -> FaultConfig:
        kw: dict[str, Any] = {name: spec.sample(rng) for name, spec in sorted(self.levels.items())}
        if self.wind_steady is not None:
            mag, az = self.wind_steady.sample(rng), float(rng.uniform(-math.pi, math.pi))
            kw["wind_steady"] = (mag * math.cos(az), mag * math.sin(az), 0.0)
        if len(self.terrains) > 1:
            kw["terrain"] = self.terrains[int(rng.integers(len(self.terrains)))]
        elif self.terrains != ("flat",):
            kw["terrain"] = self.terrains[0]
        return FaultConfig(seed=seed, predict=self.predict, **kw)

    def describe(self) -> dict[str, str]:
        d = {name: str(spec) for name, spec in sorted(self.levels.items())}
        if self.wind_steady is not None:
            d["wind_steady"] = str(self.wind_steady)
        if self.terrains != ("flat",):
            d["terrain"] = ",".join(self.terrains)
        return d if self.predict else d | {"predict": "false"}


@dataclass(frozen=True)
class DockSetup:
    """Sensors and environment of every run of a sweep (``SimConfig`` fields): the downward
    camera (None: off), the ground effect, the cooperating rover."""

    camera: CameraConfig | None = None
    ground_effect: bool = False
    cooperative_rover: bool = False

    def to_row(self) -> dict:
        """Flat CSV columns."""
        cam = self.camera
        return {"camera": "off" if cam is None else cam.fusion,
                "camera_dropout": math.nan if cam is None else cam.dropout,
                "ground_effect": self.ground_effect, "cooperative_rover": self.cooperative_rover}

    def describe(self) -> dict:
        return {"camera": None if self.camera is None else self.camera.to_dict(),
                "ground_effect": self.ground_effect,
                "cooperative_rover": self.cooperative_rover}


@dataclass(frozen=True)
class ScenarioSpec:
    """One randomised docking run (all angles [rad], lengths [m], speeds [m/s], times [s])."""

    index: int
    quad_start: tuple[float, float, float]  # inertial, z down (negative z = above ground)
    rover_start: tuple[float, float, float]  # x, y, psi
    rover_speed: float
    rover_yaw_rate: float
    duration_s: float
    faults: FaultConfig = field(default_factory=FaultConfig)
    setup: DockSetup = field(default_factory=DockSetup)

    @property
    def start_distance_m(self) -> float:
        q, r = self.quad_start, self.rover_start
        return math.sqrt((q[0] - r[0]) ** 2 + (q[1] - r[1]) ** 2 + q[2] ** 2)

    def to_row(self) -> dict:
        """Flat CSV inputs of this spec."""
        f = self.faults
        return {
            "index": self.index,
            "quad_x0": self.quad_start[0], "quad_y0": self.quad_start[1],
            "quad_z0": self.quad_start[2], "rover_x0": self.rover_start[0],
            "rover_y0": self.rover_start[1], "rover_psi0": self.rover_start[2],
            "rover_speed": self.rover_speed, "rover_yaw_rate": self.rover_yaw_rate,
            "start_distance_m": self.start_distance_m, "duration_s": self.duration_s,
            "delay_s": f.delay_s, "loss_prob": f.loss_prob, "noise_sigma": f.noise_sigma,
            "wind_n": f.wind_n, "rover_accel": f.rover_accel,
            "rover_turn_rate": f.rover_yaw_rate, "fault_seed": f.seed, "predict": f.predict,
            "wind_steady_n": math.hypot(*f.wind_steady), "terrain": f.terrain,
            **self.setup.to_row(),
        }

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class SamplingConfig:
    """Ranges of the random starts (defaults: within 20 m, rover up to 1 m/s)."""

    max_range_m: float = 20.0
    altitude_m: tuple[float, float] = (1.0, 4.0)  # height above ground of the quad start
    max_rover_speed: float = 1.0
    max_rover_yaw_rate: float = 0.2  # constant turn of the rover [rad/s]
    duration_s: float | None = None  # fixed duration; None: ``duration_for(distance, speed)``
    base_duration_s: float = 20.0
    closing_speed: float = 0.5  # [m/s] closing speed assumed for the time budget
    max_duration_s: float = 60.0

    def duration_for(self, distance: float) -> float:
        """Simulated time budget [s]: fixed, or base + distance / closing speed (capped)."""
        if self.duration_s is not None:
            return self.duration_s
        return min(self.max_duration_s, self.base_duration_s + distance / self.closing_speed)


def sample_specs(n: int, seed: int, faults: FaultSpace | None = None,
                 cfg: SamplingConfig | None = None,
                 setup: DockSetup | None = None) -> list[ScenarioSpec]:
    """``n`` scenario specs drawn from ``seed``: the first ``k`` specs do not depend on ``n``."""
    if n < 1:
        raise ScenarioError(f"--n must be >= 1, got {n}")
    if seed < 0:
        raise ScenarioError(f"--seed must be >= 0, got {seed}")
    faults = faults or FaultSpace()
    cfg = cfg or SamplingConfig()
    specs = []
    for i in range(n):
        rng = np.random.default_rng([int(seed), i])
        h = float(rng.uniform(*cfg.altitude_m))
        r_max = math.sqrt(max(cfg.max_range_m**2 - h**2, 0.0))
        r = r_max * math.sqrt(float(rng.uniform()))  # uniform over the disc
        phi = float(rng.uniform(-math.pi, math.pi))
        rover = (float(rng.uniform(-5, 5)), float(rng.uniform(-5, 5)),
                 float(rng.uniform(-math.pi, math.pi)))
        quad = (rover[0] + r * math.cos(phi), rover[1] + r * math.sin(phi), -h)
        speed = float(rng.uniform(0.0, cfg.max_rover_speed))
        yaw_rate = float(rng.uniform(-cfg.max_rover_yaw_rate, cfg.max_rover_yaw_rate))
        fc = faults.sample(rng, seed=int(rng.integers(2**31)))
        dist = math.sqrt(r * r + h * h)
        specs.append(ScenarioSpec(i, quad, rover, speed, yaw_rate, cfg.duration_for(dist), fc,
                                  setup or DockSetup()))
    return specs
