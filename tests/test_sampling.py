"""The sampling-period study: the linearised sampled loop against closed forms, the bisection, the order fit.

CTC on the nominal SCARA in regulation linearises to one ZOH double integrator per joint with
PD gains (the nominal model cancels M and G exactly at first order, and the SCARA's gravity
acts on the vertical joint alone, so ∂G/∂q = 0): per joint the tick map in (q̃, q̃̇) is
[[1 − K_p T²/2, T − K_v T²/2], [−K_p T, 1 − K_v T]], and by Jury's test it is stable iff
T < 2/K_v, T < 2 K_v/K_p and K_p T²/2 − K_v T + 2 > 0: with Table 2, T* = 2/K_v3 = 2 ms.
The linearised ITSM (r < 1: deadbeat on s, the surface's band slope λ_i = Λ_i (2 − p) ε^(p−1))
decouples the same way into z² − (1 − 3c/2) z − c/2, c = T λ_i: T* = 1/max λ_i.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from scara_pin.control.adaptive_sliding import AdaptiveTerminalSlidingController
from scara_pin.control.computed_torque import PAPER_KP, PAPER_KV, ComputedTorqueController
from scara_pin.control.implicit_sliding import ImplicitTerminalSlidingController
from scara_pin.control.terminal_sliding import DEFAULT_EPSILON, PAPER_LAMBDA, PAPER_P, TerminalSlidingController
from scara_pin.exceptions import InvalidInputError
from scara_pin.model import scara_regressor as sr
from scara_pin.study import limit_check as lc
from scara_pin.study import sampled_loop as sl
from scara_pin.study import sampling


def ctc(robot, dt):
    return ComputedTorqueController(robot, dt=dt)


def ctc_closed_form(t: float) -> float:
    """ρ of the CTC loop at period t: the largest over joints of the 2×2 ZOH PD map's."""
    out = 0.0
    for kp, kv in zip(PAPER_KP, PAPER_KV):
        a = np.array([[1 - kp * t * t / 2, t - kv * t * t / 2], [-kp * t, 1 - kv * t]])
        out = max(out, float(np.abs(np.linalg.eigvals(a)).max()))
    return out


@pytest.mark.parametrize("t", [1e-4, 5e-4, 1e-3, 1.9e-3, 2.1e-3, 3e-3])
def test_ctc_linearisation_matches_the_double_integrator(scara, t):
    assert sl.spectral_radius(ctc, scara, t) == pytest.approx(ctc_closed_form(t), abs=1e-5)


def test_ctc_limit_is_two_over_kv3(scara):
    lim = sl.stability_limit(ctc, scara, tolerance=1e-4)
    assert lim.bounded and lim.joint == 2
    assert 2e-3 * (1 - 1e-4) <= lim.period <= 2e-3
    assert lim.radius_below < 1 <= lim.radius_above


def test_itsm_linearisation_is_deadbeat_with_the_band_slope(scara):
    theta0 = sr.theta(scara.parameters)

    def itsm(robot, dt):
        return ImplicitTerminalSlidingController(robot, regressor=sr.regressor, theta0=theta0, dt=dt)

    lam = max(PAPER_LAMBDA) * (2 - PAPER_P) * DEFAULT_EPSILON ** (PAPER_P - 1)
    lim = sl.stability_limit(itsm, scara, tolerance=1e-4)
    assert lim.joint == 0 and "deadbeat" in lim.how
    assert lim.period == pytest.approx(1 / lam, rel=2e-4)
    c = 1.5e-3 * lam  # the scalar polynomial's root of largest modulus against J's
    root = np.abs(np.roots([1, -(1 - 1.5 * c), -c / 2])).max()
    assert sl.spectral_radius(itsm, scara, 1.5e-3) == pytest.approx(root, abs=1e-5)


def test_explicit_tsm_has_no_linearisation(scara):
    def tsm(robot, dt):
        return TerminalSlidingController(robot, rho=0.0)

    assert sl.tick_jacobian(tsm(scara, 1e-3), scara, 1e-3) is None
    lim = sl.stability_limit(tsm, scara)
    assert lim.period == 0 and "infinite slope" in lim.how and math.isinf(lim.radius_below)
    robust = TerminalSlidingController(
        scara, r=1.0, rho=0.01, regressor=sr.regressor, theta0=sr.theta(scara.parameters)
    )
    assert sl.linearised_law(robust, scara)[0] is None


def test_adaptation_enters_the_loop_through_the_gravity_column(scara):
    theta0 = sr.theta(scara.parameters)
    adaptive = AdaptiveTerminalSlidingController(scara, regressor=sr.regressor, theta0=theta0, dt=1e-3)
    frozen = AdaptiveTerminalSlidingController(scara, regressor=sr.regressor, theta0=theta0, dt=1e-3, gamma=0.0)
    assert sl.tick_jacobian(adaptive, scara, 1e-3).shape == (9, 9)
    assert sl.tick_jacobian(frozen, scara, 1e-3).shape == (8, 8)


def test_bisection_finds_the_first_crossing():
    # stable below 1.3 ms, unstable on [1.3, 2] ms, stable again above: T* is the first end
    def radius(t):
        return 2.0 if 1.3e-3 <= t < 2e-3 else 0.5

    period, bounded, below, above, hi = sl.largest_stable_period(radius, 1e-4, 5e-3, points=30, tolerance=1e-6)
    assert bounded and below == 0.5 and above == 2.0
    assert period < 1.3e-3 <= hi and hi - period <= 1e-6 * period
    assert sl.largest_stable_period(lambda t: 0.9, 1e-4, 1e-3)[:2] == (1e-3, False)
    assert sl.largest_stable_period(lambda t: math.inf, 1e-4, 1e-3)[:2] == (0.0, True)


