"""The SCARA's Slotine–Li regressor in closed form: the function the sliding controllers call.

Notation: q = (q1, q2, q3, q4) [rad, rad, rad, m], q̇ its velocity, q̇r, q̈r the reference
velocity and acceleration of the sliding controller; C_i = cos q_i, S_i = sin q_i,
C23 = cos(q2 + q3), S23 = sin(q2 + q3); d2 = 0.5 m, d3 = 0.3 m; g = 9.81 m/s².

Derived with sympy from the links' standard parameters (``tools/derive_scara_regressor.py``),
with the Christoffel-symbol C, which equals Pinocchio's C for the SCARA (tested). Columns
:data:`COLUMNS`: the paper's Eq. (15) order with ZZ3 and ZZ4 merged into ZZ3R = ZZ3 + ZZ4
(they are not separately identifiable) and the column the paper lacks appended: M4, the tool
slide's mass, through which joint 4 carries gravity. ``regressor(q, v, v_ref, a_ref) @
theta(base)`` = M(q) q̈r + C(q, q̇) q̇r + G(q); it is plain Python floats into one numpy array
(about 7× pin.rnea checked, 3× through ``regressor.unchecked``, which takes four lists of floats
and is what the sliding controller calls). Eq. (15) as printed, and the erratum, are in
:mod:`scara_pin.study.eq15`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_vector, finite_result
from ..exceptions import InvalidInputError
from .friction import friction_columns, friction_parameters
from .parameters import D2, D3, GRAVITY, group_base_parameters
from .robot import Robot, as_robot
from .scara import scara_geometry

#: Columns of :func:`regressor`: the paper's order, ZZ3 and ZZ4 merged into ZZ3R, M4 appended.
COLUMNS: tuple[str, ...] = ("ZZ1R", "ZZ2R", "ZZ3R", "MX2R", "MX3R", "MY2R", "MY3R", "Ia2", "Ia3", "Ia4", "M4")
#: The friction columns ``regressor(..., friction=True)`` appends: viscous F_v1…F_v4, then
#: Coulomb F_c1…F_c4 (:mod:`scara_pin.model.friction`).
FRICTION_COLUMNS: tuple[str, ...] = ("Fv1", "Fv2", "Fv3", "Fv4", "Fc1", "Fc2", "Fc3", "Fc4")


def regressor(q: ArrayLike, v: ArrayLike, v_ref: ArrayLike, a_ref: ArrayLike, *, friction: bool = False) -> np.ndarray:
    """The SCARA's Slotine–Li regressor in base parameters, shape (4, 11), :data:`COLUMNS`.

    ``regressor(q, v, v_ref, a_ref) @ theta(base)`` = M(q) q̈r + C(q, q̇) q̇r + G(q), with
    C Pinocchio's (here equal to the Christoffel C). With ω2 = q̇1 + q̇2, ω3 = ω2 + q̇3 and
    ρ2, ρ3 the same sums of q̇r (d2, d3 the nominal arm lengths, g = 9.81 m/s²):

    - ZZ1R: (q̈r1, 0, 0, 0); ZZ2R: (q̈r1 + q̈r2) in rows 1–2; ZZ3R: (q̈r1 + q̈r2 + q̈r3) in rows 1–3;
    - MX2R: d2 [C2 (2q̈r1 + q̈r2) − S2 (ω2ρ2 − q̇1q̇r1)], d2 [C2 q̈r1 + S2 q̇1q̇r1];
    - MX3R: d2 [C23 (2q̈r1 + q̈r2 + q̈r3) − S23 (ω3ρ3 − q̇1q̇r1)] + d3 [C3 (2q̈r1 + 2q̈r2 + q̈r3)
      − S3 (ω3ρ3 − ω2ρ2)]; row 2: d2 [C23 q̈r1 + S23 q̇1q̇r1] + d3 [same]; row 3:
      d2 [C23 q̈r1 + S23 q̇1q̇r1] + d3 [C3 (q̈r1 + q̈r2) + S3 ω2ρ2];
    - MY2R, MY3R: the MX columns with C → −S and S → C;
    - Ia2, Ia3, Ia4: q̈r2, q̈r3, q̈r4 on their own rows; M4: (0, 0, 0, q̈r4 + g).

    Plain numpy, no Pinocchio call (:data:`~scara_pin.study.eq15.CORRECT` holds the same entries as text).

    With ``friction`` the 8 :data:`FRICTION_COLUMNS` follow, shape (4, 19): diag(q̇) and
    diag(tanh(q̇/v_s)) at the *measured* velocity q̇ (``v``, not q̇r: friction is a force of the
    actual motion), so that ``Y @ theta(base, friction=True)`` adds τ_f(q̇).

    Args:
        q: configuration (4,) [rad, rad, rad, m].
        v: velocity q̇ (4,) [rad/s, rad/s, rad/s, m/s].
        v_ref: reference velocity q̇r (4,) [same units as v].
        a_ref: reference acceleration q̈r (4,) [rad/s², rad/s², rad/s², m/s²].
        friction: append the friction columns.

    Returns:
        Y [rad/s² (ZZ*, Ia2, Ia3), m·rad/s² (MX*, MY*), m/s² (Ia4, M4); rad/s | m/s (Fv*), 1 (Fc*)]:
        Y θ in [N·m, N·m, N·m, N].

    Raises:
        ShapeError, NonFiniteError: an argument is not a finite (4,) vector (named).
    """
    state = _state(q, v, v_ref, a_ref)
    try:
        y = _regressor(*state)
    except (ValueError, OverflowError):  # math.cos of an overflowed q2 + q3
        y = np.full((4, 11), np.nan)
    if friction:
        y = np.hstack([y, friction_columns(np.array(state[1]))])
    return finite_result("regressor", y, ("q", "v", "v_ref", "a_ref"), *(np.array(x) for x in state))


def _state(q: ArrayLike, v: ArrayLike, v_ref: ArrayLike, a_ref: ArrayLike) -> tuple[list[float], ...]:
    """The four (4,) vectors checked by :func:`as_vector`, as lists of floats.

    :func:`as_vector` names the argument on failure; its fast path makes this cheap for float64
    arrays.
    """
    return (
        as_vector("q", q, 4).tolist(),
        as_vector("v", v, 4).tolist(),
        as_vector("v_ref", v_ref, 4).tolist(),
        as_vector("a_ref", a_ref, 4).tolist(),
    )


def _regressor(q: list[float], v: list[float], v_ref: list[float], a_ref: list[float]) -> np.ndarray:
    """:func:`regressor` without the checks or conversions.

    Four lists of four finite floats (the sliding controller's hot path, through
    ``regressor.unchecked``).
    """
    (_, q2, q3, _), (w1, w2, w3, _), (r1, r2, r3, _), (a1, a2, a3, a4) = q, v, v_ref, a_ref
    c2, s2, c3, s3 = math.cos(q2), math.sin(q2), math.cos(q3), math.sin(q3)
    c23, s23 = math.cos(q2 + q3), math.sin(q2 + q3)
    w12, r12, a12 = w1 + w2, r1 + r2, a1 + a2
    a123 = a12 + a3
    p1 = w1 * r1
    p2 = w12 * r12
    p3 = (w12 + w3) * (r12 + r3)
    e1, e2 = a1 + a123, a12 + a123  # 2q̈r1 + q̈r2 + q̈r3, 2q̈r1 + 2q̈r2 + q̈r3
    u, w = p3 - p1, p3 - p2
    d2, d3 = D2, D3
    x2 = d2 * (c23 * a1 + s23 * p1)  # d2 part of MX3R rows 2 and 3
    y2 = d2 * (c23 * p1 - s23 * a1)  # d2 part of MY3R rows 2 and 3
    x3 = d3 * (c3 * e2 - s3 * w)  # d3 part of MX3R rows 1 and 2
    y3 = d3 * (s3 * e2 + c3 * w)  # minus the d3 part of MY3R rows 1 and 2
    # fmt: off
    y = [
        a1, a12, a123, d2 * (c2 * (a1 + a12) - s2 * (p2 - p1)), d2 * (c23 * e1 - s23 * u) + x3,
        -d2 * (s2 * (a1 + a12) + c2 * (p2 - p1)), -d2 * (s23 * e1 + c23 * u) - y3, 0.0, 0.0, 0.0, 0.0,
        0.0, a12, a123, d2 * (c2 * a1 + s2 * p1), x2 + x3, d2 * (c2 * p1 - s2 * a1), y2 - y3, a2, 0.0, 0.0, 0.0,
        0.0, 0.0, a123, 0.0, x2 + d3 * (c3 * a12 + s3 * p2), 0.0, y2 + d3 * (c3 * p2 - s3 * a12), 0.0, a3, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, a4, a4 + GRAVITY,
    ]
    # fmt: on
    return np.fromiter(y, float, 44).reshape(4, 11)


#: The unchecked core, for callers that validated once (see :class:`TerminalSlidingController`).
regressor.unchecked = _regressor


def _theta(base: Mapping[str, float], names: tuple[str, ...]) -> np.ndarray:
    if not isinstance(base, Mapping):
        raise InvalidInputError("base", base, "a mapping of base-parameter names to values")
    missing = [k for k in names if k not in base]
    if missing:
        raise InvalidInputError("base", sorted(base), f"values for {list(names)}", f"missing {missing}")
    out = np.array([float(base[k]) for k in names])
    bad = [k for k, x in zip(names, out) if not math.isfinite(x)]
    if bad:
        raise InvalidInputError(f"base[{bad[0]!r}]", base[bad[0]], "a finite number")
    return out


def theta(base: Mapping[str, float], *, friction: bool = False) -> np.ndarray:
    """θ in :data:`COLUMNS` order from base parameters by name (e.g. ``robot.parameters``).

    Args:
        base: base-parameter values by name, at least every name of :data:`COLUMNS`
            [kg·m² (ZZ*, Ia2, Ia3), kg·m (MX*, MY*), kg (Ia4, M4)]; other names are ignored.
        friction: also the :data:`FRICTION_COLUMNS` [N·m·s/rad ×3, N·s/m, N·m ×3, N] (e.g.
            ``{**robot.parameters, **friction_values(robot)}``).

    Returns:
        (11,) [kg·m² (ZZ*, Ia2, Ia3), kg·m (MX*, MY*), kg (Ia4, M4)], (19,) with friction.

    Raises:
        InvalidInputError: a name of :data:`COLUMNS` is missing or its value is not finite.
    """
    return _theta(base, COLUMNS + FRICTION_COLUMNS if friction else COLUMNS)


def friction_values(robot: Robot) -> dict[str, float]:
    """The SCARA's friction by :data:`FRICTION_COLUMNS` name, from ``model.damping`` / ``model.friction``.

    Units: N·m·s/rad (Fv1–Fv3), N·s/m (Fv4), N·m (Fc1–Fc3), N (Fc4).
    """
    as_robot("robot", robot)
    return dict(zip(FRICTION_COLUMNS, (float(x) for x in friction_parameters(robot))))


def scara_grouping(robot: Robot) -> np.ndarray:
    """β of the closed-form grouping (:func:`scara_pin.model.parameters.group_base_parameters`), (11, 44).

    θ = β π in :data:`COLUMNS` order, with π the standard parameters of
    :func:`scara_pin.model.regressor.standard_parameters` (four bodies, then four rotor inertias).
    The grouping is linear, so β's column k is the grouping of the k-th unit vector.

    Args:
        robot: a SCARA; its arm lengths d2, d3 [m] are read from the model.

    Returns:
        β, shape (11, 44) [1, m or m²: the unit of θ_i per unit of π_k].

    Raises:
        InvalidInputError: the robot is not a SCARA (:func:`scara_pin.model.scara.scara_geometry`).
    """
    as_robot("robot", robot)
    d2, d3 = scara_geometry(robot)
    n = 44
    beta = np.zeros((len(COLUMNS), n))
    for k in range(n):
        pi = np.eye(n)[k]
        body = pi[:40].reshape(4, 10)
        grouped = group_base_parameters(body[:, 0], body[:, 1:3], body[:, 9], pi[40:], d2, d3)
        beta[:, k] = [grouped[c] for c in COLUMNS]
    return beta
