"""The sampling-period sweep: each controller on the paper's circle at T from 0.1 to 2 ms, gains fixed.

Every controller keeps its 1 ms gains (K, Λ, ρ, K_p, K_v, Γ: only the period changes; the
laws that use T in their formula, the implicit step's prediction and the adaptation's Euler
step, get the new T). Each run is the paper's circle (``circle/main``, left elbow, 0.1 mm
start offset) with the scenario's ``dt`` set to T, recorded between the ticks at 10 points a
tick (``output_rate`` = 10/T), and scored:

* the stationary error between the ticks, max ‖x − x_ref‖ over the window on ``result.fine``,
  and at the ticks (``result``), what a logger at 1/T would see [m];
* the chattering metrics of :mod:`scara_pin.sim.chatter` over the same window, per joint;
* a run that diverges (:class:`~scara_pin.exceptions.SimulationDivergedError`, a joint
  limit included) or whose implicit step fails is recorded as unstable, with the time.

The error order in T of a controller is the least-squares slope n of log e = n log T + c over
its stable runs (:func:`error_order`): e ∝ T^n. The linearised loop's stability limit is in
:mod:`scara_pin.study.sampled_loop`.
"""

from __future__ import annotations

import concurrent.futures
import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .._validation import real_array
from ..control import registry
from ..control.controller import Controller
from ..exceptions import ImplicitSolverError, InvalidInputError, SimulationDivergedError
from ..model.robot import Robot, as_robot
from ..sim import chatter
from ..sim.metrics import STATIONARY_WINDOW, stationary_error
from ..sim.simulator import GRID_TOLERANCE
from . import parallel
from .limit_check import TimedController
from .parallel import Plan, Progress, Task
from .sampled_loop import ControllerFactory, StabilityLimit, stability_limit
from .scenarios import Scenario, run_scenario, with_changes

#: The periods of the sweep [s]: 0.1 to 2 ms, each dividing 3 s (and 1.5 s) into whole ticks.
DEFAULT_PERIODS = (1e-4, 2e-4, 2.5e-4, 5e-4, 1e-3, 1.25e-3, 1.5e-3, 2e-3)
#: Fine points a tick of the record between the ticks.
FINE_POINTS = 10
#: The quick study of ``scara-pin reproduce`` (:func:`period_study`'s defaults): the 1.2 s circle,
#: window 0.5–1.2 s, T from 0.25 ms.
QUICK = {"periods": DEFAULT_PERIODS[2:], "duration": 1.2, "window": (0.5, 1.2)}


#: The sweep's default controllers, names of the law registry.
SWEPT = ("CTC", "TSM", "ITSM", "ITSM-tuned", "ATSM")


def default_controllers(nominal: Robot, names: Sequence[str] = SWEPT) -> dict[str, ControllerFactory]:
    """The sweep's controllers, name → (nominal, T) → controller, each with its 1 ms gains.

    Each is the registry's (:func:`scara_pin.control.build`) at the period T: by default CTC
    (Table 2), the paper's explicit TSM (K, Λ, p = r = 9/11, ρ = 0.045 with the project's
    regressor), the implicit TSM with the paper's gains and with the retuned ones
    (:data:`~scara_pin.control.gains.ITSM_TUNED`), the adaptive TSM with its defaults (r = 1,
    Γ = 1e4 diag(θ0²)). A caller adds others to the mapping.

    Args:
        nominal: the controller's nominal SCARA (unused: each factory takes its robot).
        names: registered law names (refused by name when unknown).
    """
    as_robot("nominal", nominal)
    return {registry.resolve(name): functools.partial(_built, registry.resolve(name)) for name in names}


def _built(name: str, robot: Robot, dt: float) -> Controller:
    return registry.build(name, robot, dt=dt)


