"""Dynamics properties on random seeded states, for the SCARA and two example-robot-data robots."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numerics import derivative, random_state, rng

import scara_pin as sp
from scara_pin._validation import as_array, as_vector, is_finite_vector
from scara_pin.exceptions import NonFiniteError, NonFiniteResultError, ShapeError
from scara_pin.model import dynamics as dy
from scara_pin.model import kinetic_energy, nonlinear_effects, potential_energy

N_STATES = 25


def _robots(scara, example_robots):
    return {"scara": scara, **example_robots}


@pytest.fixture(params=["scara", "ur5", "solo12"])
def robot(request, scara, example_robots):
    return _robots(scara, example_robots)[request.param]


def test_mass_matrix_symmetric_positive_definite(robot):
    gen = rng(10)
    for _ in range(N_STATES):
        q, _, _ = random_state(robot, gen)
        m = sp.mass_matrix(robot, q)
        assert m.shape == (robot.nv, robot.nv)
        np.testing.assert_array_equal(m, m.T)
        assert np.linalg.eigvalsh(m)[0] > 0


def test_coriolis_plus_gravity_is_rnea_at_zero_acceleration(robot):
    gen = rng(11)
    for _ in range(N_STATES):
        q, v, _ = random_state(robot, gen)
        lhs = sp.coriolis_matrix(robot, q, v) @ v + sp.gravity(robot, q)
        np.testing.assert_allclose(lhs, sp.inverse_dynamics(robot, q, v, np.zeros(robot.nv)), rtol=1e-10, atol=1e-10)


def test_mdot_minus_2c_is_skew_symmetric(robot):
    """Ṁ by central differences along q(t) = q ⊕ t v; the skew test has an O(h²) residual."""
    gen = rng(12)
    for _ in range(N_STATES):
        q, v, _ = random_state(robot, gen)
        mdot = derivative(lambda t: sp.mass_matrix(robot, pin.integrate(robot.model, q, t * v)), h=1e-5)
        n = mdot - 2 * sp.coriolis_matrix(robot, q, v)
        scale = max(1.0, np.abs(mdot).max())
        np.testing.assert_allclose(n + n.T, 0, atol=1e-7 * scale)


def test_forward_after_inverse_is_identity(robot):
    gen = rng(13)
    for _ in range(N_STATES):
        q, v, a = random_state(robot, gen)
        tau = sp.inverse_dynamics(robot, q, v, a)
        np.testing.assert_allclose(sp.forward_dynamics(robot, q, v, tau), a, rtol=1e-8, atol=1e-8)


def test_inverse_dynamics_is_m_qdd_plus_nle(robot):
    gen = rng(14)
    for _ in range(N_STATES):
        q, v, a = random_state(robot, gen)
        expected = sp.mass_matrix(robot, q) @ a + nonlinear_effects(robot, q, v)
        np.testing.assert_allclose(sp.inverse_dynamics(robot, q, v, a), expected, rtol=1e-10, atol=1e-10)


def test_energy_derivative_is_power(scara):
    """d/dt (T + V) = q̇ᵀ τ along the motion that τ produces (checks M, C, G together)."""
    gen = rng(15)
    for _ in range(N_STATES):
        q, v, _ = random_state(scara, gen)
        tau = gen.standard_normal(4)
        a = sp.forward_dynamics(scara, q, v, tau)

        def energy(t):
            qt, vt = q + t * v + 0.5 * t * t * a, v + t * a
            return kinetic_energy(scara, qt, vt) + potential_energy(scara, qt)

        assert derivative(energy, h=1e-6) == pytest.approx(v @ tau, rel=1e-6, abs=1e-7)


@pytest.mark.parametrize(
    "func, args",
    [
        (sp.mass_matrix, ("q",)),
        (sp.gravity, ("q",)),
        (sp.coriolis_matrix, ("q", "v")),
        (sp.inverse_dynamics, ("q", "v", "a")),
        (sp.forward_dynamics, ("q", "v", "tau")),
    ],
)
def test_bad_inputs_name_the_argument(scara, func, args):
    good = {"q": np.zeros(4), "v": np.zeros(4), "a": np.zeros(4), "tau": np.zeros(4)}
    for name in args:
        bad = dict(good)
        bad[name] = np.zeros(3)
        with pytest.raises(ShapeError, match=rf"^{name}: expected an array of shape \(4,\)") as info:
            func(scara, *(bad[a] for a in args))
        assert info.value.argument == name
        bad[name] = np.array([0.0, np.nan, 0.0, 0.0])
        with pytest.raises(NonFiniteError, match=rf"^{name}: expected finite entries.*index \(1,\)"):
            func(scara, *(bad[a] for a in args))
        bad[name] = np.array([0.0, 0.0, np.inf, 0.0])
        with pytest.raises(NonFiniteError, match=rf"^{name}:"):
            func(scara, *(bad[a] for a in args))
        bad[name] = "four"
        with pytest.raises(sp.InvalidInputError, match=rf"^{name}:"):
            func(scara, *(bad[a] for a in args))


def test_free_flyer_sizes(example_robots):
    solo = example_robots["solo12"]
    assert solo.nq == solo.nv + 1
    with pytest.raises(ShapeError, match=r"^q: .*\(19,\)"):
        sp.gravity(solo, np.zeros(solo.nv))


# --- the unchecked core and the fast validation path ---------------------------------------------


def test_core_reference_torque_is_m_ar_plus_c_vr_plus_g(robot):
    """The one M q̈r + C q̇r + G of the package: the public M, C, G composed, and RNEA at q̇r = q̇."""
    gen = rng(16)
    for _ in range(5):
        q, v, a = random_state(robot, gen)
        v_r = v + gen.standard_normal(robot.nv)
        expected = sp.mass_matrix(robot, q) @ a + sp.coriolis_matrix(robot, q, v) @ v_r + sp.gravity(robot, q)
        np.testing.assert_allclose(dy.reference_torque(robot.model, robot.data, q, v, v_r, a), expected, rtol=1e-12)
        rnea = sp.inverse_dynamics(robot, q, v, a)
        np.testing.assert_allclose(dy.reference_torque(robot.model, robot.data, q, v, v, a), rnea, atol=1e-10)


def test_core_results_do_not_alias_pinocchio_data(robot):
    """The core returns Pinocchio's arrays without copying: they must be fresh, not views of data."""
    model, data = robot.model, robot.data
    q, v, a = random_state(robot, rng(17))
    outputs = {
        "M": (dy.mass(model, data, q), data.M),
        "C": (dy.coriolis(model, data, q, v), data.C),
        "G": (dy.generalized_gravity(model, data, q), data.g),
        "tau": (dy.rnea(model, data, q, v, a), data.tau),
        "ddq": (dy.aba(model, data, q, v, a), data.ddq),
    }
    for name, (out, field) in outputs.items():
        assert not np.shares_memory(out, field), name


