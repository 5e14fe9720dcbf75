"""The paper's experiments as named, frozen configurations, with the variants its text leaves open.

Every scenario runs one controller (CTC or TSM, the paper's gains) on a plant along a path, and
is scored by the metric the paper reports for it. The interpretations (docs/reproduction.md):

* **Start.** The transient figures start at ≈ 1e-4 m, so the robot starts 0.1 mm off the path,
  outward of the circle (to the right of the direction of travel), moving with the path's
  velocity (``start_moving``); the variant ``from-rest`` starts at rest.
* **Placement and elbow.** Paths at the workspace centre of :mod:`scara_pin.control.paths` with
  the tool yaw φ = 0. The paper does not say which elbow; the main runs use ``"left"``
  (q2 < 0, q3 ≈ +90°), where the paper's TSM gains are stable under 1 ms sampling, and the
  variant ``right-elbow`` (q3 ≈ −90°), where the fastest mode of M⁻¹K is 1.5 times faster.
* **Corner.** Heading turns by 55° at 1.5 s (the corner figures span 1400–1900 ms); the variant
  ``interior-55`` reads "55°" as the angle between the segments (heading turns by 125°).
* **Parametric uncertainty.** "Up to 35 % errors from the known values": the plant's Table 1
  parameters are all 35 % *above* the controller's (``+35%``), or all 35 % below except ZZ2R
  (``-35%``: ZZ2R − 35 % is not realisable by rigid bodies, see tests/test_plants.py); the
  controller keeps Table 1. ``rho-bound`` runs TSM with ρ = ‖θ0 − θ‖, the paper's own bound,
  instead of its ρ = 0.045.
* **Disturbance.** "A joint disturbance of 0.08 radians introduced at 0.3 seconds, tested in
  regulation mode": a sudden 0.08 rad displacement of one joint of the plant at 0.3 s while
  holding the workspace centre; the paper does not say which joint, so joints 1, 2 and 3 are
  each a variant.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import numbers
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..control import registry
from ..control.controller import Controller
from ..control.paths import PAPER_CIRCLE, PAPER_HOLD, PAPER_POLYLINE, WORKSPACE_CENTRE, Polyline
from ..control.references import JointReference, TabulatedReference
from ..control.terminal_sliding import GFTSM_ALPHA, TerminalSlidingController
from ..control.terminal_sliding import LAW as TSM_LAW
from ..exceptions import InvalidInputError
from ..model import scara_regressor as sr
from ..model.robot import Robot, as_robot
from ..model.scara import load_scara, scara_geometry
from ..model.scara_ik import inverse_kinematics
from ..sim.disturbances import PositionKick
from ..sim.metrics import corner_error, peak_to_peak_joint_error, stationary_error, transient_error
from ..sim.plants import perturbed_plant
from ..sim.results import SimulationResult
from ..sim.simulator import simulate
from . import eq15

#: The paper's reported numbers (NOTES.md): experiment → metric → controller → value [m | rad].
PAPER_RESULTS: Mapping[str, Mapping[str, Mapping[str, float]]] = {
    "circle": {
        "transient error [m]": {"CTC": 1.0e-4, "TSM": 0.9e-4},
        "stationary error [m]": {"CTC": 8.5e-7, "TSM": 6e-7},
    },
    "polyline": {"corner error [m]": {"CTC": 4.5e-4, "TSM": 4e-4}},
    "uncertainty": {
        "transient error [m]": {"CTC": 1.2e-4, "TSM": 1.0e-4},
        "stationary error [m]": {"CTC": 1.2e-6, "TSM": 8e-7},
    },
    "disturbance": {"peak-to-peak joint error [rad]": {"CTC": 0.4, "TSM": 0.25}},
}

#: The paper's figures for each experiment and metric: (CTC figure, TSM figure).
PAPER_FIGURES: Mapping[tuple[str, str], tuple[int, int]] = {
    ("circle", "transient error [m]"): (4, 7),
    ("circle", "stationary error [m]"): (5, 8),
    ("polyline", "corner error [m]"): (6, 9),
    ("uncertainty", "transient error [m]"): (10, 12),
    ("uncertainty", "stationary error [m]"): (11, 13),
    ("disturbance", "peak-to-peak joint error [rad]"): (14, 15),
}

PLUS_35 = {
    "ZZ1R": 0.35,
    "ZZ2R": 0.35,
    "ZZ3R": 0.35,
    "MX2R": 0.35,
    "MX3R": 0.35,
    "MY2R": 0.35,
    "MY3R": 0.35,
    "Ia4": 0.35,
}
MINUS_35 = {k: (0.0 if k == "ZZ2R" else -0.35) for k in PLUS_35}

#: The other reading of "a change of direction of 55°": the segments meet at 55° (the heading
#: turns by 125°), symmetric about the x axis like :data:`~scara_pin.control.paths.PAPER_POLYLINE`.
INTERIOR_55_POLYLINE = Polyline.with_corner_at(
    WORKSPACE_CENTRE, angle=math.radians(125.0), heading=math.pi / 2 - math.radians(125.0) / 2
)


DISTURBANCE_TIME = 0.3  # [s]
DISTURBANCE_SIZE = 0.08  # [rad]


#: The built-in controllers of the reproduction; a scenario runs any name of the law registry
#: (:func:`scara_pin.control.catalogue`), a user's own law included once registered.
CONTROLLERS = ("CTC", "TSM", "TSM-printed", "GFTSM", "ITSM", "ITSM-tuned", "ATSM")
#: The controllers every setup of the paper runs (the others run in their own variants).
COMPARED = ("CTC", "TSM", "ITSM", "ITSM-tuned", "ATSM")


class RhoChoice(enum.Enum):
    """How a scenario's TSM controller picks ρ when no number is given.

    Attributes:
        PAPER: the paper's ρ = 0.045 (:data:`~scara_pin.control.terminal_sliding.PAPER_RHO`).
        BOUND: ρ = ‖θ0 − θ‖, the bound the paper's proof needs, from the scenario's plant
            (:func:`parameter_error_norm`).
    """

    PAPER = "paper"
    BOUND = "bound"


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """One run of one controller.

    Attributes:
        experiment: "circle", "polyline", "uncertainty" or "disturbance".
        controller: a name of the law registry (:func:`scara_pin.control.catalogue`), e.g.
            one of :data:`CONTROLLERS`: "CTC", "TSM", "TSM-printed" (TSM with the
            paper's Eq. 15 as printed), "GFTSM" (the global fast terminal sliding mode the
            paper names as future work), "ITSM" (the implicit, chatter-free discretisation of
            TSM, the paper's gains), "ITSM-tuned" (ITSM with the gains retuned on the circle,
            :data:`~scara_pin.control.gains.ITSM_TUNED`) or "ATSM" (adaptive TSM).
        variant: the interpretation, "main" for the primary reading.
        path: the task-space path; duration: simulated time [s].
        elbow: IK branch, "left" (q2 < 0) or "right".
        start_offset: initial tool offset from the path, outward [m]; start_moving: start
            with the path's velocity (else at rest).
        plant_fractions: base parameters of the plant off by these fractions.
        kick: a position disturbance of the plant, or None.
        rho: ρ of TSM: a number ≥ 0 [units of θ], or a :class:`RhoChoice` (default
            ``RhoChoice.PAPER``, the paper's 0.045; ``RhoChoice.BOUND``: ‖θ0 − θ‖).
        dt: controller period [s].

    Raises:
        InvalidInputError: an unknown experiment, controller or elbow, a ρ that is neither
            a :class:`RhoChoice` nor a finite number ≥ 0, a non-positive duration or period.
    """

    experiment: str
    controller: str
    variant: str = "main"
    path: Any = PAPER_CIRCLE
    duration: float = 3.0
    elbow: str = "left"
    start_offset: float = 1e-4
    start_moving: bool = True
    plant_fractions: Mapping[str, float] = field(default_factory=dict)
    kick: PositionKick | None = None
    rho: float | RhoChoice = RhoChoice.PAPER
    dt: float = 1e-3

    def __post_init__(self) -> None:
        if self.experiment not in PAPER_RESULTS:
            raise InvalidInputError("experiment", self.experiment, f"one of {list(PAPER_RESULTS)}")
        registry.entry(self.controller)  # a registered law, or the error listing them
        if self.elbow not in ("left", "right"):
            raise InvalidInputError("elbow", self.elbow, "'left' or 'right'")
        if not isinstance(self.rho, RhoChoice):
            ok = isinstance(self.rho, numbers.Real) and not isinstance(self.rho, bool)
            if not (ok and math.isfinite(self.rho) and self.rho >= 0):
                choices = ", ".join(f"RhoChoice.{c.name}" for c in RhoChoice)
                raise InvalidInputError("rho", self.rho, f"a finite number ≥ 0 or one of {choices}")
        for name in ("duration", "dt"):
            value = getattr(self, name)
            if not (isinstance(value, numbers.Real) and math.isfinite(value) and value > 0):
                raise InvalidInputError(name, value, "a finite time > 0 [s]")

    @property
    def name(self) -> str:
        """A unique name, e.g. ``circle/main/TSM``."""
        return f"{self.experiment}/{self.variant}/{self.controller}"

    @property
    def metrics(self) -> tuple[str, ...]:
        """The metrics the paper reports for this experiment."""
        return tuple(PAPER_RESULTS[self.experiment])


def _pair(experiment: str, variant: str, **kw: Any) -> list[Scenario]:
    """The paper's two controllers, then the chatter-free and adaptive ones, on one setup."""
    return [Scenario(experiment=experiment, controller=c, variant=variant, **kw) for c in COMPARED]


def paper_scenarios() -> list[Scenario]:
    """Every scenario of the reproduction: the main reading and the variants (module docstring)."""
    out: list[Scenario] = []
    out += _pair("circle", "main")
    out += _pair("circle", "right-elbow", elbow="right")
    out += _pair("circle", "from-rest", start_moving=False)
    out += [Scenario(experiment="circle", controller="TSM-printed", variant="printed-Y")]
    out += [Scenario(experiment="circle", controller="TSM", variant="rho-0", rho=0.0)]
    out += [Scenario(experiment="circle", controller="GFTSM", variant="fast-TSM")]
    out += _pair("polyline", "main", path=PAPER_POLYLINE)
    out += _pair("polyline", "right-elbow", path=PAPER_POLYLINE, elbow="right")
    out += _pair("polyline", "interior-55", path=INTERIOR_55_POLYLINE)
    out += [Scenario(experiment="polyline", controller="GFTSM", variant="fast-TSM", path=PAPER_POLYLINE)]
    out += [Scenario(experiment="uncertainty", controller="GFTSM", variant="fast-TSM", plant_fractions=PLUS_35)]
    out += _pair("uncertainty", "main", plant_fractions=PLUS_35)
    out += _pair("uncertainty", "-35%", plant_fractions=MINUS_35)
    out += _pair("uncertainty", "right-elbow", plant_fractions=PLUS_35, elbow="right")
    out += [
        Scenario(
            experiment="uncertainty",
            controller="TSM",
            variant="rho-bound",
            plant_fractions=PLUS_35,
            rho=RhoChoice.BOUND,
        )
    ]
    for joint in range(3):
        kick = PositionKick(time=DISTURBANCE_TIME, joint=joint, delta=DISTURBANCE_SIZE)
        variant = "main" if joint == 0 else f"joint-{joint + 1}"
        out += _pair("disturbance", variant, path=PAPER_HOLD, duration=1.0, start_offset=0.0, kick=kick)
    return out


def make_plant(nominal: Robot, scenario: Scenario) -> Robot:
    """The scenario's plant: the nominal SCARA, or one with perturbed base parameters."""
    as_robot("nominal", nominal)
    if scenario.plant_fractions:
        return perturbed_plant(nominal, scenario.plant_fractions, name="plant")
    return nominal.copy(name="plant")


def parameter_error_norm(nominal: Robot, plant: Robot) -> float:
    """‖θ0 − θ‖ over the base parameters in the paper's regressor columns [mixed units]."""
    as_robot("nominal", nominal)
    as_robot("plant", plant)
    return float(np.linalg.norm(sr.theta(nominal.parameters) - sr.theta(plant.parameters)))


def make_controller(nominal: Robot, scenario: Scenario, plant: Robot | None = None) -> Controller:
    """The scenario's controller on the nominal model (the paper's gains).

    Args:
        nominal: the controller's nominal SCARA.
        scenario: the scenario; its ``controller`` and ``rho`` choose the law and ρ.
        plant: the scenario's plant, for ρ = ‖θ0 − θ‖ (``RhoChoice.BOUND``); default
            :func:`make_plant` (nominal, scenario).

    Returns:
        A :class:`~scara_pin.control.computed_torque.ComputedTorqueController` (``"CTC"``),
        a :class:`~scara_pin.control.terminal_sliding.TerminalSlidingController` (``"TSM"``,
        ``"TSM-printed"``, ``"GFTSM"``), an
        :class:`~scara_pin.control.implicit_sliding.ImplicitTerminalSlidingController`
        (``"ITSM"``: the paper's K, Λ, p, r and ρ; ``"ITSM-tuned"``:
        :data:`~scara_pin.control.gains.ITSM_TUNED`) or an
        :class:`~scara_pin.control.adaptive_sliding.AdaptiveTerminalSlidingController`
        (``"ATSM"``: its defaults), its ``name`` the scenario's controller.
    """
    as_robot("nominal", nominal)
    as_robot("plant", plant, optional=True)
    overrides = {}
    if scenario.rho is not RhoChoice.PAPER:  # the paper's ρ is each law's default
        if scenario.rho is RhoChoice.BOUND:
            rho = parameter_error_norm(nominal, plant if plant is not None else make_plant(nominal, scenario))
        else:
            rho = float(scenario.rho)
        options = registry.entry(scenario.controller).options
        if options is not None and "rho" not in options:
            raise InvalidInputError("rho", scenario.rho, f"RhoChoice.PAPER for {scenario.controller} (it takes no ρ)")
        overrides["rho"] = rho
    return registry.build(scenario.controller, nominal, dt=scenario.dt, **overrides)


def _tsm_printed(nominal: Robot, *, dt: float = 1e-3, **options: object) -> Controller:  # noqa: ARG001 (no period)
    """TSM on the paper's Eq. (15) as printed and its θ (:mod:`scara_pin.study.eq15`): the erratum's effect.

    The SCARA's own equation: another robot is refused (NotAScaraError naming ``robot``).
    """
    scara_geometry(nominal)
    printed = {"regressor": eq15.regressor_as_printed, "theta0": eq15.theta_as_printed(nominal.parameters)}
    return TerminalSlidingController(nominal, **{**printed, **options})


registry.register(
    "TSM-printed",
    _tsm_printed,
    law=TSM_LAW,
    summary="TSM on the paper's Eq. (15) as printed (study/eq15.py): the erratum's effect",
)


def initial_state(nominal: Robot, scenario: Scenario, reference: Callable) -> tuple[np.ndarray, np.ndarray]:
    """The initial state (q0, q̇0) of a scenario's run.

    The tool starts ``start_offset`` outward of the path's start, with the path's joint
    velocity (or at rest, unless ``start_moving``).

    Args:
        nominal: the controller's nominal SCARA (for the inverse kinematics).
        scenario: the scenario.
        reference: the joint reference, ``reference(t)`` → (q_d, q̇_d, q̈_d), each (4,).

    Returns:
        (q0, v0), each (4,) [rad | m], [rad/s | m/s].
    """
    as_robot("nominal", nominal)
    q_d, v_d, _ = reference(0.0)
    if scenario.start_offset == 0:
        q0 = np.array(q_d, dtype=float)
    else:
        q0 = inverse_kinematics(nominal, scenario.path.start_pose(scenario.start_offset), elbow=scenario.elbow)
    v0 = np.array(v_d, dtype=float) if scenario.start_moving else np.zeros_like(q0)
    return q0, v0


def run_scenario(
    scenario: Scenario,
    nominal: Robot | None = None,
    *,
    controller: Controller | None = None,
    plant: Robot | None = None,
    **options: object,
) -> SimulationResult:
    """Simulate one scenario (its path, start, plant, kick); the result's ``meta`` names it.

    Args:
        scenario: the scenario.
        nominal: the controller's nominal SCARA (default :func:`load_scara`).
        controller: another controller to run on the scenario (default the scenario's,
            :func:`make_controller`): the benchmarks compare laws on the paper's setups.
        plant: another plant (default :func:`make_plant` (nominal, scenario)).
        **options: more arguments of :func:`~scara_pin.sim.simulator.simulate`
            (``output_rate``, ``substeps``, …).
    """
    as_robot("nominal", nominal, optional=True)
    as_robot("plant", plant, optional=True)
    nominal = nominal or load_scara()
    plant = plant or make_plant(nominal, scenario)
    reference = JointReference(robot=nominal, path=scenario.path, elbow=scenario.elbow)
    table = TabulatedReference(reference, scenario.duration, scenario.dt)
    q0, v0 = initial_state(nominal, scenario, reference)
    ctrl = controller or make_controller(nominal, scenario, plant)
    meta = {"scenario": scenario.name, "experiment": scenario.experiment, "variant": scenario.variant}
    meta["controller"] = scenario.controller if controller is None else controller.name
    meta["rho"] = getattr(ctrl, "rho", None)
    return simulate(
        plant,
        ctrl,
        table,
        duration=scenario.duration,
        q0=q0,
        v0=v0,
        dt=scenario.dt,
        kicks=() if scenario.kick is None else (scenario.kick,),
        meta=meta,
        **options,
    )


def score(scenario: Scenario, result: SimulationResult, *, signal: str = "continuous") -> dict[str, float]:
    """The paper's metrics for this scenario's experiment, by name [m | rad].

    Args:
        scenario: the scenario (its experiment names the metrics, its kick the joint).
        result: its run.
        signal: ``"continuous"`` (between the ticks, the default) or ``"ticks"`` (what a
            1 kHz logger records): :mod:`scara_pin.sim.metrics`.
    """
    out: dict[str, float] = {}
    for metric in scenario.metrics:
        if metric == "transient error [m]":
            out[metric] = transient_error(result, signal=signal)
        elif metric == "stationary error [m]":
            out[metric] = stationary_error(result, signal=signal)
        elif metric == "corner error [m]":
            out[metric] = corner_error(result, signal=signal)
        else:
            kick = scenario.kick
            out[metric] = peak_to_peak_joint_error(result, kick.joint, start=kick.time, signal=signal)
    return out


def with_changes(scenario: Scenario, **changes: Any) -> Scenario:
    """A variant of a scenario (``dataclasses.replace``).

    Args:
        scenario: the scenario to vary.
        **changes: new values of fields of :class:`Scenario`, by name (checked again).

    Returns:
        A new :class:`Scenario`.
    """
    return dataclasses.replace(scenario, **changes)


__all__ = [
    "COMPARED",
    "CONTROLLERS",
    "DISTURBANCE_SIZE",
    "DISTURBANCE_TIME",
    "GFTSM_ALPHA",
    "INTERIOR_55_POLYLINE",
    "MINUS_35",
    "PAPER_FIGURES",
    "PAPER_RESULTS",
    "PLUS_35",
    "RhoChoice",
    "Scenario",
    "initial_state",
    "make_controller",
    "make_plant",
    "paper_scenarios",
    "parameter_error_norm",
    "run_scenario",
    "score",
    "with_changes",
]
