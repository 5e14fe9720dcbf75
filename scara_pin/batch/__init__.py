"""The same plant and laws for many plants at once: the batched simulator, on numpy or compiled (numba).

:func:`~scara_pin.batch.simulate.simulate_batch` runs one control law on B SCARA plants
(:class:`~scara_pin.batch.simulate.BatchPlants`) on the closed-form dynamics
(:mod:`~scara_pin.batch.dynamics`), the batched laws built from the single-run controllers
(:mod:`~scara_pin.batch.control`, :mod:`~scara_pin.batch.adaptive`,
:mod:`~scara_pin.batch.implicit`), the window metrics accumulated tick by tick
(:mod:`~scara_pin.batch.metrics`), on numpy over B or on the compiled engine
(:mod:`~scara_pin.batch.numba_engine` and its ``_numba_*`` kernels). It imports the single-run
simulator's pieces (:mod:`scara_pin.sim`), never the other way round (docs/batched.md).
"""

from .simulate import BatchNoise, BatchPlants, BatchResult, simulate_batch

__all__ = ["BatchNoise", "BatchPlants", "BatchResult", "simulate_batch"]
