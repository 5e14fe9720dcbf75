"""The real-plant study: every controller on the paper's circle and corner, one effect at a time.

Issue 14, item 4. The controllers keep the paper's rigid, frictionless Table 1 model (they see
only their nominal Robot); the plant and the loop get, one at a time and then together:

* ``friction``: the "real" SCARA's joint friction (:func:`~scara_pin.model.scara.load_real_scara`,
  viscous + Coulomb, docs/model.md), a disturbance the robust term is meant to reject;
* ``saturation``: the drives' effort limits (:attr:`~scara_pin.sim.actuators.TorqueLimit.MODEL`,
  the URDF's, docs/model.md);
* ``quantisation``: 2^17 counts a revolution, 1 µm on the slide, velocity by backward
  difference of the counts (:class:`~scara_pin.sim.sensors.Encoder` defaults);
* ``delay``: the torque applied one period late (``delay_ticks=1``);
* ``quantisation+delay``: both (the issue's pairing), and ``all``: every effect at once.

The delay destabilises the paper's CTC gains on joints 2 and 3 (docs/real_plant.md), so where the
loop has the delay every controller also runs **compensated** by a stated rule: CTC with the
retuned K_v of :data:`~scara_pin.study.delayed_loop.CTC_DELAY_KV` (the K_v minimising the delayed
loop's spectral radius, K_p kept), and every law wrapped in
:class:`~scara_pin.study.predictor.Predictive` (its nominal model predicts the state one period
ahead). Rows say which: ``paper`` (the gains as they are) or ``compensated``.

Scored between the ticks (:mod:`scara_pin.sim.metrics`): the circle's stationary error (0.5–3 s),
the corner error (1.4–1.9 s), and the chattering columns of :func:`~scara_pin.study.tables.chattering`.
A run that diverges, leaves a joint limit or whose implicit step fails is recorded as such, with
the time and the reason, not dropped.

Every run is independent (:func:`real_plant_plan`: one task a run, for worker processes,
:mod:`~scara_pin.study.parallel`). Two kinds are not run twice when their run is already there
(``known``, the reproduction's main scenarios): the ideal loop (``none``, paper's gains) is
the main scenario itself, and the saturated loop of a run whose torque stays inside the effort
limits at every tick is that run, tick for tick (clipping inside the limits changes nothing), so
it is scored from it. The compensated runs share their predictor's reference: it is evaluated
once a time per process (:func:`compensated`), the same values as evaluating it in every run.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..control import registry
from ..control.controller import Controller
from ..control.references import JointReference
from ..exceptions import ImplicitSolverError, InvalidInputError, SimulationDivergedError
from ..model.robot import Robot, as_robot
from ..sim import actuators
from ..sim.actuators import TorqueLimit
from ..sim.metrics import corner_error, stationary_error
from ..sim.results import SimulationResult
from ..sim.sensors import Encoder
from . import parallel
from .delayed_loop import CTC_DELAY_KV
from .parallel import Plan, Progress, Task
from .predictor import Predictive
from .scenarios import COMPARED, Scenario, make_controller, paper_scenarios, run_scenario
from .tables import Record, chattering

#: The effects, in the table's order (module docstring).
EFFECTS = ("none", "friction", "saturation", "quantisation", "delay", "quantisation+delay", "all")
#: The effects whose loop has the one-period delay (and so a compensated row).
DELAYED = ("delay", "quantisation+delay", "all")
#: The paper's setups the study runs: the circle and the corner, main reading.
SETUPS = ("circle", "polyline")


@dataclass(frozen=True)
class RealRun:
    """One controller on one setup under one effect.

    Attributes:
        setup: "circle" or "polyline"; effect: one of :data:`EFFECTS`; controller: its name;
        gains: "paper" or "compensated" (module docstring).
        error: the setup's metric between the ticks [m], or None if the run stopped.
        error_at_ticks: the same at the ticks [m], or None.
        chattering: :func:`~scara_pin.study.tables.chattering` of the run, or None.
        stopped: why and when the run stopped, or None.
    """

    setup: str
    effect: str
    controller: str
    gains: str
    error: float | None
    error_at_ticks: float | None
    chattering: dict | None
    stopped: str | None


def setup_scenario(setup: str, controller: str) -> Scenario:
    """The paper's main-reading scenario of ``setup`` ("circle" or "polyline") for ``controller``."""
    experiment = "circle" if setup == "circle" else "polyline"
    for sc in paper_scenarios():
        if sc.experiment == experiment and sc.variant == "main" and sc.controller == controller:
            return sc
    raise InvalidInputError("setup", setup, f"one of {SETUPS}")  # pragma: no cover: SETUPS are the paper's


