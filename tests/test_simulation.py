"""The sampled-data simulator: tracking, convergence, Lyapunov decrease, Eq. (8), energy,
errors and repeatability."""

from __future__ import annotations

import numpy as np
import pytest
from numerics import ZeroTorque

import scara_pin as sp
from scara_pin.control.computed_torque import ComputedTorqueController
from scara_pin.control.references import JointSine, hold
from scara_pin.control.terminal_sliding import PAPER_LAMBDA, PAPER_P, TerminalSlidingController
from scara_pin.exceptions import NonFiniteError
from scara_pin.model import TABLE1, kinetic_energy, potential_energy
from scara_pin.sim.disturbances import MeasurementNoise, PositionKick
from scara_pin.sim.limits import JointLimits
from scara_pin.sim.simulator import TorqueLimit, simulate

Q_MID = np.array([0.2, 1.5, 1.5, 0.0])  # elbow at ~86°, well inside the limits
# At q3 ≈ −0.46 rad the coupling of links 2 and 3 is strongest (MX3R cos q3 − MY3R sin q3 is
# largest) and the fastest mode of M⁻¹K is ≈ 6e3 1/s; at q3 = 1.5 rad it is ≈ 1.2e3 1/s.
Q_STIFF = np.array([0.2, 1.5, -0.5, 0.0])


def _sine(centre):
    """A smooth joint reference around ``centre`` (analytic q_d, q̇_d, q̈_d, vectorised in t)."""
    shape = 0.05 * np.array([1.0, -1.0, 1.0, 0.2])
    return JointSine(centre=centre, amplitude=shape, angular_velocity=2.0, phase=[0.0, 0.5, 1.0, 1.5])


# Passed as themselves, not wrapped in a function: the fine record then evaluates them at all its
# times at once rather than one call a sample (sim.dense.fine_reference).
sine_reference, stiff_reference = _sine(Q_MID), _sine(Q_STIFF)


class NaNAfter:
    name = "nan"

    def __init__(self, t_bad):
        self.t_bad = t_bad

    def reset(self):
        pass

    def compute(self, t, q, v, reference):
        tau = np.zeros(len(v))
        if t >= self.t_bad:
            tau[2] = np.nan
        return tau


def test_ctc_perfect_start_tracks_to_machine_precision(scara):
    res = simulate(scara.copy(), ComputedTorqueController(scara), sine_reference, duration=1.0)
    assert res.task_error.max() < 1e-6
    assert res.t.shape == (1001,) and res.q.shape == (1001, 4) and res.x.shape == (1001, 3)


@pytest.mark.parametrize(
    "make, dt",
    [
        (lambda r: ComputedTorqueController(r), 1e-3),
        (lambda r: TerminalSlidingController(r, rho=0.0), 1e-3),
        (lambda r: TerminalSlidingController(r, rho=0.0, p=1.0, r=1.0), 1e-3),
    ],
    ids=["CTC", "TSM", "SMC"],
)
def test_controllers_converge_from_an_initial_error(scara, make, dt):
    q0 = sine_reference(0.0)[0] + np.array([2e-3, -1e-3, 1.5e-3, 1e-3])
    res = simulate(scara.copy(), make(scara), sine_reference, duration=1.0, q0=q0, dt=dt)
    e = np.abs(res.joint_error)
    assert e[0].max() > 1e-3
    assert e[res.t > 0.8].max() < 1e-6


@pytest.mark.xfail(
    strict=True,
    reason="TSM with the paper's K = diag(100, 50, 20, 100) sampled at 1 ms is unstable on the "
    "Table 1 model near q3 = -0.5 rad: M⁻¹K has an eigenvalue ≈ 6e3 1/s there (links 2 and 3 "
    "nearly degenerate), T·λ ≈ 6 > 2, and the loop chatters at the scale of 1e4 N·m",
)
def test_tsm_paper_gains_at_1ms_near_q3_stiff(scara):
    ref = stiff_reference
    res = simulate(scara.copy(), TerminalSlidingController(scara, rho=0.0), ref, duration=1.0, q0=ref(0.0)[0] + 1e-4)
    assert res.task_error[res.t > 0.5].max() < 1e-5


