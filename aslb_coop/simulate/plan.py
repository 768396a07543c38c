"""Read a walking plan (``walk.npz``, format "aslb-walk/1", or an equivalent object) for replay.

Keys used: ``t`` (K,) [s], ``q_tree`` (K, nq), ``q_active`` (K, 6) [rad], ``torques`` (K, 6)
[N m], ``body_velocity`` (K, 3) [m/s, F_B], ``contact_leg`` (K,) (2 right, 3 left); optional
``mu``, ``config_json`` (JSON with ``mu``), ``contact_force`` (K, 3) [N, F_B]; ``sim_*`` ignored.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aslb_coop.errors import InputError

REQUIRED = ("t", "q_tree", "q_active", "torques", "body_velocity", "contact_leg")


@dataclass
class WalkPlan:
    """The arrays of a plan that the simulator needs (see the module docstring)."""

    t: np.ndarray
    q_tree: np.ndarray
    q_active: np.ndarray
    torques: np.ndarray
    body_velocity: np.ndarray
    contact_leg: np.ndarray
    mu: float | None = None
    contact_force: np.ndarray | None = None

    @property
    def K(self) -> int:
        return int(self.t.shape[0])

    def phase_starts(self) -> np.ndarray:
        """Sample indices where a contact phase (a step) begins, first one included."""
        cl = self.contact_leg
        return np.concatenate([[0], np.flatnonzero(cl[1:] != cl[:-1]) + 1])

    def averaging_window(self) -> slice:
        """Samples of the steps after the first two (the plan's mean_body_velocity window);
        the whole plan if it has fewer than three steps."""
        starts = self.phase_starts()
        return slice(int(starts[2]), self.K) if starts.size >= 3 else slice(0, self.K)


def _get(src, key):
    if isinstance(src, Mapping) or hasattr(src, "files"):
        return src[key] if key in src else None
    return getattr(src, key, None)


def load_plan(src) -> WalkPlan:
    """A WalkPlan from a path to walk.npz, a mapping of arrays, or an object with those
    attributes (e.g. a WalkResult; an object with ``npz_arrays()`` is asked for them)."""
    if isinstance(src, WalkPlan):
        return src
    if isinstance(src, str | Path):
        path = Path(src)
        if path.is_dir():
            path = path / "walk.npz"
        if not path.is_file():
            raise InputError(f"walk plan '{path}' not found")
        try:
            with np.load(path, allow_pickle=False) as z:
                return load_plan({k: z[k] for k in z.files})
        except (OSError, ValueError) as err:
            raise InputError(f"cannot read walk plan '{path}': {err}") from None
    for method in ("npz_arrays", "to_npz_dict", "arrays"):
        if hasattr(src, method) and callable(getattr(src, method)):
            return load_plan(getattr(src, method)())
    missing = [k for k in REQUIRED if _get(src, k) is None]
    if missing:
        raise InputError(f"walk plan lacks {', '.join(missing)}")
    arr = {k: np.asarray(_get(src, k), dtype=float) for k in REQUIRED}
    K = arr["t"].shape[0]
    if arr["t"].ndim != 1 or K < 2:
        raise InputError(f"walk plan has {K} sample(s): nothing to simulate (need >= 2)")
    shapes = {"q_active": (K, 6), "torques": (K, 6), "body_velocity": (K, 3)}
    for k, shp in shapes.items():
        if arr[k].shape != shp:
            raise InputError(f"walk plan '{k}' has shape {arr[k].shape}, expected {shp}")
    if arr["q_tree"].ndim != 2 or arr["q_tree"].shape[0] != K:
        raise InputError(f"walk plan 'q_tree' has shape {arr['q_tree'].shape}, expected (K, nq)")
    for k, a in arr.items():
        if not np.all(np.isfinite(a)):
            raise InputError(f"walk plan '{k}' contains NaN or inf")
    mu = _get(src, "mu")
    for key in ("config_json", "config"):
        if mu is None and _get(src, key) is not None:
            try:
                mu = json.loads(str(np.asarray(_get(src, key)))).get("mu")
            except (ValueError, AttributeError):
                mu = None
    fc = _get(src, "contact_force")
    fc = None if fc is None else np.asarray(fc, dtype=float)
    if fc is not None and (fc.shape != (K, 3) or not np.all(np.isfinite(fc))):
        raise InputError(f"walk plan 'contact_force' must be finite (K, 3), got {fc.shape}")
    return WalkPlan(arr["t"], arr["q_tree"], arr["q_active"], arr["torques"],
                    arr["body_velocity"], arr["contact_leg"].astype(int),
                    None if mu is None else float(np.asarray(mu)), fc)
