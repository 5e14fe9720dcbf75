"""Regressors of any :class:`~scara_pin.model.robot.Robot`, built from Pinocchio, and their base parameters.

Standard parameters
-------------------
For each body b (one per joint, ``model.inertias[b]``, fixed links merged) Pinocchio's ten
dynamic parameters in its joint frame, in :meth:`pinocchio.Inertia.toDynamicParameters` order

    π_b = (m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz)    [kg, kg·m ×3, kg·m² ×6],

with (mx, my, mz) = m c the first moments and I the inertia about the joint-frame origin; then
one rotor inertia per velocity degree of freedom (``model.armature``, [kg·m²] for a revolute,
[kg] for a prismatic dof). π = (π_1, …, π_nb, Ia_1, …, Ia_nv), shape (10 nb + nv,).

Torque regressor
----------------
RNEA is linear in π: τ = M(q) q̈ + C(q, q̇) q̇ + G(q) = Y(q, q̇, q̈) π. Pinocchio's
``computeJointTorqueRegressor`` gives the body columns; it leaves ``model.armature`` out while
its RNEA and CRBA add diag(Ia) q̈, so :func:`torque_regressor` appends diag(q̈).

Slotine–Li regressor
--------------------
Y(q, q̇, q̇r, q̈r) π = M(q) q̈r + C(q, q̇) q̇r + G(q) with q̇r ≠ q̇, where C is Pinocchio's
``computeCoriolisMatrix`` (Ṁ − 2C skew-symmetric). That C is assembled body by body: with the
body's spatial inertia I, velocity V = J q̇ and the "reference" motions W = J q̇r,
A = J q̈r + J̇ q̇r − g (J̇ = Pinocchio's world-frame Jacobian derivative, columns V_j × S_j),

    M q̈r + C q̇r + G = Σ_b J_bᵀ f_b,
    f_b = I A + ½ [V ×* (I W) − I (V × W) + W ×* (I V)],

which is what ``computeCoriolisMatrix`` computes (its B_b = ½ (V ×* I − I V×) + ½ (I V) ×̄*);
at q̇r = q̇ it reduces to RNEA's f = I a + V ×* I V. f_b is linear in π_b, and with
Φ(v, a) = ``pin.bodyRegressor(v, a)`` (Φ π_b = I a + v ×* I v) it reads

    f_b = ¼ [Φ(V + W, 4 A − 2 V × W) − Φ(V − W, 0)] π_b,

(polarisation of the quadratic v ×* I v), so :func:`slotine_li_regressor` needs only Pinocchio's
kinematics, Jacobians and body regressor. ``method="linearity"`` builds each column instead
from Pinocchio's own M, C and G of models whose inertias are set with
``pin.Inertia.FromDynamicParameters`` (column k = f(π0 + e_k) − f(π0), with f
:func:`~scara_pin.model.dynamics.reference_torque`); the tests show both equal
M q̈r + C q̇r + G to 1e-10.

For a fixed base with scalar joints (the SCARA, UR5) Pinocchio's C is the Christoffel-symbol
C (:func:`christoffel_coriolis_matrix`, tested); with a free-flyer it is not (the base's
velocity is a twist, not a coordinate derivative) and no Christoffel C exists.

Friction
--------
With ``friction=True`` each function appends the joint friction's 2 nv parameters
(F_v, F_c) = (``model.damping``, ``model.friction``) and columns [diag(q̇), diag(tanh(q̇/v_s))]
(:mod:`scara_pin.model.friction`), evaluated at the *measured* velocity q̇ in both regressors:
friction is a force of the actual motion, not of the reference q̇r. Then
Y π = RNEA + τ_f(q̇) (torque), M q̈r + C q̇r + G + τ_f(q̇) (Slotine–Li). The default
(``friction=False``) is the inertial regressor, as the controllers use it.

Base parameters: :mod:`scara_pin.model.reduction`.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import as_vector, finite_result
from ..exceptions import InvalidInputError
from .dynamics import reference_torque
from .friction import friction_columns, friction_parameter_names, friction_parameters
from .robot import Robot, as_robot

#: Names of Pinocchio's ten dynamic parameters of a body (toDynamicParameters order).
BODY_PARAMETER_NAMES: tuple[str, ...] = ("m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")


def _bodies(model: pin.Model) -> range:
    return range(1, model.njoints)


def standard_parameters(robot: Robot, *, friction: bool = False) -> np.ndarray:
    """π = (π_1, …, π_nb, Ia_1, …, Ia_nv), shape (10 nb + nv,) (+ 2 nv with friction).

    π_b = (m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz) of body b in its joint frame
    [kg, kg·m, kg·m²] (inertia about the joint origin); Ia = ``model.armature`` [kg·m² | kg];
    with ``friction``, then F_v = ``model.damping`` [N·m·s/rad | N·s/m] and F_c =
    ``model.friction`` [N·m | N] (module docstring).
    """
    as_robot("robot", robot)
    model = robot.model
    parts = [np.asarray(model.inertias[b].toDynamicParameters()) for b in _bodies(model)]
    parts.append(np.asarray(model.armature, dtype=float))
    if friction:
        parts.append(friction_parameters(robot))
    return np.concatenate(parts)


def standard_parameter_names(robot: Robot, *, friction: bool = False) -> tuple[str, ...]:
    """Names of :func:`standard_parameters`, in its order, length 10 nb + nv (+ 2 nv).

    ``"<joint>.<m|mx|…|Izz>"`` per body, then ``"<joint>.Ia"`` per dof (``"<joint>.Ia[k]"`` for
    a joint with several dofs); with ``friction``, ``"<joint>.Fv"`` then ``"<joint>.Fc"`` per dof.

    Args:
        robot: the robot; the joint names are ``robot.model.names``.
        friction: append the friction parameters' names.
    """
    as_robot("robot", robot)
    model = robot.model
    names = [f"{model.names[b]}.{p}" for b in _bodies(model) for p in BODY_PARAMETER_NAMES]
    for b in _bodies(model):
        nv = model.joints[b].nv
        names += [f"{model.names[b]}.Ia"] if nv == 1 else [f"{model.names[b]}.Ia[{k}]" for k in range(nv)]
    return tuple(names) + (friction_parameter_names(robot) if friction else ())


def _state(robot: Robot, q: ArrayLike, **vectors: ArrayLike) -> tuple[np.ndarray, ...]:
    out = [as_vector("q", q, robot.model.nq)]
    out += [as_vector(name, value, robot.model.nv) for name, value in vectors.items()]
    return tuple(out)


def torque_regressor(robot: Robot, q: ArrayLike, v: ArrayLike, a: ArrayLike, *, friction: bool = False) -> np.ndarray:
    """Y(q, q̇, q̈) with Y π = RNEA(q, q̇, q̈) = M q̈ + C q̇ + G, shape (nv, 10 nb + nv).

    Columns: ``pin.computeJointTorqueRegressor`` (bodies), then diag(q̈) (rotor inertias); with
    ``friction``, then [diag(q̇), diag(tanh(q̇/v_s))] at the measured q̇ (shape (nv, 10 nb + 3 nv),
    Y π = RNEA + τ_f(q̇)).

    Args:
        robot: the robot.
        q: configuration (nq,) [rad | m].
        v: velocity (nv,) [rad/s | m/s], the measured one.
        a: acceleration (nv,) [rad/s² | m/s²].
        friction: append the friction columns (module docstring).

    Returns:
        Y [units of τ per unit of π: N·m/kg, …]; rows in model order.
    """
    as_robot("robot", robot)
    q, v, a = _state(robot, q, v=v, a=a)
    try:
        body = pin.computeJointTorqueRegressor(robot.model, robot.data, q, v, a)
    except RuntimeError as exc:  # a model the regressor does not support (mimic joints)
        expected = "a model Pinocchio's torque regressor supports"
        raise InvalidInputError("robot", robot.name, expected, str(exc)) from None
    parts = [body, np.diag(a), friction_columns(v)] if friction else [body, np.diag(a)]
    return finite_result("torque_regressor", np.hstack(parts), ("q", "v", "a"), q, v, a)


def slotine_li_regressor(
    robot: Robot,
    q: ArrayLike,
    v: ArrayLike,
    v_ref: ArrayLike,
    a_ref: ArrayLike,
    *,
    method: str = "recursive",
    friction: bool = False,
) -> np.ndarray:
    """Y(q, q̇, q̇r, q̈r) with Y π = M(q) q̈r + C(q, q̇) q̇r + G(q), shape (nv, 10 nb + nv).

    C is Pinocchio's ``computeCoriolisMatrix``; see the module docstring for the body-level
    formula f_b = I A + ½ [V ×* (I W) − I (V × W) + W ×* (I V)] and its regressor form. The
    rotor-inertia columns are diag(q̈r). At q̇r = q̇, q̈r = q̈ this is :func:`torque_regressor`.
    With ``friction`` the columns [diag(q̇), diag(tanh(q̇/v_s))] follow, at the *measured* q̇
    (not q̇r: friction is a force of the actual motion), shape (nv, 10 nb + 3 nv).

    Args:
        robot: the robot.
        q: configuration (nq,) [rad | m].
        v: velocity q̇ (nv,) [rad/s | m/s].
        v_ref: reference velocity q̇r (nv,) [rad/s | m/s].
        a_ref: reference acceleration q̈r (nv,) [rad/s² | m/s²].
        method: ``"recursive"`` (Jacobians and ``pin.bodyRegressor``, body by body) or
            ``"linearity"`` (each column from Pinocchio's CRBA, Coriolis matrix and gravity of
            a model with that one parameter perturbed; slower, a reference).
        friction: append the friction columns (module docstring).

    Raises:
        InvalidInputError: a wrong shape or a non-finite entry (named), an unknown method.
    """
    as_robot("robot", robot)
    q, v, v_ref, a_ref = _state(robot, q, v=v, v_ref=v_ref, a_ref=a_ref)
    if method not in ("recursive", "linearity"):
        raise InvalidInputError("method", method, "'recursive' or 'linearity'")
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is reported below, named
        if method == "recursive":
            body = _slotine_li_recursive(robot.model, robot.data, q, v, v_ref, a_ref)
        else:
            body = _slotine_li_by_linearity(robot.model, q, v, v_ref, a_ref)
    y = np.hstack([body, np.diag(a_ref), friction_columns(v)] if friction else [body, np.diag(a_ref)])
    return finite_result("slotine_li_regressor", y, ("q", "v", "v_ref", "a_ref"), q, v, v_ref, a_ref)


def _slotine_li_recursive(
    model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray, v_ref: np.ndarray, a_ref: np.ndarray
) -> np.ndarray:
    world = pin.ReferenceFrame.WORLD
    pin.computeJointJacobiansTimeVariation(model, data, q, v)
    gravity = model.gravity.vector
    out = np.zeros((model.nv, 10 * (model.njoints - 1)))
    for b in _bodies(model):
        jac = pin.getJointJacobian(model, data, b, world)
        djac = pin.getJointJacobianTimeVariation(model, data, b, world)
        to_local = data.oMi[b].inverse().toActionMatrix()
        jac_local = to_local @ jac
        vel = pin.Motion(jac_local @ v)
        ref = pin.Motion(jac_local @ v_ref)
        acc = pin.Motion(to_local @ (jac @ a_ref + djac @ v_ref - gravity))
        plus = pin.bodyRegressor(vel + ref, acc * 4.0 - vel.cross(ref) * 2.0)
        minus = pin.bodyRegressor(vel - ref, pin.Motion.Zero())
        out[:, 10 * (b - 1) : 10 * b] = 0.25 * (jac_local.T @ (plus - minus))
    return out


#: Reference body of the linearity method: 1 kg at the origin, unit inertia (physical).
_REFERENCE_BODY = np.array([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0])


def _slotine_li_by_linearity(
    model: pin.Model, q: np.ndarray, v: np.ndarray, v_ref: np.ndarray, a_ref: np.ndarray
) -> np.ndarray:
    work = model.copy()
    work.armature = np.zeros(model.nv)
    data = work.createData()
    reference = pin.Inertia.FromDynamicParameters(_REFERENCE_BODY)

    def evaluate() -> np.ndarray:
        return reference_torque(work, data, q, v, v_ref, a_ref)

    for b in _bodies(model):
        work.inertias[b] = reference
    base = evaluate()
    out = np.zeros((model.nv, 10 * (model.njoints - 1)))
    for b in _bodies(model):
        for k in range(10):
            work.inertias[b] = pin.Inertia.FromDynamicParameters(_REFERENCE_BODY + np.eye(10)[k])
            out[:, 10 * (b - 1) + k] = evaluate() - base
        work.inertias[b] = reference
    return out


def christoffel_coriolis_matrix(robot: Robot, q: ArrayLike, v: ArrayLike) -> np.ndarray:
    """The Christoffel-symbol Coriolis matrix C_ij = Σ_k Γ_ijk q̇_k, (nv, nv).

    Γ_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i), with ∂M/∂q_k exact from Pinocchio's RNEA
    derivatives at q̇ = 0: ∂(M e_j)/∂q = ∂RNEA(q, 0, e_j)/∂q − ∂RNEA(q, 0, 0)/∂q.

    Args:
        robot: a robot whose configuration is a vector space (nq = nv; e.g. a fixed base with
            revolute and prismatic joints).
        q: configuration (nq,) [rad | m].
        v: velocity (nv,) [rad/s | m/s].

    Returns:
        C [kg·m²/s, …], the unique C with Ṁ − 2C skew-symmetric and C(q, v) w = C(q, w) v.

    Raises:
        InvalidInputError: nq ≠ nv (free flyers, spherical or continuous joints), bad q, v.
    """
    as_robot("robot", robot)
    model = robot.model
    if model.nq != model.nv:
        raise InvalidInputError(
            "robot", robot.name, "a configuration space with nq = nv", f"nq = {model.nq}, nv = {model.nv}"
        )
    q, v = _state(robot, q, v=v)
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is reported below, named
        c = _christoffel(model, robot.data, q, v)
    return finite_result("christoffel_coriolis_matrix", c, ("q", "v"), q, v)


def _christoffel(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    n = model.nv
    zero = np.zeros(n)
    d0 = pin.computeRNEADerivatives(model, data, q, zero, zero)[0].copy()
    dmass = np.empty((n, n, n))  # dmass[i, j, k] = ∂M_ij / ∂q_k
    for j in range(n):
        dmass[:, j, :] = pin.computeRNEADerivatives(model, data, q, zero, np.eye(n)[j])[0] - d0
    gamma = 0.5 * (dmass + np.einsum("ikj->ijk", dmass) - np.einsum("jki->ijk", dmass))
    return np.einsum("ijk,k->ij", gamma, v)
