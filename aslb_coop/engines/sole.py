"""Flat rectangular soles for the engines: a surface contact of a robot profile.

A profile's ``surface`` contact (:class:`~aslb_coop.wbc.terms.ContactSpec`) names the sole
frame (z the sole normal, at the sole centre) and its half length (frame x) and half width
(frame y) [m]. Both engines see the same rectangle:

* MuJoCo: a box whose bottom face is the sole (:class:`~aslb_coop.engines.mjcf.SoleFoot`);
  box-plane collision gives up to four contact points, the corners of the face;
* the Pinocchio simulator: the four corners as Coulomb point contacts
  (:mod:`aslb_coop.simulate.contact`) named ``NAME/0`` .. ``NAME/3``; the resultant of their
  forces is the sole's wrench, and its centre of pressure lies in the rectangle by
  construction (the corners' normal forces are >= 0).

:func:`level_soles` moves a posture least so that every sole is flat and at the same height
(the SRDF's half-sitting has Talos' soles rolled by 2 mrad and 0.3 mm apart in height).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

#: Corner signs (x, y) in the order of the corner names NAME/0 .. NAME/3.
CORNER_SIGNS = ((1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0))


@dataclass(frozen=True)
class Sole:
    """The sole of contact ``name`` at ``frame``: parent ``joint``, the sole frame's
    ``placement`` in that joint's frame, half length / half width [m]."""

    name: str
    frame: str
    joint: int
    placement: pin.SE3
    half_length: float
    half_width: float

    def corners_local(self) -> np.ndarray:
        """(4, 3) corners [m] in the sole frame."""
        return np.array([[sx * self.half_length, sy * self.half_width, 0.0]
                         for sx, sy in CORNER_SIGNS])

    def corners_joint(self) -> list[np.ndarray]:
        """The four corners [m] in the parent joint's frame."""
        return [self.placement.act(c) for c in self.corners_local()]

    def corner_names(self) -> list[str]:
        return [corner_name(self.name, k) for k in range(4)]


def corner_name(contact: str, k: int) -> str:
    """The simulator's name of corner ``k`` of sole ``contact``."""
    return f"{contact}/{k}"


def make_sole(model: pin.Model, name: str, frame: str, half_length: float,
              half_width: float) -> Sole:
    """The :class:`Sole` of a surface contact (frame checked by the profile)."""
    fr = model.frames[model.getFrameId(frame)]
    return Sole(name, frame, int(fr.parentJoint), pin.SE3(fr.placement), float(half_length),
                float(half_width))


def sole_corners_world(model: pin.Model, data: pin.Data, sole: Sole) -> np.ndarray:
    """(4, 3) world corners [m] after ``framesForwardKinematics`` (or forwardKinematics)."""
    M = data.oMi[sole.joint] * sole.placement
    return np.array([M.act(c) for c in sole.corners_local()])


def level_soles(model: pin.Model, q: np.ndarray, soles: list[Sole], iters: int = 20,
                tol: float = 1e-10) -> np.ndarray:
    """q moved least (minimum-norm Gauss-Newton steps over every dof) so that every sole is
    flat (normal = world z) and at the height of their mean centre: rows z, roll, pitch of
    each sole frame (LOCAL_WORLD_ALIGNED), to ``tol`` [m, rad]."""
    q = np.array(q, dtype=float)
    if not soles:
        return q
    data = model.createData()
    fids = []
    m = pin.Model(model)
    for so in soles:
        fids.append(m.addFrame(pin.Frame(f"_level_{so.name}", so.joint, so.placement,
                                         pin.FrameType.OP_FRAME)))
    data = m.createData()
    for _ in range(iters):
        pin.computeJointJacobians(m, data, q)
        pin.updateFramePlacements(m, data)
        z = np.mean([data.oMf[f].translation[2] for f in fids])
        err, rows = [], []
        for f in fids:
            R = data.oMf[f].rotation
            n = R[:, 2]
            err += [data.oMf[f].translation[2] - z, -n[1], n[0]]  # small-angle roll, pitch
            J = pin.getFrameJacobian(m, data, f, pin.LOCAL_WORLD_ALIGNED)
            rows += [J[2], J[3], J[4]]
        e = np.asarray(err)
        if np.abs(e).max() < tol:
            break
        dq = np.linalg.lstsq(np.asarray(rows), -e, rcond=1e-10)[0]
        q = pin.integrate(m, q, dq)
    return q


__all__ = ["CORNER_SIGNS", "Sole", "corner_name", "level_soles", "make_sole",
           "sole_corners_world"]
