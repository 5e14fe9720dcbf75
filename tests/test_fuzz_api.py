"""A property-based fuzz of the public API (issue 13, item 7, the API half).

For anything a user might pass where an array, a scalar or a gain is expected (lists, tuples,
ndarrays of every dtype including int, bool, complex, object and str; shapes 0-d to 3-d, the
right one often; NaN, ±inf, 1e300, tiny and negative values; strings, None, ragged nesting),
every call either returns finite values (or a value documented as absent, such as None) or
raises a :class:`~scara_pin.exceptions.ScaraPinError`: never another exception, never NaN,
never a crash. Warnings are errors in this suite, so a numpy warning (a ComplexWarning, an
overflow) fails too.

Issue 25, item 7 extends it to every public entry point: the controllers' checked call for
every law of the catalogue, ``build``, ``load_urdf``'s options, ``SimulationResult.load`` of
random and corrupted bytes, and every callable in the ``__all__`` of scara_pin, scara_pin.model,
scara_pin.control and scara_pin.sim called with hostile arguments (the last section).

Bounded and deterministic: every test runs a fixed number of examples with
``derandomize=True`` (the examples are derived from the test's name, the same on every machine
and every run), ``deadline=None`` (a slow example on a loaded machine is not a failure), and no
example database (nothing written to disk). Together well under a minute in ``make test``;
``make fuzz`` raises the counts (tests/fuzzing.py).

The issue's listed failures each have an example-based test in the module of their subject
(tests/test_simulation.py, test_controllers.py, test_disturbances.py, test_trajectories.py,
test_identification.py, test_joint_limits.py); the few without one are at the end here.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable

import numpy as np
import pytest
from fuzzing import STANDARD, fuzz_settings
from hypothesis import event, given
from hypothesis import strategies as st
from hypothesis.control import currently_in_test_context
from hypothesis.extra import numpy as hnp

import scara_pin as sp
from scara_pin.control import odd_power, terminal_power
from scara_pin.control.controller import ReferencePoint, diagonal_gain
from scara_pin.control.references import hold
from scara_pin.exceptions import ScaraPinError
from scara_pin.model import scara_regressor as sr
from scara_pin.sim import metrics
from scara_pin.sim.disturbances import MeasurementNoise, PositionKick
from scara_pin.sim.limits import JointLimits
from scara_pin.sim.plants import random_plants
from scara_pin.study.identification import identify_scara

FUZZ = fuzz_settings(STANDARD)  # SCARA_PIN_FUZZ_EXAMPLES under `make fuzz` (tests/fuzzing.py)
FEW = fuzz_settings(60)  # the slower calls (a path check, a plant, a fit)

Q_MID = np.array([0.2, 1.5, 1.5, 0.0])

# ---------------------------------------------------------------------------------------------
# What a user might pass
# ---------------------------------------------------------------------------------------------

SPECIAL = [math.nan, math.inf, -math.inf, 1e300, -1e300, 1e154, -1e154, 1e-300, -1e-300, 5e-324, 0.0, -0.0, -1.0]
#: every float: the special values, moderate ones, and anything else float64 holds
FLOATS = st.one_of(st.sampled_from(SPECIAL), st.floats(-10.0, 10.0), st.floats(width=64))
MODERATE = st.floats(-3.0, 3.0)
DTYPES = [np.float64, np.float32, np.int64, np.int8, np.uint8, np.bool_, np.complex128, np.dtype("U3")]
SHAPES = hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=5)
#: what is not an array at all, or not a real one
ODD = st.one_of(
    st.none(),
    st.text(max_size=3),
    st.sampled_from(["9/11", "0.5", "1e-3", "nan", b"1"]),
    st.complex_numbers(max_magnitude=1e3),
    st.booleans(),
    st.integers(min_value=-(10**400), max_value=10**400),
    st.just([[1.0, 2.0], [3.0]]),  # ragged
    st.just(["1", "2", "3", "4"]),
    st.just({"q": 1.0}),
    st.just(object()),
)

# The model's functions (scara_pin.model, another part of issue 13) are fuzzed without the three
# kinds of input that are tested one by one at the end of this file (they were strict xfails
# until the model hardening landed): finite magnitudes beyond 1e6 (non-finite outputs, overflow
# warnings), complex arrays and integers beyond float64.
MODEL_FLOATS = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 1e-300, -1e-300, 5e-324, 0.0, -0.0, -1.0, 1e6]),
    st.floats(-10.0, 10.0),
    st.floats(-1e6, 1e6),
)
MODEL_DTYPES = [d for d in DTYPES if d is not np.complex128]
MODEL_ODD = st.one_of(
    st.none(),
    st.text(max_size=3),
    st.sampled_from(["9/11", "0.5", "1e-3", "nan", b"1"]),
    st.booleans(),
    st.integers(min_value=-(10**6), max_value=10**6),
    st.just([[1.0, 2.0], [3.0]]),
    st.just(["1", "2", "3", "4"]),
    st.just({"q": 1.0}),
    st.just(object()),
)


def array_like(shape: tuple[int, ...], *, model: bool = False) -> st.SearchStrategy:
    """Anything a user might pass for an array of ``shape``: the right shape often.

    ``model``: without the inputs the model does not handle yet (see MODEL_FLOATS).
    """
    floats, dtypes, odd = (MODEL_FLOATS, MODEL_DTYPES, MODEL_ODD) if model else (FLOATS, DTYPES, ODD)
    right = hnp.arrays(np.float64, shape, elements=floats)
    sane = hnp.arrays(np.float64, shape, elements=MODERATE)
    elements = {np.dtype(np.float64): floats, np.dtype(np.float32): st.floats(-1e6, 1e6, width=32)} if model else {}
    any_dtype = st.sampled_from(dtypes).flatmap(
        lambda d: hnp.arrays(d, st.one_of(st.just(shape), SHAPES), elements=elements.get(np.dtype(d)))
    )
    objects = hnp.arrays(object, st.just(shape), elements=st.one_of(floats, st.text(max_size=2), st.none()))
    return st.one_of(
        right,
        sane,
        sane,
        any_dtype,
        objects,
        right.map(lambda a: a.tolist()),
        right.map(lambda a: tuple(a.tolist()) if a.ndim == 1 else a.tolist()),
        floats,
        odd,
    )


def scalar_like() -> st.SearchStrategy:
    """Anything a user might pass for a real number."""
    return st.one_of(FLOATS, st.integers(-5, 5), ODD, hnp.arrays(np.float64, SHAPES, elements=FLOATS))


def gain_like(n: int) -> st.SearchStrategy:
    """Anything a user might pass for a gain: scalar, (n,), (n, n), and everything else."""
    positive = st.one_of(st.floats(1e-3, 1e6), st.sampled_from([1e-300, 1e12, 1e300, math.inf, 0.0, -1.0]))
    return st.one_of(
        positive,
        hnp.arrays(np.float64, (n,), elements=positive),
        hnp.arrays(np.float64, (n,), elements=positive).map(np.diag),
        array_like((n,)),
        array_like((n, n)),
        scalar_like(),
    )


# ---------------------------------------------------------------------------------------------
# The property
# ---------------------------------------------------------------------------------------------


def assert_finite(value: object, where: str = "result") -> None:
    """Every number in ``value`` (arrays, floats, containers, results) is finite."""
    if value is None or isinstance(value, str | bool | int | Callable | JointLimits):
        return
    if isinstance(value, np.ndarray):
        assert value.dtype.kind in "fiub", (where, value.dtype)
        assert np.all(np.isfinite(value)), (where, value)
    elif isinstance(value, float | np.floating):
        assert math.isfinite(value), (where, value)
    elif isinstance(value, tuple | list):
        for i, x in enumerate(value):
            assert_finite(x, f"{where}[{i}]")
    elif isinstance(value, dict):
        for k, x in value.items():
            assert_finite(x, f"{where}[{k!r}]")
    elif isinstance(value, ReferencePoint):
        for name in ("q", "v", "a"):
            assert_finite(getattr(value, name), f"{where}.{name}")
    elif isinstance(value, sp.SimulationResult):
        for name in ("t", "q", "v", "tau", "q_ref", "v_ref", "a_ref", "x", "x_ref", "sliding"):
            assert_finite(getattr(value, name), f"{where}.{name}")
    # other objects (robots, controllers, paths) are checked through what they compute


def finite_or_named(fn: Callable, *args: object, **kwargs: object) -> object:
    """fn(*args, **kwargs) if it returns finite values; None if it raised a ScaraPinError.

    Any other exception (or warning, an error in this suite) propagates and fails the test.
    """
    try:
        out = fn(*args, **kwargs)
    except ScaraPinError as exc:
        _event(f"{getattr(fn, '__name__', fn)}: {type(exc).__name__}")  # --hypothesis-show-statistics
        return None
    assert_finite(out)
    _event(f"{getattr(fn, '__name__', fn)}: returned")
    return out


def _event(text: str) -> None:
    """Hypothesis's ``event`` inside a @given test; nothing in a plain parametrized test."""
    if currently_in_test_context():
        event(text)


