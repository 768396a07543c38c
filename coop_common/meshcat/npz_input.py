"""Reading result ``.npz`` files for replay: right kind, current format, finite arrays."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from coop_common.errors import InputError


def load_result(path: str | Path, fmt: str, required: dict[str, int],
                error: type[Exception] = InputError) -> dict[str, np.ndarray]:
    """Arrays of the result file ``path`` whose ``format`` key is exactly ``fmt``.

    ``required`` maps key -> number of dimensions.  Raises ``error`` (one line) for a missing
    or unreadable file, another kind of result, an older format, a missing key, a wrong rank,
    or non-finite numbers.
    """
    p = Path(path)
    if not p.is_file():
        raise error(f"no such file: '{p}'")
    try:
        with np.load(p, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as err:
        raise error(f"'{p}' is not a readable .npz file ({type(err).__name__})") from None
    got = arrays.get("format")
    got_s = str(got.item()) if got is not None and got.ndim == 0 else None
    if got_s != fmt:
        kind, want_kind = (got_s or "").split("/")[0], fmt.split("/")[0]
        if got_s is None:
            why = "it has no 'format' key"
        elif kind == want_kind:
            why = f"it is format '{got_s}', this version reads '{fmt}' (regenerate it)"
        else:
            why = f"it is a '{got_s}' result, not '{fmt}'"
        raise error(f"cannot replay '{p}': {why}")
    for key, ndim in required.items():
        if key not in arrays:
            raise error(f"cannot replay '{p}': missing key '{key}'")
        a = arrays[key]
        if a.ndim != ndim:
            raise error(f"cannot replay '{p}': '{key}' has {a.ndim} dimensions, expected {ndim}")
        if a.dtype.kind in "fc" and not np.all(np.isfinite(a)):
            raise error(f"cannot replay '{p}': '{key}' contains NaN or infinite values")
    return arrays


def check_samples(arrays: dict[str, np.ndarray], path: str | Path, time_key: str,
                  keys: tuple[str, ...], error: type[Exception] = InputError) -> int:
    """The number of samples K of ``arrays[time_key]``; ``error`` (one line) when it is 0 or
    an array of ``keys`` has another number of rows."""
    K = arrays[time_key].shape[0]
    if K == 0:
        raise error(f"cannot replay '{path}': the result has no samples")
    for key in keys:
        if arrays[key].shape[0] != K:
            raise error(f"cannot replay '{path}': '{key}' has {arrays[key].shape[0]} samples, "
                        f"'{time_key}' has {K}")
    return K


def frame_indices(t: np.ndarray, fps: float, max_frames: int = 3000) -> tuple[np.ndarray, float]:
    """Sample indices into ``t`` [s] for an animation at ``fps`` (reduced if too long).

    Returns (indices, fps used); frame ``i`` shows sample ``indices[i]`` at time i / fps.
    """
    t = np.asarray(t, float)
    if t.size == 0:
        return np.zeros(0, int), fps
    dur = float(t[-1] - t[0])
    if dur <= 0:
        return np.array([0]), fps
    fps = min(fps, max_frames / dur)
    times = t[0] + np.arange(int(np.floor(dur * fps)) + 1) / fps
    idx = np.clip(np.searchsorted(t, times), 0, t.size - 1)
    return idx, fps
