"""The progress line: drawn on a terminal only, silent when quiet or piped, cleared at the end."""

from __future__ import annotations

import io

from coop_common.progress import ProgressLine


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_drawn_on_a_terminal_and_cleared():
    tty = _Tty()
    with ProgressLine(total=3, stream=tty) as line:
        line.update("first", advance=True)
        line.update("b", advance=True)
    out = tty.getvalue()
    assert out.startswith("\r[1/3] first") and "\r[2/3] b" in out
    # the shorter second text overwrites the whole first one, and the end clears the line
    first, second, clear = out.split("\r")[1:4]
    assert len(second) == len(first) and clear.strip() == "" and len(clear) >= len("[2/3] b")
    assert out.endswith("\r") and "\n" not in out


def test_silent_when_piped_or_quiet():
    pipe = io.StringIO()
    ProgressLine(stream=pipe).update("x")
    quiet = _Tty()
    line = ProgressLine(stream=quiet, quiet=True)
    line.update("x")
    line.close()
    assert pipe.getvalue() == "" and quiet.getvalue() == ""
    assert line.done == 0 and not line.enabled
