"""Dynamics properties on random seeded states, for the SCARA and two example-robot-data robots."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numerics import derivative, random_state, rng

import scara_pin as sp
from scara_pin.exceptions import NonFiniteError, ShapeError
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