@pytest.mark.parametrize(
    ("kw", "name"),
    [({"low": 0.0}, "low"), ({"high": 1e-5}, "high"), ({"points": 1}, "points"), ({"tolerance": 1.0}, "tolerance")],
)
def test_bisection_refuses_bad_arguments(kw, name):
    args = {"low": 1e-4, "high": 1e-3, **kw}
    with pytest.raises(InvalidInputError, match=name):
        sl.largest_stable_period(lambda t: 0.5, args.pop("low"), args.pop("high"), **args)


def test_error_order_fits_synthetic_power_laws():
    rng = np.random.default_rng(11)
    t = np.geomspace(1e-4, 2e-3, 8)
    assert sampling.error_order(t, 3e2 * t**3) == pytest.approx(3.0, abs=1e-12)
    noisy = 5.0 * t**1.5 * np.exp(0.01 * rng.standard_normal(t.size))
    assert sampling.error_order(t, noisy) == pytest.approx(1.5, abs=0.05)


@pytest.mark.parametrize(
    ("periods", "errors"), [([1e-3], [1e-6]), ([1e-3, 2e-3], [1e-6]), ([1e-3, -2e-3], [1, 1]), ([1e-3, 1e-3], [1, 2])]
)
def test_error_order_refuses_bad_data(periods, errors):
    with pytest.raises(InvalidInputError):
        sampling.error_order(periods, errors)


@pytest.mark.parametrize("periods", [[], [0.0], [-1e-3], [math.nan], [7e-4], [1e-3, 4e-3 / 3.0001]])
def test_periods_must_be_positive_and_divide_the_run(periods):
    with pytest.raises(InvalidInputError, match="periods"):
        sampling.check_periods(periods, 3.0)


def test_default_periods_divide_both_runs():
    assert sampling.check_periods(sampling.DEFAULT_PERIODS, 3.0) == sampling.DEFAULT_PERIODS
    assert sampling.check_periods(sampling.DEFAULT_PERIODS, 1.5) == sampling.DEFAULT_PERIODS
    assert sampling.check_periods(sampling.DEFAULT_PERIODS[2:], 1.2) == sampling.DEFAULT_PERIODS[2:]


def test_sweep_refuses_an_empty_mapping_and_a_bad_window(scara):
    with pytest.raises(InvalidInputError, match="controllers"):
        sampling.sweep_period({}, nominal=scara)
    with pytest.raises(InvalidInputError, match="window"):
        sampling.sweep_period({"CTC": ctc}, (1e-3,), nominal=scara, duration=0.6, window=(0.5, 0.7))


def test_regulation_brackets_the_ctc_limit(scara):
    lim = sl.stability_limit(ctc, scara)
    below, above = lc.check_limit(ctc, scara, lim)
    assert not below.growing and below.last.max() < 1e-9  # decays from the 1e-6 rad offset
    assert above.growing and above.stopped_at is not None  # grows until it leaves the joint limits


def test_sweep_records_a_diverging_run_and_scores_the_others(scara):
    theta0 = sr.theta(scara.parameters)

    def atsm(robot, dt):
        return AdaptiveTerminalSlidingController(robot, regressor=sr.regressor, theta0=theta0, dt=dt)

    sweep = sampling.sweep_period(
        {"CTC": ctc, "ATSM": atsm}, (1e-3, 2e-3), nominal=scara, duration=0.6, window=(0.5, 0.6)
    )
    good, bad = sweep.run("ATSM", 1e-3), sweep.run("ATSM", 2e-3)
    assert good.stable and 0 < good.error_at_ticks <= good.error_between
    assert not bad.stable and 0 < bad.stopped_at < 0.6 and math.isnan(bad.error_between)
    assert sweep.run("CTC", 2e-3).stable
    assert math.isnan(sweep.orders()["ATSM"]) and np.isfinite(sweep.orders()["CTC"])
    data = json.loads(json.dumps(sampling.as_json(sweep), allow_nan=False))
    assert data["controllers"]["ATSM"]["runs"][1]["error_between"] is None
    assert "| 2 |" in sampling.markdown_table(sweep)


@pytest.mark.slow
def test_period_figure_and_files(scara, tmp_path):
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    from scara_pin.viz import period_figure

    seen = []
    study = sampling.period_study(
        controllers={"CTC": ctc}, nominal=scara, periods=(1e-3, 2e-3), duration=0.6, window=(0.5, 0.6)
    )
    paths = period_figure.write_period_report(*study, tmp_path, written=seen.append)
    assert seen == paths and [p.name for p in paths] == ["period_sweep.png", "period_sweep.md", "period_sweep.json"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads(paths[2].read_text())
    assert data["controllers"]["CTC"]["stability_limit"]["period"] == pytest.approx(2e-3, rel=1e-3)
    sweep = sampling.sweep_period({"CTC": ctc}, (1e-3, 2e-3), nominal=scara, duration=0.6, window=(0.5, 0.6))
    artists = period_figure.plot_period_sweep(sweep, {"CTC": sl.stability_limit(ctc, scara)}, Figure().add_subplot())
    assert len(artists["CTC"]) == 2  # the line and the limit
