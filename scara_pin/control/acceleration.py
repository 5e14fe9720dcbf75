"""Acceleration-form laws: the law gives the nominal loop's acceleration a, the model turns it into τ.

    τ = M̂(q) a + Ĉ(q, q̇) q̇ + Ĝ(q),     a = step(q − q_d, q̇, q̇_d, q̈_d; parameters, state)

On the nominal model the loop is then q̈ = a, joint by joint: the sliding-mode families of
the field (boundary-layer SMC, super-twisting, NFTSM, integral SMC, Gao's reaching law), the
integral-action and disturbance-observer CTCs are written in this form, each in one module of
:mod:`scara_pin.control.laws` (docs/sliding_laws.md). A model error or a disturbance enters
as a matched acceleration δ: q̈ = a + δ.

A law is its ``step``: one function of plain Python on float64 arrays, generic in the number of
joints n::

    step(e, v, vd, ad, params, state, dt, a)    # e = q − q_d, (n,); params (k, n); state (ns, n)

which reads the per-joint parameters ``params`` (row by row: gains, exponents, options as
numbers), advances the law's own ``state`` in place (row 0 is the sliding variable, written
each tick, for a law with one: :attr:`AccelerationLaw.SLIDING`) and writes a [rad/s² | m/s²].
Both executors run that one compilation (:func:`scara_pin.control.laws._jit.small`):

* the single run (:meth:`AccelerationLaw.compute`), on any robot: e from
  ``pinocchio.difference`` (the configuration manifold), τ from one RNEA call;
* the batch kernel (:mod:`scara_pin.batch.numba_engine`), on the SCARA: it calls the law's C
  step by address (:meth:`AccelerationLaw.c_address`), τ from the closed form. The kernel is
  compiled once for every such law, a user's own too (docs/laws.md, "Adding a law").

A subclass sets :attr:`FAMILY` and :attr:`STEP`, checks its gains in its constructor and hands
the parameter and initial-state arrays to :meth:`AccelerationLaw.__init__`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import ClassVar

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import real_array, real_scalar
from ..exceptions import GainError, InvalidInputError
from ..model.dynamics import rnea
from ..model.robot import Robot, as_robot
from .controller import CheckedCall, ReferencePoint, memoryless, nominal_robot
from .gains import tuned
from .laws import _jit
from .registry import StateLaw


def joint_gain(name: str, value: ArrayLike, size: int, *, allow_zero: bool = False, unit: str = "") -> np.ndarray:
    """A per-joint gain given as a scalar or a (size,) vector, as a (size,) float64 array.

    Args:
        name: the argument's name, for the message.
        value: a scalar (every joint) or one value a joint, in the gain's unit ``unit``.
        size: the number of joints nv.
        allow_zero: accept 0 (a term switched off); otherwise every entry must be > 0.
        unit: the unit, for the message.

    Raises:
        GainError: a matrix, a wrong length, a non-finite or non-positive (negative) entry.
    """
    what = "≥ 0" if allow_zero else "> 0"
    expected = f"a scalar or a ({size},) vector of finite gains {what}" + (f" [{unit}]" if unit else "")
    arr = real_array(name, value, expected, error=GainError)
    if arr.ndim == 0:
        arr = np.full(size, float(arr))
    if arr.shape != (size,):
        raise GainError(name, value, expected, f"shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise GainError(name, value, expected, "a non-finite entry")
    bad = arr < 0 if allow_zero else arr <= 0
    if np.any(bad):
        raise GainError(name, value, expected, f"entry {int(np.argmax(bad))} is {arr[np.argmax(bad)]!r}")
    return np.ascontiguousarray(arr, dtype=float)


def sampling_period(dt: object) -> float:
    """``dt`` checked: a finite sampling period > 0 [s]."""
    value = real_scalar("dt", dt, "a sampling period > 0 [s]")
    if not (math.isfinite(value) and value > 0):
        raise InvalidInputError("dt", dt, "a finite sampling period > 0 [s]")
    return value


class AccelerationLaw(CheckedCall):
    """A law in acceleration form on a nominal robot (module docstring); the base of each such law's class.

    Args:
        robot: the controller's nominal Robot (never the plant).
        dt: the sampling period the law is discretised for [s].
        params: the law's parameters, (k, nv) float64 (checked by the subclass).
        state: the law's initial state, (ns, nv) float64 (ns ≥ 1); :meth:`reset` restores it.

    Attributes:
        name: the catalogue name (the family until :func:`~scara_pin.control.registry.build` names it).
        robot: the nominal robot; ``dt``: the period [s]; ``params``: the (k, nv) parameters.
        sliding_variable: the last sliding variable s (nv,) for a sliding law, else None.
    """

    #: The law's family name (its registry :class:`~scara_pin.control.registry.Law`).
    FAMILY: ClassVar[str] = ""
    #: The law's step, compiled by :func:`scara_pin.control.laws._jit.small`.
    STEP: ClassVar[object] = None
    #: Whether state row 0 is a sliding variable (recorded by the simulator).
    SLIDING: ClassVar[bool] = True
    _C_STEPS: ClassVar[dict[type, object]] = {}

    def __init__(self, robot: Robot, dt: float, params: np.ndarray, state: np.ndarray) -> None:
        n = nominal_robot(robot).nv
        self.name = self.FAMILY
        self.robot = robot
        self.dt = sampling_period(dt)
        self.params = np.ascontiguousarray(params, dtype=float)
        self._state0 = np.ascontiguousarray(state, dtype=float)
        if self.params.ndim != 2 or self.params.shape[1] != n or self._state0.shape[1:] != (n,):
            raise InvalidInputError("params", self.params.shape, f"(k, {n}) parameters and (ns, {n}) state")
        self._state = self._state0.copy()
        self._a = np.empty(n)
        self._step = type(self).STEP  # through the class: a dispatcher on an instance would bind it
        self.sliding_variable = None

    @property
    def state(self) -> np.ndarray:
        """A copy of the law's state (ns, nv): row 0 the sliding variable, then the law's own rows."""
        return self._state.copy()

    def reset(self) -> None:
        """Restore the initial state (integrators, observer states, the first-call flags)."""
        self._state = self._state0.copy()
        self.sliding_variable = None

    def compute(self, t: float, q: np.ndarray, v: np.ndarray, reference: ReferencePoint) -> np.ndarray:
        """τ = M̂ a + Ĉ q̇ + Ĝ, (nv,) [N·m | N], a from the law's step (the simulator's hot path, unchecked).

        Args:
            t: time [s] (unused: the law's state advances by ``dt`` a call).
            q: measured configuration (nq,) [rad | m].
            v: measured velocity (nv,) [rad/s | m/s].
            reference: the desired q_d, q̇_d, q̈_d at ``t``.
        """
        model = self.robot.model
        e = pin.difference(model, reference.q, q)  # q − q_d on the configuration manifold
        self._step(e, v, reference.v, reference.a, self.params, self._state, self.dt, self._a)
        if self.SLIDING:
            self.sliding_variable = self._state[0].copy()
        return rnea(model, self.robot.data, q, v, self._a)

    @classmethod
    def c_address(cls) -> int:
        """The address of the law's C step (:func:`~scara_pin.control.laws._jit.c_step`), built once a process."""
        step = cls._C_STEPS.get(cls)
        if step is None:
            step = cls._C_STEPS[cls] = _jit.c_step(cls.STEP)
        return int(step.address)


def factory(
    cls: type[AccelerationLaw], name: str, discretisation: str | None = None, twin: str | None = None
) -> Callable[..., AccelerationLaw]:
    """The registry factory of catalogue name ``name``, a law of class ``cls``.

    ``factory(nominal, *, dt, **overrides)`` builds ``cls`` with its tuned set under the
    overrides (:func:`scara_pin.control.gains.tuned`: its own, or its implicit ``twin``'s) and,
    for a law of several discretisations, ``discretisation`` unless an override names one.
    """

    def build(nominal: Robot, *, dt: float = 1e-3, **options: object) -> AccelerationLaw:
        options = {**tuned(name, twin), **options}
        if discretisation is not None:
            options.setdefault("discretisation", discretisation)
        return cls(nominal, dt=dt, **options)

    return build


def memoryless_linearisation(controller: AccelerationLaw, nominal: Robot) -> tuple[StateLaw, str]:
    """A law whose state is only its sliding variable: the map (q, q̇) → τ after a reset (smooth at s = 0)."""
    as_robot("nominal", nominal)
    return memoryless(controller), "the controller's own law (no state beyond s)"


def no_linearisation(reason: str) -> object:
    """A :data:`~scara_pin.control.registry.Linearisation` that says why the law has none."""

    def linearise(controller: AccelerationLaw, nominal: Robot) -> tuple[None, str]:
        as_robot("nominal", nominal)
        return None, reason

    return linearise


__all__ = [
    "AccelerationLaw",
    "factory",
    "joint_gain",
    "memoryless_linearisation",
    "no_linearisation",
    "sampling_period",
]
