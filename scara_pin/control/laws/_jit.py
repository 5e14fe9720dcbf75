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

from collections.abc import Callable

import numba as nb

#: The options of the single-run compilation: cached, numpy's error model (a division by zero
#: gives ±inf or NaN instead of raising: the simulator stops on a non-finite torque, naming it).
EXACT = {"cache": True, "error_model": "numpy"}


def exact(fn: Callable) -> Callable:
    """``fn`` compiled for the single-run controllers (module docstring)."""
    return nb.njit(**EXACT)(fn)


def inline(fn: Callable) -> Callable:
    """``fn`` compiled for inlining into the batch kernel (module docstring)."""
    return nb.njit(inline="always", error_model="numpy")(fn)