def _options(effect: str) -> dict:
    """``simulate`` options of an effect (module docstring)."""
    out: dict = {}
    if effect in ("saturation", "all"):
        out["torque_limit"] = TorqueLimit.MODEL
    if effect in ("quantisation", "quantisation+delay", "all"):
        out["encoder"] = Encoder()
    if effect in DELAYED:
        out["delay_ticks"] = 1
    return out


class _Remembered:
    """A reference evaluated once a time: ``reference(t)``'s arrays for each float t, kept, returned as copies.

    The predictor of every compensated run on one path asks for the reference at the same
    times (t_k + T); the values are those of the first call, bit for bit, at the cost of a
    dictionary look-up and three copies (each caller gets its own arrays).
    """

    def __init__(self, reference: JointReference) -> None:
        self._reference = reference
        self._values: dict[float, tuple[np.ndarray, ...]] = {}

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if type(t) is not float:  # an array of times, say: not remembered
            return self._reference(t)
        values = self._values.get(t)
        if values is None:
            values = self._values[t] = tuple(np.array(x, dtype=float) for x in self._reference(t))
        q, v, a = (x.copy() for x in values)
        return q, v, a


@functools.lru_cache(maxsize=8)
def _predicted_reference(nominal: Robot, path: object, elbow: str) -> _Remembered:
    """The compensated runs' reference of one path, shared by them in this process (:class:`_Remembered`)."""
    return _Remembered(JointReference(robot=nominal, path=path, elbow=elbow))


def compensated(nominal: Robot, scenario: Scenario, controller: Controller) -> Controller:
    """The delay rule: CTC retuned (K_v*), every law predicted one period ahead.

    The predictor's reference (the scenario's path on ``nominal``) is evaluated once a time in
    this process and shared by the compensated runs of the same path (module docstring).
    """
    as_robot("nominal", nominal)
    if scenario.controller == "CTC":
        controller = registry.build("CTC", nominal, dt=scenario.dt, kv=CTC_DELAY_KV)
    reference = _predicted_reference(nominal, scenario.path, scenario.elbow)
    return Predictive(controller, nominal, reference, dt=scenario.dt, delay=1, horizon=scenario.duration)


def _score(setup: str, result: SimulationResult) -> tuple[float, float]:
    metric = stationary_error if setup == "circle" else corner_error
    return metric(result), metric(result, signal="ticks")


def _scored(label: tuple[str, str, str, str], result: SimulationResult) -> RealRun:
    """The run of ``label`` (setup, effect, controller, gains) from its simulation."""
    between, ticks = _score(label[0], result)
    return RealRun(*label, between, ticks, chattering(result), None)


def _run(setup: str, effect: str, controller: str, gains: str, nominal: Robot | None) -> RealRun:
    """One run of the study: a task of :func:`real_plant_plan` (``nominal`` None: this process's SCARA)."""
    nominal = nominal or parallel.scara()
    plant = parallel.scara(real=True) if effect in ("friction", "all") else nominal
    scenario = setup_scenario(setup, controller)
    ctrl = make_controller(nominal, scenario, plant)
    if gains == "compensated":
        ctrl = compensated(nominal, scenario, ctrl)
    try:
        res = run_scenario(scenario, nominal, controller=ctrl, plant=plant.copy(name="plant"), **_options(effect))
    except (SimulationDivergedError, ImplicitSolverError) as exc:
        return RealRun(setup, effect, controller, gains, None, None, None, str(exc))
    return _scored((setup, effect, controller, gains), res)


