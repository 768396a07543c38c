"""Compile CasADi functions to a shared library once, cache it, load it back (``casadi.external``).

The C source of a set of functions comes from ``casadi.CodeGenerator``; it is compiled with the
system C compiler (``$CC``, else ``gcc``/``cc``; ``-O2 -shared -fPIC``) into
``<cache>/<sha256 of source, flags, CasADi version>.so``, where ``<cache>`` is
``$ASLB_COOP_CACHE`` or ``$XDG_CACHE_HOME/aslb_coop/casadi`` (default ``~/.cache/...``). A
library already in the cache is reused. Without a compiler the functions stay interpreted
(CasADi's SX virtual machine), and :func:`compile_functions` says so once (a warning).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

FLAGS = ("-O2", "-shared", "-fPIC")
_WARNED: set[str] = set()


@dataclass
class CompiledSet:
    """Functions by name, and how they were obtained."""

    functions: dict[str, object]  # name -> casadi.Function (external or the original)
    compiled: bool  # False: interpreted fallback
    library: str | None = None  # path of the .so
    cached: bool = False  # the library was found in the cache (no compiler run)
    build_s: float = 0.0  # code generation + compilation wall time [s]
    notes: list[str] = field(default_factory=list)


def cache_dir() -> Path:
    """Where compiled libraries live (created on demand)."""
    env = os.environ.get("ASLB_COOP_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "aslb_coop" / "casadi"


def find_compiler() -> str | None:
    """The C compiler to use, or None."""
    for name in (os.environ.get("CC"), "gcc", "cc"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def _source(functions: list, name: str) -> str:
    import casadi as cs

    gen = cs.CodeGenerator(f"{name}.c", {"with_header": False})
    for f in functions:
        gen.add(f)
    with tempfile.TemporaryDirectory() as tmp:
        cwd = os.getcwd()
        try:
            os.chdir(tmp)
            gen.generate()
            return Path(f"{name}.c").read_text()
        finally:
            os.chdir(cwd)


def compile_functions(functions: list, name: str = "aslb_eom",
                      compiler: str | None = "auto") -> CompiledSet:
    """Compiled (cached) externals of ``functions``; interpreted ones if no compiler is found.

    ``compiler="auto"`` looks one up (:func:`find_compiler`); ``None`` forces the fallback.
    """
    import casadi as cs

    cc = find_compiler() if compiler == "auto" else compiler
    if cc is None:
        if "no-compiler" not in _WARNED:
            warnings.warn("no C compiler found: CasADi functions run interpreted", stacklevel=2)
            _WARNED.add("no-compiler")
        return CompiledSet({f.name(): f for f in functions}, False,
                           notes=["no C compiler: interpreted"])
    t0 = time.perf_counter()
    src = _source(functions, name)
    key = hashlib.sha256("\n".join([src, " ".join(FLAGS), cs.__version__]).encode()).hexdigest()
    folder = cache_dir()
    lib = folder / f"{name}_{key[:24]}.so"
    cached = lib.exists()
    if not cached:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=folder) as tmp:
            c_file = Path(tmp) / f"{name}.c"
            c_file.write_text(src)
            out = Path(tmp) / lib.name
            proc = subprocess.run([cc, *FLAGS, str(c_file), "-o", str(out), "-lm"],
                                  capture_output=True, text=True)
            if proc.returncode != 0:
                raise RuntimeError(f"{cc} failed on generated code: {proc.stderr.strip()[:300]}")
            os.replace(out, lib)  # atomic: a concurrent run sees the whole library or none
    fns = {f.name(): cs.external(f.name(), str(lib)) for f in functions}
    return CompiledSet(fns, True, str(lib), cached, time.perf_counter() - t0)