@pytest.fixture(scope="module")
def robot():
    return sp.load_scara()


# ---------------------------------------------------------------------------------------------
# Controllers: gains, exponents, theta0, the law, the powers
# ---------------------------------------------------------------------------------------------


@FUZZ
@given(kp=gain_like(4), kv=gain_like(4), ki=gain_like(4), dt=scalar_like())
def test_ctc_constructor(robot, kp, kv, ki, dt):
    ctrl = finite_or_named(sp.ComputedTorqueController, robot, kp=kp, kv=kv, ki=ki, dt=dt)
    if ctrl is not None:
        for name in ("kp", "kv", "ki"):
            gain = getattr(ctrl, name)
            assert gain.shape == (4, 4) and np.all(np.isfinite(gain))
            assert not np.shares_memory(gain, kp) if isinstance(kp, np.ndarray) else True


@FUZZ
@given(
    k=gain_like(4),
    lam=gain_like(4),
    p=scalar_like(),
    r=scalar_like(),
    rho=scalar_like(),
    epsilon=scalar_like(),
    alpha=gain_like(4),
)
def test_tsm_constructor(robot, k, lam, p, r, rho, epsilon, alpha):
    regressor = sr.regressor if not (isinstance(rho, float) and rho == 0.0) else None
    theta0 = sr.theta(robot.parameters) if regressor is not None else None
    finite_or_named(
        sp.TerminalSlidingController,
        robot,
        k=k,
        lam=lam,
        p=p,
        r=r,
        rho=rho,
        epsilon=epsilon,
        alpha=alpha,
        regressor=regressor,
        theta0=theta0,
    )


