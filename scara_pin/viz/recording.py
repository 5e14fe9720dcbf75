"""Where meshcat commands go: a recorded scene (always), a live server (if any), a static page.

meshcat provides the pieces this module is built from: the commands and their msgpack
encoding (``command.lower()``, ``umsgpack``), the scene tree its server keeps
(:mod:`meshcat.servers.tree`: one node per path holding its object, properties, transform),
the viewer's JavaScript bundle (``meshcat/viewer/dist/main.min.js``, three.js included) and the
window protocol that ``meshcat.Visualizer`` sends through (``send``, ``get_scene``, ``close``).
:class:`SceneWindow` is such a window, so ``meshcat.Visualizer(window=...)`` and everything
built on it (Pinocchio's ``MeshcatVisualizer``) work unchanged, ``Visualizer.static_html()``
included. What meshcat lacks, and this module adds:

- **A scene without a server.** meshcat's static-HTML export (``Visualizer.static_html``) asks a
  running server for its tree; :class:`SceneRecorder` keeps the same tree in-process, so a scene
  can be exported offline and needs no child process.
- **Animations replayed last.** The server stores an animation at the root of its tree and so
  replays it first, before the objects it moves exist (the browser then animates nothing);
  the recorder replays it after every node.
- **The last value of a property only.** The server appends every ``set_property``; the
  recorder keeps one message per (node, property), so a camera moved a hundred times replays once.
- **Timeouts.** meshcat's ``ViewerWindow`` waits forever for a server that has gone away and
  prints its URL to stdout; :class:`SceneWindow` gives up after ``timeout`` with a
  :class:`~scara_pin.exceptions.ViewerError` and logs instead.
- **A page that is self-contained and says when it is ready.** The server's page replays the
  scene through ``fetch("data:...")`` promises (no order, no signal when done) and inlines the
  bundle without escaping ``</script``; :func:`static_html` replays the messages in order,
  synchronously, then sets ``window.scaraPin = {..., ready: true}``, and escapes the bundle.
"""

from __future__ import annotations

import base64
import html as _html
import json
import logging
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .._io import write_bytes
from ..exceptions import InvalidInputError, ViewerError
from ._meshcat import import_meshcat, import_module
from .limits import check_page

if TYPE_CHECKING:
    from meshcat.commands import Delete, SetAnimation, SetObject, SetProperty, SetTransform

log = logging.getLogger(__name__)

# XML namespace names: identifiers that pages pass to createElementNS, never fetched.
_NAMESPACE_PREFIXES = ("http://www.w3.org/",)


class SceneRecorder:
    """The scene as meshcat's server keeps it (a :mod:`meshcat.servers.tree` tree), in-process.

    Per scene path: the last object, the last value of each property, the last transform;
    and the last animation, kept apart so that :meth:`messages` replays it after the nodes.
    """

    def __init__(self) -> None:
        import_meshcat()
        self._tree_module = import_module("meshcat.servers.tree")
        self._umsgpack = import_module("umsgpack")
        self._tree = self._tree_module.SceneTree()
        self._animation: bytes | None = None

    def record(self, kind: str, path: Sequence[str], packed: bytes, prop: str | None = None) -> None:
        """Record one command: its type, scene path (as parts), msgpack bytes and property name."""
        path = [p for p in path if p]
        if kind == "set_animation":
            self._animation = packed
            return
        if kind == "delete":
            if not path:
                self._tree, self._animation = self._tree_module.SceneTree(), None
            else:
                self._tree_module.find_node(self._tree, path[:-1]).pop(path[-1], None)
            return
        node = self._tree_module.find_node(self._tree, path)
        if kind == "set_object":
            node.object, node.properties = packed, []
        elif kind == "set_property":  # the last value of each property wins: keep only that one
            unpack = self._umsgpack.unpackb
            node.properties = [p for p in node.properties if unpack(p).get("property") != prop] + [packed]
        elif kind == "set_transform":
            node.transform = packed

    def messages(self) -> list[bytes]:
        """The recorded scene as meshcat messages, in replay order (the animation last)."""
        out: list[bytes] = []
        for node in self._tree_module.walk(self._tree):
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties)
            if node.transform is not None:
                out.append(node.transform)
        if self._animation is not None:
            out.append(self._animation)
        return out

    def size(self) -> int:
        """The recorded scene's size: the msgpack bytes of :meth:`messages` [bytes]."""
        return sum(len(m) for m in self.messages())


