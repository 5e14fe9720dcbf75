"""The checked controller call and the masked-array refusal (issue 25, item 2).

``controller(t, q, v, reference)`` checks its inputs and its torque and then runs the unchecked
``compute`` that the simulator keeps calling; every registered law gets the same call. Masked
arrays (numpy.ma) with a masked entry are refused wherever an array enters, by the shared
helpers of scara_pin._validation.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import scara_pin as sp
from scara_pin.control import PAPER_CIRCLE, CheckedCall, build, catalogue, registry
from scara_pin.control.controller import ReferencePoint, checked_compute
from scara_pin.control.references import hold
from scara_pin.exceptions import InvalidInputError, NonFiniteError, NonFiniteResultError, ShapeError

Q = np.array([0.2, 1.5, 1.5, 0.05])
V = np.array([0.1, -0.2, 0.3, 0.01])
REF = ReferencePoint(q=Q + 0.01, v=V * 0.5, a=np.array([0.5, -0.5, 0.2, 0.1]))
LAWS = [n for n in catalogue() if not n.startswith("Toy")]


@pytest.fixture(scope="module")
def robot():
    return sp.load_scara()


@pytest.mark.parametrize("name", LAWS)
def test_the_checked_call_is_compute_bit_for_bit(robot, name):
    """On good inputs the call returns compute's torque, and leaves the same state behind."""
    a, b = build(name, robot), build(name, robot)
    for t in (0.0, 1e-3, 2e-3):
        tau = a(t, Q, V, REF)
        assert tau.dtype == np.float64 and tau.shape == (4,)
        np.testing.assert_array_equal(tau, b.compute(t, Q, V, REF))
    np.testing.assert_array_equal(
        a(0.0, Q.tolist(), tuple(V), (REF.q, REF.v.tolist(), REF.a)), b.compute(0.0, Q, V, REF)
    )


BAD_TIMES = [math.nan, math.inf, "0", None, True, np.zeros(2), 1j]
BAD_VECTORS = [
    (np.zeros((4, 1)), ShapeError),  # the column that returned a plausible, wrong torque
    (np.zeros(3), ShapeError),
    (np.zeros(5), ShapeError),
    (np.zeros((1, 4)), ShapeError),
    (np.array([0.0, math.nan, 0.0, 0.0]), NonFiniteError),
    (np.array([0.0, 0.0, math.inf, 0.0]), NonFiniteError),
    (np.zeros(4, complex), InvalidInputError),
    ("0000", InvalidInputError),
    (None, InvalidInputError),
    (np.ma.masked_array(np.zeros(4), mask=[0, 1, 0, 0]), InvalidInputError),
    ([0.0, np.ma.masked, 0.0, 0.0], InvalidInputError),
]


@pytest.mark.parametrize("name", LAWS)
def test_the_checked_call_refuses_each_input_by_name(robot, name):
    ctrl = build(name, robot)
    for t in BAD_TIMES:
        with pytest.raises(InvalidInputError) as info:
            ctrl(t, Q, V, REF)
        assert info.value.argument == "t", str(info.value)
    for value, error in BAD_VECTORS:
        for argument in ("q", "v"):
            args = {"q": Q, "v": V, argument: value}
            with pytest.raises(error) as info:
                ctrl(0.0, args["q"], args["v"], REF)
            assert info.value.argument == argument, str(info.value)
            with pytest.raises(error) as info:
                fields = {"q": REF.q, "v": REF.v, "a": REF.a, argument: value}
                ctrl(0.0, Q, V, ReferencePoint(**fields))
            assert info.value.argument == f"reference.{argument}", str(info.value)
    for reference in (None, PAPER_CIRCLE, 5, "ref", (Q, V), np.zeros((3, 4)), hold(Q)):
        with pytest.raises(InvalidInputError) as info:
            ctrl(0.0, Q, V, reference)
        assert info.value.argument == "reference" and "ReferencePoint" in info.value.expected


def test_a_non_finite_torque_names_the_inputs(robot):
    """The pure terminal law (ε = 0) at q̃_i = 0 with q̃̇_i ≠ 0: compute gives inf silently."""
    ctrl = build("TSM", robot, epsilon=0.0)
    ref = ReferencePoint(q=Q, v=np.zeros(4), a=np.zeros(4))
    assert not np.all(np.isfinite(ctrl.compute(0.0, Q, V, ref)))
    with pytest.raises(NonFiniteResultError) as info:
        ctrl(0.0, Q, V, ref)
    assert info.value.argument == "t, q, v, reference" and "TerminalSlidingController.compute" in str(info.value)


