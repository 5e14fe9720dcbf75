"""The controllers and the simulator on another robot (UR5 from example-robot-data): CTC on
its Pinocchio model, TSM with the Pinocchio-built base Slotine–Li regressor, under a 10 %
inertial error of the plant."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import scara_pin as sp
from scara_pin.control.references import JointSine
from scara_pin.model import base_parameters
from scara_pin.model.reduction import base_regressor_function

Q_CENTRE = np.array([0.3, -1.2, 1.5, -1.0, 1.2, 0.4])


reference = JointSine(centre=Q_CENTRE, amplitude=np.full(6, 0.1), angular_velocity=2.0, phase=0.4 * np.arange(6))


@pytest.fixture(scope="module")
def ur5_pair(example_robots):
    nominal = example_robots["ur5"]
    plant = nominal.copy(name="heavier ur5")
    for j in range(1, plant.model.njoints):  # every link 10 % heavier, same shape: still rigid
        inertia = plant.model.inertias[j]
        plant.model.inertias[j] = pin.Inertia(1.1 * inertia.mass, inertia.lever, 1.1 * inertia.inertia)
    return nominal, plant


def test_base_regressor_function_is_slotine_li(ur5_pair):
    nominal, _ = ur5_pair
    regressor, theta0 = base_regressor_function(nominal)
    gen = np.random.default_rng(60)
    for _ in range(5):
        q, v, vr, ar = (gen.uniform(-1, 1, 6) for _ in range(4))
        expected = sp.mass_matrix(nominal, q) @ ar + sp.coriolis_matrix(nominal, q, v) @ vr + sp.gravity(nominal, q)
        np.testing.assert_allclose(regressor(q, v, vr, ar) @ theta0, expected, rtol=1e-9, atol=1e-9)


def test_tsm_with_a_robust_term_beats_ctc_under_model_error(ur5_pair):
    nominal, plant = ur5_pair
    base = base_parameters(nominal)
    regressor, theta0 = base_regressor_function(nominal, base)
    _, theta = base_regressor_function(plant, base)
    rho = 1.05 * float(np.linalg.norm(theta0 - theta))  # the bound of Eq. (12), with a margin
    q0 = reference(0.0)[0] + 0.02
    late = {}
    for ctrl in (
        sp.ComputedTorqueController(nominal, kp=400.0, kv=40.0),
        sp.TerminalSlidingController(
            nominal, k=20.0, lam=10.0, rho=rho, regressor=regressor, theta0=theta0, boundary_layer=1e-2
        ),
    ):
        res = sp.simulate(plant, ctrl, reference, duration=1.5, q0=q0)
        assert np.all(np.isfinite(res.tau))
        late[ctrl.name] = np.abs(res.joint_error[res.t > 1.2]).max()
    assert late["TSM"] < 2e-3 < late["CTC"]
