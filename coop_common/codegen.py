"""Compile CasADi Functions to a shared object once, cache it, load it back.

``compile_functions(funcs, name)`` writes the C source of ``funcs`` with
``casadi.CodeGenerator``, builds it with the system C compiler (``$CC``, else ``cc``, else
``gcc``; ``-O2 -shared -fPIC``) and loads every function with ``casadi.external``.  The object
lives in a user cache folder (``$XDG_CACHE_HOME`` or ``~/.cache``, subfolder ``coop-codegen``;
``COOP_CODEGEN_CACHE`` overrides it) under a name keyed by the SHA-256 of the C source, the
compiler, its flags and the CasADi version, so a second run (or another process of a sweep)
reuses it.  Writes are atomic (temporary file + ``os.replace``) and a build holds a lock file, so
concurrent processes (a sweep's workers) build an object once and the others wait and reuse it.

Without a compiler, or with ``COOP_NO_COMPILE=1``, the interpreted Functions are returned and
this is said once per process (one ``logging`` warning line).  This is the one compile cache of
the project: the docking controllers and the agents' EoM benchmark use it.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

try:
    import fcntl
except ImportError:  # not POSIX
    fcntl = None  # type: ignore[assignment]

LOG = logging.getLogger(__name__)
FLAGS: tuple[str, ...] = ("-O2", "-shared", "-fPIC")
NO_COMPILE_ENV = "COOP_NO_COMPILE"
CACHE_ENV = "COOP_CODEGEN_CACHE"
_said: set[str] = set()
_builds: list[dict] = []


@dataclass
class CompiledFunctions:
    """The loaded Functions by name, and how they were obtained.

    ``compiled``: loaded from a shared object; ``cache_hit``: the object was already in the
    cache; ``build_s`` [s]: code generation + compilation time of this call (0 on a hit);
    ``path``: the shared object; ``reason``: why the interpreted Functions are used.
    """

    functions: dict[str, ca.Function]
    compiled: bool
    cache_hit: bool = False
    build_s: float = 0.0
    path: Path | None = None
    reason: str = ""
    key: str = ""

    def __getitem__(self, name: str) -> ca.Function:
        return self.functions[name]


def builds() -> list[dict]:
    """What ``compile_functions`` did in this process, one dict per call: name, compiled,
    cache_hit, build_s [s], path, reason (for run reports: build time apart from run time)."""
    return [dict(b) for b in _builds]


def _record(name: str, res: CompiledFunctions) -> CompiledFunctions:
    _builds.append({"name": name, "compiled": res.compiled, "cache_hit": res.cache_hit,
                    "build_s": round(res.build_s, 6),
                    "path": None if res.path is None else str(res.path), "reason": res.reason})
    return res


def bind(function: ca.Function, args: list[np.ndarray], results: list[np.ndarray]):
    """(buffer, evaluate): ``evaluate()`` reads ``args`` and writes ``results`` in place
    (``Function.buffer``: no allocation per call).  Each array must be contiguous and hold the
    nonzeros of its slot, read column-major (CasADi checks the sizes); keep ``buffer`` alive."""
    buf, evaluate = function.buffer()
    for i, a in enumerate(args):
        buf.set_arg(i, memoryview(a.reshape(-1)))  # type: ignore[call-arg, arg-type]
    for i, r in enumerate(results):
        buf.set_res(i, memoryview(r.reshape(-1)))  # type: ignore[call-arg, arg-type]
    return buf, evaluate


def cache_dir() -> Path:
    """The cache folder (not created): ``$COOP_CODEGEN_CACHE``, else
    ``$XDG_CACHE_HOME/coop-codegen``, else ``~/.cache/coop-codegen``."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "coop-codegen"


def find_compiler() -> str | None:
    """Path of the C compiler: ``$CC`` if found on PATH, else ``cc``, else ``gcc``; None if
    none is found or ``COOP_NO_COMPILE`` is set to a non-empty value other than ``0``."""
    if os.environ.get(NO_COMPILE_ENV, "0") not in ("", "0"):
        return None
    for cand in (os.environ.get("CC"), "cc", "gcc"):
        if cand:
            path = shutil.which(cand)
            if path:
                return path
    return None