@FUZZ
@given(theta0=array_like((11,)))
def test_tsm_theta0(robot, theta0):
    finite_or_named(sp.TerminalSlidingController, robot, regressor=sr.regressor, theta0=theta0)


_GAINS = st.one_of(st.floats(1e-3, 1e6), hnp.arrays(np.float64, (4,), elements=st.floats(1e-3, 1e6)))
_STATE = hnp.arrays(np.float64, (4,), elements=st.floats(-10.0, 10.0))


@FUZZ
@given(
    k=_GAINS,
    lam=_GAINS,
    p=st.floats(0.5, 1.0, exclude_min=True),
    r=st.floats(0.0, 1.0, exclude_min=True),
    rho=st.floats(0.0, 10.0),
    epsilon=st.floats(0.0, 1.0),
    q=_STATE,
    v=_STATE,
    qd=_STATE,
    vd=_STATE,
    ad=_STATE,
)
def test_controller_laws_are_finite_within_their_contract(robot, k, lam, p, r, rho, epsilon, q, v, qd, vd, ad):
    """compute() on finite float64 states (its contract) with any accepted gains.

    ε = 0 is excluded where the pure law is documented to be infinite (q̃_i = 0, q̃̇_i ≠ 0).
    """
    ref = ReferencePoint(q=qd, v=vd, a=ad)
    tsm = finite_or_named(
        sp.TerminalSlidingController,
        robot,
        k=k,
        lam=lam,
        p=p,
        r=r,
        rho=rho,
        epsilon=epsilon,
        regressor=sr.regressor,
        theta0=sr.theta(robot.parameters),
    )
    if tsm is None:  # refused, by name (an ε too small for its band in float64)
        return
    pure = epsilon == 0 and p < 1 and np.any((q == qd) & (v != vd))
    if not pure:
        assert_finite(tsm.compute(0.0, q, v, ref))
        assert_finite(tsm.sliding_variable)
    ctc = sp.ComputedTorqueController(robot, kp=k, kv=lam, ki=k, dt=1e-3)
    assert_finite(ctc.compute(0.0, q, v, ref))


