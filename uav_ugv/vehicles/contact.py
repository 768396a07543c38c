"""Landing gear - platform contact: unilateral spring-damper normal, stick-slip Coulomb friction.

Frames: world NED (z down); the platform frame has its origin at the pad centre on the top
surface, z pointing down INTO the plate.  A foot at depth s_z > 0 below the surface and inside
the plate's footprint (|s_x| <= half length, |s_y| <= half width) presses with
    F_n = max(0, k_n s_z + c_n s_z')            (unilateral: never pulls)
along -n (n = the platform's z axis).  Tangentially each foot carries an elastic "bristle" delta
(its displacement since it stuck): F_t = -k_t delta - c_t v_t, limited to mu F_n; when the limit
is reached the foot slips and delta is projected back onto |k_t delta| = mu F_n (elasto-plastic
stick-slip Coulomb model).  ``quad_contact_dynamics`` is eq. (60) plus the contact wrench; the
bristles are integrated with it (``delta' = v_t`` while in contact).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uav_ugv.vehicles.models import cross, quad_dynamics, rot_zyx
from uav_ugv.vehicles.params import ContactParams, QuadParams


@dataclass(frozen=True)
class PlatformState:
    """Pad centre p [m], rotation platform -> world, velocity v [m/s], angular velocity w
    [rad/s] (world), all NED."""

    p: np.ndarray
    rot: np.ndarray
    v: np.ndarray
    w: np.ndarray

    def shifted(self, tau: float) -> PlatformState:
        """The platform moved rigidly by ``tau`` [s] at constant velocity (translation only)."""
        return PlatformState(self.p + tau * self.v, self.rot, self.v, self.w)

    @property
    def normal(self) -> np.ndarray:
        """Unit normal into the plate (world, points down for a level platform)."""
        return self.rot[:, 2]


@dataclass
class FootContact:
    """Per-foot depth s_z [m] (> 0 below the surface), normal force [N], relative velocity
    [m/s] (world), in-footprint flags, force [N] (world) and the quad's contact wrench."""

    depth: np.ndarray
    f_n: np.ndarray
    v_rel: np.ndarray
    inside: np.ndarray
    force: np.ndarray
    f_world: np.ndarray
    tau_body: np.ndarray
    v_t: np.ndarray
    in_contact: np.ndarray


def feet_kinematics(x: np.ndarray, cp: ContactParams,
                    c: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """World positions and velocities (4, 3) of the feet of the quad state ``x`` (``c`` its
    body -> world rotation, computed when not given)."""
    c = rot_zyx(x[6:9]) if c is None else c
    r_w = cp.feet @ c.T
    v_w = x[3:6] + cross(x[9:12], cp.feet) @ c.T
    return x[:3] + r_w, v_w


def foot_contacts(x: np.ndarray, plat: PlatformState, cp: ContactParams,
                  delta: np.ndarray) -> FootContact:
    """Contact forces of the four feet for the bristles ``delta`` (4, 3) [m]."""
    c = rot_zyx(x[6:9])
    p_f, v_f = feet_kinematics(x, cp, c)
    rel = p_f - plat.p
    s = rel @ plat.rot  # platform coordinates
    v_plat = plat.v + cross(plat.w, rel)
    v_rel = v_f - v_plat
    n = plat.normal
    vn = v_rel @ n
    hx, hy = cp.half_size
    inside = (np.abs(s[:, 0]) <= hx) & (np.abs(s[:, 1]) <= hy)
    # feet deeper than 5 cm are under the plate, not on it
    touching = inside & (s[:, 2] > 0.0) & (s[:, 2] < 0.05)
    f_n = np.where(touching, np.maximum(0.0, cp.k_n * s[:, 2] + cp.c_n * vn), 0.0)
    v_t = v_rel - vn[:, None] * n
    f_t = -cp.k_t * delta - cp.c_t * v_t
    lim = cp.mu * f_n
    nt = np.sqrt(np.sum(f_t * f_t, axis=1))
    scale = np.where(nt > lim, lim / np.maximum(nt, 1e-12), 1.0)
    f_t = f_t * scale[:, None] * touching[:, None]
    force = f_t - f_n[:, None] * n
    tau_b = np.sum(cross(cp.feet, force @ c), axis=0)
    return FootContact(s[:, 2], f_n, v_rel, inside, force, force.sum(axis=0), tau_b,
                       v_t * touching[:, None], touching)


def quad_contact_dynamics(z: np.ndarray, u: np.ndarray, qp: QuadParams, f_ext: np.ndarray,
                          plat: PlatformState, cp: ContactParams) -> np.ndarray:
    """(x_q', delta') for z = (x_q (12), delta (12)): eq. (60) with the contact wrench added."""
    x, delta = z[:12], z[12:].reshape(4, 3)
    fc = foot_contacts(x, plat, cp, delta)
    xd = quad_dynamics(x, u, qp, f_ext + fc.f_world)
    xd[9:12] += np.linalg.solve(qp.inertia, fc.tau_body)
    return np.concatenate([xd, fc.v_t.ravel()])


def project_bristles(x: np.ndarray, plat: PlatformState, cp: ContactParams,
                     delta: np.ndarray) -> np.ndarray:
    """Bristles after a step: zero off contact, tangent to the plate, |k_t delta| <= mu F_n."""
    fc = foot_contacts(x, plat, cp, delta)
    n = plat.normal
    d = delta - (delta @ n)[:, None] * n
    lim = cp.mu * fc.f_n / cp.k_t
    nd = np.sqrt(np.sum(d * d, axis=1))
    d = d * np.where(nd > lim, lim / np.maximum(nd, 1e-15), 1.0)[:, None]
    return d * fc.in_contact[:, None]


def step_contact(x: np.ndarray, delta: np.ndarray, u: np.ndarray, qp: QuadParams,
                 f_ext: np.ndarray, plat: PlatformState, cp: ContactParams,
                 h: float) -> tuple[np.ndarray, np.ndarray]:
    """One RK4 step of ``h`` [s] of the quad with contact (platform moving at constant
    velocity over the step); returns the new state and bristles."""
    def f(zz, tau):
        return quad_contact_dynamics(zz, u, qp, f_ext, plat.shifted(tau), cp)

    z = np.concatenate([x, delta.ravel()])
    k1 = f(z, 0.0)
    k2 = f(z + 0.5 * h * k1, 0.5 * h)
    k3 = f(z + 0.5 * h * k2, 0.5 * h)
    k4 = f(z + h * k3, h)
    z = z + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    x_new = z[:12]
    return x_new, project_bristles(x_new, plat.shifted(h), cp, z[12:].reshape(4, 3))
