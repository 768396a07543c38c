"""The public API: every name in ``__all__`` resolves (lazy exports point at real objects)."""

from __future__ import annotations

import importlib

import pytest


@pytest.mark.parametrize("package", ["aslb_coop", "uav_ugv"])
def test_every_exported_name_resolves(package):
    mod = importlib.import_module(package)
    missing = [name for name in mod.__all__ if getattr(mod, name, None) is None]
    assert missing == []


def test_unknown_attribute_raises():
    import aslb_coop

    with pytest.raises(AttributeError):
        aslb_coop.no_such_name  # noqa: B018
