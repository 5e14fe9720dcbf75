"""Output files and directories: atomic writes, and a manifest that says whether a run finished.

**Files.** :func:`write_file` writes through :mod:`scara_pin._io` (temporary name in the same
directory, fsync, :func:`os.replace`): a crash or a full disk leaves the old file or the new
one, never a truncated one. It adds two things :func:`~scara_pin._io.atomic_open` lacks: the
file gets the permissions an ordinary ``open(path, "w")`` would give it (the existing file's
mode, else ``0o666`` minus the umask; :func:`tempfile.mkstemp` makes ``0o600``), and an
:class:`OSError` names the destination rather than the temporary file.

**Directories.** A run's output directory carries ``manifest.json``::

    {"tool": "scara-pin", "format": 1, "status": "incomplete" | "complete",
     "version": ..., "python": ..., "pin": ..., "numpy": ...,
     "settings": {...}, "started": "<UTC ISO 8601>", "finished": "<UTC ISO 8601>" | null,
     "files": {"results.json": {"sha256": "...", "size": 1234}, ...}}

:func:`begin` writes it first, as ``"incomplete"``; :meth:`Manifest.write` writes a file and
records its SHA-256 and size (rewriting the manifest, still ``"incomplete"``, so that a killed
run leaves a manifest that vouches for what it finished); :meth:`Manifest.finish` rewrites it
last as ``"complete"``. :func:`verify` reads a directory back and reports every problem: no
manifest, an unreadable one, ``"incomplete"``, a listed file missing or with another hash or
size, a file the manifest does not list, a temporary file left by an interrupted write.
:func:`check_file` is the check for a reader of one file (``SimulationResult.load``): a file
whose directory has a manifest must be listed in it, with its hash, and the run complete; a file
in a directory without a manifest is a lone file, not an output directory, and is not checked.

**Reading back.** Whatever is read back is untrusted: :func:`read_json` parses strict JSON of at
most a given size and :data:`MAX_JSON_DEPTH` levels of nesting (checked by a scan before the
parser, which recurses once per level: a 100,000-deep document raised RecursionError), and the
manifest is read only up to :data:`MAX_MANIFEST_BYTES`; beyond either it is "unreadable".

Strict JSON (:mod:`scara_pin._json`) throughout. ``scara-pin reproduce`` writes its directory
through this module, ``scara-pin verify DIR`` calls :func:`verify`, and the later studies use
the same manifest.
"""

from __future__ import annotations

import datetime
import errno
import hashlib
import importlib.metadata
import os
import platform
import re
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

from . import _io
from . import _json as strict_json
from .exceptions import InvalidInputError

#: The manifest's file name inside an output directory.
MANIFEST = "manifest.json"
#: The manifest's format version (bumped when its keys change meaning).
FORMAT = 1
#: Largest ``manifest.json`` read back [bytes]: a run's manifest is a few hundred bytes a file
#: (a 10,000-file study's is ≈ 1.5 MB); a larger one is reported unreadable, not parsed.
MAX_MANIFEST_BYTES = 64 * 2**20
#: Deepest nesting of a JSON document read back (a manifest is 4 levels plus its settings').
MAX_JSON_DEPTH = 64
#: Strings (skipped whole) and brackets of a JSON text, for the depth scan of :func:`read_json`.
_JSON_TOKENS = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"|[\[\]{}]')
#: A temporary file of :func:`scara_pin._io.atomic_open` (``.<name>.<random>.tmp``).
_TEMPORARY = re.compile(r"^\..+\.[A-Za-z0-9_]{8}\.tmp$")


