"""A robustness study's chunk on the batched simulator: the chunk's runs under each law at once.

:func:`run_chunk_batched` gives the rows :func:`~scara_pin.study.robustness.runs.run_chunk`
gives with ``engine="simulate"``, from :func:`~scara_pin.batch.simulate.simulate_batch` on the
settings' engine (``"numba"`` or ``"numpy"``): the same plants (run i's from (seed, i),
:func:`~scara_pin.study.robustness.runs.run_plant`), the same noise (run i's seed, one
generator a plant, :class:`~scara_pin.batch.simulate.BatchNoise`), the same saturation,
the same scenario, and the same metrics, accumulated on the fly instead of read from a stored
run:

* the transient, stationary and corner errors: the windows' maxima of the Cartesian error
  between the ticks (and at them, ``stationary_error_ticks_m``);
* the settling time to :data:`~scara_pin.study.tables.SETTLING_TOLERANCE`, held for the last
  50 ms (:func:`~scara_pin.sim.metrics.settling_time`);
* the chattering columns: :func:`~scara_pin.sim.chatter.tick_summary` of the tick torques from
  :data:`~scara_pin.study.tables.CHATTER_START` on (or half the run, if shorter), the worst
  joint's, as :func:`~scara_pin.study.tables.chattering` reads them.

The numbers agree with the ``simulate`` engine's to rounding, not bit for bit (docs/batched.md,
``tests/test_robustness.py``). A plant that diverges is its rows' status: "diverged",
or "JointLimitError" for a joint beyond its position limit (``simulate``'s exception name), with
the time, joint and reason in ``error``; the others of the chunk go on.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from ...batch import numba_engine
from ...batch.control import batched_controller
from ...batch.simulate import BatchNoise, BatchPlants, BatchResult, simulate_batch
from ...control.references import JointReference, TabulatedReference
from ...exceptions import InvalidInputError
from ...model.robot import Robot, as_robot
from ...model.scara import load_scara
from ...sim.actuators import TorqueLimit
from ...sim.chatter import tick_summary
from ...sim.metrics import CORNER_WINDOW, STATIONARY_WINDOW, TRANSIENT_WINDOW
from ..scenarios import RhoChoice, initial_state, make_controller, with_changes
from ..tables import CHATTER_START, SETTLING_TOLERANCE
from .draws import CHATTER, COLUMNS, _within, base_scenario, blank_row, head, run_plant
from .options import Settings

#: The status of a batched divergence reason (``simulate``'s exception names); any other reason is "diverged".
STATUS = {"joint beyond its position limit": "JointLimitError"}


def metric_windows(experiment: str, duration: float) -> dict[str, tuple[float, float]]:
    """The windows [s] of a run's error columns: transient, stationary and (the polyline's) corner."""
    windows = {"transient": _within(TRANSIENT_WINDOW, duration), "stationary": _within(STATIONARY_WINDOW, duration)}
    if experiment == "polyline":
        windows["corner"] = _within(CORNER_WINDOW, duration)
    return {k: w for k, w in windows.items() if w is not None}


def _metrics(out: BatchResult, dt: float) -> dict[str, np.ndarray]:
    """The metric columns of a batch, each (B,) (NaN where undefined or diverged)."""
    b = out.diverged.shape[0]
    nan = np.full(b, math.nan)
    cols = {
        "transient_error_m": out.continuous.get("transient", nan),
        "stationary_error_m": out.continuous.get("stationary", nan),
        "stationary_error_ticks_m": out.ticks.get("stationary", nan),
        "corner_error_m": out.continuous.get("corner", nan),
        "peak_to_peak_rad": nan,
        "settling_time_s": out.settling_time,
    }
    # over the whole batch at once: element-wise, each plant's bits as alone (the rows' chunk
    # independence, tests/test_robustness.py); a diverged plant's NaN torques stay in its column
    with np.errstate(invalid="ignore"):
        summary = tick_summary(out.tau_ticks, dt)
    return {**cols, **{name: summary[name].max(axis=-1) for name in CHATTER}}


def _failure(out: BatchResult, i: int) -> tuple[str, str]:
    """(status, error) of plant i's divergence."""
    why = str(out.divergence_reason[i])
    joint = int(out.divergence_joint[i])
    at = f"at t = {out.divergence_time[i]:.6g} s" + (f", joint {joint}" if joint >= 0 else "")
    return STATUS.get(why, "diverged"), f"batched simulator: {why} {at}"


