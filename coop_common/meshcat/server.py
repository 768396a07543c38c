"""meshcat's ZMQ/websocket bridge on 127.0.0.1 only: ``python -m coop_common.meshcat.server``.

meshcat 0.3.2 binds its ZMQ socket to 127.0.0.1 but its web server with ``app.listen(port)``,
i.e. on ALL interfaces.  Here the tornado application always listens on 127.0.0.1.  Prints
``zmq_url=...`` and ``web_url=...`` (one line each, like meshcat's server) and serves until
terminated, or until the process that started it (``--parent PID``) is gone: a server
never outlives its command, even one killed with SIGKILL.
"""

from __future__ import annotations

HOST = "127.0.0.1"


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

    class LocalBridge(zs.ZMQWebSocketBridge):
        def make_app(self):
            return LocalApplication([
                (r"/static/(.*)", zs.StaticFileHandlerNoCache,
                 {"path": zs.VIEWER_ROOT, "default_filename": zs.VIEWER_HTML}),
                (r"/", zs.WebSocketHandler, {"bridge": self}),
            ])

    ap = argparse.ArgumentParser(prog="python -m coop_common.meshcat.server")
    ap.add_argument("--parent", type=int, default=None, help="exit when this PID is gone")
    args = ap.parse_args(argv)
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
