"""The adaptive terminal sliding controller: bounded estimate, convergence under excitation, V, gains."""

from __future__ import annotations

import numpy as np
import pytest

import scara_pin as sp
from scara_pin.control.adaptive_sliding import AdaptiveTerminalSlidingController, scaled_gamma
from scara_pin.control.controller import ReferencePoint
from scara_pin.control.references import JointSine, TabulatedReference
from scara_pin.control.terminal_sliding import PAPER_K
from scara_pin.exceptions import GainError
from scara_pin.model import dynamics
from scara_pin.model import scara_regressor as sr
from scara_pin.sim.plants import perturbed_plant, random_plants

NOMINAL = sp.load_scara()
THETA0 = sr.theta(NOMINAL.parameters)
CENTRE = np.array([0.2, -0.8, 1.5, 0.02])  # the left elbow, away from q3 = −0.46 rad
#: The well-excited columns of the test path (MY2R is poorly excited: docs/regressor.md;
#: Ia2, Ia3 are held at 0 by the default box).
WELL_EXCITED = ("ZZ1R", "ZZ2R", "ZZ3R", "MX2R", "MX3R", "MY3R", "Ia4")


def _controller(**kw: object) -> AdaptiveTerminalSlidingController:
    return AdaptiveTerminalSlidingController(NOMINAL, regressor=sr.regressor, theta0=THETA0, **kw)


def _exciting(duration: float, dt: float) -> TabulatedReference:
    """Two sines on every joint (1.3 and 3.1 rad/s, different phases): a persistently exciting path.

    Tabulated on the ticks, so that the fine record evaluates it on all its times at once
    (sim.dense.fine_reference) rather than one call a sample.
    """
    slow = JointSine(centre=CENTRE, amplitude=[0.5, 0.5, 0.4, 0.01], angular_velocity=1.3, phase=[0, 1, 2, 3])
    fast = JointSine(centre=np.zeros(4), amplitude=[0.2, 0.3, 0.3, 0.005], angular_velocity=3.1, phase=[2, 0, 1, 0.5])

    def reference(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        a, b = slow(t), fast(t)
        return a[0] + b[0], a[1] + b[1], a[2] + b[2]

    return TabulatedReference(reference, duration, dt)


def test_theta_hat_stays_in_its_box_for_random_plants_and_gains():
    rng = np.random.default_rng(11)
    for fractions, plant in random_plants(NOMINAL, 3, seed=5):
        del fractions
        ctrl = _controller(
            k=np.array(PAPER_K) * rng.uniform(0.5, 1.5, 4),
            gamma=scaled_gamma(THETA0, 10 ** rng.uniform(3, 6)),
            bound=rng.uniform(0.36, 0.6),
            record=True,
        )
        ref = _exciting(2.0, 1e-3)
        sp.simulate(plant, ctrl, ref, duration=2.0, q0=ref(0.0).q + 1e-3, dt=1e-3)
        history = np.array(ctrl.theta_history + [ctrl.theta_hat])
        assert len(history) == 2002  # θ̂_0 … θ̂_2000 used at the ticks, then θ̂_2001
        assert np.all(history >= ctrl.theta_min) and np.all(history <= ctrl.theta_max)
        ctrl.reset()
        assert np.array_equal(ctrl.theta_hat, THETA0) and ctrl.theta_history == []


def test_error_and_parameter_error_go_to_zero_on_an_exciting_path():
    plant = perturbed_plant(NOMINAL, {"ZZ1R": 0.3, "ZZ2R": 0.25, "MX2R": -0.3, "MX3R": 0.3, "MY3R": -0.25, "Ia4": 0.3})
    truth = sr.theta(plant.parameters)
    ctrl = _controller()
    ref = _exciting(20.0, 1e-3)
    res = sp.simulate(plant, ctrl, ref, duration=20.0, q0=ref(0.0).q + 1e-3, dt=1e-3)
    err = np.abs(res.q - res.q_ref).max(axis=1)
    first, last = err[res.t < 1.0].max(), err[res.t > 19.0].max()
    # the floor at 1 ms is the zero-order hold's (≈ 1e-6 rad, measured 2.9e-6 in the last second)
    assert last < 1e-2 * first and last < 1e-5, (first, last)
    idx = [sr.COLUMNS.index(c) for c in WELL_EXCITED]
    rel = np.abs(ctrl.theta_hat[idx] - truth[idx]) / np.abs(truth[idx])
    # measured: ≤ 4.7 % (Ia4), 3.1 % (MX2R), < 2 % the others
    assert rel.max() < 0.08, dict(zip(WELL_EXCITED, rel.round(3)))


def test_lyapunov_function_does_not_increase_at_small_period():
    plant = perturbed_plant(NOMINAL, {"ZZ1R": 0.35, "MX2R": -0.3, "ZZ3R": 0.3})
    truth = sr.theta(plant.parameters)
    dt = 1e-4
    ctrl = _controller(dt=dt, record=True)
    ref = _exciting(0.5, dt)
    res = sp.simulate(plant, ctrl, ref, duration=0.5, q0=ref(0.0).q + 1e-3, dt=dt)
    gamma = np.diag(ctrl.gamma)
    adapted = gamma > 0
    values = []
    for q, s, theta_hat in zip(res.q, res.sliding, ctrl.theta_history):
        m = dynamics.mass_matrix(plant, q)
        e = (theta_hat - truth)[adapted]
        values.append(0.5 * s @ m @ s + 0.5 * e @ (e / gamma[adapted]))
    values = np.array(values)
    rise = np.diff(values).max()
    assert values[-1] < 0.5 * values[0]
    assert rise <= 1e-6 * values[0], (rise, values[0])


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"gamma": np.ones((11, 11)) + np.eye(11)}, "gamma"),
        ({"gamma": -1.0}, "gamma"),
        ({"gamma": np.nan}, "gamma"),
        ({"gamma": np.ones(3)}, "gamma"),
        ({"theta_min": THETA0 + 1.0}, "theta_min"),
        ({"theta_max": THETA0 - 1.0}, "theta_max"),
        ({"theta_min": np.full(11, np.nan)}, "theta_min"),
        ({"theta_max": np.ones(4)}, "theta_max"),
        ({"bound": -0.1}, "bound"),
        ({"k": np.ones((4, 4)) + np.eye(4)}, "k"),
        ({"k": -1.0}, "k"),
        ({"lam": np.nan}, "lam"),
        ({"record": "yes"}, "record"),
    ],
)
def test_bad_gains_are_named(kw, name):
    with pytest.raises(GainError) as info:
        _controller(**kw)
    assert info.value.argument == name


