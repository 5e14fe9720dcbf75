"""The meshcat server in a child process: on this machine only, isolated, dying with its parent.

meshcat provides the server itself (``meshcat.servers.zmqserver``: it serves the viewer's page,
keeps the scene in meshcat's scene tree and forwards commands to the open pages). What it lacks,
and this module adds, is a way to start it that a library can rely on and that exposes nothing:

- **Isolated from the working directory.** ``python -m meshcat.servers.zmqserver`` puts the
  working directory first on ``sys.path``, so a ``meshcat/`` package where the user stands
  would run. The server runs as ``python -I`` (isolated mode: neither the working directory nor
  the script's directory on ``sys.path``, no ``PYTHON*`` variables, no user site), executing
  :mod:`scara_pin.viz._server_main` by its path, in an empty temporary directory (removed when
  the server stops). The directories from which this process imported meshcat and its
  dependencies are appended to the server's ``sys.path`` (never the working directory), so
  that a user-site install keeps working.
- **Bound to one host, 127.0.0.1 by default.** meshcat's server has no host option and listens
  on every interface; ours listens on ``host`` only, and its URL names it. The ZeroMQ command
  port is always on 127.0.0.1. Any other host makes the scene reachable from the network
  (:func:`is_loopback` tells); ``scara-pin view --host`` warns about it.
- **Dies with its parent**, SIGKILL included: ``PR_SET_PDEATHSIG`` on Linux, and everywhere
  the end of the stdin pipe this process holds (see :mod:`scara_pin.viz._server_main`).
- **Bounded waits and drained output.** ``meshcat.servers.zmqserver.start_zmq_server_as_subprocess``
  reads the server's first lines with no timeout, never drains its stderr (which the server
  writes to for every page that connects, so the pipe can fill and block it), prints to stdout
  when it fails and stops the server only at exit. :func:`start_server` waits at most
  ``timeout``, drains the server's merged output into this module's logger for the server's
  whole life, raises :class:`~scara_pin.exceptions.ViewerError` with the output when the server
  fails, and returns a handle that stops the server on :meth:`MeshcatServer.close`, at garbage
  collection and at exit.
"""

from __future__ import annotations

import ipaddress
import logging
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import weakref
from pathlib import Path

from .._validation import positive_scalar
from ..exceptions import InvalidInputError, ViewerError
from ._meshcat import import_meshcat, import_module
from ._server_main import WORKDIR_PREFIX

log = logging.getLogger(__name__)

#: The host the server listens on unless told otherwise: this machine only.
DEFAULT_HOST = "127.0.0.1"

_LAUNCHER = Path(__file__).with_name("_server_main.py")
# The modules the server imports; the directories they come from are on its sys.path.
_SERVER_MODULES = ("meshcat", "tornado", "zmq", "umsgpack")


def validate_host(host: str, *, argument: str = "host") -> str:
    """The address the server may listen on: an IPv4 address, e.g. 127.0.0.1 or 0.0.0.0.

    Args:
        host: the address, as text.
        argument: the argument's name, for the error message.

    Returns:
        The address in its normal form.

    Raises:
        InvalidInputError: not an IPv4 address (host names and IPv6 are not supported).
    """
    try:
        address = ipaddress.ip_address(str(host))
    except ValueError:
        address = None
    if not isinstance(address, ipaddress.IPv4Address):
        raise InvalidInputError(
            argument, host, "an IPv4 address, e.g. 127.0.0.1 (this machine) or 0.0.0.0 (every interface)"
        )
    return str(address)


def is_loopback(host: str) -> bool:
    """Whether a server on ``host`` (an IPv4 address) is reachable from this machine only.

    Args:
        host: the address.

    Returns:
        True for 127.0.0.0/8.
    """
    return ipaddress.ip_address(validate_host(host)).is_loopback