@FUZZ
@given(x=array_like((3,)), p=scalar_like(), epsilon=scalar_like())
def test_powers(x, p, epsilon):
    """φ' = p|x|^(p−1) is documented infinite at x = 0 for the pure power (ε = 0, p < 1): there
    it must be +inf exactly, and φ finite; elsewhere everything is finite or a named error."""
    try:
        phi, slope = terminal_power(x, p, epsilon)
    except ScaraPinError:
        phi = None
    if phi is not None:
        assert_finite(phi)
        pure = np.asarray(x, dtype=float) == 0 if float(epsilon) == 0 and float(p) < 1 else np.zeros(phi.shape, bool)
        assert np.all(slope[pure] == math.inf) and np.all(np.isfinite(slope[~pure])), (x, p, epsilon, slope)
    finite_or_named(odd_power, x, p)


@FUZZ
@given(value=gain_like(3), allow_zero=st.booleans())
def test_diagonal_gain(value, allow_zero):
    gain = finite_or_named(diagonal_gain, "k", value, 3, allow_zero=allow_zero)
    if gain is not None and isinstance(value, np.ndarray):
        assert not np.shares_memory(gain, value)


# ---------------------------------------------------------------------------------------------
# Paths and references
# ---------------------------------------------------------------------------------------------


@FUZZ
@given(centre=array_like((4,)), radius=scalar_like(), w=scalar_like(), duration=scalar_like(), t=array_like((3,)))
def test_circle(centre, radius, w, duration, t):
    path = finite_or_named(sp.control.Circle, centre=centre, radius=radius, angular_velocity=w, duration=duration)
    if path is not None:
        finite_or_named(path.evaluate, t)


@FEW
@given(
    start=array_like((4,)),
    speed=scalar_like(),
    heading=scalar_like(),
    angle=scalar_like(),
    corner_time=scalar_like(),
    t=array_like((3,)),
)
def test_polyline(start, speed, heading, angle, corner_time, t):
    path = finite_or_named(
        sp.control.Polyline, start=start, speed=speed, heading=heading, angle=angle, corner_time=corner_time
    )
    if path is not None:
        finite_or_named(path.evaluate, t)


@FEW
@given(pose=array_like((4,)), duration=scalar_like(), dt=scalar_like(), offset=scalar_like())
def test_hold_path_and_sampling(pose, duration, dt, offset):
    path = finite_or_named(sp.control.Hold, pose=pose, duration=duration)
    if path is not None:
        finite_or_named(path.sample, dt)
        finite_or_named(path.start_pose, offset)


@FEW
@given(t=array_like((3,)), check_dt=st.one_of(st.none(), scalar_like()), elbow=st.sampled_from(["left", "right", "up"]))
def test_joint_reference(robot, t, check_dt, elbow):
    ref = finite_or_named(sp.JointReference, robot=robot, path=sp.PAPER_HOLD, elbow=elbow, check_dt=check_dt)
    if ref is not None:
        finite_or_named(ref, t)
        finite_or_named(ref.configuration, t)


@FUZZ
@given(centre=array_like((4,)), amplitude=array_like((4,)), w=scalar_like(), phase=array_like((4,)), t=array_like((2,)))
def test_joint_sine(centre, amplitude, w, phase, t):
    ref = finite_or_named(sp.JointSine, centre=centre, amplitude=amplitude, angular_velocity=w, phase=phase)
    if ref is not None:
        finite_or_named(ref, t)


@FEW
@given(duration=scalar_like(), dt=scalar_like())
def test_tabulated_reference(duration, dt):
    sine = sp.JointSine(centre=Q_MID, amplitude=[0.01] * 4)
    finite_or_named(sp.TabulatedReference, sine, duration, dt)


@FUZZ
@given(q=array_like((4,)))
def test_hold(q):
    ref = finite_or_named(hold, q)
    if ref is not None:
        assert_finite(ref(0.0))


# ---------------------------------------------------------------------------------------------
# The simulator, its disturbances, plants and metrics
# ---------------------------------------------------------------------------------------------

DURATIONS = st.one_of(
    st.sampled_from([0.003, 0.005, 0.0105, 0.0, -1.0, 1e300, 1e-12, 0.003 + 1e-15]),
    st.floats(0.0, 0.006),
    scalar_like(),
)
STEPS = st.one_of(st.sampled_from([1e-3, 5e-4, 2e-3, 0.3, 0.0, -1e-3]), scalar_like())


class _Zero:
    name = "zero"

    def reset(self):
        pass

    def compute(self, t, q, v, reference):
        return np.zeros(4)