def inside_limits(result: SimulationResult, plant: Robot) -> bool:
    """Every torque of ``result``'s ticks within ``plant``'s effort limits (:attr:`TorqueLimit.MODEL`), bounds included.

    Then the same run with ``torque_limit=TorqueLimit.MODEL`` is the same run, tick for tick:
    the simulator clips τ to [−limit, limit], which leaves such a τ as it is.
    """
    as_robot("plant", plant)
    limit = actuators.torque_limit(plant, TorqueLimit.MODEL)
    return bool(np.all(np.abs(result.tau) <= limit))


def _labels(effects: Sequence[str], setups: Sequence[str], controllers: Sequence[str]) -> list[tuple[str, ...]]:
    """Every (setup, effect, controller, gains) of the study, in its order."""
    return [
        (setup, effect, name, gains)
        for setup in setups
        for effect in effects
        for name in controllers
        for gains in ["paper"] + (["compensated"] if effect in DELAYED else [])
    ]


def _assemble(labels: list, done: dict, todo: list, results: Sequence[RealRun]) -> list[RealRun]:
    runs = dict(done) | dict(zip(todo, results))
    return [runs[label] for label in labels]


def real_plant_plan(
    effects: Sequence[str] = EFFECTS,
    setups: Sequence[str] = SETUPS,
    controllers: Sequence[str] = COMPARED,
    *,
    nominal: Robot | None = None,
    known: Sequence[Record] = (),
) -> Plan[list[RealRun]]:
    """:func:`run_real_plant` as a phase of independent runs (:mod:`~scara_pin.study.parallel`).

    Arguments as :func:`run_real_plant`'s (a ``nominal`` given: this process only). The runs
    ``known`` answers (module docstring) are scored here at once and are not tasks.

    Raises:
        InvalidInputError: an unknown effect or setup (``argument`` names which).
    """
    as_robot("nominal", nominal, optional=True)
    for name, values, allowed in (("effects", effects, EFFECTS), ("setups", setups, SETUPS)):
        bad = [v for v in values if v not in allowed]
        if bad or not values:
            raise InvalidInputError(name, list(values), f"a non-empty list of {allowed}")
    labels = _labels(effects, setups, controllers)
    scenarios = {(setup, name): setup_scenario(setup, name) for setup in setups for name in controllers}
    done: dict[tuple, RealRun] = {}
    for (setup, name), scenario in scenarios.items():
        record = next((r for r in known if r.scenario == scenario), None)
        if record is None:
            continue
        ideal, saturated = (setup, "none", name, "paper"), (setup, "saturation", name, "paper")
        if ideal in labels:
            done[ideal] = _scored(ideal, record.result)
        if saturated in labels and inside_limits(record.result, nominal or parallel.scara()):
            done[saturated] = _scored(saturated, record.result)
    todo = [label for label in labels if label not in done]
    compensated_cost = 2.0  # the predictor integrates the model too: about twice a run's time
    tasks = tuple(
        Task(_run, (*label, nominal), cost=scenarios[label[0], label[2]].duration
             * (compensated_cost if label[3] == "compensated" else 1.0))
        for label in todo
    )  # fmt: skip
    return Plan("real plant", tasks, functools.partial(_assemble, labels, done, todo), local=nominal is not None)