def forget_said() -> None:
    """Say every :func:`say_once` message again (a new process's state; for tests)."""
    _said.clear()


def say_once(message: str) -> None:
    """Log ``message`` as a warning the first time it is seen in this process."""
    if message not in _said:
        _said.add(message)
        LOG.warning(message)


def generate_source(funcs: list[ca.Function], name: str) -> str:
    """C source of ``funcs`` (one translation unit, no header)."""
    cg = ca.CodeGenerator(f"{name}.c", {"with_header": False})
    for f in funcs:
        cg.add(f)
    return cg.dump()


def source_key(source: str, compiler: str, flags: tuple[str, ...]) -> str:
    """SHA-256 of the source, the compiler, its flags and the CasADi version (hex)."""
    h = hashlib.sha256()
    for part in (source, compiler, " ".join(flags), ca.CasadiMeta.version()):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()


def _atomic_write_text(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@contextlib.contextmanager
def build_lock(target: Path):
    """Exclusive advisory lock on ``.<target>.lock`` beside ``target`` (POSIX ``flock``; no
    lock elsewhere: the atomic writes still keep every object whole)."""
    target.parent.mkdir(parents=True, exist_ok=True)
    with open(target.parent / f".{target.name}.lock", "a") as fh:
        if fcntl is not None:
            fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            if fcntl is not None:
                fcntl.flock(fh, fcntl.LOCK_UN)


def build_shared_object(source: str, target: Path, compiler: str,
                        flags: tuple[str, ...] = FLAGS) -> None:
    """Compile ``source`` into ``target`` atomically (temporary object, then ``os.replace``).

    Raises RuntimeError with the compiler's first error line on failure.
    """
    target.parent.mkdir(parents=True, exist_ok=True)
    src = target.with_suffix(".c")
    if not src.exists():
        _atomic_write_text(src, source)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.stem}.", suffix=".so")
    os.close(fd)
    try:
        proc = subprocess.run([compiler, *flags, str(src), "-o", tmp, "-lm"],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            first = (proc.stderr.strip().splitlines() or ["no output"])[0]
            raise RuntimeError(f"{Path(compiler).name} failed: {first}")
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def compile_functions(funcs: list[ca.Function], name: str, *, cache: Path | None = None,
                      flags: tuple[str, ...] = FLAGS,
                      compiler: str | None = None) -> CompiledFunctions:
    """``funcs`` as compiled Functions (cached shared object), or interpreted as a fallback.

    ``name`` prefixes the cached files; ``compiler`` defaults to :func:`find_compiler`.
    """
    interpreted = {f.name(): f for f in funcs}
    cc = compiler or find_compiler()
    if cc is None:
        why = ("compilation disabled by " + NO_COMPILE_ENV
               if os.environ.get(NO_COMPILE_ENV, "0") not in ("", "0")
               else "no C compiler found (cc/gcc)")
        say_once(f"CasADi code generation: {why}; using the interpreted functions")
        return _record(name, CompiledFunctions(interpreted, False, reason=why))
    t0 = time.perf_counter()
    source = generate_source(funcs, name)
    key = source_key(source, cc, flags)
    folder = cache or cache_dir()
    target = folder / f"{name}_{key[:20]}.so"
    hit = target.exists()
    try:
        if not hit:
            with build_lock(target):  # another process may be building it: wait, then reuse
                hit = target.exists()
                if not hit:
                    build_shared_object(source, target, cc, flags)
        loaded = {n: ca.external(n, str(target)) for n in interpreted}
    except (OSError, RuntimeError) as err:
        why = f"build failed ({str(err).splitlines()[0][:160]})"
        say_once(f"CasADi code generation: {why}; using the interpreted functions")
        return _record(name, CompiledFunctions(interpreted, False, reason=why, key=key))
    build_s = 0.0 if hit else time.perf_counter() - t0
    return _record(name, CompiledFunctions(loaded, True, cache_hit=hit, build_s=build_s,
                                           path=target, key=key))
