"""Identification of the base parameters from a closed-loop run, and control with the result."""

from __future__ import annotations

import pytest

import scara_pin as sp
from scara_pin.sim.metrics import stationary_error
from scara_pin.study.identification import identify_scara, midpoint_samples, relative_errors
from scara_pin.study.scenarios import PLUS_35

EXCITATION = sp.JointSine(
    centre=[0.0, 1.2, 0.0, 0.0], amplitude=[0.6, 0.5, 1.2, 0.05], angular_velocity=3.0, phase=[0.0, 1.1, 2.3, 0.7]
)


@pytest.fixture(scope="module")
def experiment(scara):
    plant = sp.perturbed_plant(scara, PLUS_35)  # the real robot: 35 % off Table 1
    run = sp.simulate(plant, sp.ComputedTorqueController(scara), EXCITATION, duration=4.0)
    return plant, run


def test_identification_recovers_the_plant(experiment):
    plant, run = experiment
    estimate = identify_scara(run)
    errors = relative_errors(estimate, plant.parameters)
    assert max(errors.values()) < 1e-3, errors  # the midpoint rule's O(dt²) error


def test_noise_degrades_the_small_parameters_first(experiment):
    plant, run = experiment
    errors = relative_errors(identify_scara(run, torque_noise_std=0.1, seed=1), plant.parameters)
    for name in ("ZZ1R", "ZZ3R", "MX2R", "MX3R", "MY3R", "M4"):
        assert errors[name] < 1e-2, (name, errors[name])
    assert errors["MY2R"] > 0.1  # 0.00135 kg·m is below what 0.1 N·m of noise can resolve


def test_control_with_the_identified_model(scara, experiment):
    """CTC on the identified model tracks the perturbed plant as CTC on an exact model does."""
    plant, run = experiment
    identified = sp.scara_plant(scara, identify_scara(run), name="identified")
    ref = sp.TabulatedReference(sp.JointReference(robot=scara, path=sp.PAPER_CIRCLE, elbow="left"), 3.0, 1e-3)
    q0 = ref(0.0).q + 1e-4
    before = stationary_error(sp.simulate(plant, sp.ComputedTorqueController(scara), ref, duration=3.0, q0=q0))
    after = stationary_error(sp.simulate(plant, sp.ComputedTorqueController(identified), ref, duration=3.0, q0=q0))
    assert after < 0.05 * before


def test_midpoint_samples_shapes_and_a_too_short_run(experiment):
    _, run = experiment
    q, v, a, tau = midpoint_samples(run)
    assert q.shape == v.shape == a.shape == tau.shape == (len(run.t) - 1, 4)
    with pytest.raises(sp.InvalidInputError, match="^result: expected a run with at least two samples"):
        midpoint_samples(run.window(0.0, 0.0))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        # issue 13, item 10: identify_scara(res, start=5) on a 4 s run (an unnamed numpy error)
        (dict(start=5.0), r"^start: expected a finite time ≤ 3.999 s, the start of the run's last interval"),
        (dict(start=float("nan")), r"^start: expected a finite time ≤ 3.999 s"),
        (dict(start="1"), r"^start: expected a finite time \[s\], got '1'"),
        (dict(seed=-1, torque_noise_std=0.1), r"^seed: expected a generator seed, an integer ≥ 0, got -1"),
        (dict(seed=1.5), r"^seed: expected a generator seed, an integer ≥ 0"),
        (dict(torque_noise_std=-0.1), r"^torque_noise_std: expected a finite std ≥ 0"),
        (
            dict(torque_noise_std=[0.1, 0.1]),
            r"^torque_noise_std: expected a finite std ≥ 0 \[N·m \| N\], scalar or \(4,\)",
        ),
        (dict(torque_noise_std="loud"), r"^torque_noise_std: expected .*a string is not a number here"),
    ],
)
def test_bad_arguments_are_named(experiment, kwargs, match):
    _, run = experiment
    with pytest.raises(sp.InvalidInputError, match=match):
        identify_scara(run, **kwargs)


def test_a_result_that_is_not_a_scara_run_is_named():
    with pytest.raises(sp.InvalidInputError, match=r"^result: expected a SimulationResult of the SCARA"):
        identify_scara({"t": [0, 1]})
