"""Identification of the SCARA's base parameters from a simulated (or recorded) run.

Beyond the paper: its controllers assume θ0 known ("an identification procedure gives the
parameters values shown in Table 1"). Here the base parameters are estimated by least squares
from a closed-loop run's measured q, q̇ and applied τ, with the closed-form regressor:

    τ_k = Y(q̄_k, q̄̇_k, q̄̇_k, q̈_k) θ,   q̄_k = (q_k + q_{k+1})/2,  q̄̇_k = (q̇_k + q̇_{k+1})/2,
    q̈_k = (q̇_{k+1} − q̇_k)/dt,

i.e. the torque held over [t_k, t_{k+1}) (zero-order hold) against the regressor at the
interval's midpoint, whose error is O(dt²) for a smooth motion. Pass ``result.fine`` (the plant
between the ticks, the torque held within each tick) for ten times the samples at a tenth of
the spacing.

Friction (``friction=True``): the 8 columns of
:data:`~scara_pin.model.scara_regressor.FRICTION_COLUMNS` at the measured q̄̇ join the 11
inertial ones, and F_v, F_c are estimated with them. :func:`identify_samples` takes samples from
anywhere (MuJoCo: ``tests/test_mujoco.py``); :func:`physical_consistency` checks an estimate;
:data:`EXCITATION` is a Fourier-series trajectory designed for a low condition number of the
stacked regressor (:mod:`scara_pin.study.excitation`).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_array, boolean, positive_scalar, real_array, real_mapping, real_scalar
from ..exceptions import InvalidInputError, PhysicalConsistencyError
from ..model import scara_regressor as sr
from ..model.parameters import fit_free_choices, scara_link_inertias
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


def identify_samples(
    q: ArrayLike,
    v: ArrayLike,
    a: ArrayLike,
    tau: ArrayLike,
    *,
    friction: bool = False,
    min_speed: float | ArrayLike = 0.0,
    sign_law: bool = False,
) -> dict[str, float]:
    """Least-squares SCARA base parameters from samples τ_k = Y(q_k, q̇_k, q̇_k, q̈_k) θ.

    Args:
        q: configurations (N, 4) [rad, rad, rad, m].
        v: velocities (N, 4) [rad/s, rad/s, rad/s, m/s] (the friction columns' q̇ too).
        a: accelerations (N, 4) [rad/s², rad/s², rad/s², m/s²].
        tau: joint torques (N, 4) [N·m, N·m, N·m, N], friction included.
        friction: estimate F_v, F_c too (:data:`~scara_pin.model.scara_regressor.FRICTION_COLUMNS`).
        min_speed: drop the rows of joint i where |q̇_i| < min_speed_i [rad/s | m/s], scalar or
            (4,) (a set-valued
            Coulomb force, e.g. MuJoCo's ``frictionloss``, is any value in [−F_c, F_c] there).
        sign_law: Coulomb columns sign(q̇) instead of tanh(q̇/v_s): the law of data from an engine
            with set-valued dry friction (MuJoCo), with ``min_speed`` above its sticking region.

    Returns:
        θ̂ by name: :data:`~scara_pin.model.scara_regressor.COLUMNS` (then the friction names).

    Raises:
        InvalidInputError: mismatched shapes, no sample, non-finite samples, a flag that is not a
            bool, or a rank-deficient stack.
    """
    friction, sign_law = boolean("friction", friction), boolean("sign_law", sign_law)
    q = as_array("q", q, (None, 4))
    n = q.shape[0]
    if n == 0:
        raise InvalidInputError("q", q, "at least one sample, shape (N, 4) with N ≥ 1", "an empty sample set")
    v, a, tau = as_array("v", v, (n, 4)), as_array("a", a, (n, 4)), as_array("tau", tau, (n, 4))
    expected = "finite speeds ≥ 0 [rad/s | m/s], scalar or (4,)"
    speed = real_array("min_speed", min_speed, expected)
    if speed.shape not in ((), (4,)) or not np.all(np.isfinite(speed)) or np.any(speed < 0):
        raise InvalidInputError("min_speed", min_speed, expected)
    y = np.stack([sr.regressor(qk, vk, vk, ak, friction=friction) for qk, vk, ak in zip(q, v, a)])
    if friction and sign_law:
        y[:, range(4), len(sr.COLUMNS) + 4 + np.arange(4)] = np.sign(v)
    keep = np.abs(v) >= speed
    theta = identify(y[keep], tau[keep])
    names = sr.COLUMNS + (sr.FRICTION_COLUMNS if friction else ())
    return dict(zip(names, (float(x) for x in theta)))


def physical_consistency(estimate: Mapping[str, float], *, tolerance: float = 1e-4) -> list[str]:
    """What is physically wrong with an estimate (an empty list: nothing).

    Checks: the slide's mass M4 > 0 [kg] (the only mass the base parameters hold alone); rotor
    inertias Ia2, Ia3, Ia4 ≥ −``tolerance`` [kg·m² | kg]; friction coefficients ≥ −``tolerance``
    (when present); and rigid bodies realising the inertial part: positive masses, positive
    definite central inertias obeying the triangle inequality
    (:func:`~scara_pin.model.parameters.fit_free_choices` then
    :func:`~scara_pin.model.parameters.scara_link_inertias`, Ia clipped at 0).

    Args:
        estimate: base parameters by name (:data:`~scara_pin.model.scara_regressor.COLUMNS`,
            optionally the friction names).
        tolerance: how far below 0 an estimate of a parameter whose true value may be 0 may lie,
            a finite number ≥ 0.

    Raises:
        InvalidInputError: ``estimate`` not a mapping of finite real numbers with every name of
            :data:`~scara_pin.model.scara_regressor.COLUMNS` (a missing one is named), a name
            that is not a base or friction parameter; a negative or non-finite ``tolerance``.
    """
    estimate = real_mapping("estimate", estimate, known=sr.COLUMNS + sr.FRICTION_COLUMNS, required=sr.COLUMNS)
    tolerance = positive_scalar("tolerance", tolerance, allow_zero=True)
    problems = []
    if not estimate.get("M4", 0.0) > 0:
        problems.append(f"M4 = {estimate.get('M4')} kg is not positive")
    for name in ("Ia2", "Ia3", "Ia4", *sr.FRICTION_COLUMNS):
        if name in estimate and estimate[name] < -tolerance:
            problems.append(f"{name} = {estimate[name]:.6g} is negative")
    inertial = {k: float(estimate[k]) for k in sr.COLUMNS}
    for name in ("Ia2", "Ia3", "Ia4"):
        inertial[name] = max(inertial[name], 0.0)
    try:
        scara_link_inertias(inertial, fit_free_choices(inertial))
    except PhysicalConsistencyError as exc:
        problems.append(f"no rigid SCARA: {exc}")
    return problems


def identify_scara(
    result: SimulationResult,
    *,
    torque_noise_std: float = 0.0,
    seed: int = 0,
    start: float = 0.0,
    friction: bool = False,
) -> dict[str, float]:
    """Least-squares base parameters of the plant that produced ``result``.

    Args:
        result: a run of the SCARA (any controller; the motion must excite every base
            parameter, e.g. a :class:`~scara_pin.control.references.JointSine` reference).
        torque_noise_std: white noise added to the torques before the fit [N·m | N]
            (scalar or (4,)), seeded by ``seed``.
        seed: seed of the numpy generator of the torque noise.
        start: ignore the samples before this time [s] (e.g. a start-up transient).
        friction: estimate the joint friction too (module docstring).

    Returns:
        The base parameters by name (:data:`scara_pin.model.scara_regressor.COLUMNS`, then
        :data:`~scara_pin.model.scara_regressor.FRICTION_COLUMNS` with ``friction``).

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
    friction = boolean("friction", friction)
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
    return identify_samples(q, v, a, tau, friction=friction)


def relative_errors(estimate: Mapping[str, float], truth: Mapping[str, float], floor: float = 1e-3) -> dict[str, float]:
    """|estimate − truth| / max(|truth|, floor) per name (``floor`` for parameters near 0).

    Raises:
        InvalidInputError: mappings that are not of finite real numbers, a name of ``estimate``
            missing from ``truth``, a ``floor`` that is not finite and > 0.
    """
    estimate = real_mapping("estimate", estimate)
    truth = real_mapping("truth", truth, required=tuple(estimate))
    floor = positive_scalar("floor", floor)
    return {k: abs(estimate[k] - truth[k]) / max(abs(truth[k]), floor) for k in estimate}
