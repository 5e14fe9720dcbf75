"""The SCARA's closed-form dynamics vectorised over B plants: the kernels of :mod:`scara_pin.batch.simulate`.

One source: :func:`scara_pin.model.scara_regressor.regressor` (Y(q, q̇, q̇r, q̈r) θ = M q̈r +
C q̇r + G, :data:`~scara_pin.model.scara_regressor.COLUMNS`). :func:`batch_regressor` is that
function's formula on arrays, entry by entry; :func:`mass_matrix` and :func:`bias` are the same
formula collected by parameter, with M's columns Y(q, 0, 0, e_j) θ − G and C q̇ + G = Y(q, q̇,
q̇, 0) θ (``tests/test_batched.py`` checks all three against the scalar regressor term by
term). With A2 = d2 (C2 MX2R − S2 MY2R), A23 = d2 (C23 MX3R − S23 MY3R), A3 = d3 (C3 MX3R −
S3 MY3R), and B2, B23, B3 the same with C → S, S → −C:

    M11 = ZZ1R + ZZ2R + ZZ3R + 2 (A2 + A23 + A3),  M12 = ZZ2R + ZZ3R + A2 + A23 + 2 A3,
    M13 = ZZ3R + A23 + A3,  M22 = ZZ2R + ZZ3R + 2 A3 + Ia2,  M23 = ZZ3R + A3,
    M33 = ZZ3R + Ia3,  M44 = Ia4 + M4 (joint 4 decoupled);
    with p1 = q̇1², p2 = (q̇1 + q̇2)², p3 = (q̇1 + q̇2 + q̇3)²:
    h1 = −(p2 − p1) B2 − (p3 − p1) B23 − (p3 − p2) B3,  h2 = p1 (B2 + B23) − (p3 − p2) B3,
    h3 = p1 B23 + p2 B3,  h4 = g M4.

Layout: joint-major, every quantity (n, B) with one row per joint or parameter, so that each
operation runs on contiguous rows of B floats. Nothing here validates (the batched simulator
checks its inputs once); d2, d3 are the nominal arm lengths of :mod:`scara_pin.model.parameters`.
"""

from __future__ import annotations

import numpy as np

from ..model.parameters import D2, D3, GRAVITY
from ..model.scara_ik import ScaraKinematics


def _trig(q: np.ndarray) -> tuple[np.ndarray, ...]:
    """(C2, S2, C3, S3, C23, S23), each (B,), of configurations (4, B) [rad | m].

    C23 and S23 from the addition formulas (four trigonometric calls, not six: they are most
    of a tick's cost); they differ from cos(q2 + q3) by rounding.
    """
    c2, s2, c3, s3 = np.cos(q[1]), np.sin(q[1]), np.cos(q[2]), np.sin(q[2])
    return c2, s2, c3, s3, c2 * c3 - s2 * s3, s2 * c3 + c2 * s3  # C23, S23 by the addition formulas


def _couplings(q: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, ...]:
    """(A2, A23, A3, B2, B23, B3) of the module docstring, each (B,) or broadcast [kg·m²]."""
    c2, s2, c3, s3, c23, s23 = _trig(q)
    mx2, mx3, my2, my3 = theta[3], theta[4], theta[5], theta[6]
    a2 = D2 * (c2 * mx2 - s2 * my2)
    a23 = D2 * (c23 * mx3 - s23 * my3)
    a3 = D3 * (c3 * mx3 - s3 * my3)
    b2 = D2 * (s2 * mx2 + c2 * my2)
    b23 = D2 * (s23 * mx3 + c23 * my3)
    b3 = D3 * (s3 * mx3 + c3 * my3)
    return a2, a23, a3, b2, b23, b3


