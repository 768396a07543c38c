"""The camera, ground-effect and cooperating-rover flags of ``uav-ugv dock`` and ``sweep``."""

from __future__ import annotations

import argparse
from dataclasses import replace
from typing import Any

#: keys of ``uav-ugv sweep --faults '...'`` that set these flags (NAME=VALUE)
SETUP_KEYS = ("camera", "camera-dropout", "camera-fusion", "ground-effect", "cooperative-rover")


def add_setup_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("sensors and environment")
    g.add_argument("--camera", metavar="default|off|FILE.json",
                   help="downward camera on the pad marker (default: off; FILE: CameraConfig "
                        "fields as a JSON object)")
    g.add_argument("--camera-dropout", metavar="P",
                   help="probability that a camera frame gives no detection (overrides FILE)")
    g.add_argument("--camera-fusion", metavar="reprojection|pnp",
                   help="camera measurement model (overrides FILE)")
    g.add_argument("--ground-effect", metavar="on|off",
                   help="thrust gain near the pad and the ground (default off)")
    g.add_argument("--cooperative-rover", action="store_true", default=None,
                   help="the rover holds its heading and bounds its acceleration in the final "
                        "approach")


def split_setup_items(faults_text: str | None) -> tuple[str | None, dict[str, str]]:
    """``--faults`` text without the setup keys, and the setup keys' values."""
    keep, setup = [], {}
    for tok in (faults_text or "").replace(";", " ").split():
        key, _, val = tok.partition("=")
        if key.strip().replace("_", "-") in SETUP_KEYS:
            setup[key.strip().replace("_", "-")] = val
        else:
            keep.append(tok)
    return (" ".join(keep) if faults_text is not None else None), setup


def _on_off(text: str, name: str) -> bool:
    from uav_ugv.errors import ScenarioError

    low = str(text).strip().lower()
    if low in ("on", "true", "1", "yes"):
        return True
    if low in ("off", "false", "0", "no"):
        return False
    raise ScenarioError(f"--{name} must be on or off, got '{text}'")


def parse_setup(args: argparse.Namespace, extra: dict[str, str] | None = None):
    """``DockSetup`` from the flags (and ``--faults`` items ``extra``; the flags win)."""
    from uav_ugv.errors import ScenarioError
    from uav_ugv.estimation.vision import load_camera
    from uav_ugv.sweep.space import DockSetup

    vals = dict(extra or {})
    for key in SETUP_KEYS:
        v = getattr(args, key.replace("-", "_"), None)
        if v is not None:
            vals[key] = "on" if v is True else v
    camera = load_camera(vals.get("camera"))
    for key, field in (("camera-dropout", "dropout"), ("camera-fusion", "fusion")):
        if key not in vals:
            continue
        if camera is None:
            raise ScenarioError(f"--{key} needs --camera default or FILE.json")
        val: Any = vals[key]
        if field == "dropout":
            try:
                val = float(vals[key])
            except ValueError:
                raise ScenarioError(f"--{key} must be a number, got '{vals[key]}'") from None
        camera = replace(camera, **{field: val})
    return DockSetup(camera=camera,
                     ground_effect=_on_off(vals.get("ground-effect", "off"), "ground-effect"),
                     cooperative_rover=_on_off(vals.get("cooperative-rover", "off"),
                                               "cooperative-rover"))
