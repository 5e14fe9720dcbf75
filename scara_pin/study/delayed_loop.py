"""Computed torque with a one-period delay: the spectral radius per joint, a retuning rule, a check.

The loop. With ``delay_ticks = d`` (:mod:`scara_pin.sim.actuators`) the torque computed from
the measurement at t_k is applied over [t_{k+d}, t_{k+d+1}). On the nominal plant, computed
torque cancels M, C and G, and in regulation (or along a reference, for the error) each joint
linearises to a zero-order-hold double integrator driven by its own PD law (docs/sampling.md
derives the undelayed case; the delay only shifts the input):

    e_{k+1} = A e_k + B u_{k−d},   A = [[1, T], [0, 1]],  B = [T²/2, T]ᵀ,  u_k = −(K_p, K_v) e_k,

with e = (q − q_d, q̇ − q̇_d). Its state (e_k, u_{k−d}, …, u_{k−1}) gives the one-tick matrix
:func:`delayed_pd_matrix` ((2 + d) × (2 + d)), and its characteristic polynomial in closed form
(:func:`delayed_pd_polynomial`):

    z^d (z − 1)² + a (z + 1) + b (z − 1) = 0,   a = K_p T²/2,  b = K_v T.

For d = 1: z³ − 2z² + (1 + a + b) z + (a − b). The spectral radius is computed both ways
(the eigenvalues of the matrix, the roots of the polynomial: its companion matrix); they agree
to round-off (``tests/test_delay.py``).

With Table 2's gains at T = 1 ms (``benchmarks/delay_study.py`` prints them): ρ = 0.980,
1.017, 1.049, 0.894 for joints 1–4 with d = 1 (0.901, 0.933, 0.835, 0.776 without the
delay): **joints 2 and 3 are unstable.** :func:`check_growth` confirms it by simulation: a
1e-9 rad offset on one joint in regulation at the workspace centre, on the nominal plant with
the simulator's delay, grows per tick at the predicted rate.

The retuning rule (:func:`retune_kv`): keep each joint's K_p (the stiffness, which sets the
tracking error) and choose K_v to minimise the delayed loop's spectral radius,
K_v* = argmin_{K_v ∈ (0, 2/T]} ρ_d(K_p, K_v, T), a bounded scalar minimisation. At T = 1 ms,
d = 1 it gives :data:`CTC_DELAY_KV` (rounded to 1 s⁻¹), with ρ ≈ 0.84–0.88 on every joint.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from .._validation import real_scalar
from ..control import registry
from ..control.computed_torque import PAPER_KP, PAPER_KV
from ..control.references import hold
from ..exceptions import GainError, InvalidInputError, SimulationDivergedError
from ..model.robot import Robot, as_robot
from ..sim.simulator import simulate
from .sampled_loop import hold_reference

#: K_v [1/s] of computed torque retuned for a one-period delay at T = 1 ms by :func:`retune_kv`
#: (Table 2's K_p kept), rounded to 1 s⁻¹; ``tests/test_delay.py`` checks the rule returns them.
CTC_DELAY_KV = (520.0, 538.0, 550.0, 513.0)


def _positive(name: str, value: object, unit: str) -> float:
    x = real_scalar(name, value, f"a finite number > 0 {unit}")
    if not (math.isfinite(x) and x > 0):
        raise InvalidInputError(name, value, f"a finite number > 0 {unit}")
    return x


def _delay(d: object) -> int:
    if isinstance(d, bool | np.bool_) or not isinstance(d, int | np.integer) or d < 0:
        raise InvalidInputError("delay", d, "an integer ≥ 0 [controller periods]")
    return int(d)


def delayed_pd_matrix(kp: float, kv: float, dt: float, delay: int = 1) -> np.ndarray:
    """The one-tick matrix of the ZOH double integrator under PD with ``delay`` periods of delay.

    Args:
        kp: K_p [1/s²], finite > 0.
        kv: K_v [1/s], finite > 0.
        dt: period T [s].
        delay: d ≥ 0 [periods].

    Returns:
        The (2 + d, 2 + d) matrix on the state (e, ė, u_{k−d}, …, u_{k−1}) [rad, rad/s, rad/s²].
    """
    kp, kv = _positive("kp", kp, "[1/s²]"), _positive("kv", kv, "[1/s]")
    dt, d = _positive("dt", dt, "[s]"), _delay(delay)
    a = np.array([[1.0, dt], [0.0, 1.0]])
    b = np.array([0.5 * dt * dt, dt])
    k = np.array([kp, kv])
    if d == 0:
        return a - np.outer(b, k)
    z = np.zeros((2 + d, 2 + d))
    z[:2, :2] = a
    z[:2, 2] = b  # the oldest queued input acts now
    z[2:-1, 3:] = np.eye(d - 1)  # the queue moves up by one
    z[-1, :2] = -k  # the newest input: computed from e_k
    return z


def delayed_pd_polynomial(kp: float, kv: float, dt: float, delay: int = 1) -> np.ndarray:
    """Coefficients (highest power first) of z^d (z − 1)² + a (z + 1) + b (z − 1), a = K_p T²/2, b = K_v T.

    Args:
        kp: K_p [1/s²].
        kv: K_v [1/s].
        dt: T [s].
        delay: d ≥ 0 [periods].
    """
    kp, kv = _positive("kp", kp, "[1/s²]"), _positive("kv", kv, "[1/s]")
    dt, d = _positive("dt", dt, "[s]"), _delay(delay)
    a, b = 0.5 * kp * dt * dt, kv * dt
    coeffs = np.zeros(d + 3)
    coeffs[:3] = (1.0, -2.0, 1.0)
    coeffs[-2:] += (a + b, a - b)
    return coeffs


def delayed_pd_spectral_radius(kp: float, kv: float, dt: float, delay: int = 1) -> float:
    """ρ of :func:`delayed_pd_matrix` (its largest eigenvalue modulus); < 1 is stable [dimensionless]."""
    return float(np.max(np.abs(np.linalg.eigvals(delayed_pd_matrix(kp, kv, dt, delay)))))


@dataclass(frozen=True)
class Retuned:
    """One joint's retuned K_v and the delayed loop's spectral radius before and after.

    Attributes:
        kp: the kept K_p [1/s²]; kv: the paper's K_v [1/s]; kv_star: the retuned K_v [1/s].
        rho_paper: ρ with (kp, kv); rho_star: ρ with (kp, kv_star) [dimensionless].
    """

    kp: float
    kv: float
    kv_star: float
    rho_paper: float
    rho_star: float


def retune_kv(kp: float, kv: float, dt: float = 1e-3, delay: int = 1) -> Retuned:
    """The rule: keep K_p, K_v* = argmin over (0, 2/T] of the delayed loop's ρ (module docstring).

    Args:
        kp: K_p [1/s²].
        kv: the K_v it replaces [1/s].
        dt: T [s].
        delay: d ≥ 0 [periods].

    Raises:
        GainError: no K_v makes the delayed loop stable for this K_p (ρ* ≥ 1), naming ``kp``.
    """
    dt = _positive("dt", dt, "[s]")
    found = minimize_scalar(
        lambda x: delayed_pd_spectral_radius(kp, x, dt, delay),
        bounds=(1e-9 / dt, 2.0 / dt),
        method="bounded",
        options=dict(xatol=1e-6 / dt),
    )
    kv_star = float(found.x)
    rho_star = delayed_pd_spectral_radius(kp, kv_star, dt, delay)
    if not rho_star < 1.0:
        raise GainError("kp", kp, f"a K_p for which some K_v stabilises a {delay}-period delay at T = {dt:g} s")
    return Retuned(kp, kv, kv_star, delayed_pd_spectral_radius(kp, kv, dt, delay), rho_star)


def paper_retuned(dt: float = 1e-3, delay: int = 1) -> list[Retuned]:
    """:func:`retune_kv` on each joint of Table 2 (PAPER_KP, PAPER_KV)."""
    return [retune_kv(kp, kv, dt, delay) for kp, kv in zip(PAPER_KP, PAPER_KV)]


@dataclass(frozen=True)
class Growth:
    """A regulation run's measured growth per tick beside the predicted spectral radius.

    Attributes:
        joint: the offset joint (0-based).
        measured: the growth factor per tick of max|e| over two windows [dimensionless].
        fitted: ρ of the recurrence of order 2 + d fitted to the run's e_j by least squares
            (the largest root modulus) [dimensionless].
        predicted: :func:`delayed_pd_spectral_radius`.
        stopped_at: the time the run diverged [s], or None.
    """

    joint: int
    measured: float
    fitted: float
    predicted: float
    stopped_at: float | None


def check_growth(
    nominal: Robot,
    joint: int,
    *,
    kp: Sequence[float] = PAPER_KP,
    kv: Sequence[float] = PAPER_KV,
    dt: float = 1e-3,
    delay: int = 1,
    ticks: int = 80,
    offset: float = 1e-6,
) -> Growth:
    """CTC in regulation at the workspace centre with the delay, one joint offset: its growth per tick.

    Two measurements. The fitted one solves e_{k+n} = −Σ c_i e_{k+n−i} (n = 2 + d, every k
    of the run) for c by least squares and takes the largest root modulus of
    z^n + c_1 z^(n−1) + … + c_n: on the linearised loop every solution obeys the characteristic
    recurrence, so this recovers ρ whatever the phase of the oscillation. The measured factor
    is (max|e_j| over the last quarter of the ticks / max|e_j| over the second quarter)^(1/(ticks/2)),
    the envelope's growth. The defaults (80 ticks, 1e-6 rad) keep a mode of ρ = 0.83 above
    round-off and one of ρ = 1.05 in the linear range.

    Args:
        nominal: the nominal SCARA, also the plant.
        joint: the joint offset (0-based).
        kp: K_p per joint [1/s²].
        kv: K_v per joint [1/s].
        dt: T [s].
        delay: d [periods].
        ticks: periods simulated (a multiple of 4, ≥ 8).
        offset: the initial offset of the joint [rad | m].
    """
    as_robot("nominal", nominal)
    if isinstance(ticks, bool) or not isinstance(ticks, int) or ticks < 8 or ticks % 4:
        raise InvalidInputError("ticks", ticks, "a multiple of 4, ≥ 8")
    ref = hold_reference(nominal)
    ctrl = registry.build("CTC", nominal, dt=dt, kp=kp, kv=kv)
    q0 = ref.q + np.eye(nominal.nv)[joint] * _positive("offset", offset, "[rad | m]")
    predicted = delayed_pd_spectral_radius(kp[joint], kv[joint], dt, delay)
    try:
        res = simulate(
            nominal, ctrl, hold(ref.q), duration=ticks * dt, q0=q0, v0=np.zeros(nominal.nv), dt=dt,
            delay_ticks=delay, output_rate=None,
        )  # fmt: skip
    except SimulationDivergedError as exc:
        return Growth(joint, math.inf, math.inf, predicted, exc.time)
    e = np.abs(res.joint_error[:, joint])
    quarter = ticks // 4
    late, early = e[3 * quarter :].max(), e[quarter : 2 * quarter].max()
    signed, n = res.joint_error[:, joint], 2 + _delay(delay)
    lags = np.column_stack([signed[n - i : len(signed) - i] for i in range(1, n + 1)])
    c = np.linalg.lstsq(lags, -signed[n:], rcond=None)[0]
    fitted = float(np.max(np.abs(np.roots(np.concatenate(([1.0], c))))))
    return Growth(joint, float((late / early) ** (1.0 / (2 * quarter))), fitted, predicted, None)