def _umask() -> int:
    """The process's umask (read from /proc on Linux; else set and restored at once)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _destination_error(exc: OSError, path: Path) -> OSError:
    """The same error, naming the destination (not the temporary file, nor nothing)."""
    return OSError(exc.errno, exc.strerror or str(exc), str(path))


def write_file(path: str | os.PathLike[str], data: bytes | str | Callable[[BinaryIO], object]) -> Path:
    """Write a file atomically (module docstring), with ordinary permissions; returns its path.

    Args:
        path: the destination; its directory must exist.
        data: the bytes, or text (written as UTF-8), or a writer called with the open binary
            temporary file (``lambda f: fig.savefig(f, format="png")``).

    Raises:
        OSError: the directory is missing or not writable, the disk is full, …; ``filename``
            is ``path``, and ``path`` is left as it was.
    """
    path = Path(path)
    try:
        mode = path.stat().st_mode & 0o7777
    except OSError:
        mode = 0o666 & ~_umask()
    payload = data.encode("utf-8") if isinstance(data, str) else data

    def writer(handle: BinaryIO) -> None:
        os.fchmod(handle.fileno(), mode)
        if isinstance(payload, bytes):
            handle.write(payload)
        else:
            payload(handle)

    try:
        return _io.write_with(path, writer)
    except OSError as exc:
        raise _destination_error(exc, path) from exc


def read_json(text: str, *, max_bytes: int, max_depth: int = MAX_JSON_DEPTH) -> strict_json.JSONValue:
    """Parse untrusted strict JSON: at most ``max_bytes`` (UTF-8) and ``max_depth`` levels deep.

    The depth is found by a scan of the text's brackets (strings skipped) before
    :func:`scara_pin._json.loads` sees it, so a deep document is refused without recursion.

    Args:
        text: the document.
        max_bytes: the most bytes of its UTF-8 encoding.
        max_depth: the most levels of nested arrays and objects.

    Returns:
        The parsed value.

    Raises:
        ValueError: ``text`` is larger or deeper than the bounds (the message says which), not
            strict JSON, or not text UTF-8 can encode.
    """
    size = len(text.encode("utf-8"))  # a lone surrogate: UnicodeEncodeError, a ValueError
    if size > max_bytes:
        raise ValueError(f"{size} bytes of JSON, more than the bound {max_bytes}")
    depth = 0
    for token in _JSON_TOKENS.finditer(text):
        c = token.group()
        if c in "[{":
            depth += 1
            if depth > max_depth:
                raise ValueError(f"JSON nested more than {max_depth} levels deep (the bound)")
        elif c in "]}":
            depth -= 1
    return strict_json.loads(text)


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _versions() -> dict[str, str]:
    try:
        ours = importlib.metadata.version("scara-pin")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover - run from a source tree
        ours = "unknown"
    try:
        pin = importlib.metadata.version("pin")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover - pinocchio built from source
        pin = "unknown"
    return {"version": ours, "python": platform.python_version(), "pin": pin, "numpy": np.__version__}


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


class Manifest:
    """An output directory being written: its files, their hashes, and whether it is finished.

    Made by :func:`begin`. Attributes: ``directory`` (Path), ``settings`` (plain data),
    ``files`` (relative POSIX path → ``{"sha256", "size"}``), ``status``.
    """

    def __init__(self, directory: Path, settings: Mapping[str, object]) -> None:
        self.directory = directory
        self.settings = strict_json.check(dict(settings), "settings")
        self.files: dict[str, dict[str, object]] = {}
        self.status = "incomplete"
        self._head = {"tool": "scara-pin", "format": FORMAT, **_versions()}
        self._started = _now()
        self._finished: str | None = None

    def as_dict(self) -> dict[str, object]:
        """The manifest as plain data (what ``manifest.json`` holds)."""
        return {
            **self._head,
            "status": self.status,
            "settings": self.settings,
            "started": self._started,
            "finished": self._finished,
            "files": dict(sorted(self.files.items())),
        }

    def _save(self) -> None:
        write_file(self.directory / MANIFEST, strict_json.dumps(self.as_dict(), name=MANIFEST, indent=2) + "\n")

    def _relative(self, full: Path) -> tuple[Path, str]:
        """(full, path relative to the directory), refusing a path outside it or the manifest."""
        path = full
        try:
            rel = full.resolve().relative_to(self.directory.resolve()).as_posix()
        except ValueError:
            raise InvalidInputError("path", str(path), f"a file inside {self.directory}") from None
        if rel == MANIFEST:
            raise InvalidInputError("path", str(path), f"a file other than {MANIFEST}")
        return full, rel

    def add(self, path: str | os.PathLike[str]) -> Path:
        """Record a file already written in the directory: its SHA-256 and size.

        The manifest is rewritten (still ``"incomplete"``) so that it vouches for the file even
        if the run is killed next.

        Args:
            path: the file, as any path (absolute, or relative to the working directory,
                e.g. ``manifest.directory / "fig.png"``); it must lie in the directory.

        Returns:
            The file's path.

        Raises:
            InvalidInputError: ``path`` is outside the directory, or is the manifest itself.
            OSError: the file cannot be read, or the manifest written.
        """
        full, rel = self._relative(Path(path))
        self.files[rel] = {"sha256": _sha256(full), "size": full.stat().st_size}
        self._save()
        return full

    def write(self, name: str, data: bytes | str | Callable[[BinaryIO], object]) -> Path:
        """:func:`write_file` of ``directory / name``, then :meth:`add`; returns the path.

        Args:
            name: the file's path relative to the directory.
            data: as for :func:`write_file`.
        """
        full, _ = self._relative(self.directory / name)
        write_file(full, data)
        return self.add(full)

    def finish(self) -> Path:
        """Rewrite the manifest as ``"complete"``, last; returns its path."""
        self.status = "complete"
        self._finished = _now()
        self._save()
        return self.directory / MANIFEST


def begin(
    out: str | os.PathLike[str],
    settings: Mapping[str, object],
    *,
    keep: Mapping[str, Mapping[str, object]] | None = None,
) -> Manifest:
    """Start a run's output directory: create it, and write its manifest first, ``"incomplete"``.

    Temporary files left in it by an interrupted write (``.<name>.<random>.tmp``) are removed.
    Files of an earlier run stay until overwritten; until :meth:`Manifest.finish`,
    :func:`verify` reports them as not listed, but those in ``keep``, which the first manifest
    already lists (a resumed run's finished files: no moment, a crash or a full disk included,
    leaves a manifest on disk that lists fewer than the earlier one did).

    Args:
        out: the directory (created with its parents).
        settings: plain data describing the run (strict JSON), kept in the manifest.
        keep: files of the earlier run to list from the start (relative path → the earlier
            manifest's ``{"sha256", "size"}``, checked by the caller).

    Returns:
        The :class:`Manifest`, to :meth:`~Manifest.write` files through and
        :meth:`~Manifest.finish`.

    Raises:
        OSError: ``out`` exists and is not a directory (:class:`NotADirectoryError`), cannot
            be created, or the manifest cannot be written; ``filename`` names the path.
        InvalidInputError: ``settings`` holds a NaN, an infinity or a value JSON cannot hold.
    """
    directory = Path(out)
    if directory.exists() and not directory.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "exists and is not a directory", str(directory))
    manifest = Manifest(directory, settings)
    manifest.files.update({rel: dict(entry) for rel, entry in (keep or {}).items()})
    strict_json.dumps(manifest.as_dict(), name=MANIFEST)  # refuse bad settings before touching a file
    directory.mkdir(parents=True, exist_ok=True)
    for leftover in directory.iterdir():
        if _TEMPORARY.match(leftover.name) and leftover.is_file():
            leftover.unlink(missing_ok=True)
    manifest._save()
    return manifest


@dataclass(frozen=True, kw_only=True)
class Report:
    """What :func:`verify` found in an output directory.

    Attributes:
        directory: the directory.
        status: ``"complete"``, ``"incomplete"``, ``"missing"`` (no manifest, or no directory)
            or ``"unreadable"`` (a manifest that is not a scara-pin manifest in strict JSON).
        problems: one sentence per problem, each naming the file; empty when intact.
        files: the number of files the manifest lists.
        manifest: the parsed manifest, or None.
    """

    directory: Path
    status: str
    problems: tuple[str, ...]
    files: int = 0
    manifest: Mapping[str, object] | None = None

    @property
    def ok(self) -> bool:
        """The run finished and every file is as the manifest says, with nothing else beside it."""
        return self.status == "complete" and not self.problems


def _read_manifest(directory: Path) -> tuple[str, Mapping[str, object] | None, str]:
    """(status, manifest or None, problem or "")."""
    path = directory / MANIFEST
    if not directory.is_dir():
        return "missing", None, f"{directory}: no such directory"
    if not path.is_file():
        return "missing", None, f"{path}: no manifest (not a scara-pin output directory, or a run that never started)"
    try:
        if path.stat().st_size > MAX_MANIFEST_BYTES:
            raise ValueError(f"{path.stat().st_size} bytes, more than the bound {MAX_MANIFEST_BYTES}")
        data = read_json(path.read_text(encoding="utf-8"), max_bytes=MAX_MANIFEST_BYTES)
    except (OSError, ValueError) as exc:
        return "unreadable", None, f"{path}: unreadable ({exc})"
    files = data.get("files") if isinstance(data, dict) else None
    if (
        not isinstance(data, dict)
        or data.get("tool") != "scara-pin"
        or data.get("status") not in ("complete", "incomplete")
        or not isinstance(files, dict)
        or not all(
            isinstance(e, dict) and isinstance(e.get("sha256"), str) and isinstance(e.get("size"), int)
            for e in files.values()
        )
    ):
        return "unreadable", None, f"{path}: not a scara-pin manifest"
    return str(data["status"]), data, ""


def _walk(directory: Path) -> Iterator[Path]:
    for path in sorted(directory.rglob("*")):
        if path.is_file() or path.is_symlink():
            yield path


def verify(out: str | os.PathLike[str]) -> Report:
    """Check an output directory against its manifest.

    Args:
        out: the directory.

    Returns:
        A :class:`Report`; ``report.ok`` when the run finished, every listed file has its
        recorded size and SHA-256, and no other file (but the manifest) is there.
    """
    directory = Path(out)
    status, data, problem = _read_manifest(directory)
    if data is None:
        return Report(directory=directory, status=status, problems=(problem,))
    problems = []
    if status == "incomplete":
        problems.append(f"{directory / MANIFEST}: incomplete (the run was interrupted, or is still running)")
    listed: dict = data["files"]
    for rel, entry in sorted(listed.items()):
        path = directory / rel
        if not path.is_file():
            problems.append(f"{path}: missing (listed in the manifest)")
        elif path.stat().st_size != entry["size"]:
            problems.append(f"{path}: size {path.stat().st_size} bytes, the manifest says {entry['size']}")
        elif _sha256(path) != entry["sha256"]:
            problems.append(f"{path}: SHA-256 differs from the manifest's")
    for path in _walk(directory):
        rel = path.relative_to(directory).as_posix()
        if rel == MANIFEST or rel in listed:
            continue
        if _TEMPORARY.match(path.name):
            problems.append(f"{path}: temporary file of an interrupted write")
        else:
            problems.append(f"{path}: not listed in the manifest")
    return Report(directory=directory, status=status, problems=tuple(problems), files=len(listed), manifest=data)


def check_file(path: str | os.PathLike[str]) -> None:
    """Refuse a file whose output directory does not vouch for it (for readers of one file).

    A file beside a ``manifest.json`` must be listed in it with its size and SHA-256, and the
    run must be complete. A file with no manifest beside it is a lone file, and passes.

    Args:
        path: the file about to be read.

    Raises:
        InvalidInputError: ``argument`` is ``"path"``; the detail says what the manifest says.
    """
    path = Path(path)
    directory = path.parent
    if not (directory / MANIFEST).exists():
        return
    status, data, problem = _read_manifest(directory)
    expected = f"a file that {directory / MANIFEST} lists, with its hash, in a complete run"
    if data is None:
        raise InvalidInputError("path", str(path), expected, problem)
    entry = data["files"].get(path.name)
    if status != "complete":
        raise InvalidInputError("path", str(path), expected, "the run that wrote it is incomplete")
    if entry is None:
        raise InvalidInputError("path", str(path), expected, "the manifest does not list it")
    if not path.is_file() or path.stat().st_size != entry["size"] or _sha256(path) != entry["sha256"]:
        raise InvalidInputError("path", str(path), expected, "its size or SHA-256 differs from the manifest's")
