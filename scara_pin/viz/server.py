"""The meshcat server (``python -m meshcat.servers.zmqserver``) in a child process.

meshcat provides the server itself: :mod:`meshcat.servers.zmqserver` serves the viewer's page,
keeps the scene in meshcat's scene tree and forwards commands to the open pages. What it lacks,
and this module adds, is a way to start it that a library can rely on:
``meshcat.servers.zmqserver.start_zmq_server_as_subprocess`` reads the server's first lines
with no timeout (a server that hangs hangs the caller), never drains the server's stderr (which
the server writes to for every page that connects, so a long session can fill the pipe and
block it), prints to stdout when it fails and stops the server only at interpreter exit.
:func:`start_server` waits at most ``timeout``, drains the server's merged output into this
module's logger for the server's whole life, raises :class:`~scara_pin.exceptions.ViewerError`
with the output when the server fails, and returns a handle that stops the server on
:meth:`MeshcatServer.close`, at garbage collection and at exit.
"""

from __future__ import annotations

import logging
import subprocess
import sys
import threading
import weakref

from .._validation import positive_scalar
from ..exceptions import ViewerError
from ._meshcat import import_meshcat

log = logging.getLogger(__name__)


class MeshcatServer:
    """A meshcat server (``python -m meshcat.servers.zmqserver``) running in a child process.

    The server serves the viewer's web page at :attr:`web_url` and takes scene commands on
    :attr:`zmq_url`; it picks free ports itself (ZeroMQ from 6000, HTTP from 7000). Its output
    goes to this module's logger at DEBUG level. Stop it with :meth:`close` (or use it as a
    context manager); it is also stopped when garbage-collected and at interpreter exit.

    Attributes:
        zmq_url: where scene commands go, e.g. ``"tcp://127.0.0.1:6000"``.
        web_url: the page that shows the scene, e.g. ``"http://127.0.0.1:7000/static/"``.
        process: the child process.
    """

    def __init__(self, process: subprocess.Popen, zmq_url: str, web_url: str, reader: threading.Thread) -> None:
        self.process = process
        self.zmq_url = zmq_url
        self.web_url = web_url
        self._finalizer = weakref.finalize(self, _stop_process, process, reader)

    @property
    def pid(self) -> int:
        """The server's process id."""
        return self.process.pid

    @property
    def alive(self) -> bool:
        """Whether the server process is still running."""
        return self.process.poll() is None

    def close(self) -> None:
        """Stop the server (SIGTERM, then SIGKILL after 5 s); idempotent."""
        self._finalizer()

    def __enter__(self) -> MeshcatServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "running" if self.alive else f"exited {self.process.returncode}"
        return f"MeshcatServer(pid={self.pid}, web_url={self.web_url!r}, zmq_url={self.zmq_url!r}, {state})"


def _stop_process(process: subprocess.Popen, reader: threading.Thread) -> None:
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    reader.join(timeout=5.0)
    if process.stdout is not None:
        process.stdout.close()
    log.debug("meshcat server (pid %d) stopped, exit status %s", process.pid, process.returncode)


def start_server(*, timeout: float = 30.0) -> MeshcatServer:
    """Start a meshcat server in a child process and wait until it listens.

    Args:
        timeout: how long to wait for the server to report its URLs [s].

    Returns:
        The running server; its page is at ``server.web_url``.

    Raises:
        ViewerError: the server exited or did not report its URLs within ``timeout``.
        MissingDependencyError: meshcat is not installed (extra ``viz``).
    """
    timeout = positive_scalar("timeout", timeout)
    import_meshcat()
    process = subprocess.Popen(
        [sys.executable, "-u", "-m", "meshcat.servers.zmqserver"],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        # Its own session: a Ctrl-C in the terminal reaches only us, and we stop it in order.
        start_new_session=True,
    )
    urls: dict[str, str] = {}
    lines: list[str] = []
    ready = threading.Event()

    def read() -> None:  # drains the pipe for the server's whole life, so that it never blocks
        for line in process.stdout:
            line = line.rstrip("\n")
            key, sep, value = line.partition("=")
            if sep and key in ("zmq_url", "web_url") and not ready.is_set():
                urls[key] = value
                if len(urls) == 2:
                    ready.set()
            else:
                if not ready.is_set():
                    lines.append(line)
                log.debug("meshcat server: %s", line)
        ready.set()  # EOF: the server exited

    reader = threading.Thread(target=read, name=f"meshcat-server-{process.pid}", daemon=True)
    reader.start()
    if not ready.wait(timeout) or len(urls) < 2:
        _stop_process(process, reader)
        output = "\n".join(lines[-20:])
        reason = (
            f"the server exited with status {process.returncode}"
            if len(urls) < 2 and process.returncode not in (None, -15)
            else f"the server did not report its URLs within {timeout:g} s"
        )
        raise ViewerError(None, f"{reason}; its output: {output or '(none)'}")
    server = MeshcatServer(process, urls["zmq_url"], urls["web_url"], reader)
    log.info("meshcat server (pid %d) serving %s, commands on %s", process.pid, server.web_url, server.zmq_url)
    return server


__all__ = ["MeshcatServer", "start_server"]
