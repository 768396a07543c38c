"""WalkResult and the ``walk.npz`` format ("aslb-walk/1").

Per-sample arrays have K rows (one per executed sample, dt apart); per-step arrays S rows.
Frames: ``body_velocity``, feet, forces in F_B (x forward, y up, z right); ``body_position`` and
``footholds`` in the paper's inertial frame F_I (F_B at t = 0: x forward, y up, z right);
``base_pose`` [x, y, z, qx, qy, qz, qw] of the URDF base in Pinocchio's z-up world.
``wrenches[k, j]``: wrench the body applies on leg j (0 right, 1 left) at F_B [N; N m].
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from aslb_coop.errors import InputError
from coop_common.io import atomic_output_file

FORMAT = "aslb-walk/1"


@dataclass
class StepRecord:
    """One step: contact leg (2 right, 3 left), Nn, per-QP status and time [ms]."""

    contact_leg: int
    Nn: int
    qp_status: dict[str, str]
    solve_ms: dict[str, float]
    dynamics_residual: float
    friction_violation: float
    force_correction_mean: list[float]   # mean (F_opt - F_nom) over the step, F_B [N]
    stance_slip: float                   # max stance-foot displacement in F_I [m]

    def to_dict(self) -> dict:
        return {k.name: getattr(self, k.name) for k in fields(self)}


@dataclass
class WalkResult:
    """Executed walk (possibly stopped early: ``status`` != "complete")."""

    dt: float
    t: np.ndarray
    body_velocity: np.ndarray
    body_omega: np.ndarray
    body_position: np.ndarray
    base_pose: np.ndarray
    q_tree: np.ndarray
    q_active: np.ndarray
    v_active: np.ndarray
    foot_right: np.ndarray
    foot_left: np.ndarray
    contact_leg: np.ndarray
    contact_force: np.ndarray
    contact_force_nominal: np.ndarray
    torques: np.ndarray
    wrenches: np.ndarray
    step_index: np.ndarray
    step_Nn: np.ndarray
    footholds: np.ndarray
    plan_contact: np.ndarray          # (S, Nn_max, 3): planned stance foot in F_B (NaN pad)
    plan_swing: np.ndarray            # (S, Nn_max + 1, 3): planned swing foot in F_B (NaN pad)
    config_json: str
    status: str = "complete"
    message: str = ""
    steps: list[StepRecord] = field(default_factory=list)

    # -- summaries ------------------------------------------------------------------------
    def mean_body_velocity(self, skip_steps: int = 2) -> np.ndarray:
        """Mean u_B over the samples of steps after the first ``skip_steps`` [m/s]."""
        sel = self.step_index >= skip_steps
        if not np.any(sel):
            sel = np.ones_like(self.step_index, dtype=bool)
        if not np.any(sel):
            return np.full(3, np.nan)
        return self.body_velocity[sel].mean(axis=0)

    def lateral_drift(self) -> float:
        """Largest |z| of r_B in F_I minus the commanded lateral travel [m]."""
        if len(self.t) == 0:
            return float("nan")
        cfg = json.loads(self.config_json)
        z_ref = cfg["u_ref"][2] * self.t
        return float(np.abs(self.body_position[:, 2] - z_ref).max())

    def summary(self) -> dict:
        """The ``--json`` object."""
        return {
            "status": self.status,
            "message": self.message,
            "steps": [{"contact_leg": s.contact_leg, "Nn": s.Nn, "qp_status": s.qp_status,
                       "solve_ms": s.solve_ms} for s in self.steps],
            "mean_body_velocity": [float(v) for v in self.mean_body_velocity()],
            "max_dynamics_residual": max((s.dynamics_residual for s in self.steps), default=None),
            "max_friction_violation": max((s.friction_violation for s in self.steps),
                                          default=None),
            "lateral_drift_m": self.lateral_drift(),
            "max_stance_slip_m": max((s.stance_slip for s in self.steps), default=None),
            "step1_force_correction": (self.steps[0].force_correction_mean if self.steps
                                       else None),
            "duration_s": float(len(self.t) * self.dt),
            "min_foot_distance_m": (float(np.linalg.norm(self.foot_right - self.foot_left,
                                                         axis=1).min()) if len(self.t) else None),
            "feet_crossing_samples": int(np.sum(self.foot_right[:, 2] < self.foot_left[:, 2])),
        }


_ARRAYS = ["t", "body_velocity", "body_omega", "body_position", "base_pose", "q_tree",
           "q_active", "v_active", "foot_right", "foot_left", "contact_leg", "contact_force",
           "contact_force_nominal", "torques", "wrenches", "step_index", "step_Nn",
           "footholds", "plan_contact", "plan_swing"]


def write_npz(res: WalkResult, path: str | Path) -> Path:
    """Write ``res`` atomically as ``aslb-walk/1``."""
    path = Path(path)
    data: dict[str, Any] = {k: np.asarray(getattr(res, k)) for k in _ARRAYS}
    data.update(format=np.array(FORMAT), dt=np.array(res.dt), config_json=np.array(res.config_json),
                status=np.array(res.status), message=np.array(res.message),
                steps_json=np.array(json.dumps([s.to_dict() for s in res.steps])))
    with atomic_output_file(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **data)
    return path


def read_npz(path: str | Path) -> WalkResult:
    """Read a ``walk.npz``; InputError if missing or not ``aslb-walk/1``."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"walk file '{path}' does not exist")
    try:
        z = np.load(path, allow_pickle=False)
        fmt = str(z["format"])
    except (OSError, ValueError, KeyError) as err:
        raise InputError(f"'{path}' is not a walk.npz file: {err}") from None
    if fmt != FORMAT:
        raise InputError(f"'{path}' has format '{fmt}', expected '{FORMAT}'")
    steps = [StepRecord(**d) for d in json.loads(str(z["steps_json"]))]
    kw = {k: z[k] for k in _ARRAYS}
    return WalkResult(dt=float(z["dt"]), config_json=str(z["config_json"]),
                      status=str(z["status"]), message=str(z["message"]), steps=steps, **kw)
