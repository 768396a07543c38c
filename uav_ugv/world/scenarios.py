"""Docking scenarios of Sec. 9 and custom ones from flags (NED, z down)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Any, cast

import numpy as np

from uav_ugv.errors import ScenarioError


@dataclass(frozen=True)
class Scenario:
    """Initial conditions: quad position [m] (at rest, level), rover (x, y [m], psi [rad]),
    rover speed [m/s] and yaw rate [rad/s], simulated duration [s]."""

    name: str
    quad_start: tuple[float, float, float]
    rover_start: tuple[float, float, float]
    rover_speed: float
    rover_yaw_rate: float = 0.0
    duration: float = 30.0

    def __post_init__(self) -> None:
        vals = [*self.quad_start, *self.rover_start, self.rover_speed, self.rover_yaw_rate,
                self.duration]
        if len(self.quad_start) != 3 or len(self.rover_start) != 3:
            raise ScenarioError("quad start needs x,y,z and rover start x,y,psi")
        if not all(math.isfinite(float(v)) for v in vals):
            raise ScenarioError(f"scenario '{self.name}' has non-finite values")
        if not self.duration > 0:
            raise ScenarioError(f"duration must be > 0 s, got {self.duration}")
        if self.duration > 3600:
            raise ScenarioError(f"duration must be <= 3600 s, got {self.duration}")
        if self.quad_start[2] > -0.15:
            raise ScenarioError(
                f"quad start z = {self.quad_start[2]} m must be above the platform "
                "(z down: z <= -0.15)")
        if abs(self.rover_speed) > 3.0 or abs(self.rover_yaw_rate) > 2.0:
            raise ScenarioError("rover speed must be within 3 m/s and yaw rate within 2 rad/s")

    def quad_x0(self) -> np.ndarray:
        x = np.zeros(12)
        x[:3] = self.quad_start
        return x

    def rover_x0(self) -> np.ndarray:
        x, y, psi = self.rover_start
        return np.array([x, y, psi, self.rover_speed, self.rover_yaw_rate], float)

    def to_dict(self) -> dict:
        return asdict(self)


SCENARIOS: dict[str, Scenario] = {
    # 9.1: quad x0 = [0, 0.5, -1, 0...], rover x0 = [0, 0, 0, 0.5, 0]
    "proximity": Scenario("proximity", (0.0, 0.5, -1.0), (0.0, 0.0, 0.0), 0.5, 0.0, 20.0),
    # 9.2: quad at [0, 0, -1], rover at [10, 10] with vx = 0.5 m/s
    "long-range": Scenario("long-range", (0.0, 0.0, -1.0), (10.0, 10.0, 0.0), 0.5, 0.0, 60.0),
}


def parse_vector(text: str, n: int, what: str) -> tuple[float, ...]:
    """'x,y,z' -> floats; ScenarioError (one line) if malformed."""
    parts = [p.strip() for p in str(text).split(",")]
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        raise ScenarioError(f"{what} must be {n} comma-separated numbers, got '{text}'") from None
    if len(vals) != n or not all(math.isfinite(v) for v in vals):
        raise ScenarioError(f"{what} must be {n} finite comma-separated numbers, got '{text}'")
    return vals


def make_scenario(name: str, quad_start=None, rover_start=None, rover_speed=None,
                  rover_yaw_rate=None, duration=None) -> Scenario:
    """A named scenario with optional overrides (``name`` "custom" starts from proximity)."""
    base = SCENARIOS.get(name)
    if base is None:
        if name != "custom":
            raise ScenarioError(
                f"unknown scenario '{name}' (choose {', '.join([*SCENARIOS, 'custom'])})")
        base = replace(SCENARIOS["proximity"], name="custom")
    kw: dict[str, Any] = {}
    if quad_start is not None:
        kw["quad_start"] = tuple(quad_start)
    if rover_start is not None:
        kw["rover_start"] = tuple(rover_start)
    for key, val in (("rover_speed", rover_speed), ("rover_yaw_rate", rover_yaw_rate),
                     ("duration", duration)):
        if val is not None:
            kw[key] = float(val)
    if base.name != "custom" and set(kw) - {"duration"}:  # a named case with other starts
        kw["name"] = f"{base.name}-modified"
    return replace(base, **kw)


def custom(quad_start, rover_start, rover_speed=0.5, rover_yaw_rate=0.0,
           duration=None) -> Scenario:
    """A custom scenario (used by the sweep); duration defaults to 20 s + 4 s per metre."""
    if duration is None:
        d = float(np.hypot(quad_start[0] - rover_start[0], quad_start[1] - rover_start[1]))
        duration = 20.0 + 4.0 * d
    return Scenario("custom",
                    cast("tuple[float, float, float]", tuple(float(v) for v in quad_start)),
                    cast("tuple[float, float, float]", tuple(float(v) for v in rover_start)),
                    float(rover_speed),
                    float(rover_yaw_rate), float(duration))