def test_a_controller_without_its_robot_is_named():
    class Bare(CheckedCall):
        def compute(self, t, q, v, reference):
            return q

    with pytest.raises(InvalidInputError, match=r"^controller\.robot: expected a scara_pin Robot"):
        Bare()(0.0, Q, V, REF)


class _UserPD:
    """A user's law: no base class, no __call__."""

    def __init__(self, robot, *, gain=10.0, shape=None):
        self.robot, self.name, self.gain, self.shape = robot, "User-PD", gain, shape  # gain nan: a NaN torque
        self.sliding_variable = None

    def reset(self):
        pass

    def compute(self, t, q, v, reference):
        tau = self.gain * (reference.q - q)
        return tau if self.shape is None else np.zeros(self.shape)


class _OwnCall(_UserPD):
    def __call__(self, *args):
        return "its own"


def test_a_registered_law_gets_the_same_checked_call(robot):
    law = registry.Law(family="User-PD", controller_type=_UserPD)
    registry.register("User-PD", lambda nominal, *, dt=1e-3, **kw: _UserPD(nominal, **kw), law=law, replace=True)
    ctrl = build("User-PD", robot)
    np.testing.assert_array_equal(ctrl(0.0, Q, V, REF), ctrl.compute(0.0, Q, V, REF))
    with pytest.raises(ShapeError, match=r"^q:"):
        ctrl(0.0, np.zeros((4, 1)), V, REF)
    with pytest.raises(NonFiniteResultError):
        build("User-PD", robot, gain=math.nan)(0.0, Q, V, REF)
    with pytest.raises(InvalidInputError, match=r"^controller: expected a law whose _UserPD.compute returns"):
        build("User-PD", robot, shape=(3,))(0.0, Q, V, REF)
    registry.register(
        "User-own",
        lambda nominal, *, dt=1e-3: _OwnCall(nominal),
        law=registry.Law(family="own", controller_type=_OwnCall),
    )
    assert build("User-own", robot)(0.0) == "its own"


def test_the_simulator_calls_compute_not_the_checked_call(robot, monkeypatch):
    def refuse(*args):
        raise AssertionError("the hot loop called the checked call")

    monkeypatch.setattr(CheckedCall, "__call__", refuse)
    run = sp.simulate(robot.copy(name="plant"), build("CTC", robot), hold(Q), duration=0.003)
    assert run.t.size == 4
    assert checked_compute is not None


# ---------------------------------------------------------------------------------------------
# Masked arrays: refused where an array enters, never read through their mask
# ---------------------------------------------------------------------------------------------

MASKED = np.ma.masked_array(Q, mask=[0, 0, 1, 0])


def test_masked_arrays_are_refused_by_the_shared_helpers(robot):
    for call, argument in [
        (lambda: sp.mass_matrix(robot, MASKED), "q"),
        (lambda: sp.inverse_dynamics(robot, Q, V, MASKED), "a"),
        (lambda: sp.forward_kinematics(robot, [MASKED]), "q"),
        (lambda: sp.inverse_kinematics(robot, np.ma.masked_invalid([0.5, 0.2, 0.1, math.nan])), "pose"),
        (lambda: sp.simulate(robot.copy(), build("CTC", robot), hold(Q), duration=0.002, q0=MASKED), "q0"),
        (lambda: sp.ComputedTorqueController(robot, kp=np.ma.masked_array([1.0] * 4, mask=[1, 0, 0, 0])), "kp"),
        (lambda: sp.JointSine(centre=MASKED, amplitude=Q), "centre"),
    ]:
        with pytest.raises(InvalidInputError, match="masked") as info:
            call()
        assert info.value.argument == argument, str(info.value)
        assert "--" in str(info.value) or "masked" in str(info.value)


def test_a_masked_array_with_nothing_masked_is_its_data(robot):
    np.testing.assert_array_equal(sp.mass_matrix(robot, np.ma.masked_array(Q)), sp.mass_matrix(robot, Q))
    np.testing.assert_array_equal(sp.mass_matrix(robot, np.ma.masked_array(Q, mask=False)), sp.mass_matrix(robot, Q))


def test_a_masked_entry_deep_in_a_nested_list_is_found_without_recursion(robot):
    deep: list = [np.ma.masked]
    for _ in range(10_000):
        deep = [deep]
    with pytest.raises(InvalidInputError, match="masked"):
        sp.mass_matrix(robot, deep)


