"""Identification of the SCARA's base parameters from a simulated (or recorded) run.

Beyond the paper: its controllers assume θ0 known ("an identification procedure gives the
parameters values shown in Table 1"). Here the base parameters are estimated by least squares
from a closed-loop run's measured q, q̇ and applied τ, with the closed-form regressor:

    τ_k = Y(q̄_k, q̄̇_k, q̄̇_k, q̈_k) θ,   q̄_k = (q_k + q_{k+1})/2,  q̄̇_k = (q̇_k + q̇_{k+1})/2,
    q̈_k = (q̇_{k+1} − q̇_k)/dt,

i.e. the torque held over [t_k, t_{k+1}) (zero-order hold) against the regressor at the
interval's midpoint, whose error is O(dt²) for a smooth motion.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping

import numpy as np

from .._validation import real_array, real_scalar
from ..exceptions import InvalidInputError
from ..model import scara_regressor as sr
from ..model.reduction import identify
from ..sim.results import SimulationResult


def midpoint_samples(result: SimulationResult) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(q̄, q̄̇, q̈, τ) at the midpoints of the controller intervals, each (N − 1, nv).

    Units [rad | m], [rad/s | m/s], [rad/s² | m/s²], [N·m | N].
    """
    if len(result.t) < 2:
        raise InvalidInputError("result", len(result.t), "a run with at least two samples")
    dt = np.diff(result.t)[:, None]
    q = 0.5 * (result.q[1:] + result.q[:-1])
    v = 0.5 * (result.v[1:] + result.v[:-1])
    a = (result.v[1:] - result.v[:-1]) / dt
    return q, v, a, result.tau[:-1]


def identify_scara(
    result: SimulationResult,
    *,
    torque_noise_std: float = 0.0,
    seed: int = 0,
    start: float = 0.0,
) -> dict[str, float]:
    """Least-squares base parameters of the plant that produced ``result``.

    Args:
        result: a run of the SCARA (any controller; the motion must excite every base
            parameter, e.g. a :class:`~scara_pin.control.references.JointSine` reference).
        torque_noise_std: white noise added to the torques before the fit [N·m | N]
            (scalar or (4,)), seeded by ``seed``.
        seed: seed of the numpy generator of the torque noise.
        start: ignore the samples before this time [s] (e.g. a start-up transient).

    Returns:
        The base parameters by name (:data:`scara_pin.model.scara_regressor.COLUMNS`).

    Raises:
        InvalidInputError: not a SCARA run, ``start`` leaving no interval of the run, a bad noise
            std or seed (each naming the argument), or a run that does not excite every base
            parameter (rank-deficient).
    """
    if not isinstance(result, SimulationResult) or result.q.ndim != 2 or result.q.shape[1:] != (4,):
        raise InvalidInputError("result", result, "a SimulationResult of the SCARA (q of shape (N, 4))")
    std = real_array("torque_noise_std", torque_noise_std, "a finite std ≥ 0 [N·m | N], scalar or (4,)")
    if std.shape not in ((), (4,)) or not np.all(np.isfinite(std)) or np.any(std < 0):
        raise InvalidInputError("torque_noise_std", torque_noise_std, "a finite std ≥ 0 [N·m | N], scalar or (4,)")
    if isinstance(seed, bool | np.bool_) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise InvalidInputError("seed", seed, "a generator seed, an integer ≥ 0")
    start = real_scalar("start", start, "a finite time [s]")
    q, v, a, tau = midpoint_samples(result)
    last = float(result.t[-2])  # the start of the run's last interval
    if not (math.isfinite(start) and start <= last + 1e-12):
        raise InvalidInputError(
            "start",
            start,
            f"a finite time ≤ {last:g} s, the start of the run's last interval",
            "no sample would be left",
        )
    keep = result.t[:-1] >= start - 1e-12
    q, v, a, tau = q[keep], v[keep], a[keep], tau[keep]
    if np.any(std):
        gen = np.random.default_rng(int(seed))
        tau = tau + np.broadcast_to(std, (tau.shape[1],)) * gen.standard_normal(tau.shape)
    y = np.stack([sr.regressor(qk, vk, vk, ak) for qk, vk, ak in zip(q, v, a)])
    theta = identify(y, tau)
    return dict(zip(sr.COLUMNS, (float(x) for x in theta)))


def relative_errors(estimate: Mapping[str, float], truth: Mapping[str, float], floor: float = 1e-3) -> dict[str, float]:
    """|estimate − truth| / max(|truth|, floor) per name (``floor`` for parameters near 0)."""
    return {k: abs(estimate[k] - truth[k]) / max(abs(truth[k]), floor) for k in estimate}
