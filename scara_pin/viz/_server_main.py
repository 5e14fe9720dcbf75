"""The meshcat server's entry point: meshcat's own server, bound to one host, tied to its parent.

:mod:`scara_pin.viz.server` runs this file by its path, as
``python -I _server_main.py --web-host HOST --parent PID [--sys-path DIR ...]`` with its working
directory set to an empty temporary directory (removed by the parent when it stops the server,
by the server itself when it stops because the parent went). It imports nothing from scara_pin
(isolated mode gives it no working directory on ``sys.path``, and it needs only meshcat).

meshcat provides the server (``meshcat.servers.zmqserver.ZMQWebSocketBridge``: the tornado
application, the ZeroMQ socket, the scene tree). What it lacks, and this file adds:

- **A host for the web server.** ``python -m meshcat.servers.zmqserver`` has no host option:
  the bridge calls ``app.listen(port)``, which tornado binds to every interface (``0.0.0.0``
  and ``[::]``), while it prints ``127.0.0.1`` in its URL. Here the application listens on
  ``--web-host`` only (default ``127.0.0.1``), and the printed URL names that host. The ZeroMQ
  command socket always stays on ``127.0.0.1``: only this machine's client sends commands.
- **Host-header check.** On a loopback host, requests whose ``Host`` header is not this
  machine's address (``127.0.0.1``, ``localhost``, the host given) get 403, so that a web page
  elsewhere cannot reach the scene through DNS rebinding.
- **Death with the parent.** On Linux, ``prctl(PR_SET_PDEATHSIG, SIGUSR1)``: the kernel signals
  the server when the thread that started it ends; the handler stops the server if its parent
  process is gone (``os.getppid()`` has changed), and ignores the signal if only a thread of a
  living parent ended. Everywhere, as a fallback: the parent holds the write end of the
  server's stdin, which the kernel closes when the parent dies however it dies (SIGKILL
  included); the server stops at end of file.
"""

from __future__ import annotations

import argparse
import ctypes
import os
import signal
import sys
import threading
import warnings

_PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>
_LOOPBACK_NAMES = ("127.0.0.1", "localhost", "[::1]")
#: The prefix of the temporary working directory the parent makes for the server.
WORKDIR_PREFIX = "scara-pin-meshcat-"


def _parse(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description="meshcat's server, bound to one host (scara-pin)")
    parser.add_argument("--web-host", default="127.0.0.1", help="address the web server listens on")
    parser.add_argument("--parent", type=int, required=True, help="pid of the process the server dies with")
    parser.add_argument("--sys-path", action="append", default=[], help="directory appended to sys.path")
    return parser.parse_args(argv)


def _die_with_parent(parent: int) -> None:
    """Ask the kernel for SIGUSR1 when the parent goes (Linux); stop if it has already gone."""

    def on_parent_death(signum: int, frame: object) -> None:
        # The kernel signals once per reparenting: to another thread of a dying parent, then to
        # init. Stop once, and ignore the next signals, which would interrupt the cleanup.
        if os.getppid() != parent:  # reparented out of the parent process: it is gone
            signal.signal(signal.SIGUSR1, signal.SIG_IGN)
            raise SystemExit(0)

    signal.signal(signal.SIGUSR1, on_parent_death)
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGUSR1), 0, 0, 0) != 0:
            print(f"prctl(PR_SET_PDEATHSIG) failed: errno {ctypes.get_errno()}", file=sys.stderr)
    if os.getppid() != parent:  # the parent died before the request took effect
        raise SystemExit(0)


def _stop_at_end_of_stdin(ioloop: object) -> None:
    """Stop the server's loop when stdin (the parent's pipe) reaches end of file."""

    def watch() -> None:
        try:
            while os.read(0, 4096):
                pass
        except OSError:
            pass
        ioloop.add_callback(ioloop.stop)

    threading.Thread(target=watch, name="parent-pipe", daemon=True).start()


def _allowed_hosts(web_host: str, port: int) -> set[str] | None:
    """The ``Host`` headers served: None (any) unless the web host is a loopback address."""
    if not web_host.startswith("127."):
        return None
    names = {*_LOOPBACK_NAMES, web_host}
    return {f"{name}:{port}" for name in names} | names


def _remove_workdir() -> None:
    """Remove the working directory if it is the parent's empty temporary one."""
    here = os.getcwd()
    if os.path.basename(here).startswith(WORKDIR_PREFIX) and not os.listdir(here):
        os.rmdir(here)


def _serve(args: argparse.Namespace) -> None:
    sys.path.extend(p for p in args.sys_path if p not in sys.path)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=DeprecationWarning)  # zmq.eventloop.ioloop, at import
        from meshcat.servers import zmqserver
    import tornado.web

    web_host = args.web_host

    class Bridge(zmqserver.ZMQWebSocketBridge):
        """meshcat's bridge whose web application listens on ``web_host`` only."""

        def make_app(self) -> tornado.web.Application:
            app = super().make_app()
            listen, find_handler = app.listen, app.find_handler
            allowed: dict[str, set[str] | None] = {}

            def listen_on_host(port: int, **kwargs: object) -> object:
                server = listen(port, address=web_host, **kwargs)
                allowed["hosts"] = _allowed_hosts(web_host, port)
                return server

            def check_host(request: object, **kwargs: object) -> object:
                hosts = allowed.get("hosts")
                if hosts is not None and request.host.lower() not in hosts:
                    return app.get_handler_delegate(request, tornado.web.ErrorHandler, {"status_code": 403})
                return find_handler(request, **kwargs)

            app.listen, app.find_handler = listen_on_host, check_host
            return app

    bridge = Bridge(host="127.0.0.1")  # the ZeroMQ socket's host
    bridge.web_url = f"http://{web_host}:{bridge.fileserver_port}/static/"
    _stop_at_end_of_stdin(bridge.ioloop)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    bridge.run()


def main(argv: list[str] | None = None) -> int:
    """Serve meshcat's viewer on ``--web-host`` until the parent dies or SIGTERM arrives.

    Args:
        argv: the arguments (default ``sys.argv[1:]``).

    Returns:
        The exit status.
    """
    args = _parse(argv)
    try:  # stopped because the parent went: nobody else removes the empty working directory
        _die_with_parent(args.parent)
        _serve(args)
    except KeyboardInterrupt:
        pass
    finally:
        # Both death notices can come: the parent's pipe at end of file stops the loop, then the
        # kernel's SIGUSR1 would raise SystemExit inside the cleanup and leave the directory behind
        signal.signal(signal.SIGUSR1, signal.SIG_IGN)
        _remove_workdir()
    return 0


if __name__ == "__main__":
    sys.exit(main())