def _fastest_mode(scara, q):
    from scara_pin.control.terminal_sliding import PAPER_K

    m = sp.mass_matrix(scara, q)
    return np.max(np.real(np.linalg.eigvals(np.linalg.solve(m, np.diag(PAPER_K)))))


def test_fastest_mode_of_the_tsm_loop(scara):
    """The measurement behind the xfail above: the fastest mode of M(q)⁻¹K [1/s] times 1 ms
    is beyond 2 (unstable under zero-order hold) at Q_STIFF and below 2 at Q_MID."""
    assert _fastest_mode(scara, Q_STIFF) * 1e-3 > 5.0
    assert _fastest_mode(scara, Q_MID) * 1e-3 < 1.5


def test_lyapunov_function_decreases_along_tsm(scara):
    """V = ½ sᵀ M(q) s is non-increasing (continuous-time-like sampling, fine substeps)."""
    q0 = sine_reference(0.0)[0] + np.array([1e-2, -1e-2, 5e-3, 5e-3])
    ctrl = TerminalSlidingController(scara, rho=0.0)
    res = simulate(scara.copy(), ctrl, sine_reference, duration=0.3, q0=q0, dt=2e-5, substeps=2)
    v_lyap = np.array([0.5 * s @ sp.mass_matrix(scara, q) @ s for s, q in zip(res.sliding, res.q)])
    assert v_lyap[0] > 1e-4
    active = v_lyap > 1e-14 * v_lyap[0]  # below that the sampled law chatters at round-off scale
    steps = np.diff(v_lyap)[active[:-1]]
    assert np.all(steps <= 1e-12 * v_lyap[0]), steps.max()


def test_finite_time_convergence_matches_eq8(scara):
    """Start on the surface (s = 0) with an error on joint 3 only: |q̃3| reaches the band ε at
    t = (|q̃3(0)|^(1−p) − ε^(1−p)) / (λ3 (1 − p)), Eq. (8) with the band's edge for 0."""
    p, lam, eps, e0 = PAPER_P, PAPER_LAMBDA[2], 1e-4, 0.05
    ctrl = TerminalSlidingController(scara, rho=0.0, epsilon=eps)
    q0 = Q_MID + np.array([0.0, 0.0, e0, 0.0])
    v0 = np.array([0.0, 0.0, -lam * e0**p, 0.0])
    dt = 1e-4
    res = simulate(scara.copy(), ctrl, hold(Q_MID), duration=0.4, q0=q0, v0=v0, dt=dt)
    t_hit = res.t[np.argmax(np.abs(res.joint_error[:, 2]) <= eps)]
    t_eq8 = (e0 ** (1 - p) - eps ** (1 - p)) / (lam * (1 - p))
    assert t_hit == pytest.approx(t_eq8, rel=0.01, abs=2 * dt)
    # the pure law's own finite time, for the record: |q̃(0)|^(1−p) / (λ(1 − p))
    assert e0 ** (1 - p) / (lam * (1 - p)) > t_eq8


def test_free_motion_conserves_energy(scara):
    """Zero torque: T + V is constant; RK4 with the default substeps keeps it to 1e-9 relative."""
    v0 = np.array([1.0, -1.5, 2.0, 0.05])
    # free motion: the slide falls through its stroke, so the limits are ignored (an explicit choice)
    res = simulate(
        scara.copy(), ZeroTorque(), hold(Q_MID), duration=2.0, v0=v0, max_error=1e6, joint_limits=JointLimits.IGNORE
    )
    energy = np.array([kinetic_energy(scara, q, v) + potential_energy(scara, q) for q, v in zip(res.q, res.v)])
    assert np.abs(energy - energy[0]).max() < 1e-9 * abs(energy[0])


