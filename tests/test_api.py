"""The public API: every name in ``__all__`` resolves (lazy exports point at real objects)."""

from __future__ import annotations

import importlib
import types

import pytest

PACKAGES = ["coop_common", "coop_common.meshcat", "aslb_coop", "aslb_coop.core",
            "aslb_coop.robots", "aslb_coop.robots.aslb", "aslb_coop.simulate", "aslb_coop.views",
            "aslb_coop.walking", "uav_ugv", "uav_ugv.sweep"]


@pytest.mark.parametrize("package", PACKAGES)
def test_every_exported_name_resolves(package):
    mod = importlib.import_module(package)
    missing = [name for name in mod.__all__ if getattr(mod, name, None) is None]
    assert missing == []
    # a second look: no exported name is shadowed by a submodule of the same name
    shadowed = [name for name in mod.__all__ if isinstance(getattr(mod, name), types.ModuleType)]
    assert shadowed == []


def test_unknown_attribute_raises():
    import aslb_coop

    with pytest.raises(AttributeError):
        aslb_coop.no_such_name  # noqa: B018
