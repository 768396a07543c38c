"""A downward pinhole camera on the quad that sees the 4 corners of a square fiducial on the pad.

No image is rendered: the corners are projected, noised and filtered for visibility.

Conventions
-----------
* Camera frame = quad body frame FRD (x forward, y right, z down: the optical axis points down
  when the quad is level); the camera sits at ``mount`` [m] in the body frame.
* Pixels: u = fx X / Z + cx along body x, v = fy Y / Z + cy along body y (640 x 480).
* The fiducial is a square of side ``marker_size`` [m] centred on the pad, in the platform
  plane; its corners in the platform frame are (+-s/2, +-s/2, 0) in the order
  ``MARKER_CORNERS``.
* A corner is detected when in front of the camera, inside the image, within ``max_range`` [m]
  and, when the camera is below ``gear_height`` [m] above the marker, inside ``gear_clear_px``
  of the principal point (the legs hide the image's outer band).  A frame is lost as a whole
  with probability ``dropout``.  Frames are taken every 1 / ``rate_hz`` s and delivered
  ``latency_s`` later with Gaussian pixel noise ``pixel_noise`` [px].
"""

from __future__ import annotations

import json
import math
from collections import deque
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from uav_ugv.errors import ScenarioError
from uav_ugv.vehicles.models import rot_zyx

#: corners of the unit marker in the platform frame, times the side (fr, fl, rl, rr)
MARKER_CORNERS = 0.5 * np.array([[1.0, 1.0, 0.0], [1.0, -1.0, 0.0], [-1.0, -1.0, 0.0],
                                 [-1.0, 1.0, 0.0]])


@dataclass(frozen=True)
class CameraConfig:
    """Downward camera (defaults: a small global-shutter module) and its fiducial.

    width, height [px]; hfov_deg [deg] horizontal field of view (square pixels); rate_hz [Hz];
    latency_s [s]; pixel_noise [px] std per coordinate; max_range [m] camera to corner;
    dropout [-] probability that a frame gives no detection; gear_height [m] and
    gear_clear_px [px] the gear occlusion; marker_size [m]; mount [m] (body frame); fusion
    "reprojection" (EKF on the corner pixels) or "pnp" (a pose per frame, then its position).
    """

    width: int = 640
    height: int = 480
    hfov_deg: float = 90.0
    rate_hz: float = 30.0
    latency_s: float = 0.03
    pixel_noise: float = 0.5
    max_range: float = 1.5
    dropout: float = 0.0
    gear_height: float = 0.15
    gear_clear_px: float = 300.0
    marker_size: float = 0.04
    mount: tuple[float, float, float] = (0.0, 0.0, -0.05)
    fusion: str = "reprojection"

    def __post_init__(self) -> None:
        for f in fields(self):
            val = getattr(self, f.name)
            if f.name == "fusion":
                if val not in ("reprojection", "pnp"):
                    raise ScenarioError(f"camera fusion must be 'reprojection' or 'pnp', "
                                        f"got {val!r}")
                continue
            if f.name == "mount":
                try:
                    m = tuple(float(v) for v in val)
                except (TypeError, ValueError):
                    m = ()
                if len(m) != 3 or not all(math.isfinite(v) for v in m):
                    raise ScenarioError(f"camera mount must be 3 finite numbers, got {val!r}")
                object.__setattr__(self, "mount", m)
                continue
            if isinstance(val, bool) or not isinstance(val, (int, float)):
                raise ScenarioError(f"camera {f.name} must be a number, got {val!r}")
            if not math.isfinite(val) or val < 0:
                raise ScenarioError(f"camera {f.name} must be finite and >= 0, got {val}")
        if self.width < 2 or self.height < 2 or int(self.width) != self.width \
                or int(self.height) != self.height:
            raise ScenarioError(f"camera width and height must be integers >= 2, got "
                                f"{self.width} x {self.height}")
        if not 0 < self.hfov_deg < 180:
            raise ScenarioError(f"camera hfov_deg must be in (0, 180), got {self.hfov_deg}")
        if not (self.rate_hz > 0 and self.marker_size > 0 and self.max_range > 0):
            raise ScenarioError("camera rate_hz, marker_size and max_range must be > 0")
        if not self.dropout < 1:
            raise ScenarioError(f"camera dropout must be in [0, 1), got {self.dropout}")

    @property
    def fx(self) -> float:
        """Focal length [px] (fy = fx)."""
        return 0.5 * self.width / math.tan(math.radians(0.5 * self.hfov_deg))

    @property
    def principal(self) -> tuple[float, float]:
        """(cx, cy) [px]."""
        return 0.5 * self.width, 0.5 * self.height

    def to_dict(self) -> dict:
        return asdict(self)


def load_camera(spec: str | None) -> CameraConfig | None:
    """``default`` -> CameraConfig(), ``off`` / None -> None, else a JSON file of fields
    (one-line ``ScenarioError`` when unreadable or invalid)."""
    if spec is None or spec == "off":
        return None
    if spec == "default":
        return CameraConfig()
    path = Path(spec)
    try:
        data = json.loads(path.read_text("utf-8"))
    except OSError as err:
        raise ScenarioError(f"--camera: cannot read '{spec}' ({err.strerror or err})") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ScenarioError(f"--camera: '{spec}' is not JSON ({err})") from None
    if not isinstance(data, dict):
        raise ScenarioError(f"--camera: '{spec}' must hold a JSON object of camera fields")
    unknown = set(data) - {f.name for f in fields(CameraConfig)}
    if unknown:
        raise ScenarioError(f"--camera: unknown field(s) {', '.join(sorted(unknown))} in "
                            f"'{spec}'")
    return CameraConfig(**data)


