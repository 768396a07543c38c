"""Progress on stderr for the long commands: shown on a terminal only, never under ``--json``.

:class:`ProgressLine` rewrites one status line in place (``\\r``) and clears it when done, so
a command's report on stdout stays as it is, and logs or pipes get no progress at all.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["ProgressLine"]


class ProgressLine:
    """``update(text)`` shows ``[k/total] text  <elapsed> s`` on one line of ``stream``.

    ``enabled`` None: on when ``stream`` is a terminal; ``quiet`` (e.g. ``--json``) turns it off.
    """

    def __init__(self, total: int | None = None, stream: TextIO | None = None,
                 enabled: bool | None = None, quiet: bool = False) -> None:
        self.stream = stream if stream is not None else sys.stderr
        tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = (tty if enabled is None else enabled) and not quiet
        self.total, self.done, self.t0, self._width = total, 0, time.monotonic(), 0

    def update(self, text: str, advance: bool = False) -> None:
        """Show ``text``; ``advance`` counts one more finished item first."""
        self.done += int(advance)
        if not self.enabled:
            return
        count = f"[{self.done}/{self.total}] " if self.total else ""
        line = f"{count}{text}  {time.monotonic() - self.t0:.0f} s"[:119]
        self.stream.write("\r" + line.ljust(self._width))
        self._width = len(line)
        self.stream.flush()

    def close(self) -> None:
        """Clear the line (nothing is left on the terminal)."""
        if self.enabled and self._width:
            self.stream.write("\r" + " " * self._width + "\r")
            self.stream.flush()
        self._width = 0

    def __enter__(self) -> ProgressLine:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
