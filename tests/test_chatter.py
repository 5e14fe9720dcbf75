"""The chattering metrics on synthetic torques whose answers are known (seeded)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from scara_pin.exceptions import InvalidInputError
from scara_pin.sim import chatter
from scara_pin.sim.results import SimulationResult


def with_torque(tau: np.ndarray, dt: float = 1e-3) -> SimulationResult:
    n, nv = tau.shape
    z = np.zeros((n, nv))
    return SimulationResult(
        t=dt * np.arange(n),
        q=z,
        v=z,
        tau=tau,
        q_ref=z,
        v_ref=z,
        a_ref=z,
        x=np.zeros((n, 3)),
        x_ref=np.zeros((n, 3)),
        dt=dt,
    )


def test_smooth_sine_does_not_chatter_and_has_no_high_frequency_power():
    rng = np.random.default_rng(11)
    t = 1e-3 * np.arange(3001)
    amp, freq = rng.uniform(5, 50, 4), rng.uniform(0.5, 3, 4)  # crosses zero many times
    res = with_torque(amp * np.sin(2 * np.pi * freq * t[:, None]))
    np.testing.assert_array_equal(chatter.increment_sign_change_rate(res), 0.0)
    assert np.all(chatter.high_frequency_power_fraction(res) < 1e-3)
    np.testing.assert_allclose(chatter.peak_torque(res), amp, rtol=1e-3)
    # ∫ a² sin²(2π f t) dt over 3 s ≈ a² · 3 / 2
    np.testing.assert_allclose(chatter.control_effort(res), amp**2 * 1.5, rtol=0.05)


def test_alternation_has_rate_one_and_its_power_at_nyquist():
    n = 2000
    sign = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    res = with_torque(np.column_stack([sign, 3 * sign, 0 * sign, 0.004 * sign]))
    rate = chatter.increment_sign_change_rate(res)
    np.testing.assert_array_equal(rate, [1.0, 1.0, 0.0, 0.0])  # 0.008 N·m steps are below 0.01
    frac = chatter.high_frequency_power_fraction(res, cutoff=100.0)
    np.testing.assert_allclose(frac[[0, 1, 3]], 1.0, rtol=1e-12)
    assert frac[2] == 0.0  # a constant torque has no power
    noisy = with_torque(0.981 + 1e-13 * np.random.default_rng(3).standard_normal((n, 4)))
    np.testing.assert_array_equal(chatter.high_frequency_power_fraction(noisy), 0.0)  # round-off is not power
    np.testing.assert_allclose(chatter.torque_total_variation(res), [2 * (n - 1), 6 * (n - 1), 0, 0.008 * (n - 1)])
    np.testing.assert_allclose(chatter.control_effort(res), [1, 9, 0, 1.6e-5] * np.array((n - 1) * 1e-3))


def test_step_total_variation_is_its_size_and_windows_apply():
    t = 1e-3 * np.arange(1001)
    tau = np.zeros((1001, 4))
    tau[t >= 0.5, 1] = 7.5
    res = with_torque(tau)
    np.testing.assert_allclose(chatter.torque_total_variation(res), [0, 7.5, 0, 0])
    np.testing.assert_array_equal(chatter.torque_total_variation(res, window=(0.6, 1.0)), 0.0)
    assert chatter.increment_sign_change_rate(res)[1] == 0.0
    assert chatter.peak_torque(res, window=(0.0, 0.4))[1] == 0.0


def test_bad_arguments_are_named():
    res = with_torque(np.zeros((10, 4)))
    for call, name in [
        (lambda: chatter.increment_sign_change_rate(res, threshold=-1.0), "threshold"),
        (lambda: chatter.high_frequency_power_fraction(res, cutoff=0.0), "cutoff"),
        (lambda: chatter.peak_torque(res, window=(5.0, 6.0)), "window"),
        (lambda: chatter.peak_torque("res"), "result"),
        (lambda: chatter.peak_torque(dataclasses.replace(res, meta={"record": "fine"})), "result"),
    ]:
        with pytest.raises(InvalidInputError) as info:
            call()
        assert info.value.argument == name


@pytest.mark.parametrize("n", [2, 3, 8, 9, 2500, 2501])
def test_the_power_fraction_is_scipys_periodogram(n) -> None:
    """The rfft form equals scipy.signal.periodogram's one-sided density ratio (odd and even lengths)."""
    import scipy.signal

    gen = np.random.default_rng(n)
    tau = gen.standard_normal((n, 3)) + np.sin(0.3 * np.arange(n))[:, None] + 5.0
    f, p = scipy.signal.periodogram(tau, fs=1e3, detrend="constant", axis=0)
    expected = p[f > 100.0].sum(axis=0) / p[f > 0].sum(axis=0)
    got = chatter.tick_summary(tau, 1e-3)["power_above_100_hz"]
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-15)
