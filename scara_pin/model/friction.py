"""Joint friction: the law, its regressor columns, and robots that carry it.

Law (per velocity dof i, at the joint velocity q̇_i of the actual motion)

    τ_f,i = F_v,i q̇_i + F_c,i tanh(q̇_i / v_s)

with F_v the viscous coefficient [N·m·s/rad | N·s/m], F_c the Coulomb level [N·m | N] and v_s
= :data:`VELOCITY_SCALE` [rad/s | m/s]. The plant's equation becomes
M q̈ + C q̇ + G + τ_f(q̇) = τ. The coefficients live on Pinocchio's own fields,
``model.damping`` (F_v) and ``model.friction`` (F_c), which its URDF parser fills from
``<dynamics damping="…" friction="…"/>`` and which its ABA and RNEA ignore; so a copy of the
robot (``Robot.copy``, every plant of :mod:`scara_pin.sim.plants`) keeps them, and a model
without them (:func:`~scara_pin.model.scara.load_scara`) is simulated exactly as before.

Why tanh, and why v_s = 0.05: the simulator integrates with fixed-step RK4 (h = 0.5 ms at its
defaults); a smooth law keeps RK4's order, and sign(q̇) would not. The tanh has the slope
F_c / v_s at rest, so RK4 is stable only if h λ_max(M⁻¹ diag(F_c)) / v_s < 2.785; for the
real SCARA (:data:`REAL_COULOMB`) λ_max = 199 1/s, hence v_s > 0.036 rad/s at h = 0.5 ms. The
price is creep: a torque |τ| < F_c, which a real joint resists without moving, drives the
joint at about v_s atanh(τ / F_c). ``benchmarks/friction_law.py`` measures both against an
event-resolved reference (sticking exact); docs/model.md gives the numbers.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_array, real_array
from ..exceptions import InvalidInputError
from .robot import Robot, as_robot

#: v_s of the Coulomb term's tanh [rad/s | m/s] (module docstring: RK4 stability at 0.5 ms).
VELOCITY_SCALE = 0.05

#: The "real" SCARA's viscous coefficients (F_v1, F_v2, F_v3, F_v4) [N·m·s/rad ×3, N·s/m]: a
#: choice, not a measurement (docs/model.md): at each joint's velocity limit (3, 4, 6 rad/s,
#: 1 m/s) they take 2 %, 4 %, 6 %, 5 % of its effort limit (300, 100, 20 N·m, 200 N).
REAL_VISCOUS = (2.0, 1.0, 0.2, 10.0)
#: The "real" SCARA's Coulomb levels (F_c1, F_c2, F_c3, F_c4) [N·m ×3, N]: a choice, 1.3 %,
#: 2 %, 2.5 %, 1 % of the effort limits (a rule of thumb, no cited source; docs/model.md).
REAL_COULOMB = (4.0, 2.0, 0.5, 2.0)


def friction_torque(v: np.ndarray, viscous: np.ndarray, coulomb: np.ndarray) -> np.ndarray:
    """τ_f = F_v q̇ + F_c tanh(q̇ / v_s), (nv,) [N·m | N]; unchecked (the simulator's hot path).

    Args:
        v: joint velocity q̇ (nv,) [rad/s | m/s].
        viscous: F_v (nv,) [N·m·s/rad | N·s/m].
        coulomb: F_c (nv,) [N·m | N].
    """
    return viscous * v + coulomb * np.tanh(v * (1.0 / VELOCITY_SCALE))


def friction_columns(v: ArrayLike) -> np.ndarray:
    """The friction part of a regressor: [diag(q̇), diag(tanh(q̇ / v_s))], shape (nv, 2 nv).

    (F_v, F_c) stacked is the parameter vector: ``friction_columns(v) @ concat(F_v, F_c)`` =
    :func:`friction_torque`. Evaluated at the *measured* velocity q̇ (friction is a force of the
    actual motion), also in a Slotine–Li regressor, whose inertial part takes q̇r, q̈r.

    Args:
        v: joint velocity q̇ (nv,) [rad/s | m/s], finite.

    Returns:
        (nv, 2 nv): [rad/s | m/s] in the viscous columns, dimensionless in the Coulomb ones.

    Raises:
        InvalidInputError: ``v`` is not a finite vector.
    """
    v = as_array("v", v, (None,))
    return np.hstack([np.diag(v), np.diag(np.tanh(v / VELOCITY_SCALE))])


def plant_friction(robot: Robot) -> tuple[np.ndarray, np.ndarray] | None:
    """(F_v, F_c) of a robot's model, each (nv,), or None when both are zero (frictionless).

    The simulator calls this once per run: None keeps its frictionless path bit for bit.
    """
    as_robot("robot", robot)
    viscous = np.asarray(robot.model.damping, dtype=float).copy()
    coulomb = np.asarray(robot.model.friction, dtype=float).copy()
    if not (viscous.any() or coulomb.any()):
        return None
    return viscous, coulomb


def friction_meta(robot: Robot) -> dict | None:
    """The plant's friction as plain data for a result's ``meta`` (None when frictionless)."""
    as_robot("robot", robot)
    law = plant_friction(robot)
    if law is None:
        return None
    return {"viscous": law[0].tolist(), "coulomb": law[1].tolist(), "velocity_scale": VELOCITY_SCALE}


def _coefficients(name: str, value: object, nv: int, unit: str) -> np.ndarray:
    expected = f"coefficients ≥ 0 [{unit}], a scalar or ({nv},)"
    arr = real_array(name, value, expected)
    if arr.shape not in ((), (nv,)) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise InvalidInputError(name, value, expected)
    return np.broadcast_to(arr, (nv,)).astype(float)


def with_friction(
    robot: Robot,
    *,
    viscous: ArrayLike | None = None,
    coulomb: ArrayLike | None = None,
    name: str | None = None,
) -> Robot:
    """A copy of ``robot`` with the given friction (a coefficient left None keeps the robot's).

    Args:
        robot: the robot (not modified).
        viscous: F_v ≥ 0, scalar or (nv,) [N·m·s/rad | N·s/m], onto ``model.damping``.
        coulomb: F_c ≥ 0, scalar or (nv,) [N·m | N], onto ``model.friction``.
        name: the copy's name (default the robot's).

    Returns:
        A new :class:`~scara_pin.model.robot.Robot` (own model); its ``parameters`` follow it.

    Raises:
        InvalidInputError: a negative, non-finite or mis-shaped coefficient (named).
    """
    as_robot("robot", robot)
    nv = robot.nv
    fv = None if viscous is None else _coefficients("viscous", viscous, nv, "N·m·s/rad | N·s/m")
    fc = None if coulomb is None else _coefficients("coulomb", coulomb, nv, "N·m | N")
    out = robot.copy(name=name)
    if fv is not None:
        out.model.damping = fv
    if fc is not None:
        out.model.friction = fc
    return out


def friction_parameter_names(robot: Robot) -> tuple[str, ...]:
    """``"<joint>.Fv"`` per dof, then ``"<joint>.Fc"`` per dof (``[k]`` for a multi-dof joint)."""
    as_robot("robot", robot)
    model = robot.model
    names: dict[str, list[str]] = {"Fv": [], "Fc": []}
    for kind, out in names.items():
        for b in range(1, model.njoints):
            nv = model.joints[b].nv
            out += [f"{model.names[b]}.{kind}"] if nv == 1 else [f"{model.names[b]}.{kind}[{k}]" for k in range(nv)]
    return (*names["Fv"], *names["Fc"])


def friction_parameters(robot: Robot) -> np.ndarray:
    """(F_v, F_c) stacked, (2 nv,) [N·m·s/rad | N·s/m, then N·m | N], in :func:`friction_parameter_names` order."""
    as_robot("robot", robot)
    return np.concatenate([np.asarray(robot.model.damping, float), np.asarray(robot.model.friction, float)])
