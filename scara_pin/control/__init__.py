"""What the controller computes from a measurement: the protocol, the laws, paths and references.

Controllers see only their own nominal :class:`~scara_pin.model.Robot` and the measurement,
never the plant (:mod:`scara_pin.sim`).
"""

from .acceleration import AccelerationLaw, joint_gain
from .adaptive_sliding import DEFAULT_ADAPTATION_RATE, AdaptiveTerminalSlidingController, scaled_gamma
from .computed_torque import PAPER_KP, PAPER_KV, ComputedTorqueController
from .controller import CheckedCall, Controller, ReferencePoint, checked_compute, diagonal_gain, odd_power
from .implicit_sliding import ImplicitTerminalSlidingController
from .implicit_step import ImplicitStep, implicit_sliding_step
from .laws.dob import DisturbanceObserverController
from .laws.gao import GaoReachingController
from .laws.ismc import IntegralSlidingController
from .laws.itsm_i import IntegralTerminalController
from .laws.nftsm import NonsingularFastTerminalController
from .laws.smc import SlidingModeController
from .laws.sta import SuperTwistingController
from .paths import PAPER_CIRCLE, PAPER_HOLD, PAPER_POLYLINE, WORKSPACE_CENTRE, Circle, Hold, Polyline, TaskPath
from .references import JointReference, JointSine, TabulatedReference, hold, joint_reference
from .registry import Entry, Law, build, catalogue, entry, law_of, register
from .terminal_sliding import (
    DEFAULT_EPSILON,
    PAPER_K,
    PAPER_LAMBDA,
    PAPER_P,
    PAPER_R,
    PAPER_RHO,
    TerminalSlidingController,
    terminal_power,
)

__all__ = [
    "AccelerationLaw",
    "DisturbanceObserverController",
    "GaoReachingController",
    "IntegralSlidingController",
    "IntegralTerminalController",
    "NonsingularFastTerminalController",
    "SlidingModeController",
    "SuperTwistingController",
    "joint_gain",
    "Entry",
    "Law",
    "build",
    "catalogue",
    "entry",
    "law_of",
    "register",
    "DEFAULT_ADAPTATION_RATE",
    "DEFAULT_EPSILON",
    "PAPER_CIRCLE",
    "PAPER_HOLD",
    "PAPER_K",
    "PAPER_KP",
    "PAPER_KV",
    "PAPER_LAMBDA",
    "PAPER_P",
    "PAPER_POLYLINE",
    "PAPER_R",
    "PAPER_RHO",
    "WORKSPACE_CENTRE",
    "AdaptiveTerminalSlidingController",
    "CheckedCall",
    "Circle",
    "ComputedTorqueController",
    "Controller",
    "Hold",
    "ImplicitStep",
    "ImplicitTerminalSlidingController",
    "JointReference",
    "JointSine",
    "Polyline",
    "ReferencePoint",
    "TabulatedReference",
    "TaskPath",
    "TerminalSlidingController",
    "checked_compute",
    "diagonal_gain",
    "hold",
    "implicit_sliding_step",
    "joint_reference",
    "odd_power",
    "scaled_gamma",
    "terminal_power",
]
