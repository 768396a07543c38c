"""``make_engine(name, **kw)``: a physics engine by name ('pinocchio' or 'mujoco')."""

from __future__ import annotations

import importlib
from difflib import get_close_matches

from aslb_coop.engines.base import Engine
from aslb_coop.errors import InputError

#: Engine name -> (module, class). Modules are imported on demand.
ENGINES: dict[str, tuple[str, str]] = {
    "pinocchio": ("aslb_coop.engines.pinocchio_engine", "PinocchioEngine"),
    "mujoco": ("aslb_coop.engines.mujoco_engine", "MujocoEngine"),
}


def make_engine(name: str, **kw) -> Engine:
    """The engine ``name`` built with ``kw`` (mu, h, ground_z, robot="aslb", terrain, ...);
    InputError for an unknown name, a missing package, or a robot the engines cannot build."""
    if name not in ENGINES:
        near = get_close_matches(str(name), list(ENGINES), n=1)
        hint = f"; did you mean {near[0]}?" if near else ""
        raise InputError(f"unknown engine '{name}' (choose {', '.join(ENGINES)}){hint}")
    if name == "mujoco":
        try:
            importlib.import_module("mujoco")
        except ImportError:
            raise InputError("engine 'mujoco' needs the mujoco package: "
                             "pip install 'mujoco>=3.2'") from None
    module, cls = ENGINES[name]
    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as err:
        if err.name != module:
            raise
        raise InputError(f"engine '{name}' is not available in this installation") from None
    return getattr(mod, cls)(**kw)