@dataclass(frozen=True, kw_only=True)
class PeriodRun:
    """One controller at one period (module docstring).

    Attributes:
        controller: the name in the sweep's mapping; period: T [s].
        stable: False when the run stopped (diverged, or the implicit step failed).
        stopped_at: the time it stopped [s], or None; reason: why, or "".
        error_between: stationary error on the record between the ticks [m] (NaN if stopped).
        error_at_ticks: stationary error at the ticks [m] (NaN if stopped).
        sign_change_rate, total_variation, power_fraction, effort, peak_torque: the chattering
            metrics of :mod:`scara_pin.sim.chatter` over the window, each (nv,) (NaN if stopped)
            [1, N·m, 1, N²·m²·s, N·m].
    """

    controller: str
    period: float
    stable: bool
    stopped_at: float | None = None
    reason: str = ""
    error_between: float = math.nan
    error_at_ticks: float = math.nan
    sign_change_rate: np.ndarray = field(default_factory=lambda: np.full(4, math.nan))
    total_variation: np.ndarray = field(default_factory=lambda: np.full(4, math.nan))
    power_fraction: np.ndarray = field(default_factory=lambda: np.full(4, math.nan))
    effort: np.ndarray = field(default_factory=lambda: np.full(4, math.nan))
    peak_torque: np.ndarray = field(default_factory=lambda: np.full(4, math.nan))


@dataclass(frozen=True, kw_only=True)
class PeriodSweep:
    """Every controller at every period, with the settings that produced it.

    Attributes:
        periods: the periods [s], increasing; controllers: the names, in the mapping's order.
        runs: one :class:`PeriodRun` per (controller, period), controller-major.
        scenario: the base scenario's name; duration: simulated time [s]; window: the
            stationary window (start, stop) [s].
    """

    periods: tuple[float, ...]
    controllers: tuple[str, ...]
    runs: tuple[PeriodRun, ...]
    scenario: str
    duration: float
    window: tuple[float, float]

    def run(self, controller: str, period: float) -> PeriodRun:
        """The run of ``controller`` at ``period`` [s], or InvalidInputError."""
        for r in self.runs:
            if r.controller == controller and abs(r.period - period) <= 1e-12:
                return r
        raise InvalidInputError("controller, period", (controller, period), "a pair of the sweep")

    def of(self, controller: str) -> list[PeriodRun]:
        """The runs of one controller, by increasing period."""
        return [r for r in self.runs if r.controller == controller]

    def orders(self, limits: Mapping[str, StabilityLimit] | None = None) -> dict[str, float]:
        """Error order in T per controller, :func:`error_order` over its stable runs (NaN if < 2).

        Args:
            limits: name → stability limit; when given, a controller's fit keeps only the
                periods below its T* (all of them for T* = 0, where no period is stable).
        """
        out = {}
        for name in self.controllers:
            lim = (limits or {}).get(name)
            top = math.inf if lim is None or lim.period == 0 or not lim.bounded else lim.period
            stable = [r for r in self.of(name) if r.stable and r.error_between > 0 and r.period < top]
            if len(stable) < 2:
                out[name] = math.nan
            else:
                out[name] = error_order([r.period for r in stable], [r.error_between for r in stable])
        return out


def error_order(periods: Sequence[float], errors: Sequence[float]) -> float:
    """Least-squares slope n of log e = n log T + c: the order of the error in the period.

    Args:
        periods: T_i > 0 [s], at least two distinct.
        errors: e_i > 0, finite, one per period [m].

    Returns:
        n [dimensionless].

    Raises:
        InvalidInputError: fewer than two points, unequal lengths, a value not finite and > 0,
            or all periods equal.
    """
    t = real_array("periods", periods, "periods > 0 [s], shape (N,)")
    e = real_array("errors", errors, "errors > 0 [m], shape (N,)")
    if t.ndim != 1 or t.shape != e.shape or t.size < 2:
        raise InvalidInputError("errors", errors, f"one error per period, N ≥ 2 (periods {t.shape}, errors {e.shape})")
    for name, x in (("periods", t), ("errors", e)):
        if not np.all(np.isfinite(x) & (x > 0)):
            raise InvalidInputError(name, x.tolist(), "finite values > 0")
    if np.ptp(np.log(t)) == 0:
        raise InvalidInputError("periods", t.tolist(), "at least two distinct periods")
    slope, _ = np.polyfit(np.log(t), np.log(e), 1)
    return float(slope)


