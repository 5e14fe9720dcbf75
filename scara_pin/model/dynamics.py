"""Rigid-body dynamics from Pinocchio: a fast unchecked core and the checked public functions.

The model is  M(q) q̈ + C(q, q̇) q̇ + G(q) = τ  (the paper's Eq. 1 without friction and
disturbance), with M including the rotor inertias ``model.armature`` on its diagonal (Pinocchio's
CRBA, RNEA and ABA all include them). Configurations have shape (nq,), velocities,
accelerations and torques (nv,). Units: q [rad | m], q̇ [rad/s | m/s], q̈ [rad/s² | m/s²],
τ [N·m | N].

The core
--------
:func:`mass`, :func:`coriolis`, :func:`generalized_gravity`, :func:`rnea`, :func:`aba` and
:func:`reference_torque` take a Pinocchio ``(model, data)`` pair and *unchecked* inputs:
float64 arrays of shape (nq,) or (nv,) with finite entries, as Pinocchio's algorithms assume.
They are what the controllers, the simulator, the regressor checks and the benchmarks call
every tick; each returns a fresh array (Pinocchio 4's bindings copy ``data.M``, ``data.tau``,
… on return, so nothing aliases ``data``). The first five *are* Pinocchio's functions (no
wrapper, no overhead); in particular ``pin.crba`` has returned the full symmetric M since
Pinocchio 4 (the project requires pin ≥ 4.1; tests/test_dynamics.py checks M = Mᵀ exactly),
so no triangle is mirrored. :func:`reference_torque` is the one place M q̈r + C q̇r + G is
written.

The public functions
--------------------
:func:`mass_matrix`, :func:`coriolis_matrix`, :func:`gravity`, :func:`inverse_dynamics`,
:func:`forward_dynamics`, … take the :class:`~scara_pin.model.robot.Robot` first, validate
their arguments once (shape and finiteness, naming the argument: :mod:`scara_pin._validation`,
whose fast path costs well under a microsecond for a float64 array), then call the core, then
check that the result is finite (:func:`scara_pin._validation.finite_result`: finite inputs
near 1e154 overflow, and a non-finite result raises
:class:`~scara_pin.exceptions.NonFiniteResultError`).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import as_vector, finite_result, finite_scalar_result
from ..exceptions import InvalidInputError
from .robot import Robot, as_robot

#: M(q), (nv, nv), full and symmetric: ``mass(model, data, q)`` (CRBA).
mass = pin.crba
#: C(q, q̇), (nv, nv), Pinocchio's (Ṁ − 2C skew-symmetric): ``coriolis(model, data, q, v)``.
coriolis = pin.computeCoriolisMatrix
#: G(q), (nv,): ``generalized_gravity(model, data, q)``.
generalized_gravity = pin.computeGeneralizedGravity
#: M(q) q̈ + C(q, q̇) q̇ + G(q), (nv,): ``rnea(model, data, q, v, a)``.
rnea = pin.rnea
#: M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q)), (nv,): ``aba(model, data, q, v, tau)``.
aba = pin.aba


def reference_torque(
    model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray, v_ref: np.ndarray, a_ref: np.ndarray
) -> np.ndarray:
    """M(q) q̈r + C(q, q̇) q̇r + G(q), (nv,) [N·m | N]: the Slotine–Li torque, unchecked.

    The nominal term of the sliding controllers and what every Slotine–Li regressor must equal.
    With q̇r = q̇ it is RNEA(q, q̇, q̈r), but for q̇r ≠ q̇ no single Pinocchio call gives it:
    C(q, q̇) q̇r needs the Coriolis matrix. Three calls (CRBA, Coriolis matrix, gravity).

    All array arguments are float64 and finite; none is checked.

    Args:
        model: the Pinocchio model (e.g. ``robot.model``).
        data: its data (e.g. ``robot.data``), used as workspace.
        q: configuration, shape (nq,) [rad | m].
        v: velocity q̇, shape (nv,) [rad/s | m/s].
        v_ref: reference velocity q̇r, shape (nv,) [rad/s | m/s].
        a_ref: reference acceleration q̈r, shape (nv,) [rad/s² | m/s²].

    Returns:
        τr = M(q) q̈r + C(q, q̇) q̇r + G(q), shape (nv,) [N·m | N], a fresh array.
    """
    return (
        pin.crba(model, data, q).dot(a_ref)
        + pin.computeCoriolisMatrix(model, data, q, v).dot(v_ref)
        + pin.computeGeneralizedGravity(model, data, q)
    )


def _q(robot: Robot, q: ArrayLike) -> np.ndarray:
    return as_vector("q", q, robot.model.nq)


def _v(robot: Robot, name: str, v: ArrayLike) -> np.ndarray:
    return as_vector(name, v, robot.model.nv)


def mass_matrix(robot: Robot, q: ArrayLike) -> np.ndarray:
    """Joint-space inertia matrix M(q), (nv, nv), symmetric [kg·m², kg·m, kg] (CRBA).

    Args:
        robot: the robot (its model and data).
        q: configuration, shape (nq,) [rad | m].
    """
    as_robot("robot", robot)
    model = robot.model
    q = as_vector("q", q, model.nq)
    m = mass(model, robot.data, q)
    if math.isfinite(sum(m.ravel().tolist())):  # finite_result's fast path, inlined: M is hot
        return m
    return finite_result("mass_matrix", m, ("q",), q)


def coriolis_matrix(robot: Robot, q: ArrayLike, v: ArrayLike) -> np.ndarray:
    """Coriolis and centrifugal matrix C(q, q̇), (nv, nv), Pinocchio's (Ṁ − 2C skew-symmetric).

    Args:
        robot: the robot (its model and data).
        q: configuration, shape (nq,) [rad | m].
        v: velocity q̇, shape (nv,) [rad/s | m/s].

    Returns:
        C(q, q̇), shape (nv, nv), such that C(q, q̇) q̇ is the Coriolis and centrifugal torque
        [N·m | N].
    """
    as_robot("robot", robot)
    q, v = _q(robot, q), _v(robot, "v", v)
    return finite_result("coriolis_matrix", coriolis(robot.model, robot.data, q, v), ("q", "v"), q, v)


def gravity(robot: Robot, q: ArrayLike) -> np.ndarray:
    """Generalised gravity G(q), (nv,) [N·m | N].

    Args:
        robot: the robot (its model and data).
        q: configuration, shape (nq,) [rad | m].
    """
    as_robot("robot", robot)
    q = _q(robot, q)
    return finite_result("gravity", generalized_gravity(robot.model, robot.data, q), ("q",), q)


def inverse_dynamics(robot: Robot, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> np.ndarray:
    """τ = M(q) q̈ + C(q, q̇) q̇ + G(q), (nv,) [N·m | N] (RNEA).

    Args:
        robot: the robot (its model and data).
        q: configuration, shape (nq,) [rad | m].
        v: velocity q̇, shape (nv,) [rad/s | m/s].
        a: acceleration q̈, shape (nv,) [rad/s² | m/s²].
    """
    as_robot("robot", robot)
    q, v, a = _q(robot, q), _v(robot, "v", v), _v(robot, "a", a)
    return finite_result("inverse_dynamics", rnea(robot.model, robot.data, q, v, a), ("q", "v", "a"), q, v, a)


def forward_dynamics(robot: Robot, q: ArrayLike, v: ArrayLike, tau: ArrayLike) -> np.ndarray:
    """q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q)), (nv,) [rad/s² | m/s²] (ABA).

    Args:
        robot: the robot (its model and data).
        q: configuration, shape (nq,) [rad | m].
        v: velocity q̇, shape (nv,) [rad/s | m/s].
        tau: joint torques τ, shape (nv,) [N·m | N].
    """
    as_robot("robot", robot)
    q, v, tau = _q(robot, q), _v(robot, "v", v), _v(robot, "tau", tau)
    try:
        a = aba(robot.model, robot.data, q, v, tau)
    except RuntimeError as exc:  # a model ABA does not support (mimic joints)
        raise InvalidInputError("robot", robot.name, "a model Pinocchio's ABA supports", str(exc)) from None
    return finite_result("forward_dynamics", a, ("q", "v", "tau"), q, v, tau)


def nonlinear_effects(robot: Robot, q: ArrayLike, v: ArrayLike) -> np.ndarray:
    """C(q, q̇) q̇ + G(q), (nv,) [N·m | N]: the torque that holds q̈ = 0 (RNEA with q̈ = 0).

    Args:
        robot: the robot (its model and data).
        q: configuration, shape (nq,) [rad | m].
        v: velocity q̇, shape (nv,) [rad/s | m/s].
    """
    as_robot("robot", robot)
    q, v = _q(robot, q), _v(robot, "v", v)
    return finite_result("nonlinear_effects", pin.nonLinearEffects(robot.model, robot.data, q, v), ("q", "v"), q, v)


def kinetic_energy(robot: Robot, q: ArrayLike, v: ArrayLike) -> float:
    """½ q̇ᵀ M(q) q̇ [J], rotor inertias included.

    Args:
        robot: the robot (its model and data).
        q: configuration, shape (nq,) [rad | m].
        v: velocity q̇, shape (nv,) [rad/s | m/s].
    """
    as_robot("robot", robot)
    q, v = _q(robot, q), _v(robot, "v", v)
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is reported below, named
        energy = float(0.5 * v @ mass(robot.model, robot.data, q) @ v)
    return finite_scalar_result("kinetic_energy", energy, ("q", "v"), q, v)


def potential_energy(robot: Robot, q: ArrayLike) -> float:
    """Gravitational potential energy Σ mᵢ g hᵢ(q) [J] (zero at the base frame's height).

    Args:
        robot: the robot (its model and data).
        q: configuration, shape (nq,) [rad | m].
    """
    as_robot("robot", robot)
    q = _q(robot, q)
    energy = float(pin.computePotentialEnergy(robot.model, robot.data, q))
    return finite_scalar_result("potential_energy", energy, ("q",), q)
