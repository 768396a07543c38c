"""Shared end of the ``view`` commands: write a static page, or serve live until Ctrl-C."""

from __future__ import annotations

import signal
import sys
import time
import webbrowser
from collections.abc import Callable
from pathlib import Path

from coop_common.meshcat.scene import Scene


def present(build: Callable[[Scene], Scene], title: str, html: str | None, open_: bool,
            prog: str) -> int:
    """Build the scene with ``build(scene)``; ``html`` -> write the page, else serve live.

    Live mode starts meshcat on 127.0.0.1 only, prints the URL and blocks until Ctrl-C, then
    stops the server and returns 130.
    """
    if html:
        from coop_common.errors import InputError

        scene = build(Scene.offline(title=title))
        try:
            path = scene.save_html(html)
        except OSError as err:
            raise InputError(f"cannot write '{html}': {err.strerror or err}") from None
        print(f"wrote {path}")
        if open_:
            webbrowser.open(Path(path).resolve().as_uri())
        return 0
    def on_term(signum, frame):  # a plain kill stops the server too
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, on_term)
    scene = Scene.live(title=title)
    try:
        build(scene)
        scene.publish_legend()
        print(f"meshcat: {scene.url}  (127.0.0.1 only; Ctrl-C to stop)", flush=True)
        if open_:
            webbrowser.open(scene.url)
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        print(f"{prog}: stopped", file=sys.stderr)
        return 130
    finally:
        scene.close()
        signal.signal(signal.SIGTERM, previous)
