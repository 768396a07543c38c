"""Walking parameters: section-6 defaults of the paper plus the few knobs we add (marked *ours*).

Frames (paper): F_B is the body frame, x forward, y up, z lateral (right); every foot position
and velocity below is in F_B [m, m/s]. Leg index 2 = right leg, 3 = left leg.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from aslb_coop.errors import InputError

GRAVITY = 9.81  # [m/s^2]

@dataclass
class WalkConfig:
    """All walking parameters (section 6 values as defaults)."""

    dt: float = 0.05                      # sampling time [s]
    Nn: int = 20                          # nominal samples per phase
    Np: int = 4                           # phases in the contact plan (incl. current)
    Nn_future: int | None = 5             # *ours*: horizon of phases p > 1 (None: Nn, paper)
    Nn_max: int | None = 8                # *ours*: longest current phase searched (None: Nn)
    Nn_min: int = 4                       # *ours*: shortest allowed step (swing needs time)
    Qs: float = 5.0                       # contact cost: velocity tracking, eq. (36)
    Qp: float = 2.0                       # contact cost: foot-to-CoM position, eq. (36)
    Q0: float = 12.5                      # swing cost: lift-off direction, eq. (41)
    Qf: float = 12.5                      # swing cost: touch-down direction, eq. (41)
    Qt: float = 30.0                      # swing cost: straight line L, eq. (41)
    Qu: float = 100.0                     # force cost: u_B tracking, eq. (56)
    Qw: float = 5.0                       # force cost: joint accelerations, eq. (56)-(59)
    Qomega: float = 100.0                 # *ours*: base angular velocity -> 0
    Qvert: float = 100.0                  # *ours*: vertical body velocity -> 0
    Qtrack: float = 1000.0                  # *ours*: swing-leg rates -> Bezier nominal
    Qreg: float = 1e-4                    # *ours*: regularisation of all corrections
    mu: float = 0.7                       # friction coefficient, eq. (54)
    r2_0: tuple[float, float, float] = (0.01, -0.344, 0.063)    # right foot at t=0 [m]
    r3_0: tuple[float, float, float] = (0.045, -0.344, -0.239)  # left foot at t=0 [m]
    u_ref: tuple[float, float, float] = (0.1, 0.0, 0.0)        # u_B,ref [m/s]
    v_max: tuple[float, float, float] = (0.25, 0.0, 0.05)  # verified |u_ref| range [m/s]
    first_contact_leg: int = 2            # the paper starts on the right leg (Agent 2)
    # CoM in F_B [m]: pinocchio.centerOfMass of urdf/aslb.urdf standing (feet under the hips)
    com_offset: tuple[float, float, float] = (-0.004, -0.035, 0.0)
    # Foot workspace boxes in F_B (centre of each leg's box; half-widths) [m], checked
    # reachable by the leg IK (corners included):
    box_center_right: tuple[float, float, float] = (0.0, -0.315, 0.115)
    box_center_left: tuple[float, float, float] = (0.0, -0.315, -0.115)
    box_half: tuple[float, float, float] = (0.12, 0.045, 0.135)
    swing_height: float = 0.04            # *ours*: apex clearance of the swing [m]
    bezier_points: int = 6                # control points of the swing Bezier (degree 5)
    track_plan_lateral: bool = False      # *ours* option: force QP tracks the plan's u_B,z
    touchdown: bool = True                # *ours*: the swing foot ends on the ground z = 0
    stance_box: bool = False               # *ours*: stance foot kept in its box in the force QP
    contact_fix_velocity: bool = True    # *ours* option: contact QP starts at the measured u_B
    height_gain: float = 2.0              # *ours*: body-height feedback on u_ref,y [1/s]
    speed_gain: float = 0.0               # *ours*: per-step integral gain on the u_B,x error
    speed_start: int = 2                  # *ours*: first step whose speed error is integrated
    drift_anchor: str = "startup"          # *ours*: lateral path from the origin or "startup"
    drift_gain: float = 2.0               # *ours*: lateral-drift feedback on u_ref,z [1/s]
    path_gain: float = 4.0                # *ours*: forward path feedback on u_ref,x [1/s]
    path_predict: bool = False            # *ours*: that error predicted at the end of the
    #                                       current phase (LIPM roll-out of the measured state)
    lipm_orbit: bool = True               # *ours*: cost (36) tracks the periodic LIPM orbit
    orbit_sagittal: bool = True           # *ours*: the orbit in x too (else dr_x -> 0)
    step_width: float = 0.12              # *ours*: lateral foot distance of that orbit [m]

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise InputError on non-physical values (never assert on user input)."""
        pos = {"dt": self.dt, "mu": self.mu}
        for k, v in pos.items():
            if not (np.isfinite(v) and v > 0):
                raise InputError(f"{k} must be finite and > 0, got {v}")
        if not (1 <= self.Nn_min <= self.Nn):
            raise InputError(f"need 1 <= Nn_min <= Nn, got Nn_min={self.Nn_min}, Nn={self.Nn}")
        if self.Nn_max is not None and self.Nn_max < 1:
            raise InputError(f"Nn_max must be >= 1, got {self.Nn_max}")
        if not (np.isfinite(self.step_width) and self.step_width >= 0):
            raise InputError(f"step_width must be finite and >= 0, got {self.step_width}")
        if self.Nn_future is not None and self.Nn_future < 1:
            raise InputError(f"Nn_future must be >= 1, got {self.Nn_future}")
        if self.drift_anchor not in ("origin", "startup"):
            raise InputError(f"drift_anchor must be 'origin' or 'startup', "
                             f"got {self.drift_anchor!r}")
        if self.Np < 2:
            raise InputError(f"Np must be >= 2 (the next contact is needed), got {self.Np}")
        if self.first_contact_leg not in (2, 3):
            raise InputError("first_contact_leg must be 2 (right) or 3 (left)")
        if self.bezier_points < 3:
            raise InputError("bezier_points must be >= 3")
        vals = [*self.u_ref, *self.r2_0, *self.r3_0]
        if not np.all(np.isfinite(vals)):
            raise InputError("u_ref and initial foot positions must be finite")

    # -- derived quantities ------------------------------------------------------------
    @property
    def nn_future(self) -> int:
        """Horizon of the later phases (the paper: the nominal Nn)."""
        return self.Nn if self.Nn_future is None else int(self.Nn_future)

    @property
    def nn_search_max(self) -> int:
        """Longest current-phase horizon of the Nn search: ``Nn_max`` clipped to [Nn_min, Nn]
        (the paper: the nominal Nn)."""
        if self.Nn_max is None:
            return self.Nn
        return max(self.Nn_min, min(self.Nn, int(self.Nn_max)))

    @property
    def com(self) -> np.ndarray:
        return np.asarray(self.com_offset, float)

    @property
    def com_height(self) -> float:
        """Height of the CoM above the ground plane of the initial feet [m]."""
        return float(self.com[1] - 0.5 * (self.r2_0[1] + self.r3_0[1]))

    @property
    def omega0(self) -> float:
        """LIPM natural frequency sqrt(g / h) [1/s], eq. (30)."""
        return float(np.sqrt(GRAVITY / self.com_height))

    def foot_box(self, leg: int) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) corners of leg ``leg``'s foot box in F_B [m] (S_i of (35), (40))."""
        c = np.asarray(self.box_center_right if leg == 2 else self.box_center_left, float)
        h = np.asarray(self.box_half, float)
        return c - h, c + h

    def contact_bounds(self, leg: int) -> tuple[np.ndarray, np.ndarray]:
        """x-z bounds of Delta r = r_c - r_CoM for a leg in contact, eq. (35) [m]."""
        lo, hi = self.foot_box(leg)
        sel = [0, 2]
        return lo[sel] - self.com[sel], hi[sel] - self.com[sel]

    def reachable_velocity(self) -> dict[str, tuple[float, float]]:
        """Range of u_B,ref per axis [m/s] accepted by the CLI: ``v_max``, the references
        verified to walk 10 steps with the default gait (docs/walking.md), capped by the
        kinematic bound of one foot-box width per future phase; no sustained vertical velocity.
        """
        T = self.nn_future * self.dt
        w = 2.0 * np.asarray(self.box_half)
        vx = min(self.v_max[0], w[0] / T)
        vz = min(self.v_max[2], w[2] / T)
        return {"x": (-vx, vx), "y": (0.0, 0.0), "z": (-vz, vz)}

    @classmethod
    def paper(cls, **kw) -> WalkConfig:
        """The paper's literal setup: later phases at the nominal Nn, free initial LIPM velocity,
        no feedback terms (drift, height)."""
        base: dict[str, Any] = dict(Nn_future=None, contact_fix_velocity=False, drift_gain=0.0,
                                    height_gain=0.0, speed_gain=0.0, touchdown=False,
                                    lipm_orbit=False, path_gain=0.0, Nn_max=None,
                                    drift_anchor="origin")
        base.update(kw)
        return cls(**base)

    def to_json(self) -> str:
        return json.dumps(asdict(self))

    @classmethod
    def from_json(cls, s: str) -> WalkConfig:
        d = json.loads(s)
        for k, v in list(d.items()):
            if isinstance(v, list):
                d[k] = tuple(v)
        return cls(**d)

def check_vref(cfg: WalkConfig, vref: np.ndarray) -> None:
    """Refuse a reference velocity outside :meth:`WalkConfig.reachable_velocity` (InputError)."""
    rng = cfg.reachable_velocity()
    for i, ax in enumerate("xyz"):
        lo, hi = rng[ax]
        if not (lo - 1e-12 <= vref[i] <= hi + 1e-12):
            ranges = ", ".join(f"v{a} in [{rng[a][0]:.3g}, {rng[a][1]:.3g}]" for a in "xyz")
            raise InputError(
                f"--vref component v{ax}={vref[i]:.4g} m/s is outside what the legs can reach "
                f"(reachable: {ranges} m/s)"
            )