def test_divergence_stops_with_time_and_joint(scara):
    # Kv·T = 5 on joint 4 (decoupled from joints 1–3): the discrete loop has a pole beyond −1
    unstable = ComputedTorqueController(scara, kv=[250, 200, 1000, 5000])
    q0 = sine_reference(0.0)[0] + 1e-4
    with pytest.raises(
        sp.SimulationDivergedError, match=r"at t = .* s, joint 4 \(index 3\): joint error beyond"
    ) as info:
        # the growing oscillation of joint 4 crosses its ±0.1 m stroke first: the limits are ignored
        simulate(
            scara.copy(), unstable, sine_reference, duration=2.0, q0=q0, max_error=0.5, joint_limits=JointLimits.IGNORE
        )
    assert info.value.joint == 3 and 0 < info.value.time < 2.0 and abs(info.value.value) > 0.5


def test_non_finite_torque_stops_the_run(scara):
    with pytest.raises(sp.SimulationDivergedError, match=r"t = 0.25 s, joint 3 .*non-finite"):
        # zero torque until then: the slide falls past its limit at 0.17 s unless the limits are ignored
        simulate(scara.copy(), NaNAfter(0.25), hold(Q_MID), duration=1.0, joint_limits=JointLimits.IGNORE)


def test_seeded_noisy_run_repeats_bit_for_bit(scara):
    kw = dict(
        duration=0.5,
        q0=Q_MID + 1e-3,
        noise=MeasurementNoise(q_std=1e-5, v_std=1e-4, seed=7),
        kicks=[PositionKick(time=0.2, joint=1, delta=0.01)],
    )
    a = simulate(scara.copy(), ComputedTorqueController(scara), sine_reference, **kw)
    b = simulate(scara.copy(), ComputedTorqueController(scara), sine_reference, **kw)
    for name in ("q", "v", "tau", "x"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    c = simulate(
        scara.copy(),
        ComputedTorqueController(scara),
        sine_reference,
        **{**kw, "noise": MeasurementNoise(q_std=1e-5, v_std=1e-4, seed=8)},
    )
    assert not np.array_equal(a.q, c.q)


def test_position_kick_and_torque_limit(scara):
    kick = PositionKick(time=0.3, joint=0, delta=0.08)
    res = simulate(scara.copy(), ComputedTorqueController(scara), hold(Q_MID), duration=0.6, kicks=[kick])
    e = res.joint_error[:, 0]
    assert np.all(e[res.t < 0.3] == 0) and e[res.t >= 0.3][0] == pytest.approx(0.08)
    assert np.abs(res.joint_error[-1]).max() < 1e-6
    small = PositionKick(time=0.3, joint=0, delta=2e-3)
    res = simulate(
        scara.copy(),
        ComputedTorqueController(scara),
        hold(Q_MID),
        duration=0.6,
        kicks=[small],
        torque_limit=TorqueLimit.MODEL,
    )
    assert np.all(np.abs(res.tau) <= scara.model.effortLimit + 1e-12)
    assert np.abs(res.tau[:, 0]).max() == pytest.approx(scara.model.effortLimit[0])


def test_torque_disturbance_enters_as_in_eq1(scara):
    """τ_d is subtracted: a constant τ_d on joint 4 is what gravity compensation must also cancel."""
    g4 = sp.gravity(scara, Q_MID)[3]
    res = simulate(
        scara.copy(), ZeroTorque(), hold(Q_MID), duration=0.2, torque_disturbance=lambda t: np.array([0, 0, 0, -g4])
    )
    np.testing.assert_allclose(res.q, np.broadcast_to(Q_MID, res.q.shape), atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(dt=0.0), r"^dt: expected a finite number > 0"),
        (dict(substeps=0), r"^substeps: expected an integer ≥ 1"),
        (dict(q0=np.zeros(3)), r"^q0: expected an array of shape \(4,\)"),
        (dict(v0=[0, 0, np.nan, 0]), r"^v0: expected finite entries"),
        (
            dict(torque_limit="model"),
            r"^torque_limit: expected None, TorqueLimit.MODEL or an \(nv,\) array.*strings are not accepted",
        ),
        (dict(kicks=[PositionKick(time=0.1, joint=4, delta=0.1)]), r"^kicks: expected a joint index in \[0, 4\)"),
        (dict(max_error=-1.0), r"^max_error: expected positive bounds"),
    ],
)
def test_bad_arguments(scara, kwargs, match):
    with pytest.raises(sp.InvalidInputError, match=match):
        simulate(scara.copy(), ZeroTorque(), hold(Q_MID), duration=0.1, **kwargs)