def marker_points(p_pad: np.ndarray, rot_plat: np.ndarray, size: float) -> np.ndarray:
    """World corners (4, 3) [m] of the marker of side ``size`` centred at ``p_pad``."""
    return np.asarray(p_pad, float) + (size * MARKER_CORNERS) @ np.asarray(rot_plat).T


def camera_points(points: np.ndarray, p_q: np.ndarray, euler: np.ndarray,
                  mount: tuple[float, float, float]) -> np.ndarray:
    """World points (n, 3) in the camera frame (n, 3) [m] for the quad at ``p_q``, ``euler``."""
    rot = rot_zyx(np.asarray(euler, float))
    cam = np.asarray(p_q, float) + rot @ np.asarray(mount, float)
    return (np.asarray(points, float) - cam) @ rot


def project(pc: np.ndarray, cfg: CameraConfig) -> np.ndarray:
    """Pixels (n, 2) of camera-frame points (n, 3) with Z > 0."""
    cx, cy = cfg.principal
    return np.column_stack([cfg.fx * pc[:, 0] / pc[:, 2] + cx, cfg.fx * pc[:, 1] / pc[:, 2] + cy])


def projection_jacobian(pc: np.ndarray, cfg: CameraConfig) -> np.ndarray:
    """d pixels / d camera point: (n, 2, 3)."""
    f, x, y, z = cfg.fx, pc[:, 0], pc[:, 1], pc[:, 2]
    j = np.zeros((pc.shape[0], 2, 3))
    j[:, 0, 0] = j[:, 1, 1] = f / z
    j[:, 0, 2] = -f * x / z ** 2
    j[:, 1, 2] = -f * y / z ** 2
    return j


def visible(pc: np.ndarray, pix: np.ndarray, cfg: CameraConfig, height: float) -> np.ndarray:
    """Mask (n,) of the detectable points; ``height`` [m] the camera above the marker plane."""
    ok = pc[:, 2] > 1e-3
    ok &= np.linalg.norm(pc, axis=1) <= cfg.max_range
    ok &= (pix[:, 0] >= 0) & (pix[:, 0] <= cfg.width) & (pix[:, 1] >= 0) \
        & (pix[:, 1] <= cfg.height)
    if height < cfg.gear_height:
        ok &= np.hypot(pix[:, 0] - cfg.principal[0], pix[:, 1] - cfg.principal[1]) \
            <= cfg.gear_clear_px
    return ok


@dataclass(frozen=True)
class Detection:
    """Corners seen in one frame: capture time t [s], corner indices (k,), pixels (k, 2)."""

    t: float
    ids: np.ndarray
    pixels: np.ndarray


class Camera:
    """The camera in the simulation: ``capture`` on the true states at every control step
    (a frame when one is due), ``deliver`` the detections whose latency has passed."""

    def __init__(self, cfg: CameraConfig, rng: np.random.Generator) -> None:
        self.cfg, self.rng = cfg, rng
        self._next = 0.0
        self._queue: deque[Detection] = deque()
        self.frames = self.detections = 0

    def capture(self, t: float, p_q: np.ndarray, euler: np.ndarray, p_pad: np.ndarray,
                rot_plat: np.ndarray) -> None:
        """Take a frame at ``t`` [s] when one is due (true quad and pad poses)."""
        if t < self._next - 1e-9:
            return
        self._next = max(self._next + 1.0 / self.cfg.rate_hz, t)
        self.frames += 1
        cfg = self.cfg
        pc = camera_points(marker_points(p_pad, rot_plat, cfg.marker_size), p_q, euler,
                           cfg.mount)
        front = pc[:, 2] > 1e-3
        pix = np.full((4, 2), np.nan)
        pix[front] = project(pc[front], cfg)
        cam = np.asarray(p_q, float) + rot_zyx(np.asarray(euler, float)) @ np.asarray(cfg.mount)
        height = float((cam - np.asarray(p_pad, float)) @ -np.asarray(rot_plat)[:, 2])
        drop = self.rng.uniform() < cfg.dropout
        noise = cfg.pixel_noise * self.rng.standard_normal((4, 2))
        ok = visible(np.where(front[:, None], pc, 1.0), np.nan_to_num(pix, nan=-1.0), cfg,
                     height) & front
        if drop or not ok.any():
            return
        self.detections += 1
        ids = np.flatnonzero(ok)
        self._queue.append(Detection(t, ids, pix[ids] + noise[ids]))

    def deliver(self, t: float) -> list[Detection]:
        """Detections captured at least ``latency_s`` before ``t`` [s], oldest first."""
        out = []
        while self._queue and self._queue[0].t + self.cfg.latency_s <= t + 1e-9:
            out.append(self._queue.popleft())
        return out
