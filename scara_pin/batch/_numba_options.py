"""The compile options every function of the compiled engine shares: the laws' (:mod:`scara_pin.control.laws._jit`).

* ``cache``: machine code kept on disk beside the sources (``__pycache__``, or
  ``NUMBA_CACHE_DIR``), checked against them by :func:`scara_pin.batch.numba_engine.refresh_cache`.
* ``fastmath={"contract"}``: LLVM may fuse a·b + c into one FMA (a rounding less); no other
  fast-math licence, so NaN and inf still reach the divergence checks.
* ``error_model="numpy"``: a division by zero gives ±inf or NaN, as numpy's, instead of raising
  ZeroDivisionError. The kernels raise nothing: a non-finite torque or state is a divergence
  they record (the plant's time, joint and reason). The parallel kernel's loop body was
  compiled so already (numba compiles a ``prange`` body with numpy's model); the implicit
  step's functions, compiled apart, now are too.
"""

from ..control.laws._jit import FAST, STEP

JIT = STEP  # one set of options for the engine and the laws' compiled-apart steps

__all__ = ["FAST", "JIT"]
