"""The two compilations of a law's arithmetic: one source, two executors (numba's options in one place).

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

The acceleration-form laws (:mod:`scara_pin.control.acceleration`: a law that gives the
nominal loop's acceleration a, the executor's model turning it into τ = M̂ a + Ĉ q̇ + Ĝ) are
small loops over the joints and are compiled differently: :func:`small` (no cache, ≈ 0.3 s
a law in each process, so an edited law is never stale) for the single run, and
:func:`c_step`, a C function around that same compilation, which the kernel calls by address
(``_numba_ccall``). The kernel therefore compiles once for every such law, a user's own
included, and a law costs its own fraction of a second; the two executors run the law's
bits identically (no fast-math on either side).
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


def small(fn: Callable) -> Callable:
    """``fn`` compiled for a small law's single run and its C step: no cache, no fast-math (module docstring)."""
    return nb.njit(error_model="numpy")(fn)


#: The C signature of an acceleration-form law's step (:func:`c_step`): the pointers to e = q − q_d,
#: q̇, q̇_d, q̈_d (n,), the parameters (k, n), the state (ns, n); T [s]; n, k, ns; the pointer to a (n,).
_PTR = nb.types.CPointer(nb.types.float64)
STEP_SIGNATURE = nb.types.int64(*(_PTR,) * 6, nb.types.float64, *(nb.types.int64,) * 3, _PTR)


def c_step(step: Callable) -> object:
    """A numba ``cfunc`` that runs the compiled ``step(e, v, vd, ad, params, state, dt, out)`` on pointers.

    ``step`` is a law's :func:`small` compilation, called as it is (the same machine code as the
    single run's); the cfunc returns 1. Compiled in each process that asks (≈ 0.5 s), not cached:
    a closure's cache key would hold the dispatcher, which numba pickles with a fresh identity each
    process, so the entry would never be found again.
    """

    def c_law(pe, pv, pvd, pad, pp, ps, dt, n, k, ns, pout):  # noqa: ANN001, ANN202
        step(
            nb.carray(pe, n), nb.carray(pv, n), nb.carray(pvd, n), nb.carray(pad, n),
            nb.carray(pp, (k, n)), nb.carray(ps, (ns, n)), dt, nb.carray(pout, n),
        )  # fmt: skip
        return 1

    return nb.cfunc(STEP_SIGNATURE, error_model="numpy")(c_law)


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


#: The law modules whose functions numba caches on disk (:func:`exact`, :func:`inline`, the
#: implicit step) and the kernel inlines: what a cached law function may depend on. The
#: acceleration-form laws' modules are not here: they are compiled in each process, never cached.
CACHED = ("_jit.py", "_newton.py", "atsm.py", "ctc.py", "implicit.py", "tsm.py")


def sources() -> list[Path]:
    """The cached law modules' files (:data:`CACHED`), sorted: what every cached law function may depend on."""
    here = Path(__file__).parent
    return [here / name for name in CACHED]