def test_regressor_and_theta0_are_required():
    with pytest.raises(GainError):
        AdaptiveTerminalSlidingController(NOMINAL, regressor=None, theta0=THETA0)
    with pytest.raises(GainError):
        AdaptiveTerminalSlidingController(NOMINAL, regressor=sr.regressor, theta0=None)


def test_without_adaptation_it_is_the_tsm_law():
    ctrl = _controller(gamma=0.0)
    tsm = sp.TerminalSlidingController(NOMINAL, r=1.0, rho=0.0, regressor=sr.regressor, theta0=THETA0)
    q, v = CENTRE, np.array([0.3, -0.2, 0.4, 0.01])
    ref = ReferencePoint(q=q + 1e-3, v=0.9 * v, a=np.array([0.5, 0.3, -0.2, 0.1]))
    assert ctrl.name == "ATSM"
    assert np.array_equal(ctrl.compute(0.0, q, v, ref), tsm.compute(0.0, q, v, ref))


def test_atsm_passes_the_robust_columns_to_the_tsm_law():
    nominal = sp.load_scara()
    theta0 = sr.theta(nominal.parameters)
    ctrl = AdaptiveTerminalSlidingController(
        nominal, regressor=sr.regressor, theta0=theta0, rho=0.045, robust_columns=["ZZ1R", "M4"]
    )
    assert ctrl.robust_columns == (0, 10)
    with pytest.raises(GainError, match=r"^robust_columns: expected .*'XX' is not a column"):
        AdaptiveTerminalSlidingController(nominal, regressor=sr.regressor, theta0=theta0, robust_columns=["XX"])