def run_chunk_batched(settings: Settings, runs: Sequence[int]) -> list[dict[str, object]]:
    """The rows of runs ``runs`` on the batched simulator (module docstring), run by run, controller order.

    Args:
        settings: the study's settings (``engine`` ``"numba"`` or ``"numpy"``).
        runs: run indices, each in [0, settings.runs).

    Returns:
        Rows as dicts with the keys of :data:`~scara_pin.study.robustness.runs.COLUMNS`.

    Raises:
        InvalidInputError: ``engine`` ``"simulate"`` (not this runner's), or a controller whose
            law the engine does not batch (named by :func:`~scara_pin.batch.simulate.simulate_batch`).
    """
    if settings.engine == "simulate":
        raise InvalidInputError("engine", settings.engine, "'numba' or 'numpy' (the batched engines)")
    runs = [int(r) for r in runs]
    nominal = load_scara()
    scenario = base_scenario(settings)
    d = scenario.duration
    plants = [run_plant(settings, r, nominal) for r in runs]
    firsts = [head(settings, r, p, d) for r, p in zip(runs, plants, strict=True)]
    batch = BatchPlants.from_robots([p.robot for p in plants])
    seeds = [int(f["noise_seed"]) for f in firsts]
    noise = BatchNoise.from_std(*settings.noise, seeds) if any(settings.noise) else None
    reference = JointReference(robot=nominal, path=scenario.path, elbow=scenario.elbow)
    table = TabulatedReference(reference, d, scenario.dt)
    q0, v0 = initial_state(nominal, scenario, reference)
    options = dict(
        duration=d,
        nominal=nominal,
        q0=q0,
        v0=v0,
        dt=scenario.dt,
        windows=metric_windows(scenario.experiment, d),
        noise=noise,
        torque_limit=TorqueLimit.MODEL if settings.saturate else None,
        settle_tolerance=SETTLING_TOLERANCE,
        torque_from=min(CHATTER_START, d / 2),
        engine=settings.engine,
    )
    by_controller = {}
    for name in settings.controllers:
        sc = with_changes(scenario, controller=name)
        if sc.rho is RhoChoice.BOUND:  # ρ would be each plant's own: no one law for the batch
            raise InvalidInputError("scenario", sc.name, "a scenario whose ρ does not depend on the plant")
        out = simulate_batch(batch, make_controller(nominal, sc), table, **options)
        by_controller[name] = (out, _metrics(out, scenario.dt))
    rows = []
    for i, first in enumerate(firsts):
        for name in settings.controllers:
            out, cols = by_controller[name]
            row = blank_row(first, name)
            if out.diverged[i]:
                status, error = _failure(out, i)
                row.update(status=status, error=error)
            else:
                row.update({k: float(v[i]) for k, v in cols.items()})
            rows.append({c: row[c] for c in COLUMNS})
    return rows


def batched_laws(settings: Settings, nominal: Robot) -> dict[str, object]:
    """Each of the settings' controllers as its batched law, by name, on the nominal model ``nominal``."""
    as_robot("nominal", nominal)
    scenario = base_scenario(settings)
    return {
        name: batched_controller(make_controller(nominal, with_changes(scenario, controller=name)))
        for name in settings.controllers
    }


def implicit_laws(settings: Settings, nominal: Robot) -> bool:
    """Whether one of the settings' controllers runs the implicit TSM (ITSM, ITSM-tuned)."""
    as_robot("nominal", nominal)
    return any(law.KERNEL_LAW == numba_engine.ITSM_LAW for law in batched_laws(settings, nominal).values())


def warm_up(settings: Settings, part: str) -> None:
    """Compile, or load from numba's cache, one part of the compiled engine in this process.

    ``part`` ``"kernel"``: the kernel (``_numba_kernels.run``), by run 0 under CTC (the rows
    thrown away), which does not need the implicit step; ``"implicit"``: the implicit step's C
    function (:func:`~scara_pin.batch.numba_engine.implicit_address`). A cold study runs the two
    on two workers at once (:func:`scara_pin.study.robustness.run_study`): about 44 s and 26 s
    instead of 70 s one after the other (docs/batched.md, "Compile time").

    Raises:
        InvalidInputError: ``part`` not one of the two.
    """
    if part == "implicit":
        numba_engine.implicit_address()
    elif part == "kernel":
        run_chunk_batched(dataclasses.replace(settings, controllers=("CTC",)), [0])
    else:
        raise InvalidInputError("part", part, "'kernel' or 'implicit'")


__all__ = ["STATUS", "batched_laws", "implicit_laws", "metric_windows", "run_chunk_batched", "warm_up"]
