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
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from ..control import registry
from ..control.controller import Controller
from ..control.references import JointReference
from ..exceptions import ImplicitSolverError, InvalidInputError, SimulationDivergedError
from ..model.robot import Robot
from ..model.scara import load_real_scara, load_scara
from ..sim.actuators import TorqueLimit
from ..sim.metrics import corner_error, stationary_error
from ..sim.results import SimulationResult
from ..sim.sensors import Encoder
from .delayed_loop import CTC_DELAY_KV
from .predictor import Predictive
from .scenarios import COMPARED, Scenario, make_controller, paper_scenarios, run_scenario
from .tables import chattering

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


def compensated(nominal: Robot, scenario: Scenario, controller: Controller) -> Controller:
    """The delay rule: CTC retuned (K_v*), every law predicted one period ahead."""
    if scenario.controller == "CTC":
        controller = registry.build("CTC", nominal, dt=scenario.dt, kv=CTC_DELAY_KV)
    reference = JointReference(robot=nominal, path=scenario.path, elbow=scenario.elbow)
    return Predictive(controller, nominal, reference, dt=scenario.dt, delay=1, horizon=scenario.duration)


def _score(setup: str, result: SimulationResult) -> tuple[float, float]:
    metric = stationary_error if setup == "circle" else corner_error
    return metric(result), metric(result, signal="ticks")


def run_real_plant(
    effects: Sequence[str] = EFFECTS,
    setups: Sequence[str] = SETUPS,
    controllers: Sequence[str] = COMPARED,
    *,
    nominal: Robot | None = None,
    progress: Callable[[str], object] | None = None,
) -> list[RealRun]:
    """Run the study (module docstring): every (setup, effect, controller) with the paper's gains.

    Where the loop is delayed, every controller also runs compensated.

    Args:
        effects: of :data:`EFFECTS`.
        setups: of :data:`SETUPS`.
        controllers: scenario controller names (default every compared one).
        nominal: the controllers' model (default :func:`~scara_pin.model.scara.load_scara`).
        progress: called with each run's label before it runs.

    Returns:
        The runs, in order.

    Raises:
        InvalidInputError: an unknown effect or setup (``argument`` names which).
    """
    for name, values, allowed in (("effects", effects, EFFECTS), ("setups", setups, SETUPS)):
        bad = [v for v in values if v not in allowed]
        if bad or not values:
            raise InvalidInputError(name, list(values), f"a non-empty list of {allowed}")
    nominal = nominal or load_scara()
    real = load_real_scara()
    out = []
    for setup in setups:
        for effect in effects:
            plant = real if effect in ("friction", "all") else nominal
            for name in controllers:
                scenario = setup_scenario(setup, name)
                variants = ["paper"] + (["compensated"] if effect in DELAYED else [])
                for gains in variants:
                    label = f"{setup}/{effect}/{name}/{gains}"
                    if progress is not None:
                        progress(label)
                    ctrl = make_controller(nominal, scenario, plant)
                    if gains == "compensated":
                        ctrl = compensated(nominal, scenario, ctrl)
                    try:
                        res = run_scenario(
                            scenario, nominal, controller=ctrl, plant=plant.copy(name="plant"), **_options(effect)
                        )
                    except (SimulationDivergedError, ImplicitSolverError) as exc:
                        out.append(RealRun(setup, effect, name, gains, None, None, None, str(exc)))
                        continue
                    between, ticks = _score(setup, res)
                    out.append(RealRun(setup, effect, name, gains, between, ticks, chattering(res), None))
    return out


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
    "real_plant_json",
    "render_real_plant_table",
    "run_real_plant",
    "setup_scenario",
]
