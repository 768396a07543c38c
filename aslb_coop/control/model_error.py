"""The controller's model is wrong: link masses and centres of mass perturbed, seeded.

Every body (joint) of a copy of the controller's ``pin.Model`` gets a mass factor
``1 + U(-mass, mass)`` (its rotational inertia about the CoM scaled alike: same shape,
other density) and a CoM offset ``U(-com, com)`` [m] per axis. The draw depends on the seed
and the joint's name only, so a body shared by several models (a split's agents, the lumped
tree) is perturbed alike wherever its name recurs. The engine keeps the true model.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from aslb_coop.errors import InputError


@dataclass(frozen=True)
class ModelError:
    """mass [fraction]; com [m]; seed."""

    mass: float = 0.1
    com: float = 0.01
    seed: int = 0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.mass) and 0 <= self.mass < 1 and np.isfinite(self.com)
                and self.com >= 0):
            raise InputError(f"model error needs a mass error in [0, 1) and a CoM error >= 0 "
                             f"[m], got {self.mass}, {self.com}")


def body_error(name: str, err: ModelError) -> tuple[float, np.ndarray]:
    """(mass factor [-], CoM offset [m]) of the body of joint ``name``."""
    rng = np.random.default_rng([err.seed, zlib.crc32(name.encode())])
    return 1.0 + rng.uniform(-err.mass, err.mass), rng.uniform(-err.com, err.com, 3)


def perturb_inertias(model: pin.Model, err: ModelError) -> pin.Model:
    """A copy of ``model`` with every body's mass and CoM perturbed (massless ones kept)."""
    out = pin.Model(model)
    for j in range(1, out.njoints):
        I = out.inertias[j]
        if I.mass <= 0:
            continue
        f, dc = body_error(out.names[j], err)
        Ic = I.inertia.copy()  # about the CoM
        out.inertias[j] = pin.Inertia(I.mass * f, I.lever + dc, Ic * f)
    return out


__all__ = ["ModelError", "body_error", "perturb_inertias"]
