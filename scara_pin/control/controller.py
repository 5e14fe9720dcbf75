"""The controller protocol and the gain checks shared by every controller.

A controller is reset before a run and then, every sampling period, turns the time, the
measured state and the reference into joint torques:

    tau = controller.compute(t, q, v, reference)

It sees only its own nominal :class:`~scara_pin.model.robot.Robot` (its ``robot`` attribute)
and the measurement, never the plant. Controllers that have a sliding variable expose the last
one as ``sliding_variable`` (shape (nv,)); the simulator records it.

The contract of ``compute``: it runs every tick, so it does not validate. q is a finite float64
array of shape (nq,), q̇ one of shape (nv,), and the reference a :class:`ReferencePoint` of
finite float64 arrays (nq,), (nv,), (nv,); :func:`~scara_pin.sim.simulator.simulate` checks
the initial state and the reference once and the plant's state with one finite sum a tick
(the check at the boundary, then a tight core: the house style). Gains and options are
validated once, in the constructor.

The checked call is the controller itself: ``controller(t, q, v, reference)``
(:func:`checked_compute`) checks t (one finite real number), q and q̇ (real, finite, shapes
(nq,) and (nv,) exactly: a (4, 1) column is refused, so is a masked array with a masked entry)
and the reference (a :class:`ReferencePoint` or a (q_d, q̇_d, q̈_d) triple of the same kind),
each refused by name; then it calls ``compute`` and checks that the torque is finite
(:class:`~scara_pin.exceptions.NonFiniteResultError` naming the inputs otherwise). It is written
once, here: the built-in controllers inherit it (:class:`CheckedCall`), and
:func:`~scara_pin.control.registry.register` gives it to a registered law's class that has no
``__call__`` of its own. Call the controller from a notebook or a test; the simulator keeps
calling ``compute``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_array, as_vector, finite_result, integer_at_least, is_vector, real_array, real_scalar
from ..exceptions import GainError, InvalidInputError, NonFiniteError
from ..model.robot import Robot, as_robot


@dataclass(frozen=True, kw_only=True, slots=True)
class ReferencePoint:
    """Desired joint motion at one instant.

    Attributes:
        q: desired position q_d, shape (nq,) [rad | m].
        v: desired velocity q̇_d, shape (nv,) [rad/s | m/s].
        a: desired acceleration q̈_d, shape (nv,) [rad/s² | m/s²].
    """

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray


@runtime_checkable
class Controller(Protocol):
    """What the simulator needs from a controller."""

    name: str

    def reset(self) -> None:
        """Forget any internal state (integrators, last sliding variable)."""

    def compute(self, t: float, q: np.ndarray, v: np.ndarray, reference: ReferencePoint) -> np.ndarray:
        """Joint torques τ, shape (nv,) [N·m | N], from the time, the measurement and the reference.

        Unchecked (the contract in the module docstring): every array is finite float64.

        Args:
            t: time [s].
            q: measured configuration, shape (nq,) [rad | m].
            v: measured velocity q̇, shape (nv,) [rad/s | m/s].
            reference: the desired q_d, q̇_d, q̈_d at ``t``.
        """


def reference_point(name: str, value: object, nq: int, nv: int) -> ReferencePoint:
    """``value`` checked as a reference point: a ReferencePoint of finite float64 arrays.

    A :class:`ReferencePoint` or a (q_d, q̇_d, q̈_d) triple (what a
    :class:`~scara_pin.control.references.JointReference` returns); a ReferencePoint of float64
    arrays of the right shapes costs three finite sums (the simulator checks one a tick), and the
    argument names are only built for an error.

    Args:
        name: the argument's name, for the message (``"reference"``, ``"reference(0.5)"``).
        value: the candidate [rad | m, rad/s | m/s, rad/s² | m/s²].
        nq: the expected length of q_d.
        nv: the expected length of q̇_d and q̈_d.

    Returns:
        The reference point, arrays of shapes (nq,), (nv,), (nv,) (``value`` itself when it is
        already one).

    Raises:
        InvalidInputError: not a reference point or a triple (None, a path, a number); a wrong
            shape or a non-finite entry, naming ``name.q``, ``name.v`` or ``name.a``.
    """
    if isinstance(value, ReferencePoint):
        ref = value
    else:
        if isinstance(value, str | bytes | np.ndarray) or not _is_triple(value):
            raise InvalidInputError(
                name, value, "a ReferencePoint(q=…, v=…, a=…) or a (q_d, v_d, a_d) triple (the desired motion at t)"
            )
        q, v, a = value
        ref = ReferencePoint(q=_floats(f"{name}.q", q), v=_floats(f"{name}.v", v), a=_floats(f"{name}.a", a))
    if is_vector(ref.q, nq) and is_vector(ref.v, nv) and is_vector(ref.a, nv):
        return ref
    return ReferencePoint(
        q=as_vector(f"{name}.q", ref.q, nq), v=as_vector(f"{name}.v", ref.v, nv), a=as_vector(f"{name}.a", ref.a, nv)
    )


def _is_triple(value: object) -> bool:
    try:
        return len(value) == 3  # type: ignore[arg-type]
    except TypeError:
        return False


def _floats(name: str, value: object) -> np.ndarray:
    """A float64 ndarray as it is (the fast path), anything else through :func:`real_array`."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        return value
    return real_array(name, value, "a real array")


