"""A meshcat server that listens on one interface only (default ``127.0.0.1``).

meshcat's own ``meshcat-server`` puts ``127.0.0.1`` into its URLs and binds its ZeroMQ
socket there, but its web server (tornado) listens on **every** interface.  This
module runs meshcat's bridge with the web server bound to the same host as the
ZeroMQ socket.  Run it as a process::

    python -m kinova_splat.viz.meshcat_server [--host 127.0.0.1] [--port 7000]

It prints ``zmq_url=...`` and ``web_url=...`` on two lines (meshcat's protocol), then
serves until killed.  :class:`kinova_splat.viz.meshcat.MeshcatViewer` starts it.
"""

from __future__ import annotations

import argparse
import functools

from meshcat.servers.zmqserver import ZMQWebSocketBridge


class LocalBridge(ZMQWebSocketBridge):
    """meshcat's ZeroMQ/WebSocket bridge with its web server bound to ``host`` only."""

    def make_app(self):
        app = super().make_app()
        # tornado's Application.listen(port, address="") binds every interface
        app.listen = functools.partial(app.listen, address=self.host)
        return app


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--host", default="127.0.0.1", help="interface to bind (web and ZeroMQ)")
    p.add_argument("--port", type=int, default=None, help="web port (default: first free >= 7000)")
    args = p.parse_args(argv)
    bridge = LocalBridge(host=args.host, port=args.port)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    main()
