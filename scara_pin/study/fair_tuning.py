"""One tuning procedure for every controller: CMA-ES on the batch engine, the same budget for each.

The question "which law, and by how much?" has an answer only when every law, the baselines
included, is tuned the same way. This module is that way (docs/tuning.md):

* **Training plants**, from the study's distribution (:mod:`scara_pin.study.robustness`): each
  base parameter of Table 1 within ±35 %, a payload of 0–0.5 kg at the tool, the real SCARA's
  joint friction scaled by 0–1; run i's plant from (``seed``, i) alone
  (:func:`~scara_pin.study.robustness.draws.run_plant`). The same plants for every trial and
  every law. Measurement noise is left out: the flip constraint below counts sign changes of
  the tick-to-tick torque increment above 0.01 N·m, which white noise on q produces for every
  law, so with noise it would measure the noise (the drive's noise belongs to "A drive's-eye view").
* **Two paths**: the paper's circle and its 55° polyline, 3 s each, at T = 1 ms, on the compiled
  engine (:func:`~scara_pin.batch.simulate.simulate_batch`, ``engine="numba"``).
* **Objective**: log₁₀ of the larger of the two paths' 99th-percentile stationary error between
  the ticks (0.5–3 s, the polyline's corner inside the window) [m].
* **Constraints**, each as a penalty 10 · log₁₀(ratio) on the objective when its ratio exceeds 1:
  the 99th percentile of the flip rate ≤ 0.001 (from 0.5 s on, the worst joint); the 99th
  percentile of the torque's total variation ≤ 2 × the paper's CTC's on the same plants and path;
  the peak torque of every plant within the drives' effort limits (the URDF's 300, 100, 20 N·m,
  200 N); no divergence (a diverged plant adds 100).
* **The search**: CMA-ES (N. Hansen's ``cma`` package, a well-kept implementation: its
  step-size adaptation and restarts are not ours to rewrite) on the law's parameters mapped to
  [0, 1] (log-uniform between their bounds, :data:`SPACES`), from the law's defaults, σ₀ = 0.25,
  seeded, at most ``trials`` evaluations (120 by default: 120 × 256 plants × 2 paths × 3000 ticks
  ≈ 1.8e8 plant-ticks a law). The winner is the feasible trial (no penalty) of smallest
  objective; a law with none is reported infeasible with its least-penalised trial.

Every scalar gain is tuned as one value for all joints: the acceleration-form laws' gains are
accelerations and rates, the same unit on every joint. The TSM family's torque gain K is tuned as
a factor of the paper's per-joint K. ``scara-pin tune NAME`` (or ``--all``) runs it
(:mod:`scara_pin.cli.tune`); the record of each trial is written to a JSON file, whose first
trials ``tests/test_fair_tuning.py`` reruns.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .._optional import require
from .._validation import integer_at_least
from ..batch.simulate import BatchPlants, simulate_batch
from ..control import registry
from ..control.references import JointReference, TabulatedReference
from ..control.terminal_sliding import PAPER_K
from ..exceptions import InvalidInputError
from ..model.robot import Robot, as_robot
from ..model.scara import load_scara
from ..sim.actuators import TorqueLimit, torque_limit
from ..sim.chatter import tick_summary
from .robustness.batched import metric_windows
from .robustness.draws import run_plant
from .robustness.options import Settings
from .scenarios import initial_state, paper_scenarios

#: The flip-rate bound, the TV ratio to the paper's CTC, and the penalty's weight.
MAX_FLIPS, TV_RATIO, PENALTY = 1e-3, 2.0, 10.0
#: The percentile the objective and the constraints read [%].
PERCENTILE = 99.0
#: The defaults of the budget: trials, training plants, the training seed.
TRIALS, PLANTS, SEED = 120, 256, 20261222
#: From when the chattering metrics count [s].
CHATTER_FROM = 0.5


@dataclass(frozen=True)
class Parameter:
    """One tuned parameter: a keyword of the law's factory, its bounds, and how the value enters.

    Attributes:
        name: the keyword (``"k"``, ``"lam"``, ...).
        low, high: the bounds, 0 < low < high (log-uniform) or any (``log`` False).
        log: search log₁₀ of the value (every gain); False for an exponent.
        scale: None (the value, the same on every joint) or per-joint factors (the value × scale).
    """

    name: str
    low: float
    high: float
    log: bool = True
    scale: tuple[float, ...] | None = None

    def value(self, u: float) -> object:
        """The override for the unit coordinate u in [0, 1]."""
        u = min(max(float(u), 0.0), 1.0)
        if self.log:
            x = 10.0 ** (math.log10(self.low) + u * (math.log10(self.high) - math.log10(self.low)))
        else:
            x = self.low + u * (self.high - self.low)
        return x if self.scale is None else tuple(x * s for s in self.scale)

    def unit(self, x: float) -> float:
        """The unit coordinate of a scalar value x (clipped to the bounds)."""
        if self.log:
            u = (math.log10(x) - math.log10(self.low)) / (math.log10(self.high) - math.log10(self.low))
        else:
            u = (x - self.low) / (self.high - self.low)
        return min(max(u, 0.0), 1.0)


@dataclass(frozen=True)
class Space:
    """A law's search space: its parameters, their starting values (scalars), fixed overrides."""

    parameters: tuple[Parameter, ...]
    start: tuple[float, ...]
    fixed: Mapping[str, object] = field(default_factory=dict)

    def overrides(self, u: Sequence[float]) -> dict[str, object]:
        """The factory's keyword arguments at the unit point u."""
        return {**self.fixed, **{p.name: p.value(x) for p, x in zip(self.parameters, u, strict=True)}}

    def start_unit(self) -> list[float]:
        """The unit coordinates of the starting values (clipped to the bounds)."""
        return [p.unit(x) for p, x in zip(self.parameters, self.start, strict=True)]