def run_real_plant(
    effects: Sequence[str] = EFFECTS,
    setups: Sequence[str] = SETUPS,
    controllers: Sequence[str] = COMPARED,
    *,
    nominal: Robot | None = None,
    known: Sequence[Record] = (),
    progress: Progress | None = None,
    executor: concurrent.futures.Executor | None = None,
) -> list[RealRun]:
    """Run the study (module docstring): every (setup, effect, controller) with the paper's gains.

    Where the loop is delayed, every controller also runs compensated.

    Args:
        effects: of :data:`EFFECTS`.
        setups: of :data:`SETUPS`.
        controllers: scenario controller names (default every compared one).
        nominal: the controllers' model (default :func:`~scara_pin.model.scara.load_scara`);
            only without an executor.
        known: scored runs of the main scenarios on this nominal model (the reproduction's
            records, :func:`scara_pin.study.reproduction.run_all`): the ideal runs and the
            saturated ones they answer are taken from them (module docstring), not run again.
        progress: the bar, ``progress(total=n, desc="real plant")`` (e.g. ``tqdm.tqdm``), over
            the runs made.
        executor: runs them (:func:`scara_pin.study.parallel.workers`); None: here, in order.
            The same numbers either way.

    Returns:
        The runs, in order.

    Raises:
        InvalidInputError: an unknown effect or setup (``argument`` names which), ``nominal``
            with an executor.
    """
    plan = real_plant_plan(effects, setups, controllers, nominal=nominal, known=known)
    return parallel.run(plan, executor, progress)


def _fmt(x: float | None) -> str:
    return "—" if x is None else f"{x:.2g}"


def render_real_plant_table(runs: Sequence[RealRun]) -> str:
    """Markdown: one row per (setup, controller, gains), one column per effect.

    Each cell: the metric between the ticks [m], "stopped" for a run that did not finish, and
    the worst joint's increment sign-change rate in parentheses when it is above 0.1 (chattering).
    """
    effects = [e for e in EFFECTS if any(r.effect == e for r in runs)]
    head = "| setup | controller | gains | " + " | ".join(effects) + " |"
    lines = [head, "|" + "---|" * (3 + len(effects))]
    keys = dict.fromkeys((r.setup, r.controller, r.gains) for r in runs)
    cells = {(r.setup, r.controller, r.gains, r.effect): r for r in runs}
    metric = {"circle": "stationary error [m]", "polyline": "corner error [m]"}
    for setup, controller, gains in keys:
        row = [f"{setup} ({metric[setup]})", controller, gains]
        for effect in effects:
            r = cells.get((setup, controller, gains, effect))
            if r is None:
                row.append("")  # the paper's gains only where the loop has no delay
            elif r.stopped is not None:
                row.append("stopped")
            else:
                flips = max(r.chattering["sign_change_rate"])
                row.append(_fmt(r.error) + (f" (flips {flips:.2g})" if flips > 0.1 else ""))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def best_by_effect(runs: Sequence[RealRun]) -> dict[tuple[str, str], dict[str, tuple | None]]:
    """(setup, effect) → the best run, and the best that does not chatter.

    Returns:
        {"best": (controller/gains, error [m], the runner-up's error / its error), "calm": the
        same among the runs whose worst joint's increment sign-change rate is ≤ 0.1, or None if
        every finished run chatters}; the ratio is inf when there is no runner-up. Runs that
        stopped are not ranked.
    """

    def ranked(pool: list[RealRun]) -> tuple | None:
        if not pool:
            return None
        pool = sorted(pool, key=lambda r: r.error)
        ratio = pool[1].error / pool[0].error if len(pool) > 1 and pool[0].error > 0 else math.inf
        return f"{pool[0].controller}/{pool[0].gains}", pool[0].error, ratio

    out = {}
    for setup in SETUPS:
        for effect in EFFECTS:
            done = [r for r in runs if r.setup == setup and r.effect == effect and r.error is not None]
            if done:
                calm = [r for r in done if max(r.chattering["sign_change_rate"]) <= 0.1]
                out[(setup, effect)] = {"best": ranked(done), "calm": ranked(calm)}
    return out


def real_plant_json(runs: Sequence[RealRun]) -> list[dict]:
    """Plain data of the runs (strict JSON: None for what a stopped run has not)."""
    return [dataclasses.asdict(r) for r in runs]


__all__ = [
    "DELAYED",
    "EFFECTS",
    "SETUPS",
    "RealRun",
    "best_by_effect",
    "compensated",
    "inside_limits",
    "real_plant_json",
    "real_plant_plan",
    "render_real_plant_table",
    "run_real_plant",
    "setup_scenario",
]
