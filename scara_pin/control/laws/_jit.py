"""The two compilations of a law's arithmetic: one source, two executors (no numba import here).

A law's per-tick arithmetic is written once, as plain Python functions on float64 arrays
(loops over the joints and the parameters, generic in nv and in the parameter count m), and
compiled twice by numba:

* :func:`exact` for the single-run controller, called from Python each tick: cached on disk,
  no fast-math licence at all, so every operation is the IEEE operation the source writes
  (the law's bits do not depend on FMA contraction);
* :func:`inline` for the batch engine's kernel, inlined into it when the kernel is built
  (``inline="always"``: calling instead of inlining cost ×0.65–0.86, docs/batched.md), under
  the kernel's own options (the kernel's ``fastmath={"contract"}`` then applies: a·b + c may
  be one FMA there). Not cached by itself: the kernel's cache holds it, and is refreshed when
  a law module changes (:func:`scara_pin.batch.numba_engine.sources_digest`).

So the two executors run the same formulas in the same order and may differ only by the
kernel's FMA roundings, as they did before the laws were shared.
"""

from __future__ import annotations

import hashlib
import logging
import os
from collections.abc import Callable, Iterable
from pathlib import Path

import numba as nb

_log = logging.getLogger(__name__)

#: The options of the single-run compilation: cached, numpy's error model (a division by zero
#: gives ±inf or NaN instead of raising: the simulator stops on a non-finite torque, naming it).
EXACT = {"cache": True, "error_model": "numpy"}
#: The options of the compiled engine and of the functions both executors call compiled apart
#: (the implicit step, :mod:`.implicit`): cached; ``fastmath={"contract"}``, so LLVM may fuse
#: a·b + c into one FMA (a rounding less) and takes no other fast-math licence (NaN and inf
#: still reach the divergence checks); numpy's error model (±inf or NaN, never an exception).
FAST = {"contract"}
STEP = {"cache": True, "fastmath": FAST, "error_model": "numpy"}


def exact(fn: Callable) -> Callable:
    """``fn`` compiled for the single-run controllers (module docstring)."""
    return nb.njit(**EXACT)(fn)


def inline(fn: Callable) -> Callable:
    """``fn`` compiled for inlining into the batch kernel (module docstring)."""
    return nb.njit(inline="always", error_model="numpy")(fn)


def digest(sources: Iterable[Path], extra: object = ()) -> str:
    """SHA-256 of the files ``sources`` (name and content, in order), ``repr(extra)`` and numba's version."""
    h = hashlib.sha256()
    for path in sources:
        h.update(path.name.encode() + b"\0" + path.read_bytes())
    h.update(repr((extra, nb.__version__)).encode())
    return h.hexdigest()


_refreshed: set[tuple[str, str]] = set()


def refresh_cache(dispatcher: object, stamp_name: str, pattern: str, sources_digest: str) -> None:
    """Empty a disk cache of numba's if what it was compiled from has changed, once a process.

    Numba checks a cached function against its own file only, not against the functions it
    calls or inlines from other files, nor the module constants it read: a change there would
    load stale machine code. So a stamp beside the index files, in ``dispatcher``'s cache
    directory, holds ``sources_digest`` (:func:`digest` of everything the cached code was built
    from); when it differs, the index files matching ``pattern`` there are deleted (numba then
    compiles and saves anew) and the stamp rewritten (a temporary file renamed into place).
    """
    where = getattr(getattr(dispatcher, "_cache", None), "_cache_path", None)
    if where is None or (where, stamp_name) in _refreshed:
        return
    stamp = Path(where) / stamp_name
    try:
        old = stamp.read_text().strip() if stamp.is_file() else None
        if old != sources_digest:
            for index in Path(where).glob(pattern):
                index.unlink(missing_ok=True)
            stamp.parent.mkdir(parents=True, exist_ok=True)
            tmp = stamp.with_name(f".{stamp.name}.{os.getpid()}.tmp")
            tmp.write_text(sources_digest + "\n")
            os.replace(tmp, stamp)
    except OSError as exc:  # a read-only cache: numba recompiles what it cannot save; say so once
        _log.warning("numba cache %s not refreshed (%s): stale compiled code may be loaded", where, exc)
    _refreshed.add((where, stamp_name))


def sources() -> list[Path]:
    """The law modules' files, sorted: what every compiled law function may depend on."""
    return sorted(Path(__file__).parent.glob("*.py"))
