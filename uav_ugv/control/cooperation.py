"""A rover that cooperates in the final approach (opt-in: ``--cooperative-rover``).

Over the link that carries its own state to the quad, the rover receives the quad's state
(the same delay and loss, the quad's noisy fix).  Its controller has two tasks on its rates
S' = [vx', wz'] (eq. (61)):

* the mission: the speed and turn profile of ``RoverManoeuvre`` (M = I_2,
  eps = [vx'_ref, wz'_ref]);
* the cooperation: hold the heading it had when the final approach began (M = [0, 1],
  eps = k_w (k_psi wrap(psi_hold - psi) - wz)).

They are ranked by the recursive null-space projection of eq. (75)-(76)
(``uav_ugv.control.priority.prioritized_velocity``): away from the quad the mission ranks first (it
fills S' and the cooperation has no null space left); in the final approach (the quad within
``radius`` [m] horizontally and ``height`` [m] above the pad, left at ``hysteresis`` times
both) the cooperation ranks first, and the mission keeps the speed row in its null space,
its acceleration bounded to ``accel_max`` [m/s^2].
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from uav_ugv.control.priority import prioritized_velocity
from uav_ugv.control.references import wrap
from uav_ugv.world.faults import FaultConfig, state_noise
from uav_ugv.world.manoeuvre import RoverManoeuvre, rover_forces

MISSION = np.eye(2)
HEADING = np.array([[0.0, 1.0]])


@dataclass(frozen=True)
class CooperationConfig:
    """Final-approach region radius, height [m], hysteresis [-]; accel_max [m/s^2]; heading
    gains k_psi [1/s], k_w [1/s]."""

    radius: float = 2.0
    height: float = 1.5
    hysteresis: float = 1.5
    accel_max: float = 0.2
    k_psi: float = 1.0
    k_w: float = 5.0


def prioritized_rates(mission: np.ndarray, heading: float, cooperate: bool,
                      accel_max: float) -> np.ndarray:
    """S' = [vx', wz'] from the mission's rates and the heading task's wz' ranked by eq. (75):
    the mission first, or the heading first with the acceleration bounded."""
    eps_m, eps_h = np.asarray(mission, float), np.array([heading])
    if not cooperate:
        return prioritized_velocity([MISSION, HEADING], [eps_m, eps_h])
    s = prioritized_velocity([HEADING, MISSION], [eps_h, eps_m])
    s[0] = float(np.clip(s[0], -accel_max, accel_max))
    return s


class _QuadLink:
    """Quad -> rover messages: the quad's position fix, delayed and lost like the rover's."""

    def __init__(self, faults: FaultConfig, rng: np.random.Generator) -> None:
        self.faults, self.rng = faults, rng
        self._queue: deque[tuple[float, np.ndarray]] = deque()
        self.last: np.ndarray | None = None

    def exchange(self, t: float, x_q: np.ndarray) -> np.ndarray | None:
        """Send the quad state at ``t`` [s]; the newest position received (None: none yet)."""
        x = state_noise(x_q, self.rng, self.faults.noise_sigma, "quad")
        if self.faults.loss_prob == 0 or self.rng.random() >= self.faults.loss_prob:
            self._queue.append((t + self.faults.delay_s, x[:3]))
        while self._queue and self._queue[0][0] <= t + 1e-9:
            self.last = self._queue.popleft()[1]
        return self.last


class CooperativeRover:
    """The rover's controller with the cooperation task (module docstring)."""

    def __init__(self, manoeuvre: RoverManoeuvre, faults: FaultConfig,
                 cfg: CooperationConfig | None = None) -> None:
        self.man, self.cfg = manoeuvre, cfg or CooperationConfig()
        self.link = _QuadLink(faults, np.random.default_rng([faults.seed, 77]))
        self.cooperating = False
        self.psi_hold = 0.0
        self.time_cooperating = 0.0

    def _in_region(self, p_q: np.ndarray, pad: np.ndarray, scale: float) -> bool:
        c = self.cfg
        return (math.hypot(p_q[0] - pad[0], p_q[1] - pad[1]) <= scale * c.radius
                and pad[2] - p_q[2] <= scale * c.height)

    def traction(self, t: float, dt: float, x_r: np.ndarray, x_q: np.ndarray, pad: np.ndarray,
                 m_r: float, j_r: float, track_width: float, yaw_sign: float = -1.0
                 ) -> np.ndarray:
        """Traction forces (f_right, f_left) [N] at ``t`` [s]; ``x_q`` the true quad state (sent
        over the link), ``pad`` [m] the pad centre (NED)."""
        p_q = self.link.exchange(t, x_q)
        if p_q is not None:
            inside = self._in_region(p_q, pad, self.cfg.hysteresis if self.cooperating else 1.0)
            if inside and not self.cooperating:
                self.psi_hold = float(x_r[2])
            self.cooperating = inside
        self.time_cooperating += dt if self.cooperating else 0.0
        c = self.cfg
        heading = c.k_w * (c.k_psi * float(wrap(self.psi_hold - x_r[2])) - x_r[4])
        acc, wdot = prioritized_rates(np.array(self.man.rates(t, x_r)), heading,
                                      self.cooperating, c.accel_max)
        return rover_forces(acc, wdot, m_r, j_r, track_width, yaw_sign)