@FUZZ
@given(
    duration=DURATIONS,
    dt=STEPS,
    q0=st.one_of(st.none(), array_like((4,))),
    v0=st.one_of(st.none(), array_like((4,))),
    substeps=st.one_of(st.integers(-1, 3), scalar_like()),
    max_error=st.one_of(st.just(1.0), array_like((4,)), scalar_like()),
    torque_limit=st.one_of(st.none(), st.just(sp.sim.TorqueLimit.MODEL), array_like((4,))),
    joint_limits=st.one_of(st.sampled_from(list(JointLimits)), st.sampled_from(["raise", None, 0])),
)
def test_simulate(robot, duration, dt, q0, v0, substeps, max_error, torque_limit, joint_limits):
    plant = robot.copy(name="plant")
    ctrl = sp.ComputedTorqueController(robot)
    finite_or_named(
        sp.simulate,
        plant,
        ctrl,
        hold(Q_MID),
        duration=duration,
        dt=dt,
        q0=q0,
        v0=v0,
        substeps=substeps,
        max_error=max_error,
        torque_limit=torque_limit,
        joint_limits=joint_limits,
    )


@FUZZ
@given(
    q_std=array_like((4,)),
    v_std=scalar_like(),
    seed=st.one_of(st.integers(-5, 2**70), scalar_like()),
    time=scalar_like(),
    joint=st.one_of(st.integers(-2, 6), scalar_like()),
    delta=scalar_like(),
    disturbance=st.one_of(array_like((4,)), st.none()),
)
def test_simulate_with_disturbances(robot, q_std, v_std, seed, time, joint, delta, disturbance):
    noise = finite_or_named(MeasurementNoise, q_std=q_std, v_std=v_std, seed=seed)
    kick = finite_or_named(PositionKick, time=time, joint=joint, delta=delta)
    tau_d = None if disturbance is None else (lambda t: disturbance)
    finite_or_named(
        sp.simulate,
        robot.copy(name="plant"),
        _Zero(),
        hold(Q_MID),
        duration=0.004,
        noise=noise,
        kicks=[] if kick is None else [kick],
        torque_disturbance=tau_d,
        max_error=math.inf,
        joint_limits=JointLimits.HARD_STOP,
    )


@FEW
@given(
    fractions=st.dictionaries(
        st.sampled_from([*sp.model.TABLE1, "nope"]),
        st.one_of(st.floats(-0.5, 0.5), MODEL_FLOATS),  # perturb (scara_pin.model): see the cases below
        max_size=3,
    ),
    count=st.one_of(st.integers(-1, 2), scalar_like()),
    max_fraction=scalar_like(),
    seed=st.one_of(st.integers(-3, 3), scalar_like()),
)
def test_plants(robot, fractions, count, max_fraction, seed):
    plant = finite_or_named(sp.perturbed_plant, robot, fractions)
    if plant is not None:
        assert_finite(plant.parameters)
    finite_or_named(random_plants, robot, count, max_fraction=max_fraction, seed=seed, max_tries=3)


@pytest.fixture(scope="module")
def run(robot):
    ref = sp.JointSine(centre=Q_MID, amplitude=[0.3, 0.3, 0.3, 0.05], angular_velocity=6.0)
    return sp.simulate(robot.copy(name="plant"), sp.ComputedTorqueController(robot), ref, duration=0.4)


@FUZZ
@given(
    window=st.one_of(st.tuples(scalar_like(), scalar_like()), scalar_like()),
    joint=st.one_of(st.integers(-1, 5), scalar_like()),
    start=scalar_like(),
    stop=st.one_of(st.none(), scalar_like()),
    tolerance=scalar_like(),
)
def test_metrics(run, window, joint, start, stop, tolerance):
    for fn in (metrics.transient_error, metrics.stationary_error, metrics.corner_error):
        finite_or_named(fn, run, window)
    finite_or_named(metrics.peak_to_peak_joint_error, run, joint, start, stop)
    # settling and recovery times are documented as inf when the error is above the tolerance
    # at the last sample
    for fn, args in ((metrics.settling_time, (tolerance,)), (metrics.recovery_time, (joint,))):
        try:
            out = fn(run, *args, start=start, **({} if fn is metrics.settling_time else {"tolerance": tolerance}))
        except ScaraPinError:
            continue
        assert isinstance(out, float) and (out == math.inf or math.isfinite(out)), (fn.__name__, out)


@FEW
@given(start=scalar_like(), std=st.one_of(st.just(0.0), array_like((4,)), scalar_like()), seed=scalar_like())
def test_identification(run, start, std, seed):
    finite_or_named(identify_scara, run, start=start, torque_noise_std=std, seed=seed)