def _p(name: str, low: float, high: float, **kw: object) -> Parameter:
    return Parameter(name, low, high, **kw)


_KP, _KV, _KI = _p("kp", 1e3, 1e6), _p("kv", 10.0, 3000.0), _p("ki", 1e3, 1e8)
_LAM, _K, _KD = _p("lam", 10.0, 800.0), _p("k", 0.1, 1000.0), _p("kd", 1.0, 800.0)
#: The search space of each tunable catalogue name (the keyword arguments of its factory).
SPACES: Mapping[str, Space] = MappingProxyType(
    {
        "CTC": Space((_KP, _KV), (125000.0, 250.0)),
        "CTC-I": Space((_KP, _KV, _KI), (125000.0, 250.0, 2e6)),
        "DOB-CTC": Space((_KP, _KV, _p("omega", 1.0, 900.0)), (125000.0, 250.0, 50.0)),
        "SMC-BL": Space((_LAM, _K, _KD, _p("phi", 1e-5, 1.0)), (200.0, 20.0, 200.0, 0.05)),
        "SMC-implicit": Space((_LAM, _K, _KD), (200.0, 20.0, 200.0)),
        "STA-implicit": Space(
            (_LAM, _p("k1", 1.0, 5000.0), _p("k2", 10.0, 1e7)), (200.0, 316.0, 1100.0), {"perturbation_rate": 0.0}
        ),
        "NFTSM-implicit": Space(
            (_p("k1", 1e-3, 100.0), _p("k2", 1e-5, 1.0), _p("gamma2", 1.05, 1.95, log=False), _p("k", 1.0, 3000.0)),
            (1.0, 2e-3, 1.5, 200.0),
        ),
        "ISMC-implicit": Space((_KP, _KV, _K), (40000.0, 400.0, 100.0)),
        "ITSM-I": Space(
            (_p("alpha", 10.0, 800.0), _p("beta", 10.0, 1e6), _p("k_linear", 1.0, 800.0), _K),
            (200.0, 1e4, 200.0, 50.0),
        ),
        "GAO": Space((_LAM, _p("q", 1.0, 990.0), _p("epsilon", 0.01, 100.0)), (200.0, 200.0, 5.0)),
        "TSM": Space((_p("k", 0.1, 100.0, scale=PAPER_K), _p("rho", 1e-4, 1.0)), (1.0, 0.045)),
        "ITSM": Space((_p("k", 0.1, 100.0, scale=PAPER_K), _p("rho", 1e-4, 1.0)), (1.0, 0.045)),
        "ATSM": Space((_p("k", 0.1, 100.0, scale=PAPER_K),), (1.0,)),
    }
)


