"""meshcat's ZMQ/websocket bridge, bound to 127.0.0.1 only: ``python -m aslb_coop.viz.server``.

meshcat 0.3.2 binds its ZMQ socket to 127.0.0.1 but its web server with ``app.listen(port)``,
i.e. on ALL interfaces.  Here the tornado application always listens on 127.0.0.1.  Prints
``zmq_url=...`` and ``web_url=...`` (one line each, like meshcat's server) and serves until
terminated.
"""

from __future__ import annotations

HOST = "127.0.0.1"


def main() -> None:
    import tornado.web
    from meshcat.servers import zmqserver as zs

    class LocalApplication(tornado.web.Application):
        def listen(self, port, address=HOST, **kwargs):  # type: ignore[override]
            return super().listen(port, address=HOST, **kwargs)

    class LocalBridge(zs.ZMQWebSocketBridge):
        def make_app(self):
            return LocalApplication([
                (r"/static/(.*)", zs.StaticFileHandlerNoCache,
                 {"path": zs.VIEWER_ROOT, "default_filename": zs.VIEWER_HTML}),
                (r"/", zs.WebSocketHandler, {"bridge": self}),
            ])

    bridge = LocalBridge(host=HOST)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:  # pragma: no cover
        pass


if __name__ == "__main__":
    main()