class MeshcatServer:
    """A meshcat server running in a child process (see the module docstring).

    The server serves the viewer's web page at :attr:`web_url` and takes scene commands on
    :attr:`zmq_url`; it picks free ports itself (ZeroMQ from 6000, HTTP from 7000). Its output
    goes to this module's logger at DEBUG level. Stop it with :meth:`close` (or use it as a
    context manager); it is also stopped when garbage-collected and at interpreter exit, and
    it stops by itself when this process dies.

    Attributes:
        zmq_url: where scene commands go, e.g. ``"tcp://127.0.0.1:6000"``.
        web_url: the page that shows the scene, e.g. ``"http://127.0.0.1:7000/static/"``.
        host: the address the web server listens on.
        process: the child process.
    """

    def __init__(
        self,
        process: subprocess.Popen,
        zmq_url: str,
        web_url: str,
        reader: threading.Thread,
        *,
        host: str,
        workdir: str,
    ) -> None:
        self.process = process
        self.zmq_url = zmq_url
        self.web_url = web_url
        self.host = host
        self._finalizer = weakref.finalize(self, _stop_process, process, reader, workdir)

    @property
    def pid(self) -> int:
        """The server's process id."""
        return self.process.pid

    @property
    def alive(self) -> bool:
        """Whether the server process is still running."""
        return self.process.poll() is None

    @property
    def loopback(self) -> bool:
        """Whether the server is reachable from this machine only."""
        return is_loopback(self.host)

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


def _stop_process(process: subprocess.Popen, reader: threading.Thread, workdir: str) -> None:
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    reader.join(timeout=5.0)
    for pipe in (process.stdin, process.stdout):
        if pipe is not None:
            pipe.close()
    shutil.rmtree(workdir, ignore_errors=True)
    log.debug("meshcat server (pid %d) stopped, exit status %s", process.pid, process.returncode)


def _server_sys_path() -> list[str]:
    """Where this process found the server's modules: appended to the server's sys.path."""
    here = os.path.realpath(os.getcwd())
    dirs: list[str] = []
    for name in _SERVER_MODULES:
        module = import_module(name)
        top = Path(module.__file__).resolve().parent
        root = str(top.parent if top.name == name else top)  # a package's parent, a module's dir
        if root != here and root not in dirs:
            dirs.append(root)
    return dirs


def _command(host: str) -> list[str]:
    command = [sys.executable, "-I", "-u", str(_LAUNCHER), "--web-host", host, "--parent", str(os.getpid())]
    for directory in _server_sys_path():
        command += ["--sys-path", directory]
    return command


def start_server(*, host: str = DEFAULT_HOST, timeout: float = 30.0) -> MeshcatServer:
    """Start a meshcat server in a child process and wait until it listens.

    Args:
        host: the IPv4 address the web page is served on: 127.0.0.1 (default) is this machine
            only; any other address (0.0.0.0: every interface) makes the scene reachable from
            the network.
        timeout: how long to wait for the server to report its URLs [s].

    Returns:
        The running server; its page is at ``server.web_url``.

    Raises:
        InvalidInputError: ``host`` is not an IPv4 address.
        ViewerError: the server exited or did not report its URLs within ``timeout``.
        MissingDependencyError: meshcat is not installed (extra ``viz``).
    """
    host = validate_host(host)
    timeout = positive_scalar("timeout", timeout)
    import_meshcat()
    command = _command(host)
    workdir = tempfile.mkdtemp(prefix=WORKDIR_PREFIX)
    try:
        process = subprocess.Popen(
            command,
            cwd=workdir,
            stdin=subprocess.PIPE,  # we hold its write end: at its end of file the server stops
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            # Its own session: a Ctrl-C in the terminal reaches only us, and we stop it in order.
            start_new_session=True,
        )
    except BaseException:
        shutil.rmtree(workdir, ignore_errors=True)
        raise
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
        _stop_process(process, reader, workdir)
        output = "\n".join(lines[-20:])
        reason = (
            f"the server exited with status {process.returncode}"
            if len(urls) < 2 and process.returncode not in (None, -15)
            else f"the server did not report its URLs within {timeout:g} s"
        )
        raise ViewerError(None, f"{reason}; its output: {output or '(none)'}")
    server = MeshcatServer(process, urls["zmq_url"], urls["web_url"], reader, host=host, workdir=workdir)
    log.info("meshcat server (pid %d) serving %s, commands on %s", process.pid, server.web_url, server.zmq_url)
    return server


__all__ = ["DEFAULT_HOST", "MeshcatServer", "is_loopback", "start_server", "validate_host"]