def test_result_save_load_roundtrip(scara, tmp_path):
    from scara_pin.sim.results import SimulationResult

    res = simulate(scara.copy(), TerminalSlidingController(scara, rho=0.0), sine_reference, duration=0.05, dt=1e-4)
    path = res.save(tmp_path / "run.npz")
    back = SimulationResult.load(path)
    for name in ("t", "q", "v", "tau", "q_ref", "x", "x_ref", "sliding"):
        np.testing.assert_array_equal(getattr(back, name), getattr(res, name))
    assert back.meta == res.meta and back.dt == res.dt


@pytest.mark.parametrize("elbow", ["left", "right"])
def test_ctc_tracks_the_paper_circle_from_a_perfect_start(scara, elbow):
    """Nominal plant, start on the path with its velocity: the 20 mm circle to below 1e-6 m."""
    from scara_pin.control.paths import PAPER_CIRCLE
    from scara_pin.control.references import JointReference

    ref = JointReference(robot=scara, path=PAPER_CIRCLE, elbow=elbow)
    res = simulate(scara.copy(), ComputedTorqueController(scara), ref, duration=PAPER_CIRCLE.duration)
    assert res.task_error.max() < 1e-6
    # and the tool really went round the circle: radius 20 mm about the centre
    radius = np.linalg.norm(res.x[:, :2] - np.asarray(PAPER_CIRCLE.centre)[:2], axis=1)
    np.testing.assert_allclose(radius, 0.02, atol=1e-6)


def test_tsm_with_rho_above_the_bound_decreases_v_on_a_perturbed_plant(scara):
    """ρ ≥ ‖θ0 − θ‖ (Eq. 12's condition): V = ½ sᵀMs of the plant decreases despite a 20 %
    error on every Table 1 parameter (fine sampling, so that the continuous-time argument holds)."""
    from scara_pin.model import scara_regressor as sr
    from scara_pin.sim.plants import perturbed_plant

    plant = perturbed_plant(scara, {k: 0.2 for k in TABLE1})
    rho = 1.01 * np.linalg.norm(sr.theta(scara.parameters) - sr.theta(plant.parameters))
    ctrl = TerminalSlidingController(
        scara, rho=rho, regressor=sr.regressor, theta0=sr.theta(scara.parameters), boundary_layer=0.0
    )
    q0 = sine_reference(0.0)[0] + np.array([1e-2, -1e-2, 5e-3, 5e-3])
    res = simulate(plant, ctrl, sine_reference, duration=0.1, q0=q0, dt=2e-5, substeps=1)
    v_lyap = np.array([0.5 * s @ sp.mass_matrix(plant, q) @ s for s, q in zip(res.sliding, res.q)])
    active = v_lyap > 1e-6 * v_lyap[0]
    assert np.all(np.diff(v_lyap)[active[:-1]] <= 1e-12 * v_lyap[0])


def test_global_fast_terminal_convergence_time(scara):
    """Yu & Man's surface s = q̃̇ + α q̃ + λ q̃^p: on it |q̃3| reaches ε at
    t = ln((α|q̃(0)|^(1−p) + λ)/(α ε^(1−p) + λ)) / (α(1 − p)), sooner than with α = 0 (Eq. 8)."""
    p, lam, alpha, eps, e0 = PAPER_P, PAPER_LAMBDA[2], 10.0, 1e-4, 0.05
    ctrl = TerminalSlidingController(scara, rho=0.0, epsilon=eps, alpha=alpha)
    assert ctrl.name == "GFTSM"
    q0 = Q_MID + np.array([0.0, 0.0, e0, 0.0])
    v0 = np.array([0.0, 0.0, -alpha * e0 - lam * e0**p, 0.0])
    dt = 1e-4
    res = simulate(scara.copy(), ctrl, hold(Q_MID), duration=0.3, q0=q0, v0=v0, dt=dt)
    t_hit = res.t[np.argmax(np.abs(res.joint_error[:, 2]) <= eps)]
    expected = np.log((alpha * e0 ** (1 - p) + lam) / (alpha * eps ** (1 - p) + lam)) / (alpha * (1 - p))
    assert t_hit == pytest.approx(expected, rel=0.01, abs=2 * dt)
    assert expected < (e0 ** (1 - p) - eps ** (1 - p)) / (lam * (1 - p))


