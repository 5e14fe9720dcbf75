"""The draws of a robustness study: run i's plant, payload, friction and noise from (seed, i), and its row's columns.

The seeding (docs/robustness.md) and the row schema of
:mod:`scara_pin.study.robustness.runs`, shared by both runners: the ``simulate`` one there and
the batched one (:mod:`scara_pin.study.robustness.batched`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ...exceptions import InvalidInputError, PhysicalConsistencyError
from ...model.friction import REAL_COULOMB, REAL_VISCOUS, with_friction
from ...model.parameters import TABLE1, Payload, perturb
from ...model.robot import Robot, as_robot
from ...model.scara import scara_base_parameters
from ...sim.disturbances import MeasurementNoise
from ...sim.plants import scara_plant
from ..scenarios import Scenario, paper_scenarios, with_changes
from .options import Settings

#: The base parameters a study perturbs, in the columns' order.
PARAMETERS = tuple(TABLE1)
#: The chattering summary's columns: the worst joint's value of each metric of
#: :func:`~scara_pin.study.tables.chattering`.
CHATTER = ("sign_change_rate", "power_above_100_hz", "total_variation", "effort", "peak_torque")
#: The metric columns [m | rad | s | chatter units], NaN where the scenario does not define one.
METRICS = (
    "transient_error_m",
    "stationary_error_m",
    "stationary_error_ticks_m",
    "corner_error_m",
    "peak_to_peak_rad",
    "settling_time_s",
    *CHATTER,
)
#: Every column of a row, in order (docs/robustness.md).
COLUMNS = (
    "seed",
    "run",
    "controller",
    "scenario",
    "duration_s",
    "draws",
    *(f"frac_{p}" for p in PARAMETERS),
    "payload_kg",
    "friction_scale",
    "noise_q_std",
    "noise_v_std",
    "noise_seed",
    *METRICS,
    "status",
    "error",
)


def base_scenario(settings: Settings) -> Scenario:
    """The scenario every run of the study runs (its controller replaced per row)."""
    (scenario,) = [s for s in paper_scenarios() if s.name == f"{settings.scenario}/main/CTC"]
    if settings.duration is not None:
        scenario = with_changes(scenario, duration=settings.duration)
    return scenario


class Plant(NamedTuple):
    """One run's plant: how many draws it took, its draw and the Robot built from it."""

    draws: int
    fractions: dict[str, float]
    payload: float
    friction: float
    robot: Robot


def draw(settings: Settings, run: int, attempt: int) -> tuple[dict[str, float], float, float]:
    """Run ``run``'s draw number ``attempt``: (fractions by base parameter, payload mass [kg], friction scale)."""
    gen = np.random.default_rng(np.random.SeedSequence([settings.seed, run, 0, attempt]))
    fractions = {p: float(gen.uniform(-settings.spread, settings.spread)) for p in PARAMETERS}
    low, high = settings.payload
    payload = float(gen.uniform(low, high))
    return fractions, payload, float(gen.uniform(*settings.friction))


def noise_seed(settings: Settings, run: int) -> int:
    """Run ``run``'s measurement-noise seed (module docstring)."""
    return int(np.random.SeedSequence([settings.seed, run, 1]).generate_state(1, np.uint32)[0])


def measurement_noise(settings: Settings, run: int) -> MeasurementNoise | None:
    """Run ``run``'s measurement noise (None when both standard deviations are 0)."""
    if not any(settings.noise):
        return None
    return MeasurementNoise(q_std=settings.noise[0], v_std=settings.noise[1], seed=noise_seed(settings, run))


def build_plant(nominal: Robot, fractions: dict[str, float], payload: float, friction: float = 0.0) -> Robot:
    """The plant of one draw.

    Its base parameters scaled, a point mass ``payload`` [kg] at the tool, and the real SCARA's
    joint friction times ``friction``.
    """
    as_robot("nominal", nominal)
    base = perturb(scara_base_parameters(nominal), fractions)
    plant = scara_plant(nominal, base, payload=Payload(mass=payload, radius=0.0) if payload > 0 else None)
    if friction > 0:
        viscous, coulomb = friction * np.array(REAL_VISCOUS), friction * np.array(REAL_COULOMB)
        plant = with_friction(plant, viscous=viscous, coulomb=coulomb)
    return plant


def _culprit(nominal: Robot, fractions: dict[str, float]) -> str:
    """The base parameter that alone makes a draw unrealisable, or a description of the combination."""
    for name, frac in fractions.items():
        try:
            build_plant(nominal, {name: frac}, 0.0)
        except PhysicalConsistencyError:
            return f"{name} alone at {frac:+.1%} gives no rigid SCARA"
    return "no single parameter alone, their combination gives no rigid SCARA"


def run_plant(settings: Settings, run: int, nominal: Robot) -> Plant:
    """Run ``run``'s :class:`Plant`, redrawing unrealisable draws.

    Raises:
        InvalidInputError: ``argument`` ``"spread"``: :attr:`Settings.max_redraws` draws in a
            row were unrealisable; the detail names the parameter that alone is at fault.
    """
    as_robot("nominal", nominal)
    for attempt in range(settings.max_redraws):
        fractions, payload, friction = draw(settings, run, attempt)
        try:
            return Plant(attempt + 1, fractions, payload, friction, build_plant(nominal, fractions, payload, friction))
        except PhysicalConsistencyError:
            continue
    raise InvalidInputError(
        "spread",
        settings.spread,
        f"a spread at which each run finds a rigid plant within max_redraws = {settings.max_redraws} draws",
        f"run {run}: {settings.max_redraws} draws in a row were unrealisable; {_culprit(nominal, fractions)}",
    )


def _within(window: tuple[float, float], duration: float) -> tuple[float, float] | None:
    """The window cut at the run's end, or None when it starts after it."""
    return None if window[0] >= duration else (window[0], min(window[1], duration))


def head(settings: Settings, run: int, plant: Plant, duration: float) -> dict[str, object]:
    """The columns of run ``run``'s rows that every controller shares (the seed, the draw, the noise)."""
    return {
        "seed": settings.seed,
        "run": int(run),
        "scenario": settings.scenario,
        "duration_s": float(duration),
        "draws": plant.draws,
        **{f"frac_{p}": plant.fractions[p] for p in PARAMETERS},
        "payload_kg": plant.payload,
        "friction_scale": plant.friction,
        "noise_q_std": settings.noise[0],
        "noise_v_std": settings.noise[1],
        "noise_seed": noise_seed(settings, int(run)),
    }


def blank_row(first: dict[str, object], controller: str) -> dict[str, object]:
    """A row of ``controller`` with the shared columns ``first``, its metrics NaN and status "ok"."""
    return {**first, "controller": controller, **dict.fromkeys(METRICS, math.nan), "status": "ok", "error": ""}


__all__ = [
    "CHATTER",
    "COLUMNS",
    "METRICS",
    "PARAMETERS",
    "Plant",
    "base_scenario",
    "blank_row",
    "build_plant",
    "draw",
    "head",
    "measurement_noise",
    "noise_seed",
    "run_plant",
]