# ---------------------------------------------------------------------------------------------
# Robot itself, built by hand
# ---------------------------------------------------------------------------------------------


def test_a_robot_built_by_hand_is_checked(robot):
    good = {
        "name": "x",
        "model": robot.model,
        "tool_frame": robot.tool_frame,
        "tool_frame_id": robot.tool_frame_id,
        "source": "here",
    }
    assert sp.Robot(**good).nv == 4
    for key, bad in [
        ("model", "scara"),
        ("model", None),
        ("name", 5),
        ("tool_frame", "nowhere"),
        ("tool_frame", 5),
        ("tool_frame_id", 0),
        ("source", None),
        ("package_dirs", "/opt"),
        ("parameters_fn", 5),
    ]:
        with pytest.raises(InvalidInputError) as info:
            sp.Robot(**{**good, key: bad})
        assert info.value.argument == key
    assert isinstance(pin.Model(), pin.Model)


# ---------------------------------------------------------------------------------------------
# Wrong types where the issue found them: each named
# ---------------------------------------------------------------------------------------------

URDF = Path(__file__).resolve().parents[1] / "urdf" / "scara.urdf"


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("tool_frame", 5),
        ("tool_frame", b"tool"),
        ("package_dirs", 5),
        ("package_dirs", ["/opt", 5]),
        ("package_dirs", None),
        ("mimic", "yes"),
        ("mimic", 1),
        ("floating_base", "no"),
        ("check", None),
        ("name", 5),
        ("name", ["scara"]),
        ("parameters_fn", "scara_base_parameters"),
    ],
)
def test_load_urdf_options_of_the_wrong_type_are_named(option, value):
    """tool_frame=5, package_dirs=5 and mimic="yes" raised C++ signature errors; name=5 loaded."""
    with pytest.raises(InvalidInputError) as info:
        sp.load_urdf(URDF, **{option: value})
    assert info.value.argument == option


def test_load_urdf_takes_one_directory_as_one_directory():
    """package_dirs="/opt" was split into the directories "/", "o", "p", "t"."""
    assert sp.load_urdf(URDF, package_dirs="/opt").package_dirs == ("/opt",)
    assert sp.load_urdf(URDF, package_dirs=Path("/opt")).package_dirs == ("/opt",)
    assert sp.load_urdf(URDF, package_dirs=["/opt", Path("/usr")]).package_dirs == ("/opt", "/usr")


def test_a_long_path_is_named_with_a_short_message():
    with pytest.raises(InvalidInputError) as info:
        sp.load_urdf("/" + "a" * 4097)
    assert info.value.argument == "path" and len(str(info.value)) < 600


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"mass": "1"}, "mass"),
        ({"mass": None}, "mass"),
        ({"mass": True}, "mass"),
        ({"mass": 1.0, "radius": "0.1"}, "radius"),
        ({"mass": 1.0, "offset": 5}, "offset"),
        ({"mass": 1.0, "offset": "abc"}, "offset"),
        ({"mass": 1.0, "offset": (0.0, 0.0)}, "offset"),
        ({"mass": 1.0, "offset": (0.0, math.nan, 0.0)}, "offset"),
    ],
)
def test_payload_of_the_wrong_type_is_named(kwargs, argument):
    with pytest.raises(InvalidInputError) as info:
        sp.Payload(**kwargs)
    assert info.value.argument == argument


def test_payload_keeps_floats():
    p = sp.Payload(mass=np.float32(2), offset=np.array([0.0, 0.0, 0.1]), radius=0)
    assert (p.mass, p.offset, p.radius) == (2.0, (0.0, 0.0, 0.1), 0.0)
    assert all(type(x) is float for x in (p.mass, p.radius, *p.offset))


@pytest.mark.parametrize("fractions", [[1, 2], None, "ZZ1R", 0.1, {"ZZ1R"}])
def test_perturbed_plant_needs_a_mapping(robot, fractions):
    with pytest.raises(InvalidInputError) as info:
        sp.perturbed_plant(robot, fractions)
    assert info.value.argument == "fractions"


@pytest.mark.parametrize(
    ("base", "argument"),
    [([1.0], "base"), ({"ZZ1R": "x"}, "base['ZZ1R']"), ({"ZZ1R": None}, "base['ZZ1R']"), ({1: 1.0}, "base")],
)
def test_scara_plant_base_is_a_mapping_of_reals(robot, base, argument):
    with pytest.raises(InvalidInputError) as info:
        sp.scara_plant(robot, base)
    assert info.value.argument == argument


