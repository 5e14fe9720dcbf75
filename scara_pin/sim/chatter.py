"""Chattering metrics of the torque, each defined with its formula and threshold.

All are computed per joint on the torque the controller held over each tick, τ_k over
[t_k, t_k + dt) (the tick record: ``result``, not ``result.fine``, whose τ repeats each τ_k m
times and would dilute the tick-to-tick increments; a fine record is refused). Each returns an
(nv,) array. ``window`` = (start, stop) [s] keeps the ticks with start ≤ t_k ≤ stop (default
the whole run), checked as in :mod:`scara_pin.sim.metrics`; the tick-to-tick increment is

    Δτ_k = τ_{k+1} − τ_k,   for consecutive ticks k, k + 1 of the window.
"""

from __future__ import annotations

import numpy as np

from .._validation import real_scalar
from ..exceptions import InvalidInputError
from .metrics import _pair, _result
from .results import SimulationResult

#: Default noise threshold on |Δτ_k| of :func:`increment_sign_change_rate` [N·m | N].
INCREMENT_THRESHOLD = 0.01

#: RMS variation about the mean below which a torque counts as constant [N·m | N].
POWER_FLOOR = 1e-6

#: Default cutoff of :func:`high_frequency_power_fraction` [Hz].
CUTOFF_FREQUENCY = 100.0


def _ticks(result: object, window: tuple[float, float] | None) -> tuple[np.ndarray, np.ndarray, float]:
    """(t, τ) of the ticks in the window, and dt; the fine record refused."""
    result = _result(result)
    if result.meta.get("record") == "fine":
        raise InvalidInputError("result", result, "the tick record (result, not result.fine)")
    t, tau = result.t, result.tau
    if window is not None:
        start, stop = _pair(window)
        keep = (t >= start - 1e-12) & (t <= stop + 1e-12)
        t, tau = t[keep], tau[keep]
    if len(t) < 1:
        run = f"[{result.t[0]:g}, {result.t[-1]:g}] s"
        raise InvalidInputError("window", window, f"a window holding ticks of the run {run}")
    return t, tau, result.dt


def torque_total_variation(result: SimulationResult, window: tuple[float, float] | None = None) -> np.ndarray:
    """Total variation of each joint's torque, TV_j = Σ_k |Δτ_{k,j}|, (nv,) [N·m | N].

    A step of size c has TV = c; a period-2 cycle ±a has TV = 2a a tick.
    """
    _, tau, _ = _ticks(result, window)
    return _total_variation(tau)


def _total_variation(tau: np.ndarray) -> np.ndarray:
    return np.abs(np.diff(tau, axis=0)).sum(axis=0)


def increment_sign_change_rate(
    result: SimulationResult, threshold: float = INCREMENT_THRESHOLD, window: tuple[float, float] | None = None
) -> np.ndarray:
    """Fraction of consecutive increment pairs whose sign flips, per joint, (nv,) in [0, 1].

    rate_j = #{k : Δτ_{k,j} · Δτ_{k+1,j} < 0 and |Δτ_{k,j}|, |Δτ_{k+1,j}| > threshold} / (K − 1)

    over the K increments of the window (0 for K < 2). A ±a alternation (a > threshold / 2) has
    rate 1. The threshold [N·m | N] keeps smooth torques out: two consecutive increments of
    opposite signs satisfy |Δτ_k| + |Δτ_{k+1}| = |Δτ_{k+1} − Δτ_k| ≤ max|τ̈| dt², so a torque
    with max|τ̈| < 2·threshold/dt² (2e4 N·m/s² at dt = 1 ms and the default 0.01 N·m) never
    counts, whether or not it crosses zero.
    """
    thr = real_scalar("threshold", threshold, "a finite threshold ≥ 0 [N·m | N]")
    if not (np.isfinite(thr) and thr >= 0):
        raise InvalidInputError("threshold", threshold, "a finite threshold ≥ 0 [N·m | N]")
    _, tau, _ = _ticks(result, window)
    return _sign_change_rate(tau, thr)


def _sign_change_rate(tau: np.ndarray, thr: float) -> np.ndarray:
    d = np.diff(tau, axis=0)
    if len(d) < 2:
        return np.zeros(tau.shape[1:])
    big = np.abs(d) > thr
    flips = (d[:-1] * d[1:] < 0) & big[:-1] & big[1:]
    return flips.sum(axis=0) / (len(d) - 1)