# ---------------------------------------------------------------------------------------------
# The listed cases without an example test elsewhere
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [-1, 1.5, "0", True])
def test_random_plants_names_a_bad_seed(robot, seed):
    """Issue 13, item 10: a negative seed raised numpy's ValueError."""
    with pytest.raises(sp.InvalidInputError, match=r"^seed: expected a generator seed, an integer ≥ 0"):
        random_plants(robot, 1, seed=seed)


# ---------------------------------------------------------------------------------------------
# The model: dynamics, kinematics, IK, regressors (scara_pin.model, top-level API)
# ---------------------------------------------------------------------------------------------

MODEL_REASON = "model output check lands with the URDF/model hardening"

_Q = ("q",)
_QV = ("q", "v")
_QVA = ("q", "v", "a")
MODEL_CALLS = {
    "mass_matrix": (sp.mass_matrix, _Q),
    "gravity": (sp.gravity, _Q),
    "forward_kinematics": (sp.forward_kinematics, _Q),
    "task_jacobian": (sp.task_jacobian, _Q),
    "potential_energy": (sp.model.potential_energy, _Q),
    "coriolis_matrix": (sp.coriolis_matrix, _QV),
    "task_jacobian_derivative": (sp.task_jacobian_derivative, _QV),
    "kinetic_energy": (sp.model.kinetic_energy, _QV),
    "nonlinear_effects": (sp.model.nonlinear_effects, _QV),
    "inverse_dynamics": (sp.inverse_dynamics, _QVA),
    "forward_dynamics": (sp.forward_dynamics, _QVA),
    "torque_regressor": (sp.model.torque_regressor, _QVA),
    "slotine_li_regressor": (sp.model.slotine_li_regressor, ("q", "v", "v", "a")),
    "scara_regressor": (sr.regressor, ("q", "v", "v", "a")),
}


@FUZZ
@given(data=st.data(), name=st.sampled_from(sorted(MODEL_CALLS)))
def test_model_functions(robot, data, name):
    fn, args = MODEL_CALLS[name]
    values = [data.draw(array_like((4,), model=True), label=a) for a in args]
    if fn is sr.regressor:
        finite_or_named(fn, *values)
    else:
        finite_or_named(fn, robot, *values)


@FUZZ
@given(pose=array_like((4,), model=True), elbow=st.sampled_from(["left", "right", "up", None]))
def test_inverse_kinematics(robot, pose, elbow):
    finite_or_named(sp.inverse_kinematics, robot, pose, elbow=elbow)


# ---------------------------------------------------------------------------------------------
# What the fuzz found in scara_pin.model and scara_pin._validation (other parts of issue 13):
# each case a test of its own (strict xfails until the model hardening landed)
# ---------------------------------------------------------------------------------------------

_HUGE_Q = np.full(4, 1e300)


@pytest.mark.parametrize("name", ["coriolis_matrix", "forward_dynamics", "kinetic_energy", "mass_matrix"])
def test_model_finite_huge_configuration_gives_finite_output_or_a_named_error(robot, name):
    """q = 1e300 (finite): non-finite outputs with no error (issue 13, item 11: near 1e154)."""
    fn, args = MODEL_CALLS[name]
    finite_or_named(fn, robot, _HUGE_Q, *[np.zeros(4)] * (len(args) - 1))


@pytest.mark.parametrize("size", [1e154, 1e300])
def test_model_inverse_kinematics_of_a_huge_pose(robot, size):
    """A pose of 1e154 m: numpy's overflow warning inside the IK, not a named error."""
    finite_or_named(sp.inverse_kinematics, robot, np.full(4, size))


@pytest.mark.parametrize("name", sorted(MODEL_CALLS))
def test_model_complex_arrays_are_a_named_error(robot, name):
    fn, args = MODEL_CALLS[name]
    values = [np.full(4, 0.1 + 0.1j)] + [np.zeros(4)] * (len(args) - 1)
    finite_or_named(fn, *values) if fn is sr.regressor else finite_or_named(fn, robot, *values)


@pytest.mark.parametrize("name", sorted(MODEL_CALLS))
def test_model_integers_beyond_float64_are_a_named_error(robot, name):
    fn, args = MODEL_CALLS[name]
    values = [[10**400, 0, 0, 0]] + [np.zeros(4)] * (len(args) - 1)
    finite_or_named(fn, *values) if fn is sr.regressor else finite_or_named(fn, robot, *values)


