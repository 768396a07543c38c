"""Fault injection for the docking simulation: delays, packet loss, noise (wind: ``wind``,
rover manoeuvres: ``manoeuvre``).

Section 10 of the paper leaves open "the impact of communication delays and environmental
disturbances"; this module provides the (pure, seeded) fault models that ``sim.simulate`` applies.

Conventions
-----------
* Quadcopter state (12): [p (3) [m], v (3) [m/s], Euler z-y-x (3) [rad], body rates (3) [rad/s]],
  inertial frame z down (as in eq. (60)).
* Rover state (5): [px, py [m], psi [rad], vx [m/s], wz [rad/s]] (eq. (61)); psi about the same
  vertical axis as the sim uses; the unicycle prediction only needs d(psi)/dt = wz.
* Every random draw comes from a ``numpy.random.Generator``; ``fault_rngs(seed)`` gives one
  independent stream per fault so that e.g. turning on wind does not change the loss pattern.

Usage in a sim loop (``dt`` the control period [s])::

    from uav_ugv.world.faults import FaultConfig, NeighbourChannel, fault_rngs, state_noise
    from uav_ugv.world.manoeuvre import RoverManoeuvre
    from uav_ugv.world.wind import WindGust

    faults = faults or FaultConfig()                     # validated on construction
    rngs = fault_rngs(faults.seed)
    chan = NeighbourChannel(dt, faults, rngs["channel"])  # rover -> quad link
    wind = WindGust(faults, rngs["wind"])
    man = RoverManoeuvre(faults, rngs["rover"], v0=x_r[3], yaw_rate0=x_r[4])
    for k in range(n_steps):
        t = k * dt
        chan.send(t, state_noise(x_r, rngs["noise"], faults.noise_sigma, "rover"))
        x_r_est = chan.receive(t)                        # delayed / lost / predicted forward
        x_q_est = state_noise(x_q, rngs["noise"], faults.noise_sigma, "quad")
        u_q = controller(x_q_est, x_r_est)               # must be finite (fallback otherwise)
        # (f_right, f_left) [N]; yaw_sign=-1 for the FRD rover of models.rover_dynamics
        u_r = man.traction(t, x_r, rp.mass, rp.j_z, rp.track_width, yaw_sign=-1.0,
                           f_max=rp.f_max)
        x_q = integrate_quad(x_q, u_q, extra_force=wind.force(t))   # inertial force [N]
        x_r = integrate_rover(x_r, u_r)

With ``FaultConfig()`` (all zero) every model is the identity: the channel returns the rover state
sent at the same instant, the noise is zero, the wind is zero and the manoeuvre holds the
initial speed and yaw rate (zero traction when the rover already moves that way).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import asdict, dataclass

import numpy as np

from uav_ugv.errors import ScenarioError

NQ, NR = 12, 5
#: Per-component scale of ``noise_sigma`` on the quad state: p [m], v [m/s], angles, rates [rad(/s)]
QUAD_NOISE_SCALE = np.array([1, 1, 1, 1, 1, 1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1], dtype=float)
#: Per-component scale of ``noise_sigma`` on the rover state: px, py [m], psi [rad], vx, wz
ROVER_NOISE_SCALE = np.array([1, 1, 0.1, 1, 0.1], dtype=float)
_EPS_T = 1e-9  # [s] tolerance when comparing message arrival times with the clock


@dataclass(frozen=True)
class FaultConfig:
    """Fault levels of one docking run; all zero is the nominal, fault-free case.

    delay_s [s]: latency of the rover -> quad state messages.  loss_prob [-]: probability that one
    message is lost, in [0, 1).  noise_sigma [m]: std of the state-estimate noise of both agents
    (scaled per component by ``QUAD_NOISE_SCALE`` / ``ROVER_NOISE_SCALE``).  wind_n [N]: bound on
    the gust force on the quad.  rover_accel [m/s^2]: magnitude of the rover's speed changes.
    rover_yaw_rate [rad/s]: magnitude of the rover's turns.  seed: seed of every fault stream.
    predict: the receiver predicts the rover forward from the newest message (default); False
    holds the newest message as it is (zero-order hold, for comparison).
    """

    delay_s: float = 0.0
    loss_prob: float = 0.0
    noise_sigma: float = 0.0
    wind_n: float = 0.0
    rover_accel: float = 0.0
    rover_yaw_rate: float = 0.0
    seed: int = 0
    predict: bool = True
    wind_steady: tuple[float, float, float] = (0.0, 0.0, 0.0)
    terrain: str = "flat"

    def __post_init__(self) -> None:
        try:
            ws = tuple(float(v) for v in self.wind_steady)
        except (TypeError, ValueError):
            raise ScenarioError(f"fault wind_steady must be 3 numbers, got "
                                f"{self.wind_steady!r}") from None
        if len(ws) != 3 or not all(math.isfinite(v) for v in ws):
            raise ScenarioError(f"fault wind_steady must be 3 finite numbers, got {ws}")
        object.__setattr__(self, "wind_steady", ws)
        if not isinstance(self.terrain, str):
            raise ScenarioError(f"fault terrain must be a string, got {self.terrain!r}")
        for name in ("delay_s", "loss_prob", "noise_sigma", "wind_n", "rover_accel",
                     "rover_yaw_rate"):
            val = getattr(self, name)
            try:
                val = float(val)
            except (TypeError, ValueError):
                raise ScenarioError(f"fault {name} must be a number, got {val!r}") from None
            if not math.isfinite(val):
                raise ScenarioError(f"fault {name} must be finite, got {val}")
            if val < 0:
                raise ScenarioError(f"fault {name} must be >= 0, got {val}")
            object.__setattr__(self, name, val)
        if not self.loss_prob < 1.0:
            raise ScenarioError(f"fault loss_prob must be in [0, 1), got {self.loss_prob}")
        if self.delay_s > 10.0:
            raise ScenarioError(f"fault delay_s must be <= 10 s, got {self.delay_s}")
        if self.rover_yaw_rate > 2.0:
            raise ScenarioError(
                f"fault rover_yaw_rate must be <= 2 rad/s, got {self.rover_yaw_rate}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)):
            raise ScenarioError(f"fault seed must be an integer, got {self.seed!r}")
        if self.seed < 0:
            raise ScenarioError(f"fault seed must be >= 0, got {self.seed}")
        object.__setattr__(self, "seed", int(self.seed))
        if not isinstance(self.predict, (bool, np.bool_)):
            raise ScenarioError(f"fault predict must be a boolean, got {self.predict!r}")
        object.__setattr__(self, "predict", bool(self.predict))

    @property
    def nominal(self) -> bool:
        """True when no fault is active (the seed does not matter then)."""
        d = self.to_dict()
        d.pop("seed"), d.pop("predict")
        steady, terrain = d.pop("wind_steady"), d.pop("terrain")
        return all(v == 0.0 for v in d.values()) and not any(steady) and terrain == "flat"

    def to_dict(self) -> dict:
        """Plain-JSON dict of the settings (keys are the field names)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> FaultConfig:
        """Inverse of ``to_dict``; unknown keys raise ``ScenarioError``."""
        unknown = set(d) - set(cls.__dataclass_fields__)
        if unknown:
            raise ScenarioError(f"unknown fault setting(s): {', '.join(sorted(unknown))}")
        return cls(**d)