def check_periods(periods: object, duration: float) -> tuple[float, ...]:
    """The periods, sorted, each > 0 and a whole divisor of ``duration`` (within the simulator's 1e-9).

    Args:
        periods: the periods [s], a non-empty sequence.
        duration: the run's duration [s].

    Raises:
        InvalidInputError: empty, a period not finite and > 0, or one that does not divide the duration.
    """
    arr = real_array("periods", periods, "a non-empty sequence of periods > 0 [s]")
    if arr.ndim != 1 or arr.size == 0:
        raise InvalidInputError("periods", periods, "a non-empty sequence of periods > 0 [s]")
    for t in arr.tolist():
        if not (math.isfinite(t) and t > 0):
            raise InvalidInputError("periods", periods, "periods > 0 [s]", f"{t!r}")
        n = round(duration / t)
        if n < 1 or abs(n * t - duration) > GRID_TOLERANCE * duration:
            raise InvalidInputError(
                "periods", periods, f"periods dividing the duration {duration:g} s into whole ticks", f"{t:g} s"
            )
    return tuple(sorted(set(arr.tolist())))


def _score(
    name: str, scenario: Scenario, nominal: Robot | None, factory: ControllerFactory, window: tuple
) -> PeriodRun:
    """One controller at one period, scored (a task of :func:`sweep_plan`; ``nominal`` None: this process's)."""
    nominal = nominal or parallel.scara()
    t = scenario.dt
    clock = TimedController(factory(nominal, t))
    try:
        res = run_scenario(scenario, nominal, controller=clock, output_rate=FINE_POINTS / t)
    except SimulationDivergedError as exc:
        return PeriodRun(controller=name, period=t, stable=False, stopped_at=exc.time, reason=str(exc))
    except ImplicitSolverError as exc:
        return PeriodRun(controller=name, period=t, stable=False, stopped_at=clock.time, reason=str(exc))
    return PeriodRun(
        controller=name,
        period=t,
        stable=True,
        error_between=stationary_error(res.fine, window),
        error_at_ticks=stationary_error(res, window, signal="ticks"),
        sign_change_rate=chatter.increment_sign_change_rate(res, window=window),
        total_variation=chatter.torque_total_variation(res, window),
        power_fraction=chatter.high_frequency_power_fraction(res, window=window),
        effort=chatter.control_effort(res, window),
        peak_torque=chatter.peak_torque(res, window),
    )


def _limit(factory: ControllerFactory, nominal: Robot | None) -> StabilityLimit:
    """:func:`~scara_pin.study.sampled_loop.stability_limit` as a task (``nominal`` None: this process's)."""
    return stability_limit(factory, nominal or parallel.scara())


def _sweep(
    controllers: Mapping[str, ControllerFactory] | None,
    periods: Sequence[float],
    nominal: Robot | None,
    duration: float,
    window: tuple[float, float],
) -> tuple[dict[str, ControllerFactory], tuple[Task, ...], dict]:
    """(the controllers, one task per (controller, period), controller-major, the sweep's settings)."""
    controllers = default_controllers(nominal) if controllers is None else dict(controllers)
    if not controllers or not all(callable(f) for f in controllers.values()):
        raise InvalidInputError("controllers", controllers, "a non-empty mapping name → callable(nominal, dt)")
    base = Scenario(experiment="circle", controller="TSM", variant="main")
    base = with_changes(base, duration=duration)
    grid = check_periods(periods, base.duration)
    start, stop = window
    if not (0 <= start <= stop <= base.duration):
        raise InvalidInputError("window", window, f"a (start, stop) window inside [0, {base.duration:g}] s")
    tasks = tuple(
        Task(_score, (name, with_changes(base, dt=t), nominal, factory, (start, stop)), cost=duration / t)
        for name, factory in controllers.items()
        for t in grid
    )
    settings = {
        "periods": grid,
        "controllers": tuple(controllers),
        "scenario": "circle/main",
        "duration": base.duration,
        "window": (float(start), float(stop)),
    }
    return controllers, tasks, settings


def _assemble(settings: dict, runs: Sequence[PeriodRun]) -> PeriodSweep:
    return PeriodSweep(runs=tuple(runs), **settings)


def sweep_plan(
    controllers: Mapping[str, ControllerFactory] | None = None,
    periods: Sequence[float] = DEFAULT_PERIODS,
    *,
    nominal: Robot | None = None,
    duration: float = 3.0,
    window: tuple[float, float] = STATIONARY_WINDOW,
) -> Plan[PeriodSweep]:
    """:func:`sweep_period` as a phase of independent runs (:mod:`~scara_pin.study.parallel`).

    Arguments as :func:`sweep_period`'s; a ``nominal`` given makes a plan that runs in this
    process only, and the factories must pickle (module-level functions, ``functools.partial``)
    for the runs to go to worker processes.

    Raises:
        InvalidInputError: as :func:`sweep_period`.
    """
    as_robot("nominal", nominal, optional=True)
    _, tasks, settings = _sweep(controllers, periods, nominal, duration, window)
    return Plan("period sweep", tasks, functools.partial(_assemble, settings), local=nominal is not None)


