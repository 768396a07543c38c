"""meshcat's ZMQ/websocket bridge on 127.0.0.1 only: ``python -m coop_common.meshcat.server``.

meshcat 0.3.2 binds its ZMQ socket to 127.0.0.1 but its web server with ``app.listen(port)``,
i.e. on ALL interfaces.  Here the tornado application always listens on 127.0.0.1.  Prints
``zmq_url=...`` and ``web_url=...`` (one line each, like meshcat's server) and serves until
terminated, or until the process that started it (``--parent PID``) is gone: a server
never outlives its command, even one killed with SIGKILL.

With ``--legend FILE`` it also serves ``/viewer``: meshcat's viewer with the same legend box as
the static pages, read from FILE (an HTML fragment the command writes once its scene is built)
and refreshed every second.
"""

from __future__ import annotations

HOST = "127.0.0.1"

VIEWER_PAGE = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>meshcat</title>
<style>
body { margin: 0; font-family: sans-serif; overflow: hidden; }
iframe { border: 0; width: 100vw; height: 100vh; }
#legend { position: absolute; top: 8px; left: 8px; max-width: 360px; padding: 6px 8px;
  background: rgba(255,255,255,0.85); border-radius: 4px; font-size: 12px; line-height: 1.4; }
#legend:empty { display: none; }
#legend .sw { display: inline-block; width: 10px; height: 10px; margin-right: 5px; }
</style></head>
<body>
<iframe src="static/"></iframe>
<div id="legend"></div>
<script>
function refresh() {
  fetch("legend").then(function (r) { return r.text(); }).then(function (t) {
    var box = document.getElementById("legend");
    if (box.innerHTML !== t) box.innerHTML = t;
  }).catch(function () {});
}
refresh();
setInterval(refresh, 1000);
</script>
</body></html>
"""


def _alive(pid: int) -> bool:
    import os

    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - exists, owned by someone else
        return True
    return True


def main(argv: list[str] | None = None) -> None:
    import argparse

    import tornado.ioloop
    import tornado.web
    from meshcat.servers import zmqserver as zs

    class LocalApplication(tornado.web.Application):
        def listen(self, port, address=HOST, **kwargs):
            return super().listen(port, address=HOST, **kwargs)

    ap = argparse.ArgumentParser(prog="python -m coop_common.meshcat.server")
    ap.add_argument("--parent", type=int, default=None, help="exit when this PID is gone")
    ap.add_argument("--legend", default=None, metavar="FILE",
                    help="serve /viewer with the legend fragment read from FILE")
    args = ap.parse_args(argv)

    class ViewerPage(tornado.web.RequestHandler):
        def get(self):
            self.set_header("Content-Type", "text/html; charset=utf-8")
            self.write(VIEWER_PAGE)

    class LegendFragment(tornado.web.RequestHandler):
        def get(self):
            from pathlib import Path

            self.set_header("Content-Type", "text/html; charset=utf-8")
            self.set_header("Cache-Control", "no-store")
            try:
                self.write(Path(args.legend).read_text("utf-8") if args.legend else "")
            except OSError:
                self.write("")

    class LocalBridge(zs.ZMQWebSocketBridge):
        def make_app(self):
            return LocalApplication([
                (r"/static/(.*)", zs.StaticFileHandlerNoCache,
                 {"path": zs.VIEWER_ROOT, "default_filename": zs.VIEWER_HTML}),
                (r"/viewer", ViewerPage),
                (r"/legend", LegendFragment),
                (r"/", zs.WebSocketHandler, {"bridge": self}),
            ])

    bridge = LocalBridge(host=HOST)
    if args.parent is not None:
        def check() -> None:
            if not _alive(args.parent):
                bridge.ioloop.stop()

        tornado.ioloop.PeriodicCallback(check, 500).start()
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:  # pragma: no cover
        pass


if __name__ == "__main__":
    main()