def high_frequency_power_fraction(
    result: SimulationResult, cutoff: float = CUTOFF_FREQUENCY, window: tuple[float, float] | None = None
) -> np.ndarray:
    """Fraction of each joint's torque power above ``cutoff`` [Hz], (nv,) in [0, 1].

    P_j(f) is the periodogram of τ_{k,j} over the window's ticks (sampled at 1/dt, mean
    removed, boxcar window: ``scipy.signal.periodogram``'s one-sided density, here from numpy's
    ``rfft``, 40× quicker on a 2,500-tick window); the fraction is
    Σ_{f > cutoff} P_j(f) / Σ_{f > 0} P_j(f), 0 for a constant torque. A ±1 alternation puts
    all its power at the Nyquist frequency 1/(2 dt), fraction 1. A torque whose RMS variation
    about its mean is ≤ :data:`POWER_FLOOR` counts as constant (fraction 0): the round-off in a
    constant gravity torque is white and would otherwise read as ≈ 1 − 2 cutoff·dt.
    """
    fc = real_scalar("cutoff", cutoff, "a finite frequency > 0 [Hz]")
    if not (np.isfinite(fc) and fc > 0):
        raise InvalidInputError("cutoff", cutoff, "a finite frequency > 0 [Hz]")
    _, tau, dt = _ticks(result, window)
    return _power_fraction(tau, dt, fc)


def _power_fraction(tau: np.ndarray, dt: float, fc: float) -> np.ndarray:
    # scipy.signal.periodogram's one-sided density (mean removed, boxcar), from numpy's rfft:
    # |X_k|² doubled but for the DC and (N even) the Nyquist bins; its scale cancels in the ratio
    n = tau.shape[0]
    f = np.fft.rfftfreq(n, dt)
    centred = tau - tau.mean(axis=0)
    spectrum = np.fft.rfft(centred, axis=0)
    p = spectrum.real**2 + spectrum.imag**2
    p[1 : (n + 1) // 2] *= 2.0
    total = p[f > 0].sum(axis=0)
    high = p[f > fc].sum(axis=0)
    varies = np.sqrt((centred * centred).sum(axis=0) / n) > POWER_FLOOR  # numpy's std, from the centred torque
    return np.divide(high, total, out=np.zeros_like(total), where=varies & (total > 0))


def control_effort(result: SimulationResult, window: tuple[float, float] | None = None) -> np.ndarray:
    """∫ τ_j² dt of the held torque over the window, E_j = Σ_k τ_{k,j}² dt, (nv,) [N²·m²·s | N²·s].

    The sum runs over the ticks k of the window but its last (the held τ_k covers
    [t_k, t_k + dt), so the integral over [t_first, t_last] is exact).
    """
    _, tau, dt = _ticks(result, window)
    return _effort(tau, dt)


def _effort(tau: np.ndarray, dt: float) -> np.ndarray:
    return (tau[:-1] ** 2).sum(axis=0) * dt


def peak_torque(result: SimulationResult, window: tuple[float, float] | None = None) -> np.ndarray:
    """Largest |τ_{k,j}| over the window's ticks, (nv,) [N·m | N]."""
    _, tau, _ = _ticks(result, window)
    return np.abs(tau).max(axis=0)


def window_ticks(result: SimulationResult, window: tuple[float, float] | None = None) -> tuple[np.ndarray, float]:
    """(τ of the window's ticks (N, nv) [N·m | N], dt [s]) of a run's tick record (module docstring)."""
    _, tau, dt = _ticks(result, window)
    return tau, dt


def tick_summary(tau: np.ndarray, dt: float) -> dict[str, np.ndarray]:
    """Every metric of this module, at the defaults, from tick torques ``tau`` (N, ...) [N·m | N].

    ``tau`` holds the torque of N consecutive ticks along axis 0 (one run's (N, nv), or a batch's
    (N, B, nv)), ``dt`` the period [s]. Returns ``sign_change_rate``, ``power_above_100_hz``,
    ``total_variation``, ``effort`` and ``peak_torque``, each of shape ``tau.shape[1:]``: the
    values the functions above give on a run's ticks (the same arithmetic).
    """
    return {
        "sign_change_rate": _sign_change_rate(tau, INCREMENT_THRESHOLD),
        "power_above_100_hz": _power_fraction(tau, dt, CUTOFF_FREQUENCY),
        "total_variation": _total_variation(tau),
        "effort": _effort(tau, dt),
        "peak_torque": np.abs(tau).max(axis=0),
    }