def sweep_period(
    controllers: Mapping[str, ControllerFactory] | None = None,
    periods: Sequence[float] = DEFAULT_PERIODS,
    *,
    nominal: Robot | None = None,
    duration: float = 3.0,
    window: tuple[float, float] = STATIONARY_WINDOW,
    progress: Progress | None = None,
    executor: concurrent.futures.Executor | None = None,
) -> PeriodSweep:
    """Run every controller on the paper's circle at every period (module docstring).

    Args:
        controllers: name → (nominal, T) → controller; default :func:`default_controllers`.
        periods: the periods T [s], each dividing ``duration`` into whole ticks.
        nominal: the nominal SCARA (also the plant); default :func:`~scara_pin.model.scara.load_scara`, and only
            without an executor.
        duration: simulated time [s] (the paper's 3 s; a shorter run, e.g. 1.5 s with the
            window (0.5, 1.5), for a quick study).
        window: the stationary window (start, stop) [s] inside [0, duration].
        progress: the bar, ``progress(total=n, desc="period sweep")`` (e.g. ``tqdm.tqdm``).
        executor: runs the (controller, T) pairs (:func:`scara_pin.study.parallel.workers`);
            None: here, in order. The same numbers either way.

    Returns:
        The :class:`PeriodSweep`.

    Raises:
        InvalidInputError: an empty mapping or a non-callable factory, bad periods
            (:func:`check_periods`), a window outside the run, ``nominal`` with an executor.
    """
    plan = sweep_plan(controllers, periods, nominal=nominal, duration=duration, window=window)
    return parallel.run(plan, executor, progress)


def _study(settings: dict, names: tuple[str, ...], results: Sequence) -> tuple[PeriodSweep, dict[str, StabilityLimit]]:
    runs, limits = results[: -len(names)], results[-len(names) :]
    return _assemble(settings, runs), dict(zip(names, limits))


def period_plan(
    *,
    controllers: Mapping[str, ControllerFactory] | None = None,
    nominal: Robot | None = None,
    periods: Sequence[float] = QUICK["periods"],
    duration: float = QUICK["duration"],
    window: tuple[float, float] = QUICK["window"],
) -> Plan[tuple[PeriodSweep, dict[str, StabilityLimit]]]:
    """:func:`period_study` as a phase of independent runs: the sweep's, then one stability limit a controller.

    Arguments as :func:`period_study`'s (a ``nominal`` given: this process only).

    Raises:
        InvalidInputError: as :func:`sweep_period`.
    """
    as_robot("nominal", nominal, optional=True)
    controllers, tasks, settings = _sweep(controllers, periods, nominal, duration, window)
    limits = tuple(Task(_limit, (f, nominal)) for f in controllers.values())
    finish = functools.partial(_study, settings, tuple(controllers))
    return Plan("period sweep", tasks + limits, finish, local=nominal is not None)


def period_study(
    *,
    controllers: Mapping[str, ControllerFactory] | None = None,
    nominal: Robot | None = None,
    periods: Sequence[float] = QUICK["periods"],
    duration: float = QUICK["duration"],
    window: tuple[float, float] = QUICK["window"],
    progress: Progress | None = None,
    executor: concurrent.futures.Executor | None = None,
) -> tuple[PeriodSweep, dict[str, StabilityLimit]]:
    """The period study: the sweep over T and each controller's linearised stability limit T*.

    Defaults: :data:`QUICK` (the 1.2 s circle, stationary window 0.5–1.2 s, T from 0.25 to
    2 ms; its runtime is in docs/sampling.md), the four controllers of
    :func:`default_controllers`. The full study is ``benchmarks/sweep_period.py``.

    Args:
        controllers: name → (nominal, T) → controller (e.g. the defaults plus a retuned set).
        nominal: the nominal SCARA (also the plant); default :func:`~scara_pin.model.scara.load_scara`, and only
            without an executor.
        periods: the periods [s].
        duration: the circle's simulated time [s].
        window: the stationary window (start, stop) [s].
        progress: the bar, ``progress(total=n, desc="period sweep")``, over the runs and the limits.
        executor: runs them (:func:`scara_pin.study.parallel.workers`); None: here, in order.

    Returns:
        (the :class:`PeriodSweep`, name → :class:`~scara_pin.study.sampled_loop.StabilityLimit`).
    """
    plan = period_plan(controllers=controllers, nominal=nominal, periods=periods, duration=duration, window=window)
    return parallel.run(plan, executor, progress)


