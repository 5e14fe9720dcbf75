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
validated once, in the constructor. To call ``compute`` on untrusted values, pass them through
:func:`scara_pin._validation.as_vector` first (that is what the public dynamics do).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_array, as_vector, real_array, real_scalar
from ..exceptions import GainError, InvalidInputError, NonFiniteError
from ..model.robot import Robot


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
    if not isinstance(robot, Robot):
        raise InvalidInputError("robot", robot, "a scara_pin Robot (the controller's nominal model)")
    return robot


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
    """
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
