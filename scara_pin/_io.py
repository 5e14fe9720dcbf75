"""Atomic file output: every file scara-pin writes appears whole or not at all.

A file is written to a temporary name in its own directory (same file system), flushed and
fsynced, then renamed into place with :func:`os.replace`, which POSIX makes atomic: a reader, a
crash (SIGKILL) or a full disk mid-write leaves either the old file or the new one, never a
truncated one; the temporary file is removed when the write fails. The standard library has
:func:`os.replace` and :mod:`tempfile` but no one call that does the whole dance.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import BinaryIO


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike[str]) -> Iterator[BinaryIO]:
    """A binary file to write that replaces ``path`` only when the block ends without error.

    Args:
        path: the destination; its directory must exist.

    Yields:
        The open temporary file (binary mode).

    Raises:
        OSError: the directory is missing or not writable, the disk is full, … (the
            destination is left as it was).
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (module docstring); returns the path."""
    with atomic_open(path) as handle:
        handle.write(data)
    return Path(path)


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically (module docstring); returns the path."""
    return write_bytes(path, text.encode("utf-8"))


def write_with(path: str | os.PathLike[str], writer: Callable[[BinaryIO], object]) -> Path:
    """Let ``writer(handle)`` fill a temporary file, then rename it onto ``path`` atomically.

    For writers that take a file object (``Figure.savefig``, ``numpy.savez``).

    Args:
        path: the destination.
        writer: called once with the open binary temporary file.
    """
    with atomic_open(path) as handle:
        writer(handle)
    return Path(path)