def test_fast_terms_zero_is_the_paper_law(scara):
    gen = np.random.default_rng(5)
    a, b = TerminalSlidingController(scara, rho=0.0), TerminalSlidingController(scara, rho=0.0, alpha=0.0, k_linear=0.0)
    for _ in range(5):
        q = Q_MID + 0.01 * gen.standard_normal(4)
        v = gen.standard_normal(4)
        ref = sine_reference(0.3)
        from scara_pin.control.controller import ReferencePoint

        point = ReferencePoint(q=ref[0], v=ref[1], a=ref[2])
        np.testing.assert_array_equal(a.compute(0.0, q, v, point), b.compute(0.0, q, v, point))


def test_bad_reference_names_the_time(scara):
    def broken(t):
        q, v, a = sine_reference(t)
        if t >= 0.1:
            v = v.copy()
            v[1] = np.nan
        return q, v, a

    with pytest.raises(NonFiniteError, match=r"^reference\(0\.1\)\.v: expected finite entries"):
        simulate(scara.copy(), ComputedTorqueController(scara), broken, duration=0.5)


class Huge:
    name = "huge"

    def reset(self):
        pass

    def compute(self, t, q, v, reference):
        tau = np.zeros(len(v))
        tau[1] = 1e308 if t >= 0.05 else 0.0
        return tau


def test_non_finite_plant_state_stops_the_run(scara):
    # the overflow turns the whole state into NaN: the first non-finite joint is named
    with pytest.raises(sp.SimulationDivergedError, match=r"t = 0.051 s, joint 1 \(index 0\): non-finite plant state"):
        simulate(scara.copy(), Huge(), hold(Q_MID), duration=0.5, max_error=1e300)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        # issue 13, item 11: simulate(dt=0.3, duration=0.2) ended at 0.3 s
        (dict(dt=0.3, duration=0.2), r"^duration: expected a whole number ≥ 1 of periods dt = 0.3 s"),
        (dict(duration=0.0105), r"^duration: expected a whole number ≥ 1 of periods dt = 0.001 s.*10.5"),
        (dict(duration=0.0), r"^duration: expected a finite number > 0 \[s\]"),
        # issue 13, item 10: duration=1e300 (a memory error, or a hang)
        (dict(duration=1e300), r"^duration: expected ticks at most 10000000, got 1e\+300 .*dt = 0.001 s.*3.5 GB"),
        (dict(duration="1"), r"^duration: expected a finite number > 0 \[s\], got '1'"),
        (dict(dt=True), r"^dt: expected a finite number > 0 \[s\], got True"),
        (dict(dt=np.array([1e-3])), r"^dt: expected a finite number > 0"),
        (dict(substeps=True), r"^substeps: expected an integer ≥ 1"),
        # issue 13, item 10: noise, max_error or torque_disturbance of the wrong shape (broadcast errors)
        (dict(noise=MeasurementNoise(q_std=[1e-3] * 3)), r"^noise.q_std: expected a scalar or \(4,\) standard"),
        (dict(noise=MeasurementNoise(v_std=[1e-3] * 5)), r"^noise.v_std: expected a scalar or \(4,\) standard"),
        (dict(noise="loud"), r"^noise: expected None or a MeasurementNoise"),
        (dict(max_error=[1.0, 2.0, 3.0]), r"^max_error: expected positive bounds \[rad \| m\], a scalar or \(4,\)"),
        (dict(max_error=np.ones((4, 1))), r"(?s)^max_error: expected positive bounds.*shape \(4, 1\)"),
        (dict(max_error="big"), r"^max_error: expected positive bounds.*a string is not a number"),
        (dict(max_error=[1, 1, 1, np.nan]), r"^max_error: expected positive bounds"),
        (
            dict(torque_disturbance=lambda t: np.zeros(3)),
            r"^torque_disturbance\(0\): expected an array of shape \(4,\)",
        ),
        (dict(torque_disturbance=lambda t: 0.0), r"^torque_disturbance\(0\): expected an array of shape \(4,\)"),
        (dict(torque_disturbance=lambda t: [0, 0, 0, np.inf]), r"^torque_disturbance\(0\): expected finite entries"),
        (dict(torque_disturbance=lambda t: "τ"), r"^torque_disturbance\(0\): expected \(4,\).*string"),
        (dict(torque_disturbance=np.zeros(4)), r"^torque_disturbance: expected None or a callable"),
        (dict(kicks=PositionKick(time=0.1, joint=0, delta=0.1)), r"^kicks: expected a sequence of PositionKick"),
        (dict(kicks=[(0.1, 0, 0.1)]), r"^kicks: expected a sequence of PositionKick"),
        (dict(kicks=3), r"^kicks: expected a sequence of PositionKick"),
    ],
)
def test_bad_arguments_are_named(scara, kwargs, match):
    kwargs = {"duration": 0.1, **kwargs}
    with pytest.raises(sp.InvalidInputError, match=match):
        simulate(scara.copy(), ZeroTorque(), hold(Q_MID), **kwargs)


