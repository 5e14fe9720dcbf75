"""Each control law's per-tick arithmetic, written once and compiled for every executor.

One module a law: :mod:`.ctc` (computed torque), :mod:`.tsm` (the terminal sliding surface,
its robust term and reaching law), :mod:`.atsm` (the adaptive TSM's parameter update). Each
function is plain Python on float64 arrays, generic in the number of joints nv and of
parameters m, and exists in two compilations (:mod:`._jit`): ``exact`` for the single-run
controllers of :mod:`scara_pin.control` on any robot, ``inline`` for the compiled batch
engine's kernel on the SCARA. The model quantities a law needs (M̂, Ĉ q̇ + Ĝ, the regressor
Y) are the executor's: Pinocchio for a single run, the closed form in the kernel.
"""

from . import _jit, tsm

# The laws call each other across files (the implicit step calls _newton's Newton), and numba
# checks each cached function against its own file only: refresh the laws' cache when any law
# file changed since it was compiled (once a process; a few file reads).
_jit.refresh_cache(tsm.surface_exact, "laws.sources.sha256", "*.nbi", _jit.digest(_jit.sources()))