def mass_matrix(q: np.ndarray, theta: np.ndarray, couplings: tuple | None = None) -> tuple[np.ndarray, ...]:
    """M(q)'s distinct entries (M11, M12, M13, M22, M23, M33, M44), each (B,) [kg·m² | kg].

    Args:
        q: configurations (4, B) [rad, rad, rad, m].
        theta: base parameters (11, B) or (11, 1), :data:`~scara_pin.model.scara_regressor.COLUMNS`.
        couplings: :func:`_couplings` already computed at (q, θ), or None.
    """
    a2, a23, a3, _, _, _ = _couplings(q, theta) if couplings is None else couplings
    zz1, zz2, zz3 = theta[0], theta[1], theta[2]
    zz23 = zz2 + zz3
    m13 = zz3 + a23 + a3
    m12 = zz23 + a2 + a23 + 2.0 * a3
    m11 = zz1 + zz23 + 2.0 * (a2 + a23 + a3)
    m22 = zz23 + 2.0 * a3 + theta[7]
    m23 = zz3 + a3
    m33 = zz3 + theta[8]
    m44 = theta[9] + theta[10]
    return m11, m12, m13, m22, m23, m33, m44


def bias(q: np.ndarray, v: np.ndarray, theta: np.ndarray, couplings: tuple | None = None) -> np.ndarray:
    """The bias h = C(q, q̇) q̇ + G(q), (4, B) [N·m, N·m, N·m, N] (module docstring).

    Args:
        q: configurations (4, B) [rad, rad, rad, m].
        v: velocities (4, B) [rad/s, rad/s, rad/s, m/s].
        theta: base parameters (11, B) or (11, 1).
        couplings: :func:`_couplings` already computed at (q, θ), or None.
    """
    _, _, _, b2, b23, b3 = _couplings(q, theta) if couplings is None else couplings
    w1 = v[0]
    w12 = w1 + v[1]
    p1, p2 = w1 * w1, w12 * w12
    w123 = w12 + v[2]
    p3 = w123 * w123
    w = p3 - p2
    out = np.empty((4, v.shape[1]))
    out[0] = -(p2 - p1) * b2 - (p3 - p1) * b23 - w * b3
    out[1] = p1 * (b2 + b23) - w * b3
    out[2] = p1 * b23 + p2 * b3
    out[3] = GRAVITY * theta[10]
    return out


