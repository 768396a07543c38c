"""Ground that is not flat: one terrain description for both engines.

A :class:`Terrain` is the height ``z = ground_z + height(x, y)`` [m] of the ground over the
world's horizontal plane and its unit upward normal ``normal(x, y)``; both are pure functions
on arrays (:func:`terrain_height`, :func:`terrain_normal`, closed-form gradient). MuJoCo
samples it into a height field (:mod:`.mjcf`), the Pinocchio simulator evaluates it under each
contact point (:mod:`aslb_coop.simulate.contact`). Kinds (``parse_terrain`` spec):

* ``flat``: z = 0;
* ``rough:AMP[:SEED[:LENGTH]]``: random heights, uniform in [-AMP, AMP] [m], on a square
  lattice of spacing LENGTH [m] (the correlation length, default 0.1 m), joined by the C1
  smoothstep interpolation (|height| <= AMP everywhere), seeded (no SEED: the caller's seed);
* ``slope:DEG[:HEADING_DEG]``: a plane rising at DEG [deg] (negative: falling) towards the
  world heading HEADING_DEG [deg] (0: +x, forward; 90: +y, left);
* ``step:DZ@D``: the ground changes by DZ [m] (negative: a step down) at x = D [m] ahead,
  over a ramp of ``EDGE`` = 1 cm.

Rough and sloped ground are flat on a start pad around the origin (radius ``PAD`` = (0.08,
0.2) m: flat within the first, blended by a smoothstep up to the second), so every robot
starts standing on level ground; the controller is not told the terrain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from aslb_coop.errors import InputError

#: The start pad [m]: flat within PAD[0] of the origin, blended up to PAD[1].
PAD = (0.08, 0.2)
#: Width [m] of the ramp of a step.
EDGE = 0.01
#: Half extent [m] of the rough terrain's random lattice (constant beyond).
ROUGH_EXTENT = 5.0
KINDS = ("flat", "rough", "slope", "step")
SPEC_HELP = ("flat, rough:AMP[:SEED[:LENGTH]] (m), slope:DEG[:HEADING_DEG] or step:DZ@D (m), "
             "e.g. rough:0.01, slope:5, step:-0.02@0.3")


@dataclass(frozen=True)
class Terrain:
    """A ground shape (see the module docstring). kind; amplitude [m] (rough: the bound, step:
    the height change DZ); seed (rough; None: not yet given); length [m] (rough: lattice
    spacing); angle_deg, heading_deg [deg] (slope); distance [m] (step: x of its edge)."""

    kind: str = "flat"
    amplitude: float = 0.0
    seed: int | None = None
    length: float = 0.1
    angle_deg: float = 0.0
    heading_deg: float = 0.0
    distance: float = 0.0

    @property
    def flat(self) -> bool:
        """Whether the ground is the plane z = 0."""
        return self.kind == "flat" or (self.kind in ("rough", "step") and self.amplitude == 0.0) \
            or (self.kind == "slope" and self.angle_deg == 0.0)

    def height(self, x, y) -> np.ndarray:
        """Ground height [m] at the world points (x, y) [m] (arrays broadcast)."""
        return terrain_height(self, x, y)

    def normal(self, x, y) -> np.ndarray:
        """Unit upward normal (..., 3) of the ground at (x, y)."""
        return terrain_normal(self, x, y)

    def with_seed(self, seed: int) -> Terrain:
        """The same terrain with ``seed`` if it has none yet (rough ground)."""
        return replace(self, seed=int(seed)) if self.kind == "rough" and self.seed is None \
            else self

    def spec(self) -> str:
        """The spec text that parses back to this terrain."""
        if self.kind == "rough":
            seed = "" if self.seed is None else f":{self.seed}"
            return f"rough:{self.amplitude:g}{seed}" + (
                f":{self.length:g}" if self.length != 0.1 and self.seed is not None else "")
        if self.kind == "slope":
            return f"slope:{self.angle_deg:g}" + (
                f":{self.heading_deg:g}" if self.heading_deg else "")
        if self.kind == "step":
            return f"step:{self.amplitude:g}@{self.distance:g}"
        return "flat"


FLAT = Terrain()


def _smooth(u):
    """Smoothstep s(u) = u^2 (3 - 2u) on [0, 1] (clipped) and its derivative."""
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u)


@lru_cache(maxsize=8)
def _lattice(amplitude: float, seed: int, length: float) -> np.ndarray:
    n = int(math.ceil(ROUGH_EXTENT / length))
    return np.random.default_rng(seed).uniform(-amplitude, amplitude, (2 * n + 1, 2 * n + 1))


def _rough(t: Terrain, x: np.ndarray, y: np.ndarray):
    """Smoothstep-interpolated lattice heights and their gradient."""
    if t.seed is None:
        raise InputError("rough terrain needs a seed (rough:AMP:SEED)")
    c = _lattice(float(t.amplitude), int(t.seed), float(t.length))
    n = (c.shape[0] - 1) // 2
    gx = np.clip(x / t.length + n, 0.0, 2 * n - 1e-9)
    gy = np.clip(y / t.length + n, 0.0, 2 * n - 1e-9)
    i, j = np.floor(gx).astype(int), np.floor(gy).astype(int)
    su, du = _smooth(gx - i)
    sv, dv = _smooth(gy - j)
    c00, c10, c01, c11 = c[i, j], c[i + 1, j], c[i, j + 1], c[i + 1, j + 1]
    h = (1 - su) * (1 - sv) * c00 + su * (1 - sv) * c10 + (1 - su) * sv * c01 + su * sv * c11
    inside_x = (x / t.length + n > 0) & (x / t.length + n < 2 * n)
    inside_y = (y / t.length + n > 0) & (y / t.length + n < 2 * n)
    hx = inside_x * du / t.length * ((1 - sv) * (c10 - c00) + sv * (c11 - c01))
    hy = inside_y * dv / t.length * ((1 - su) * (c01 - c00) + su * (c11 - c10))
    return h, hx, hy


def _field(t: Terrain, x, y):
    """(height, dh/dx, dh/dy) [m, -] at the points (x, y)."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    zero = np.zeros(x.shape)
    if t.flat:
        return zero, zero, zero
    if t.kind == "step":
        u = (x - t.distance) / EDGE
        inside = (u > 0.0) & (u < 1.0)
        return t.amplitude * np.clip(u, 0.0, 1.0), inside * t.amplitude / EDGE, zero
    if t.kind == "slope":
        g = math.tan(math.radians(t.angle_deg))
        a = math.radians(t.heading_deg)
        f, fx, fy = g * (x * math.cos(a) + y * math.sin(a)), g * math.cos(a) + zero, \
            g * math.sin(a) + zero
    else:
        f, fx, fy = _rough(t, x, y)
    r = np.hypot(x, y)
    w, dw = _smooth((r - PAD[0]) / (PAD[1] - PAD[0]))
    dw = dw / (PAD[1] - PAD[0]) / np.maximum(r, 1e-12)   # dw/dr / r
    return w * f, w * fx + dw * x * f, w * fy + dw * y * f


