"""The toolkit's compiled Pinocchio (``coop_common.native_ext``, built from ``csrc/`` by
``pip install -e .``), loaded after ``pinocchio`` and ``casadi`` and checked against them.

The extension is compiled against the pin and casadi wheels' headers of the build environment
and links their libraries (Boost.Serialization, libcasadi) by soname: importing the Python
packages first puts those very libraries in the process. Models cross the boundary as
Pinocchio's text archive (``pin.Model.saveToString()``), CasADi functions as CasADi's own
serialisation, so no C++ object is shared with either Python binding.
"""

from __future__ import annotations

from types import ModuleType

_EXT: ModuleType | None = None


class NativeBuildError(ImportError):
    """The compiled extension is missing or was built against other pin / casadi versions."""


def extension() -> ModuleType:
    """``coop_common.native_ext``, imported once (raises :class:`NativeBuildError`)."""
    global _EXT
    if _EXT is not None:
        return _EXT
    import casadi
    import pinocchio

    try:
        from coop_common import native_ext
    except ImportError as err:
        raise NativeBuildError(
            f"coop_common.native_ext is not built ({err}); install the package with "
            "`pip install -e .` (it compiles csrc/)") from None
    want = (native_ext.pinocchio_version, native_ext.casadi_version)
    have = (getattr(pinocchio, "__version__", "?"), getattr(casadi, "__version__", "?"))
    if want != have:
        raise NativeBuildError(
            f"coop_common.native_ext was built for pin {want[0]} / casadi {want[1]} but pin "
            f"{have[0]} / casadi {have[1]} are installed; reinstall with `pip install -e .`")
    _EXT = native_ext
    return native_ext