@dataclass
class TrainingSet:
    """The training plants and the two paths' tabulated references, built once for a tuning (:func:`training_set`).

    Attributes:
        nominal: the controllers' nominal SCARA; ``plants``: the training plants.
        paths: each path's tabulated reference, initial state, period, duration and windows.
        ctc_tv: the paper's CTC's 99th-percentile torque TV on each path [N·m].
        limits: the drives' effort limits (4,) [N·m | N].
    """

    nominal: Robot
    plants: BatchPlants
    paths: dict[str, dict[str, object]]
    ctc_tv: dict[str, float]
    limits: np.ndarray

    def __post_init__(self) -> None:
        as_robot("nominal", self.nominal, "the controllers' nominal SCARA")
        if not isinstance(self.plants, BatchPlants):
            raise InvalidInputError("plants", self.plants, "a BatchPlants of the training plants")


def training_set(
    plants: int = PLANTS, seed: int = SEED, duration: float = 3.0, nominal: Robot | None = None
) -> TrainingSet:
    """The training plants from the study's distribution (module docstring) and the two paths.

    Args:
        plants: number of training plants, ≥ 1.
        seed: the draws' seed (run i's plant from (seed, i)).
        duration: each path's simulated time [s] (3 s for the tuning; shorter in the tests).
        nominal: the controllers' nominal SCARA (default :func:`load_scara`).
    """
    plants = integer_at_least("plants", plants, 1)
    nominal = load_scara() if nominal is None else as_robot("nominal", nominal)
    settings = Settings(runs=plants, spread=0.35, payload=(0.0, 0.5), friction=(0.0, 1.0), seed=int(seed))
    robots = [run_plant(settings, r, nominal).robot for r in range(plants)]
    batch = BatchPlants.from_robots(robots)
    paths = {}
    for experiment in ("circle", "polyline"):
        (scenario,) = [s for s in paper_scenarios() if s.name == f"{experiment}/main/CTC"]
        reference = JointReference(robot=nominal, path=scenario.path, elbow=scenario.elbow)
        q0, v0 = initial_state(nominal, scenario, reference)
        windows = metric_windows(experiment, duration)
        windows["stationary"] = (min(CHATTER_FROM, duration / 2), duration)
        paths[experiment] = {
            "table": TabulatedReference(reference, duration, scenario.dt),
            "q0": q0,
            "v0": v0,
            "dt": scenario.dt,
            "duration": duration,
            "windows": windows,
        }
    limits = torque_limit(nominal, TorqueLimit.MODEL)
    out = TrainingSet(nominal, batch, paths, {}, limits)
    baseline = registry.build("CTC", nominal)
    for experiment in paths:
        out.ctc_tv[experiment] = _run(out, baseline, experiment)["tv"]
    return out


def _run(training: TrainingSet, controller: object, experiment: str) -> dict[str, float]:
    """One path on every training plant: p99 error, p99 flips, p99 TV, peak torque ratio, diverged count."""
    path = training.paths[experiment]
    out = simulate_batch(
        training.plants, controller, path["table"], duration=path["duration"], nominal=training.nominal,
        q0=path["q0"], v0=path["v0"], dt=path["dt"], windows=path["windows"],
        torque_from=min(CHATTER_FROM, path["duration"] / 2), engine="numba",
    )  # fmt: skip
    ok = ~out.diverged
    if not ok.any():
        return {
            "error": math.inf,
            "flips": math.inf,
            "tv": math.inf,
            "peak": math.inf,
            "diverged": int(out.diverged.sum()),
        }
    with np.errstate(invalid="ignore"):
        summary = tick_summary(out.tau_ticks[:, ok], path["dt"])  # tau_ticks (N', B, 4)
    peak = np.nanmax(np.abs(out.tau_ticks[:, ok]), axis=(0, 1)) / training.limits
    return {
        "error": float(np.percentile(out.continuous["stationary"][ok], PERCENTILE)),
        "flips": float(np.percentile(summary["sign_change_rate"].max(axis=-1), PERCENTILE)),
        "tv": float(np.percentile(summary["total_variation"].max(axis=-1), PERCENTILE)),
        "peak": float(peak.max()),
        "diverged": int(out.diverged.sum()),
    }