def terrain_height(t: Terrain, x, y) -> np.ndarray:
    """Ground height [m] of ``t`` at the world points (x, y) [m]."""
    return _field(t, x, y)[0]


def terrain_normal(t: Terrain, x, y) -> np.ndarray:
    """Unit upward normal (..., 3) of ``t`` at (x, y): (-dh/dx, -dh/dy, 1) normalised."""
    _, hx, hy = _field(t, x, y)
    n = np.stack([-hx, -hy, np.ones(hx.shape)], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def _number(text: str, what: str, spec: str) -> float:
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        raise InputError(f"--terrain '{spec}': {what} must be a finite number, got '{text}' "
                         f"(expected {SPEC_HELP})")
    return v


def parse_terrain(spec: str | None) -> Terrain:
    """The terrain of a spec (module docstring; None or '' -> flat); InputError (one line)
    when malformed or out of range (rough amplitude in [0, 0.05] m, length in [0.02, 1] m,
    slope within +-30 deg, step |DZ| <= 0.1 m)."""
    text = "flat" if spec is None or not str(spec).strip() else str(spec).strip()
    kind, _, rest = text.partition(":")
    kind = kind.strip().lower()

    def bad(why: str) -> InputError:
        return InputError(f"--terrain '{text}': {why} (expected {SPEC_HELP})")

    if kind not in KINDS:
        raise bad(f"unknown kind '{kind}'")
    parts = [p.strip() for p in rest.split(":")] if rest else []
    if kind == "flat":
        if parts:
            raise bad("flat takes no parameters")
        return FLAT
    if kind == "rough":
        if not 1 <= len(parts) <= 3:
            raise bad("rough takes AMP[:SEED[:LENGTH]]")
        amp = _number(parts[0], "the amplitude", text)
        seed = None
        if len(parts) >= 2:
            try:
                seed = int(parts[1])
            except ValueError:
                raise bad(f"the seed must be an integer, got '{parts[1]}'") from None
            if seed < 0:
                raise bad("the seed must be >= 0")
        length = _number(parts[2], "the length", text) if len(parts) == 3 else 0.1
        if not (0.0 <= amp <= 0.05) or not (0.02 <= length <= 1.0):
            raise bad("need 0 <= AMP <= 0.05 m and 0.02 <= LENGTH <= 1 m")
        return Terrain("rough", amplitude=amp, seed=seed, length=length)
    if kind == "slope":
        if not 1 <= len(parts) <= 2:
            raise bad("slope takes DEG[:HEADING_DEG]")
        deg = _number(parts[0], "the angle", text)
        heading = _number(parts[1], "the heading", text) if len(parts) == 2 else 0.0
        if abs(deg) > 30.0:
            raise bad("the slope must be within +-30 deg")
        return Terrain("slope", angle_deg=deg, heading_deg=heading)
    if len(parts) != 1 or parts[0].count("@") != 1:
        raise bad("step takes DZ@D")
    dz_text, d_text = parts[0].split("@")
    dz, d = _number(dz_text, "the height change", text), _number(d_text, "the distance", text)
    if abs(dz) > 0.1:
        raise bad("the step must be within +-0.1 m")
    return Terrain("step", amplitude=dz, distance=d)


__all__ = ["EDGE", "FLAT", "PAD", "SPEC_HELP", "Terrain", "parse_terrain", "terrain_height",
           "terrain_normal"]