def checked_compute(controller: Controller, t: object, q: object, v: object, reference: object) -> np.ndarray:
    """``controller.compute(t, q, v, reference)`` with every input and the torque checked.

    The checked call (module docstring): what ``controller(t, q, v, reference)`` runs.

    Args:
        controller: a controller whose ``robot`` is its nominal :class:`~scara_pin.model.robot.Robot`.
        t: time, one finite real number [s].
        q: measured configuration, shape (nq,) [rad | m].
        v: measured velocity q̇, shape (nv,) [rad/s | m/s].
        reference: the desired q_d, q̇_d, q̈_d at ``t`` (:func:`reference_point`).

    Returns:
        τ, a finite float64 array of shape (nv,) [N·m | N].

    Raises:
        InvalidInputError: a controller without a nominal robot; t not a finite real number;
            q, v or the reference not real, of the wrong shape (ShapeError) or not finite
            (NonFiniteError), each named.
        NonFiniteResultError: the law's torque is not finite (e.g. the pure terminal law,
            ε = 0, at q̃_i = 0 with q̃̇_i ≠ 0), naming the inputs.
    """
    robot = as_robot("controller.robot", getattr(controller, "robot", None), "the controller's nominal model")
    nq, nv = robot.nq, robot.nv
    time = real_scalar("t", t, "a finite time [s]")
    if not math.isfinite(time):
        raise NonFiniteError("t", t, "a finite time [s]")
    q = as_vector("q", q, nq)
    v = as_vector("v", v, nv)
    ref = reference_point("reference", reference, nq, nv)
    tau = controller.compute(time, q, v, ref)
    law = f"{type(controller).__name__}.compute"
    if not (type(tau) is np.ndarray and tau.dtype == np.float64 and tau.shape == (nv,)):
        out = real_array("controller", tau, f"a law whose {law} returns a real torque of shape ({nv},)")
        if out.shape != (nv,):
            raise InvalidInputError(
                "controller", controller, f"a law whose {law} returns a torque of shape ({nv},)", f"shape {out.shape}"
            )
        tau = out
    return finite_result(law, tau, ("t", "q", "v", "reference"), np.array([time]), q, v, ref.q, ref.v, ref.a)


class CheckedCall:
    """The checked call ``controller(t, q, v, reference)`` (:func:`checked_compute`), as a base class.

    The built-in controllers derive from it; a law of one's own may too (or be registered:
    :func:`~scara_pin.control.registry.register` gives the call to a class without one).
    """

    __slots__ = ()

    def __call__(self, t: float, q: ArrayLike, v: ArrayLike, reference: ReferencePoint) -> np.ndarray:
        """τ (nv,) [N·m | N] from checked inputs: :func:`checked_compute`, then ``compute``.

        Args:
            t: time, one finite real number [s].
            q: measured configuration, shape (nq,) [rad | m].
            v: measured velocity q̇, shape (nv,) [rad/s | m/s].
            reference: a :class:`ReferencePoint` or a (q_d, q̇_d, q̈_d) triple at ``t``.
        """
        return checked_compute(self, t, q, v, reference)  # type: ignore[arg-type]


def memoryless(controller: Controller) -> Callable[[np.ndarray, np.ndarray, ReferencePoint], np.ndarray]:
    """The controller as a function of the state alone: reset, then one ``compute`` at t = 0.

    What the sampled-loop analyses differentiate (:mod:`scara_pin.study.sampled_loop`); a law
    whose ``reset`` forgets all its state (integrators, last torque) is then the map
    (q, q̇, reference) → τ (nv,) [N·m | N].

    Args:
        controller: any controller (:class:`Controller`).
    """

    def law(q: np.ndarray, v: np.ndarray, reference: ReferencePoint) -> np.ndarray:
        controller.reset()
        return np.asarray(controller.compute(0.0, q, v, reference), dtype=float)

    return law


def nominal_robot(robot: object) -> Robot:
    """``robot`` itself if it is a :class:`~scara_pin.model.robot.Robot`, else InvalidInputError.

    Args:
        robot: a controller's nominal robot.
    """
    return as_robot("robot", robot, "the controller's nominal model")