def evaluate(training: TrainingSet, name: str, overrides: Mapping[str, object]) -> dict[str, object]:
    """The objective of ``name`` with ``overrides`` on the training set (module docstring)."""
    try:
        controller = registry.build(name, training.nominal, **overrides)
    except InvalidInputError as exc:  # a point the law refuses (a gain condition): infeasible
        return {"objective": math.inf, "penalty": math.inf, "refused": str(exc)}
    per_path = {experiment: _run(training, controller, experiment) for experiment in training.paths}
    error = max(r["error"] for r in per_path.values())
    penalty = 0.0
    for experiment, r in per_path.items():
        ratios = (r["flips"] / MAX_FLIPS, r["tv"] / (TV_RATIO * training.ctc_tv[experiment]), r["peak"])
        penalty += sum(PENALTY * math.log10(x) for x in ratios if x > 1.0)
        penalty += 100.0 * r["diverged"]
    objective = math.log10(error) if error > 0 and math.isfinite(error) else math.inf
    return {"objective": objective + penalty, "penalty": penalty, "error": error, "paths": per_path}


@dataclass
class TuningResult:
    """A tuning's outcome: the winner's overrides and every trial's record."""

    name: str
    overrides: dict[str, object]
    feasible: bool
    trials: list[dict[str, object]]
    seed: int
    budget: dict[str, object]
    seconds: float

    def as_dict(self) -> dict[str, object]:
        """The result as plain data (the JSON record), with the command that regenerates it."""
        return {
            "name": self.name, "overrides": self.overrides, "feasible": self.feasible, "seed": self.seed,
            "budget": self.budget, "seconds": self.seconds, "trials": self.trials,
            "command": f"scara-pin tune {self.name} --trials {self.budget['trials']} --plants {self.budget['plants']}"
                       f" --seed {self.seed}",
        }  # fmt: skip


def tune(
    name: str,
    *,
    trials: int = TRIALS,
    training: TrainingSet | None = None,
    seed: int = SEED,
    progress: Callable[[int, dict[str, object]], None] | None = None,
) -> TuningResult:
    """Tune catalogue name ``name`` by CMA-ES on the training set (module docstring).

    Args:
        name: a name of :data:`SPACES`.
        trials: the budget of evaluations, ≥ 1.
        training: the training set (default :func:`training_set` with the defaults).
        seed: CMA-ES's seed.
        progress: called after each trial with its index and record.

    Raises:
        InvalidInputError: an unknown name (the tunable ones listed), a budget ≤ 0.
    """
    try:
        entry = registry.entry(name)
    except InvalidInputError:
        entry = None
    space = None if entry is None else SPACES.get(entry.name)
    if space is None:
        raise InvalidInputError("name", name, f"a tunable law, one of {sorted(SPACES)}")
    trials = integer_at_least("trials", trials, 1, "a tuning budget of at least one trial")
    cma = require("cma", "tune", purpose="the tuning's CMA-ES (scara-pin tune)")
    training = training or training_set()
    start = time.perf_counter()
    options = {"seed": int(seed) % (2**32 - 1) + 1, "bounds": [0.0, 1.0], "maxfevals": trials, "verbose": -9}
    es = cma.CMAEvolutionStrategy(space.start_unit(), 0.25, options)
    record: list[dict[str, object]] = []
    while not es.stop() and len(record) < trials:
        points = es.ask()[: trials - len(record)]
        values = []
        for u in points:
            overrides = space.overrides(u)
            result = evaluate(training, entry.name, overrides)
            trial = {"unit": [float(x) for x in u], "overrides": _plain(overrides), **_plain(result)}
            record.append(trial)
            values.append(float(result["objective"]) if math.isfinite(result["objective"]) else 1e9)
            if progress is not None:
                progress(len(record) - 1, trial)
        if len(points) < es.popsize:  # the budget ended inside a generation
            break
        es.tell(points, values)
    feasible = [t for t in record if t["penalty"] == 0 and math.isfinite(t["objective"])]
    pool = feasible or [t for t in record if math.isfinite(t["objective"])] or record
    best = min(pool, key=lambda t: (t["penalty"], t["objective"]))
    budget = {
        "trials": trials,
        "plants": training.plants.size,
        "paths": list(training.paths),
        "ctc_tv": training.ctc_tv,
    }
    return TuningResult(entry.name, best["overrides"], bool(feasible), record, int(seed), budget,
                        time.perf_counter() - start)  # fmt: skip


def _plain(value: object) -> object:
    """Numbers, lists and dicts only (for JSON): numpy scalars and tuples converted."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, tuple | list | np.ndarray):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


__all__ = ["SPACES", "Parameter", "Space", "TrainingSet", "TuningResult", "evaluate", "training_set", "tune"]
