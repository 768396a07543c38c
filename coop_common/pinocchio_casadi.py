"""CasADi-typed Pinocchio: a model's dynamics and frame kinematics as ``casadi.Function``s.

Any ``pin.Model`` (from any URDF, or an agent of a split) is handed to the compiled extension
as its text archive; Pinocchio's algorithms run there on ``casadi::SX`` and come back as
serialised CasADi functions (common subexpressions eliminated). Conventions are Pinocchio's:
``q`` its configuration (free flyer ``[p, quat xyzw]``), ``v`` LOCAL joint velocities, ABA in
the LOCAL convention, generalized forces [N, N m].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca

from coop_common.errors import InputError
from coop_common.native import extension

REFERENCE = {"world": 0, "local": 1, "local_world_aligned": 2}  #: pinocchio.ReferenceFrame


@dataclass(frozen=True)
class ModelFunctions:
    """One model's CasADi functions (SX, each with named inputs ``q``, ``v``, ...).

    ``aba(q, v, tau) -> ddq``, ``crba(q) -> M`` (symmetric), ``rnea(q, v, a) -> tau``,
    ``nle(q, v) -> C v + G``, ``gravity(q) -> G``, ``coriolis(q, v) -> C``.
    """

    nq: int
    nv: int
    aba: ca.Function
    crba: ca.Function
    rnea: ca.Function
    nle: ca.Function
    gravity: ca.Function
    coriolis: ca.Function

    def cv(self) -> ca.Function:
        """``Cv(q, v) -> nle - G``: the Coriolis and centrifugal term alone."""
        q, v = ca.SX.sym("q", self.nq), ca.SX.sym("v", self.nv)
        return ca.Function("Cv", [q, v], [self.nle(q, v) - self.gravity(q)], ["q", "v"], ["Cv"],
                           {"cse": True})


def _archive(model: Any) -> str:
    if model.nv == 0:
        raise InputError(f"model '{model.name}' has no degree of freedom")
    return str(model.saveToString())


def model_functions(model: Any) -> ModelFunctions:
    """All dynamics functions of the Pinocchio model ``model`` (nv >= 1)."""
    ext, text = extension(), _archive(model)
    f = {name: ca.Function.deserialize(getattr(ext, f"sx_{name}")(text))
         for name in ("aba", "crba", "rnea", "nle", "gravity", "coriolis")}
    return ModelFunctions(nq=model.nq, nv=model.nv, **f)


def aba_function(model: Any) -> ca.Function:
    """``aba(q, v, tau) -> ddq`` alone (cheaper to build than :func:`model_functions`)."""
    return ca.Function.deserialize(extension().sx_aba(_archive(model)))


def frame_functions(model: Any, frames: list[str | int],
                    reference: str = "local_world_aligned") -> dict[str, ca.Function]:
    """Per frame (name or id): ``q -> (p [3] [m], R [3x3], J [6 x nv])``, ``p, R`` its world
    placement and ``J`` its Jacobian ``[v; w]`` in ``reference`` (see :data:`REFERENCE`)."""
    if reference not in REFERENCE:
        raise InputError(f"reference must be one of {sorted(REFERENCE)}, got '{reference}'")
    ids = []
    for f in frames:
        fid = model.getFrameId(f) if isinstance(f, str) else int(f)
        if not 0 <= fid < model.nframes:
            raise InputError(f"no frame '{f}' in model '{model.name}'")
        ids.append(fid)
    out = extension().sx_frames(_archive(model), ids, REFERENCE[reference])
    return {model.frames[i].name: ca.Function.deserialize(s) for i, s in zip(ids, out,
                                                                              strict=True)}