def test_a_duration_on_the_grid_within_rounding_is_accepted(scara):
    res = simulate(scara.copy(), ZeroTorque(), hold(Q_MID), duration=0.1 + 1e-12, torque_disturbance=_gravity(scara))
    assert res.t[-1] == pytest.approx(0.1) and len(res.t) == 101
    res = simulate(scara.copy(), ZeroTorque(), hold(Q_MID), dt=0.3, duration=0.3, torque_disturbance=_gravity(scara))
    assert res.t.tolist() == [0.0, 0.3]


def _gravity(scara):
    g4 = sp.gravity(scara, Q_MID)[3]
    tau_d = np.array([0.0, 0.0, 0.0, -g4])
    return lambda t: tau_d


def test_a_torque_disturbance_that_goes_wrong_later_is_named(scara):
    """Checked at every call, not only at t = 0: a wrong shape later is a named error too."""
    good = _gravity(scara)

    def later(t):
        return good(t) if t < 0.05 else good(t)[:2]

    with pytest.raises(sp.InvalidInputError, match=r"^torque_disturbance\(0\.05\): expected an array of shape \(4,\)"):
        simulate(scara.copy(), ZeroTorque(), hold(Q_MID), duration=0.1, torque_disturbance=later)


def test_plant_and_controller_are_checked(scara):
    with pytest.raises(sp.InvalidInputError, match=r"^plant: expected a scara_pin Robot"):
        simulate("scara", ZeroTorque(), hold(Q_MID), duration=0.1)
    with pytest.raises(sp.InvalidInputError, match=r"^controller: expected a Controller"):
        simulate(scara.copy(), object(), hold(Q_MID), duration=0.1)


class Strings:
    name = "strings"

    def reset(self):
        pass

    def compute(self, t, q, v, reference):
        return ["0"] * len(v)


def test_a_controller_returning_no_numbers_is_named(scara):
    with pytest.raises(sp.SimulationDivergedError, match=r"t = 0 s, state: controller strings returned no real torque"):
        simulate(scara.copy(), Strings(), hold(Q_MID), duration=0.1)


def test_overflow_in_the_loop_is_an_error_not_a_warning(scara):
    """A huge initial velocity overflows the plant's state: the run stops with the named error,
    and numpy's overflow warnings (errors under this suite's settings) are not raised."""
    with pytest.raises(sp.SimulationDivergedError, match=r"non-finite"):
        simulate(
            scara.copy(),
            ZeroTorque(),
            hold(Q_MID),
            duration=0.1,
            v0=[1e300, 1e300, 0, 0],
            max_error=np.inf,
            joint_limits=JointLimits.IGNORE,
        )