def inverse_dynamics(q: np.ndarray, v: np.ndarray, a: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """M(q) q̈ + C(q, q̇) q̇ + G(q), (4, B) [N·m | N], at accelerations a (4, B) [rad/s² | m/s²]."""
    cp = _couplings(q, theta)
    m11, m12, m13, m22, m23, m33, m44 = mass_matrix(q, theta, cp)
    out = bias(q, v, theta, cp)
    a1, a2, a3 = a[0], a[1], a[2]
    out[0] += m11 * a1 + m12 * a2 + m13 * a3
    out[1] += m12 * a1 + m22 * a2 + m23 * a3
    out[2] += m13 * a1 + m23 * a2 + m33 * a3
    out[3] += m44 * a[3]
    return out


def forward_dynamics(q: np.ndarray, v: np.ndarray, tau: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q)), (4, B) [rad/s² | m/s²], τ (4, B) [N·m | N].

    The 3×3 block of the revolute joints by its adjugate (M is symmetric positive definite;
    its condition number for the SCARA is small), joint 4 by division.
    """
    cp = _couplings(q, theta)
    m11, m12, m13, m22, m23, m33, m44 = mass_matrix(q, theta, cp)
    rhs = tau - bias(q, v, theta, cp)
    r1, r2, r3 = rhs[0], rhs[1], rhs[2]
    c11 = m22 * m33 - m23 * m23
    c12 = m13 * m23 - m12 * m33
    c13 = m12 * m23 - m13 * m22
    c22 = m11 * m33 - m13 * m13
    c23 = m12 * m13 - m11 * m23
    c33 = m11 * m22 - m12 * m12
    inv_det = 1.0 / (m11 * c11 + m12 * c12 + m13 * c13)
    out = np.empty_like(rhs)
    out[0] = (c11 * r1 + c12 * r2 + c13 * r3) * inv_det
    out[1] = (c12 * r1 + c22 * r2 + c23 * r3) * inv_det
    out[2] = (c13 * r1 + c23 * r2 + c33 * r3) * inv_det
    out[3] = rhs[3] / m44
    return out


def batch_regressor(q: np.ndarray, v: np.ndarray, v_ref: np.ndarray, a_ref: np.ndarray) -> np.ndarray:
    """:func:`~scara_pin.model.scara_regressor.regressor` for B states, (4, 11, B), entry by entry.

    Args:
        q: configurations (4, B) [rad, rad, rad, m].
        v: velocities q̇ (4, B) [rad/s, rad/s, rad/s, m/s].
        v_ref: reference velocities q̇r (4, B) [same units as v].
        a_ref: reference accelerations q̈r (4, B) [rad/s², rad/s², rad/s², m/s²].

    Returns:
        Y (4, 11, B), in the units of the scalar regressor; ``(Y * θ[None]).sum(1)`` = M q̈r + C q̇r + G.
    """
    c2, s2, c3, s3, c23, s23 = _trig(q)
    w1, w2, w3 = v[0], v[1], v[2]
    r1, r2, r3 = v_ref[0], v_ref[1], v_ref[2]
    a1, a2, a3, a4 = a_ref[0], a_ref[1], a_ref[2], a_ref[3]
    w12, r12, a12 = w1 + w2, r1 + r2, a1 + a2
    a123 = a12 + a3
    p1 = w1 * r1
    p2 = w12 * r12
    p3 = (w12 + w3) * (r12 + r3)
    e1, e2 = a1 + a123, a12 + a123
    u, w = p3 - p1, p3 - p2
    x2 = D2 * (c23 * a1 + s23 * p1)
    y2 = D2 * (c23 * p1 - s23 * a1)
    x3 = D3 * (c3 * e2 - s3 * w)
    y3 = D3 * (s3 * e2 + c3 * w)
    y = np.zeros((4, 11, q.shape[1]))
    y[0, 0], y[0, 1], y[0, 2] = a1, a12, a123
    y[0, 3] = D2 * (c2 * (a1 + a12) - s2 * (p2 - p1))
    y[0, 4] = D2 * (c23 * e1 - s23 * u) + x3
    y[0, 5] = -D2 * (s2 * (a1 + a12) + c2 * (p2 - p1))
    y[0, 6] = -D2 * (s23 * e1 + c23 * u) - y3
    y[1, 1], y[1, 2] = a12, a123
    y[1, 3] = D2 * (c2 * a1 + s2 * p1)
    y[1, 4] = x2 + x3
    y[1, 5] = D2 * (c2 * p1 - s2 * a1)
    y[1, 6] = y2 - y3
    y[1, 7] = a2
    y[2, 2] = a123
    y[2, 4] = x2 + D3 * (c3 * a12 + s3 * p2)
    y[2, 6] = y2 + D3 * (c3 * p2 - s3 * a12)
    y[2, 8] = a3
    y[3, 9] = a4
    y[3, 10] = a4 + GRAVITY
    return y


def tool_positions(kin: ScaraKinematics, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The tool's (x, y, z) [m], each of q[0]'s shape, at configurations q (4, ...) [rad, rad, rad, m].

    :meth:`scara_pin.model.scara_ik.ScaraKinematics.positions`' closed form (the same
    operations), joint-major.
    """
    a, b = kin.tool_xy
    t1 = q[0]
    t12 = t1 + q[1]
    t123 = t12 + q[2]
    c, s = np.cos(t123), np.sin(t123)
    x = kin.base_xy[0] + kin.d2 * np.cos(t1) + kin.d3 * np.cos(t12) + (c * a - s * b)
    y = kin.base_xy[1] + kin.d2 * np.sin(t1) + kin.d3 * np.sin(t12) + (s * a + c * b)
    return x, y, kin.z0 + q[3]