@pytest.mark.parametrize(
    "fractions",
    [{"ZZ1R": None}, {"ZZ1R": "0.1"}, {"MY2R": 1e200}, {"MX3R": 1e300}],
    ids=["None", "str", "MY2R", "MX3R"],
)
def test_model_perturbed_plant_with_a_non_real_or_huge_fraction(robot, fractions):
    """perturb takes None or a string as a fraction to a TypeError; fit_free_choices squares a
    fraction of 1e200 of MY2R or MX3R to an OverflowError."""
    finite_or_named(sp.perturbed_plant, robot, fractions)


@FEW
@given(
    k=gain_like(4),
    lam=gain_like(4),
    rho=st.floats(0.0, 1e300),
    epsilon=st.floats(0.0, 1.0),
    q0=st.one_of(st.none(), st.none(), array_like((4,))),
)
def test_simulate_tsm_with_any_accepted_gains(robot, k, lam, rho, epsilon, q0):
    """Huge accepted gains overflow the law: the simulator names the non-finite torque."""
    ctrl = finite_or_named(
        sp.TerminalSlidingController,
        robot,
        k=k,
        lam=lam,
        rho=rho,
        epsilon=epsilon,
        regressor=sr.regressor,
        theta0=sr.theta(robot.parameters),
    )
    if ctrl is not None:
        finite_or_named(sp.simulate, robot.copy(name="plant"), ctrl, hold(Q_MID), duration=0.004, q0=q0)


# ---------------------------------------------------------------------------------------------
# Issue 25, item 7: every public entry point
# ---------------------------------------------------------------------------------------------

from scara_pin.control import catalogue  # noqa: E402
from scara_pin.control import registry as _registry  # noqa: E402

LAWS = [n for n in catalogue() if n in ("ATSM", "CTC", "GFTSM", "ITSM", "ITSM-tuned", "TSM", "TSM-printed")]


@pytest.fixture(scope="module")
def controllers(robot):
    return {name: _registry.build(name, robot) for name in LAWS}


def reference_like() -> st.SearchStrategy:
    """Anything a user might pass for the reference point of the checked call."""
    ref = st.builds(lambda q, v, a: ReferencePoint(q=q, v=v, a=a), array_like((4,)), array_like((4,)), array_like((4,)))
    triple = st.tuples(array_like((4,)), array_like((4,)), array_like((4,)))
    return st.one_of(ref, triple, ODD, st.just(hold(Q_MID)), array_like((3, 4)))


@FUZZ
@given(name=st.sampled_from(LAWS), t=scalar_like(), q=array_like((4,)), v=array_like((4,)), reference=reference_like())
def test_the_checked_call_of_every_law(controllers, name, t, q, v, reference):
    tau = finite_or_named(controllers[name], t, q, v, reference)
    if tau is not None:
        assert tau.shape == (4,) and tau.dtype == np.float64


@FEW
@given(
    name=st.one_of(st.sampled_from(LAWS), st.text(max_size=8), ODD),
    nominal=st.one_of(st.just("robot"), ODD, st.just(sp.control.PAPER_CIRCLE)),
    dt=scalar_like(),
    overrides=st.dictionaries(
        st.sampled_from(["kp", "kv", "ki", "k", "lam", "p", "r", "rho", "epsilon", "alpha", "gamma", "nope"]),
        st.one_of(gain_like(4), scalar_like()),
        max_size=2,
    ),
)
def test_build(robot, name, nominal, dt, overrides):
    ctrl = finite_or_named(_registry.build, name, robot if nominal == "robot" else nominal, dt, **overrides)
    if ctrl is not None:
        assert ctrl.name == _registry.resolve(name)


URDF_PATH = sp.load_scara().source


@FEW
@given(
    path=st.one_of(
        st.just(URDF_PATH),
        ODD,
        st.sampled_from(["", ".", "/", "/dev/null", "/proc/self/status", "a\x00b", "x" * 5000, "/" + "a" * 4097]),
    ),
    options=st.fixed_dictionaries(
        {},
        optional={
            "tool_frame": st.one_of(st.just("tool"), st.text(max_size=4), ODD),
            "package_dirs": st.one_of(st.just("/opt"), st.lists(st.text(max_size=3), max_size=2), ODD),
            "floating_base": st.one_of(st.booleans(), ODD),
            "armature": array_like((4,)),
            "name": st.one_of(st.text(max_size=4), ODD),
            "check": st.one_of(st.booleans(), ODD),
            "mimic": st.one_of(st.booleans(), ODD),
            "parameters_fn": st.one_of(st.just(sp.scara_base_parameters), ODD),
        },
    ),
)
def test_load_urdf(path, options):
    robot = finite_or_named(sp.load_urdf, path, **options)
    if robot is not None:
        assert isinstance(robot, sp.Robot) and all(
            isinstance(d, str) and len(d) != 1 or d == "/" for d in robot.package_dirs
        )


