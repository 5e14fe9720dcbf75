"""One chunk of a robustness study: run i's plant, payload and noise from (seed, i), and its rows.

**Draws.** Run i's d-th draw (d = 0, 1, …) takes a numpy generator seeded with
``SeedSequence([seed, i, 0, d])``: eight fractions, each uniform in [−spread, spread], one per
base parameter of Table 1 (:data:`~scara_pin.model.parameters.TABLE1`), then the payload mass,
uniform in [low, high] kg, then the friction scale, uniform in the ``friction`` range (the
plant's joint friction is the real SCARA's times it). A draw that no rigid SCARA realises
(:class:`~scara_pin.exceptions.PhysicalConsistencyError`) is redrawn with d + 1, and the row
records how many draws the run took (``draws``). The noise seed is the first 32-bit word of
``SeedSequence([seed, i, 1])``; every controller of a run sees the same plant and the same noise.
Nothing depends on the chunk, its other runs or the worker, so any split of the runs gives the
same rows.

**Rows.** :func:`run_chunk` returns one row per (run, controller), with the columns of
:data:`COLUMNS` (docs/robustness.md). A run that diverges, leaves a joint limit, whose implicit
step fails or that raises anything else is a row with its status and message, not an error.

:func:`run_chunk` is the interface a batched simulator replaces: any callable
``(settings, run indices) -> rows`` with the same columns can be passed to
:func:`~scara_pin.study.robustness.run_study` as ``runner``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from ...exceptions import SimulationDivergedError
from ...model.scara import load_scara
from ...sim.actuators import TorqueLimit
from ...sim.metrics import (
    CORNER_WINDOW,
    STATIONARY_WINDOW,
    TRANSIENT_WINDOW,
    corner_error,
    peak_to_peak_joint_error,
    recovery_time,
    settling_time,
    stationary_error,
    transient_error,
)
from ...sim.results import SimulationResult
from ..scenarios import Scenario, make_controller, run_scenario, with_changes
from ..tables import CHATTER_START, RECOVERY_TOLERANCE, SETTLING_TOLERANCE, chattering
from .batched import run_chunk_batched
from .draws import (
    CHATTER,
    COLUMNS,
    METRICS,
    PARAMETERS,
    Plant,
    _within,
    base_scenario,
    blank_row,
    build_plant,
    draw,
    head,
    measurement_noise,
    noise_seed,
    run_plant,
)
from .options import Settings


def score(scenario: Scenario, result: SimulationResult) -> dict[str, float]:
    """The metric columns (:data:`METRICS`) of one run, between the ticks unless named ``ticks``."""
    d = scenario.duration
    fine = result.fine
    out = dict.fromkeys(METRICS, math.nan)
    out["transient_error_m"] = transient_error(fine, _within(TRANSIENT_WINDOW, d))
    if scenario.kick is None:
        stationary = _within(STATIONARY_WINDOW, d)
        if stationary is not None:
            out["stationary_error_m"] = stationary_error(fine, stationary)
            out["stationary_error_ticks_m"] = stationary_error(result, stationary, signal="ticks")
        corner = _within(CORNER_WINDOW, d) if scenario.experiment == "polyline" else None
        if corner is not None:
            out["corner_error_m"] = corner_error(fine, corner)
        out["settling_time_s"] = settling_time(fine, SETTLING_TOLERANCE)
    elif scenario.kick.time < d:
        kick = scenario.kick
        out["peak_to_peak_rad"] = peak_to_peak_joint_error(fine, kick.joint, start=kick.time)
        out["settling_time_s"] = recovery_time(fine, kick.joint, start=kick.time, tolerance=RECOVERY_TOLERANCE)
    values = chattering(result, start=min(CHATTER_START, d / 2))
    out.update({name: max(values[name]) for name in CHATTER})
    return out


def run_chunk(settings: Settings, runs: Sequence[int]) -> list[dict[str, object]]:
    """The rows of runs ``runs`` (module docstring), one per (run, controller).

    On the batched simulator (:mod:`scara_pin.study.robustness.batched`) unless the settings'
    ``engine`` is ``"simulate"``: then run by run, each on ``simulate``.

    Args:
        settings: the study's settings.
        runs: run indices, each in [0, settings.runs).

    Returns:
        Rows as dicts with the keys of :data:`COLUMNS`.
    """
    if settings.engine != "simulate":
        return run_chunk_batched(settings, runs)
    nominal = load_scara()
    scenario = base_scenario(settings)
    limit = TorqueLimit.MODEL if settings.saturate else None
    rows = []
    for run in runs:
        plant = run_plant(settings, int(run), nominal)
        noise = measurement_noise(settings, int(run))
        first = head(settings, run, plant, scenario.duration)
        for name in settings.controllers:
            sc = with_changes(scenario, controller=name)
            row = blank_row(first, name)
            try:
                ctrl = make_controller(nominal, sc, plant.robot)
                result = run_scenario(sc, nominal, controller=ctrl, plant=plant.robot, noise=noise, torque_limit=limit)
                row.update(score(sc, result))
            except SimulationDivergedError as exc:
                row.update(status="diverged", error=f"{type(exc).__name__}: {exc}")
            except Exception as exc:  # noqa: BLE001 - one plant's failure is a row, never the study's end
                row.update(status=type(exc).__name__, error=str(exc))
            rows.append({c: row[c] for c in COLUMNS})
    return rows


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
    "run_chunk",
    "run_plant",
    "score",
]