@pytest.mark.parametrize(
    "bad, error, match",
    [
        ([0.0, np.nan, 0.0, 0.0], NonFiniteError, r"^q: expected finite entries.*index \(1,\)"),
        ([np.inf, -np.inf, 0.0, 0.0], NonFiniteError, r"^q: expected finite entries.*index \(0,\)"),
        ([1e308, 1e308, np.inf, 0.0], NonFiniteError, r"^q: expected finite entries.*index \(2,\)"),
        ([1e308, -1e308, np.nan, 1e308], NonFiniteError, r"^q: expected finite entries.*index \(2,\)"),
    ],
)
def test_fast_validation_path_rejects_non_finite(scara, bad, error, match):
    """The fast path's finite sum never lets NaN or ±inf through, whatever the other entries."""
    with pytest.raises(error, match=match) as info:
        sp.mass_matrix(scara, np.array(bad))
    assert info.value.argument == "q"


def test_fast_validation_path_accepts_huge_finite_values():
    """A sum that overflows (1e308 + 1e308) falls back to the full check, which accepts it."""
    huge = np.array([1e308, 1e308, 1e308, -1e308])
    assert as_vector("q", huge, 4) is huge
    table = np.full((3, 4), 1e308)
    assert as_array("x", table, (None, 4)) is table
    big = np.full((100, 4), 1e308)  # above the list-sum size: numpy's sum, same fallback
    assert as_array("x", big, (100, 4)) is big
    big[50, 2] = np.nan
    with pytest.raises(NonFiniteError, match=r"(?s)^x: expected finite entries.*index \(50, 2\)"):
        as_array("x", big, (100, 4))
    assert is_finite_vector(huge) and not is_finite_vector(np.array([1e308, np.inf]))


def test_fast_validation_path_keeps_the_slow_paths_conversions():
    """Lists, integer arrays, float32 and subclasses still convert (to a float64 array)."""
    for value in ([0, 1, 2, 3], np.arange(4), np.arange(4, dtype=np.float32), np.ma.masked_array(np.arange(4.0))):
        out = as_vector("q", value, 4)
        assert type(out) is np.ndarray and out.dtype == np.float64
        np.testing.assert_array_equal(out, [0.0, 1.0, 2.0, 3.0])
    with pytest.raises(ShapeError, match=r"^q: expected an array of shape \(4,\)"):
        as_vector("q", np.zeros((4, 1)), 4)


# Issue 13, item 11: finite inputs near 1e154 gave inf or NaN outputs with no error.
_BIG = 1e154


@pytest.mark.parametrize(
    ("function", "arguments"),
    [
        (dy.inverse_dynamics, ("q", "v", "a")),
        (dy.forward_dynamics, ("q", "v", "tau")),
        (dy.coriolis_matrix, ("q", "v")),
        (nonlinear_effects, ("q", "v")),
        (kinetic_energy, ("q", "v")),
    ],
)
def test_finite_inputs_beyond_the_numerical_range_raise_a_named_error(scara, function, arguments):
    args = [np.full(4, _BIG)] * len(arguments)
    with pytest.raises(NonFiniteResultError, match=rf"^{', '.join(arguments)}: expected inputs within") as info:
        function(scara, *args)
    err = info.value
    assert err.function == function.__name__ and err.magnitude == _BIG
    assert "finite inputs gave a non-finite result: the inputs are beyond the model's numerical range" in str(err)
    assert isinstance(err, NonFiniteError) and isinstance(err, sp.ScaraPinError)


def test_the_checked_functions_stay_finite_inside_the_range(scara):
    q, v = np.full(4, 1e3), np.full(4, 1e3)
    for value in (dy.mass_matrix(scara, q), dy.gravity(scara, q), dy.inverse_dynamics(scara, q, v, v)):
        assert np.all(np.isfinite(value))
    assert np.isfinite(potential_energy(scara, q)) and np.isfinite(kinetic_energy(scara, q, v))


def test_finite_result_falls_back_to_the_full_check_on_an_overflowing_sum():
    from scara_pin._validation import finite_result

    huge = np.array([[1e308, 1e308], [1e308, 1e308]])  # the sum overflows, every entry is finite
    assert finite_result("f", huge, ("x",), huge) is huge
    with pytest.raises(NonFiniteResultError, match=r"^x: .* got 1e\+308 \(f: finite inputs"):
        finite_result("f", np.array([np.inf]), ("x",), huge)