@pytest.fixture(scope="module")
def saved(robot, tmp_path_factory):
    run = sp.simulate(robot.copy(name="plant"), sp.ComputedTorqueController(robot), hold(Q_MID), duration=0.003)
    path = tmp_path_factory.mktemp("saved") / "run.npz"
    run.save(path)
    return path.read_bytes()


@FUZZ
@given(data=st.data(), how=st.sampled_from(["flip", "cut", "splice", "random"]))
def test_result_load_of_corrupted_bytes(saved, tmp_path_factory, data, how):
    """A saved result with bytes flipped, cut or spliced, or random bytes: loads or ResultFileError."""
    raw = bytearray(saved)
    if how == "flip":
        for i in data.draw(st.lists(st.integers(0, len(raw) - 1), min_size=1, max_size=8)):
            raw[i] ^= data.draw(st.integers(1, 255))
    elif how == "cut":
        raw = raw[: data.draw(st.integers(0, len(raw)))]
    elif how == "splice":
        at = data.draw(st.integers(0, len(raw)))
        raw = raw[:at] + data.draw(st.binary(max_size=64)) + raw[at:]
    else:
        raw = bytearray(data.draw(st.binary(max_size=512)))
    path = tmp_path_factory.mktemp("tampered") / "run.npz"
    path.write_bytes(bytes(raw))
    finite_or_named(sp.SimulationResult.load, path, max_bytes=data.draw(st.one_of(st.none(), scalar_like())))


def _public_callables() -> list[tuple[str, Callable]]:
    """Every function and class in the __all__ of scara_pin and its model, control, sim packages.

    Left out: ``simulate`` and the controllers' constructors (fuzzed above with their own
    strategies), ``load_example_robot`` (an optional dependency's files), the exception classes,
    and the protocol and enum types, which take no arguments a user builds.
    """
    import enum
    from typing import Protocol

    found = {}
    for module in (sp, sp.model, sp.control, sp.sim):
        for name in module.__all__:
            obj = getattr(module, name)
            if not callable(obj) or name in ("simulate", "load_example_robot"):
                continue
            kinds = (enum.Enum, BaseException)  # enums, and the exceptions themselves
            if isinstance(obj, type) and (issubclass(obj, kinds) or Protocol in getattr(obj, "__mro__", ())):
                continue
            found[f"{getattr(obj, '__module__', module.__name__)}.{name}"] = obj
    return sorted(found.items())


PUBLIC_CALLABLES = _public_callables()
#: What the generic fuzz passes: odd values, arrays of every kind, numbers, the robot itself.
ANYTHING = st.one_of(
    ODD, array_like((4,)), array_like((3,)), scalar_like(), st.integers(-5, 5), st.just("robot"), st.just(Q_MID)
)


@FUZZ
@given(
    target=st.sampled_from(PUBLIC_CALLABLES),
    args=st.lists(ANYTHING, max_size=4),
    kwargs=st.dictionaries(
        st.sampled_from(["q", "v", "name", "path", "t", "duration", "dt", "seed"]), ANYTHING, max_size=2
    ),
)
def test_every_public_callable_refuses_hostile_arguments_by_name(robot, target, args, kwargs):
    """Whatever the arguments, a public call returns or raises a ScaraPinError (no TypeError,
    AttributeError, IndexError or numpy error). A call with the wrong number of arguments is
    Python's TypeError from the signature itself, before any code runs: those are not drawn."""
    _, fn = target
    args = [robot if isinstance(a, str) and a == "robot" else a for a in args]
    kwargs = {k: robot if isinstance(v, str) and v == "robot" else v for k, v in kwargs.items()}
    try:
        inspect.signature(fn).bind(*args, **kwargs)
    except TypeError:
        return  # the signature refuses the call: Python's own error, not the function's
    except ValueError:  # no signature (a builtin): call it anyway
        pass
    finite_or_named(fn, *args, **kwargs)