def markdown_table(sweep: PeriodSweep, limits: Mapping[str, StabilityLimit] | None = None) -> str:
    """The sweep as Markdown: per period and controller the errors [m], the sign-change rate, stable.

    The sign-change rate is the largest over the joints. Below the table: the error order of
    each controller and, if given, its linearised stability limit T* [ms].

    Args:
        sweep: the sweep.
        limits: name → :class:`~scara_pin.study.sampled_loop.StabilityLimit`, optional.
    """
    head = "| T [ms] | " + " | ".join(
        f"{n}: between [m] / at ticks [m] / sign changes / stable" for n in sweep.controllers
    )
    lines = [head + " |", "|---" * (1 + len(sweep.controllers)) + "|"]
    for t in sweep.periods:
        cells = []
        for name in sweep.controllers:
            r = sweep.run(name, t)
            if r.stable:
                cells.append(f"{r.error_between:.2g} / {r.error_at_ticks:.2g} / {np.max(r.sign_change_rate):.2f} / yes")
            else:
                when = "" if r.stopped_at is None else f" (stopped at {r.stopped_at:.3g} s)"
                cells.append(f"— / — / — / no{when}")
        lines.append(f"| {1e3 * t:g} | " + " | ".join(cells) + " |")
    lines.append("")
    orders = sweep.orders(limits)
    lines.append(
        "error order n (e ∝ T^n, stable runs below T*): " + ", ".join(f"{n} {o:.2f}" for n, o in orders.items())
    )
    if limits:
        parts = []
        for n, lim in limits.items():
            if lim.period == 0:
                parts.append(f"{n} 0 (unstable at every T)")
            else:
                parts.append(f"{n} {'≥ ' if not lim.bounded else ''}{1e3 * lim.period:.3f} ms")
        lines.append("stability limit T* of the linearised loop: " + ", ".join(parts))
    return "\n".join(lines) + "\n"


def as_json(sweep: PeriodSweep, limits: Mapping[str, StabilityLimit] | None = None) -> dict:
    """The sweep (and the limits) as plain data: periods [s], per controller the runs and the order."""
    out: dict = {"scenario": sweep.scenario, "duration": sweep.duration, "window": list(sweep.window)}
    out["periods"] = list(sweep.periods)
    orders = sweep.orders(limits)
    out["controllers"] = {}
    for name in sweep.controllers:
        runs = []
        for r in sweep.of(name):
            item = {"period": r.period, "stable": r.stable, "stopped_at": r.stopped_at, "reason": r.reason}
            for key in ("error_between", "error_at_ticks"):
                item[key] = None if math.isnan(getattr(r, key)) else getattr(r, key)
            for key in ("sign_change_rate", "total_variation", "power_fraction", "effort", "peak_torque"):
                value = getattr(r, key)
                item[key] = None if np.isnan(value).any() else value.tolist()
            runs.append(item)
        entry = {"runs": runs, "order": None if math.isnan(orders[name]) else orders[name]}
        if limits and name in limits:
            lim = limits[name]
            entry["stability_limit"] = {
                "period": lim.period,
                "bounded": lim.bounded,
                "joint": lim.joint,
                "how": lim.how,
                "radius_below": None if math.isinf(lim.radius_below) else lim.radius_below,
            }
        out["controllers"][name] = entry
    return out


__all__ = [
    "DEFAULT_PERIODS",
    "FINE_POINTS",
    "PeriodRun",
    "PeriodSweep",
    "QUICK",
    "as_json",
    "check_periods",
    "default_controllers",
    "error_order",
    "markdown_table",
    "period_plan",
    "period_study",
    "sweep_period",
    "sweep_plan",
]