def fault_rngs(seed: int) -> dict[str, np.random.Generator]:
    """Independent generators ``channel``, ``noise``, ``wind``, ``rover`` spawned from ``seed``."""
    names = ("channel", "noise", "wind", "rover")
    children = np.random.SeedSequence(int(seed)).spawn(len(names))
    return {n: np.random.default_rng(s) for n, s in zip(names, children, strict=True)}


def check_state(x: np.ndarray, n: int, what: str) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.shape != (n,):
        raise ScenarioError(f"{what} state must have shape ({n},), got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ScenarioError(f"{what} state is not finite: {x}")
    return x


def predict_rover(x: np.ndarray, tau: float) -> np.ndarray:
    """Rover state ``tau`` [s] ahead at constant vx and wz (exact unicycle arc, eq. (61) unforced).

    px' = vx cos(psi), py' = vx sin(psi), psi' = wz; vx and wz held.  ``tau`` may be 0.
    """
    x = check_state(x, NR, "rover")
    px, py, psi, vx, wz = x
    if abs(wz * tau) < 1e-9:  # straight line (2nd-order term keeps it smooth in wz)
        c, s = math.cos(psi + 0.5 * wz * tau), math.sin(psi + 0.5 * wz * tau)
        dx, dy = vx * tau * c, vx * tau * s
    else:
        dx = vx / wz * (math.sin(psi + wz * tau) - math.sin(psi))
        dy = -vx / wz * (math.cos(psi + wz * tau) - math.cos(psi))
    return np.array([px + dx, py + dy, psi + wz * tau, vx, wz])


class NeighbourChannel:
    """Rover -> quad state link with latency ``delay_s`` and i.i.d. loss ``loss_prob``.

    ``send(t, x)`` stamps the message with ``t``; it is lost with probability ``loss_prob`` (one
    uniform draw per send) or arrives at ``t + delay_s``.  ``receive(t)`` delivers every arrived
    message, keeps the newest stamp, and returns that state predicted forward to ``t`` with
    ``predict_rover`` (or as it is when ``faults.predict`` is False).  The very first message
    is the mission prior (the quad knows where the rover starts): it is never lost and is
    available immediately, unless ``prior`` is given.

    Counters: ``sent``, ``lost``, ``delivered``; ``age`` [s] = t - stamp of the last
    ``receive``.  ``dt`` [s] is the sim period (used only for validation and ``max_age_steps``).
    """

    def __init__(self, dt: float, faults: FaultConfig, rng: np.random.Generator,
                 prior: np.ndarray | None = None, prior_t: float = 0.0) -> None:
        if not (math.isfinite(dt) and dt > 0):
            raise ScenarioError(f"channel dt must be > 0, got {dt}")
        self.dt = float(dt)
        self.faults = faults
        self.rng = rng
        self._queue: deque[tuple[float, float, np.ndarray]] = deque()  # (arrival, stamp, x)
        self._last: tuple[float, np.ndarray] | None = None
        if prior is not None:
            self._last = (float(prior_t), check_state(prior, NR, "rover prior").copy())
        self.sent = self.lost = self.delivered = 0
        self.age = 0.0

    def send(self, t: float, x_rover: np.ndarray) -> bool:
        """Transmit the rover state at time ``t`` [s]; return False when the packet is lost."""
        x = check_state(x_rover, NR, "rover").copy()
        self.sent += 1
        if self._last is None:  # mission prior
            self._last = (float(t), x)
            return True
        if self.faults.loss_prob > 0 and self.rng.random() < self.faults.loss_prob:
            self.lost += 1
            return False
        self._queue.append((float(t) + self.faults.delay_s, float(t), x))
        return True

    def receive(self, t: float) -> np.ndarray:
        """Best estimate of the rover state at time ``t`` [s] from the messages arrived by ``t``."""
        while self._queue and self._queue[0][0] <= t + _EPS_T:
            _, stamp, x = self._queue.popleft()
            self.delivered += 1
            if self._last is None or stamp >= self._last[0]:
                self._last = (stamp, x)
        if self._last is None:
            raise ScenarioError("neighbour channel: receive() before any send()")
        stamp, x = self._last
        self.age = max(0.0, float(t) - stamp)
        return predict_rover(x, self.age) if self.faults.predict else x.copy()

    @property
    def max_age_steps(self) -> int:
        """Age of the current estimate in sim periods (rounded)."""
        return int(round(self.age / self.dt))


def state_noise(x: np.ndarray, rng: np.random.Generator, sigma: float, kind: str) -> np.ndarray:
    """``x`` plus N(0, (sigma * scale)^2) per component; ``kind`` is "quad" (12) or "rover" (5).

    Returns a copy; with ``sigma == 0`` it returns ``x`` unchanged and draws nothing.
    """
    if kind == "quad":
        scale = QUAD_NOISE_SCALE
    elif kind == "rover":
        scale = ROVER_NOISE_SCALE
    else:
        raise ScenarioError(f"noise kind must be 'quad' or 'rover', got {kind!r}")
    x = check_state(x, scale.size, kind)
    if sigma < 0 or not math.isfinite(sigma):
        raise ScenarioError(f"noise sigma must be finite and >= 0, got {sigma}")
    if sigma == 0:
        return x.copy()
    return x + sigma * scale * rng.standard_normal(scale.size)
