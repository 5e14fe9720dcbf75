"""Rigid-body dynamics from Pinocchio, with checked inputs.

The model is  M(q) q̈ + C(q, q̇) q̇ + G(q) = τ  (the paper's Eq. 1 without friction and
disturbance), with M including the rotor inertias ``model.armature`` on its diagonal (Pinocchio's
CRBA, RNEA and ABA all include them). Every function takes the :class:`~scara_pin.model.robot.Robot`
first; configurations have shape (nq,), velocities, accelerations and torques (nv,).
Units: q [rad | m], q̇ [rad/s | m/s], q̈ [rad/s² | m/s²], τ [N·m | N].
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .._validation import as_vector
from .robot import Robot


def _q(robot: Robot, q) -> np.ndarray:
    return as_vector("q", q, robot.model.nq)


def _v(robot: Robot, name: str, v) -> np.ndarray:
    return as_vector(name, v, robot.model.nv)


def mass_matrix(robot: Robot, q) -> np.ndarray:
    """Joint-space inertia matrix M(q), (nv, nv), symmetric [kg·m², kg·m, kg] (CRBA).

    Args:
        robot: the robot.
        q: configuration, shape (nq,) [rad | m].
    """
    q = _q(robot, q)
    m = pin.crba(robot.model, robot.data, q)
    upper = np.triu(m)
    return upper + np.triu(m, 1).T


def coriolis_matrix(robot: Robot, q, v) -> np.ndarray:
    """Coriolis and centrifugal matrix C(q, q̇), (nv, nv), Pinocchio's (Ṁ − 2C skew-symmetric).

    Args:
        q: configuration (nq,) [rad | m]; v: velocity (nv,) [rad/s | m/s].
    """
    q, v = _q(robot, q), _v(robot, "v", v)
    return pin.computeCoriolisMatrix(robot.model, robot.data, q, v).copy()


def gravity(robot: Robot, q) -> np.ndarray:
    """Generalised gravity G(q), (nv,) [N·m | N].

    Args:
        q: configuration (nq,) [rad | m].
    """
    return pin.computeGeneralizedGravity(robot.model, robot.data, _q(robot, q)).copy()


def inverse_dynamics(robot: Robot, q, v, a) -> np.ndarray:
    """τ = M(q) q̈ + C(q, q̇) q̇ + G(q), (nv,) [N·m | N] (RNEA).

    Args:
        q: configuration (nq,); v: velocity (nv,); a: acceleration (nv,) [rad/s² | m/s²].
    """
    q, v, a = _q(robot, q), _v(robot, "v", v), _v(robot, "a", a)
    return pin.rnea(robot.model, robot.data, q, v, a).copy()


def forward_dynamics(robot: Robot, q, v, tau) -> np.ndarray:
    """q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q)), (nv,) [rad/s² | m/s²] (ABA).

    Args:
        q: configuration (nq,); v: velocity (nv,); tau: joint torques (nv,) [N·m | N].
    """
    q, v, tau = _q(robot, q), _v(robot, "v", v), _v(robot, "tau", tau)
    return pin.aba(robot.model, robot.data, q, v, tau).copy()


def nonlinear_effects(robot: Robot, q, v) -> np.ndarray:
    """C(q, q̇) q̇ + G(q), (nv,) [N·m | N]."""
    q, v = _q(robot, q), _v(robot, "v", v)
    return pin.nonLinearEffects(robot.model, robot.data, q, v).copy()


def kinetic_energy(robot: Robot, q, v) -> float:
    """½ q̇ᵀ M(q) q̇ [J], rotor inertias included."""
    q, v = _q(robot, q), _v(robot, "v", v)
    return float(0.5 * v @ mass_matrix(robot, q) @ v)


def potential_energy(robot: Robot, q) -> float:
    """Gravitational potential energy [J] (zero at the base frame's height)."""
    return float(pin.computePotentialEnergy(robot.model, robot.data, _q(robot, q)))