class SceneWindow:
    """A ``meshcat.visualizer.ViewerWindow`` that records the scene and forwards it to a server.

    Args:
        zmq_url: the server's ZeroMQ URL, or None for a recorded scene only.
        timeout: how long to wait for each answer of the server [s].

    Attributes:
        recorder: the recorded scene.
        zmq_url: as given.
        web_url: the server's page (asked from the server), or None.
    """

    def __init__(self, zmq_url: str | None, timeout: float) -> None:
        self.recorder = SceneRecorder()
        self._umsgpack = import_module("umsgpack")
        self.zmq_url = zmq_url
        self.web_url: str | None = None
        self._timeout_ms = int(timeout * 1000)
        self._socket = None
        if zmq_url is not None:
            self._connect()
            self.web_url = self._request([b"url"]).decode()
            # The server mishandles the first scene command on a socket that asked for the URL
            # before a browser connected; meshcat's own client reconnects here too.
            self._connect()

    def _connect(self) -> None:
        zmq = import_module("zmq")
        if self._socket is not None:
            self._socket.close(linger=0)
        sock = zmq.Context.instance().socket(zmq.REQ)
        sock.setsockopt(zmq.LINGER, 0)
        sock.setsockopt(zmq.RCVTIMEO, self._timeout_ms)
        sock.setsockopt(zmq.SNDTIMEO, self._timeout_ms)
        sock.connect(self.zmq_url)
        self._socket = sock

    def _request(self, frames: list[bytes]) -> bytes:
        zmq = import_module("zmq")
        if self._socket is None:
            raise ViewerError(self.zmq_url, "the viewer is closed")
        try:
            self._socket.send_multipart(frames)
            return self._socket.recv()
        except zmq.Again:
            self.close()
            raise ViewerError(
                self.zmq_url, f"no answer from the meshcat server within {self._timeout_ms / 1000:g} s"
            ) from None

    @property
    def live(self) -> bool:
        """Whether commands are forwarded to a server."""
        return self._socket is not None

    def send(self, command: SetObject | SetTransform | Delete | SetProperty | SetAnimation) -> None:
        """Record a meshcat command and, if live, send it to the server (meshcat's window API).

        Args:
            command: one of ``meshcat.commands``' scene commands (anything with ``lower()``
                giving meshcat's message dict).

        Raises:
            ViewerError: the server did not answer in time, or refused the command.
        """
        data = command.lower()
        kind, path = data["type"], data["path"]
        packed = self._umsgpack.packb(data)
        self.recorder.record(kind, path.split("/"), packed, data.get("property"))
        if self._socket is not None:
            reply = self._request([kind.encode(), path.encode(), packed])
            if reply != b"ok":
                raise ViewerError(self.zmq_url, f"the server refused {kind} {path}: {reply.decode(errors='replace')}")

    def messages(self) -> list[bytes]:
        """The recorded scene (see :meth:`SceneRecorder.messages`)."""
        return self.recorder.messages()

    def get_scene(self, *, title: str = "MeshCat", info: dict[str, Any] | None = None) -> str:
        """The recorded scene as a static page (``meshcat.Visualizer.static_html()`` calls this)."""
        return static_html(self.messages(), title=title, info=info or {})

    def get_image(self, *args: Any) -> None:  # pragma: no cover - meshcat API we do not support
        """Refuse to capture an image (meshcat's ``Visualizer.get_image`` calls this).

        Raises:
            ViewerError: always: image capture is not supported; take a browser screenshot.
        """
        raise ViewerError(self.zmq_url, "image capture is not supported; take a browser screenshot")

    def open(self) -> None:  # pragma: no cover - needs a desktop
        """Open the server's page in a web browser, if there is a server."""
        import webbrowser

        if self.web_url:
            webbrowser.open(self.web_url, new=2)

    def close(self) -> None:
        """Disconnect from the server (the recorded scene is kept); idempotent."""
        if self._socket is not None:
            self._socket.close(linger=0)
            self._socket = None


def _bundle() -> Path:
    return Path(import_meshcat().__file__).parent / "viewer" / "dist" / "main.min.js"