def diagonal_gain(name: str, value: ArrayLike, size: int, *, allow_zero: bool = False) -> np.ndarray:
    """A gain given as a scalar, a vector of diagonal entries or a matrix, as a (size, size) matrix.

    A scalar k gives k I, a vector d gives diag(d); a matrix must be symmetric. The result K must
    be positive definite (eigenvalues > 0), or positive semi-definite (≥ 0) with ``allow_zero``.

    Args:
        name: the argument name for the error message (e.g. ``"Kp"``).
        value: scalar, (size,) or (size, size), in the gain's own unit (e.g. [1/s²] for K_p).
        size: number of joints.
        allow_zero: accept a positive semi-definite gain (e.g. a zero integral gain).

    Returns:
        K, shape (size, size), symmetric, in the unit of ``value``.

    Raises:
        ~scara_pin.exceptions.GainError: a wrong shape, a non-finite entry, an asymmetric matrix,
            or a gain that is not positive (semi-)definite.
        ~scara_pin.exceptions.InvalidInputError: ``name`` not a string, ``size`` not an integer ≥ 1.
    """
    if not isinstance(name, str):
        raise InvalidInputError("name", name, "the gain's name, a string")
    size = integer_at_least("size", size, 1)
    expected = f"a scalar, a ({size},) vector or a ({size}, {size}) matrix"
    arr = real_array(name, value, expected, error=GainError)  # a copy: the caller's array stays theirs
    if arr.ndim > 2:
        raise GainError(name, value, expected, f"shape {arr.shape}")
    try:
        if arr.ndim == 0:
            arr = np.full(size, float(arr))
        if arr.ndim == 1:
            arr = np.diag(as_vector(name, arr, size))
        else:
            arr = as_array(name, arr, (size, size))
    except InvalidInputError as exc:
        raise GainError(name, value, exc.expected, exc.detail) from None
    if not np.allclose(arr, arr.T, rtol=0, atol=1e-12 * max(1.0, np.abs(arr).max())):
        raise GainError(name, arr, "a symmetric matrix")
    eig = np.linalg.eigvalsh(arr)
    if (eig.min() < 0) if allow_zero else (eig.min() <= 0):
        what = "positive semi-definite" if allow_zero else "positive definite"
        raise GainError(name, arr, f"a {what} gain", f"eigenvalues {eig.tolist()}")
    return arr


def odd_power(x: ArrayLike, p: float) -> np.ndarray:
    """Element-wise odd-ratio power x^p := sign(x)·|x|^p (the paper's convention).

    Args:
        x: finite reals, any shape.
        p: a finite real exponent ≥ 0.

    Returns:
        sign(x)·|x|^p, of x's shape (0^0 is 0: sign(0) = 0).

    Raises:
        ~scara_pin.exceptions.InvalidInputError: ``x`` or ``p`` not finite reals, p < 0, or a
            power beyond float64's range (NonFiniteError, naming ``x``).
    """
    arr = real_array("x", x, "finite reals")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError("x", x, "finite reals")
    p = real_scalar("p", p, "a finite exponent ≥ 0")
    if not (math.isfinite(p) and p >= 0):
        raise InvalidInputError("p", p, "a finite exponent ≥ 0")
    with np.errstate(over="ignore"):
        out = np.sign(arr) * np.abs(arr) ** p
    if not np.all(np.isfinite(out)):
        raise NonFiniteError("x", x, f"values whose power {p:g} is finite in float64", "the power overflows")
    return out


def exponent(name: str, value: object, low: float, high: float, *, low_open: bool = True) -> float:
    """A scalar exponent in (low, high] (or [low, high]), as a float.

    Args:
        name: the argument name for the error message (e.g. ``"p"``).
        value: the exponent [dimensionless].
        low: the lower bound of the interval.
        high: the upper bound of the interval (included).
        low_open: exclude ``low`` (the default) or include it.

    Raises:
        ~scara_pin.exceptions.GainError: ``value`` is not a real number in the interval.
    """
    x = real_scalar(name, value, "a real exponent", error=GainError)
    ok = (low < x if low_open else low <= x) and x <= high and np.isfinite(x)
    if not ok:
        raise GainError(name, value, f"an exponent in {'(' if low_open else '['}{low:g}, {high:g}]")
    return x


def nonnegative(name: str, value: object) -> float:
    """A finite scalar ≥ 0, as a float.

    Args:
        name: the argument name for the error message.
        value: the scalar, in its own unit.

    Raises:
        ~scara_pin.exceptions.GainError: ``value`` is not a finite real number ≥ 0.
    """
    x = real_scalar(name, value, "a finite number ≥ 0", error=GainError)
    if not (np.isfinite(x) and x >= 0):
        raise GainError(name, value, "a finite number ≥ 0")
    return x