def test_identification_of_no_samples_is_named():
    from scara_pin.study.identification import identify_samples

    empty = np.zeros((0, 4))
    with pytest.raises(InvalidInputError, match=r"^q: expected at least one sample"):
        identify_samples(empty, empty, empty, empty)
    for flag in ("friction", "sign_law"):
        with pytest.raises(InvalidInputError) as info:
            identify_samples(np.zeros((3, 4)), np.zeros((3, 4)), np.zeros((3, 4)), np.zeros((3, 4)), **{flag: "yes"})
        assert info.value.argument == flag


def test_physical_consistency_of_a_bad_estimate_is_named(robot):
    from scara_pin.study.identification import physical_consistency, relative_errors

    good = dict(robot.parameters)
    assert physical_consistency(good) == []
    for estimate, argument in [
        ({**good, "Ia2": math.nan}, "estimate['Ia2']"),
        ({**good, "M4": math.inf}, "estimate['M4']"),
        ({**good, "Ia3": "0"}, "estimate['Ia3']"),
        ({"M4": 1.0}, "estimate"),
        ([1, 2], "estimate"),
        (None, "estimate"),
        ({**good, "nonsense": 1.0}, "estimate"),
    ]:
        with pytest.raises(InvalidInputError) as info:
            physical_consistency(estimate)
        assert info.value.argument == argument, str(info.value)
    for tolerance in (-1e-4, math.nan, math.inf, "1e-4", None):
        with pytest.raises(InvalidInputError) as info:
            physical_consistency(good, tolerance=tolerance)
        assert info.value.argument == "tolerance"
    with pytest.raises(InvalidInputError, match=r"^truth: expected every one of"):
        relative_errors(good, {})
    for floor in (0.0, -1.0, math.nan):
        with pytest.raises(InvalidInputError) as info:
            relative_errors(good, good, floor=floor)
        assert info.value.argument == "floor"


# ---------------------------------------------------------------------------------------------
# What the fuzz of every public callable found (tests/test_fuzz_api.py)
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("theta0", [np.full(4, 1e300), np.array([1e300, 1.0], dtype=object), [1e155]])
def test_scaled_gamma_of_a_huge_theta0_is_named(theta0):
    """Γ_ii = γ θ0_i² overflowed with numpy's RuntimeWarning (an error in this suite)."""
    from scara_pin.control import scaled_gamma
    from scara_pin.exceptions import GainError

    with pytest.raises(GainError, match=r"^theta0: expected base parameters whose squares"):
        scaled_gamma(theta0)


@pytest.mark.parametrize(
    ("args", "argument"), [((None, 1.0, 4), "name"), (("k", 1.0, None), "size"), (("k", 1.0, 0), "size")]
)
def test_diagonal_gain_of_a_bad_name_or_size_is_named(args, argument):
    """diagonal_gain("k", 0, None) reached numpy's "Use () not None as shape arguments"."""
    from scara_pin.control import diagonal_gain

    with pytest.raises(InvalidInputError) as info:
        diagonal_gain(*args)
    assert info.value.argument == argument


def test_base_regressor_function_of_a_wrong_base_is_named(robot):
    """base=robot reached "'mappingproxy' object is not callable"."""
    from scara_pin.model import base_regressor_function

    for base in (robot, "base", 5):
        with pytest.raises(InvalidInputError, match=r"^base: expected None or a BaseParameters"):
            base_regressor_function(robot, base)


@pytest.mark.parametrize("t", [[1e300, 1e300], [0.0, 0.0]])
def test_joint_sine_of_overflowing_values_is_named(t):
    """ω t and amplitude·ω² overflowed with numpy's RuntimeWarning (the fuzz at 1,000 examples)."""
    huge = np.full(4, 1e300)
    sine = sp.JointSine(centre=huge, amplitude=huge, angular_velocity=1e300)
    with pytest.raises(NonFiniteResultError, match="JointSine"):
        sine(t)


def test_an_object_whose_repr_is_a_report_is_named_in_one_line(scara):
    """A pin.Model's repr is a many-line report of its joints: the message gives its type and first line."""
    with pytest.raises(InvalidInputError) as info:
        sp.mass_matrix(scara.model, np.zeros(4))
    message = str(info.value)
    assert "\n" not in message and "<Model: Nb joints = 5" in message and "pin.Model" in message, message