def viewer_script_size() -> int:
    """The size of meshcat's bundled viewer, which every page inlines [bytes] (0 if missing)."""
    path = _bundle()
    return path.stat().st_size if path.is_file() else 0


def viewer_script() -> str:
    r"""The JavaScript of meshcat's bundled viewer (three.js included), for an inline ``<script>``.

    Returns:
        The script, every ``</script`` escaped as ``<\/script``.

    Raises:
        ViewerError: meshcat's bundled ``main.min.js`` is missing (a broken install).
    """
    path = _bundle()
    if not path.is_file():
        raise ViewerError(None, f"meshcat's bundled viewer {path} is missing; reinstall meshcat")
    # Inline <script> content must not close the element early; "<\/" is "</" in JavaScript.
    return re.sub(r"</(script)", r"<\\/\1", path.read_text(encoding="utf-8"), flags=re.I)


def static_html(messages: Sequence[bytes], *, title: str, info: dict[str, Any]) -> str:
    """One self-contained page that replays ``messages`` (meshcat's msgpack commands) on load.

    The page inlines :func:`viewer_script`, replays the messages in order, then sets
    ``window.scaraPin`` to ``info`` plus ``{ready: true, commands: len(messages)}``.

    Args:
        messages: meshcat's msgpack commands, in the order to replay them.
        title: the page's ``<title>``.
        info: plain data for ``window.scaraPin`` (for tests and scripts reading the page).

    Returns:
        The HTML text.
    """
    commands = json.dumps([base64.b64encode(m).decode("ascii") for m in messages])
    info_json = json.dumps(info).replace("</", "<\\/")
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{_html.escape(title)}</title>
<style>
  body {{ margin: 0; }}
  #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{viewer_script()}
</script>
<script>
// The scene, replayed in order: meshcat messages (msgpack), base64-encoded. No server needed.
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = {commands};
  for (var i = 0; i < commands.length; i++) {{
    var text = atob(commands[i]);
    var bytes = new Uint8Array(text.length);
    for (var j = 0; j < text.length; j++) bytes[j] = text.charCodeAt(j);
    viewer.handle_command_bytearray(bytes);
  }}
  window.scaraPin = Object.assign({info_json}, {{ready: true, commands: commands.length}});
}})();
</script>
</body>
</html>
"""


def write_page(path: str | os.PathLike[str], text: str) -> Path:
    """Write a page atomically (:mod:`scara_pin._io`), creating its directory; at most 100 MB.

    Args:
        path: the HTML file to write (not a directory).
        text: the page.

    Returns:
        The path written.

    Raises:
        InvalidInputError: an empty path, a directory, an unwritable place (argument ``path``),
            or a page past :data:`~scara_pin.viz.limits.MAX_PAGE_BYTES` (argument ``page``).
    """
    if not str(path):
        raise InvalidInputError("path", str(path), "an HTML file to write", "the path is empty")
    path = Path(path)
    if path.is_dir():
        raise InvalidInputError("path", str(path), "an HTML file to write", "it is a directory")
    data = text.encode("utf-8")
    check_page(len(data), estimated=False)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return write_bytes(path, data)
    except OSError as exc:
        reason = f"{type(exc).__name__}: {exc.strerror or exc}"
        raise InvalidInputError("path", str(path), "a writable HTML file", reason) from None


def external_urls(html: str) -> list[str]:
    """The network references of a page: ``http(s)://`` URLs and protocol-relative sources.

    XML namespace names (``http://www.w3.org/...``, which pages pass to ``createElementNS``
    and browsers never fetch) are not references and are left out.

    Args:
        html: the page's text.

    Returns:
        The distinct references, sorted; empty for a self-contained page.
    """
    found = set(re.findall(r"https?://[^\s\"'<>`)\\]+", html))
    found |= set(re.findall(r"""(?:src|href)\s*=\s*["']?(//[^\s"'>]+)""", html, flags=re.I))
    found |= set(re.findall(r"""url\(\s*["']?(//[^\s"')]+)""", html, flags=re.I))
    return sorted(u for u in found if not u.startswith(_NAMESPACE_PREFIXES))


__all__ = [
    "SceneRecorder",
    "SceneWindow",
    "external_urls",
    "static_html",
    "viewer_script",
    "viewer_script_size",
    "write_page",
]
