"""The settings of a robustness study, checked, and the parsers of its command-line ranges and names.

A :class:`Settings` is everything that decides a study's rows (docs/robustness.md): the runs,
the spread of the base parameters, the payload and noise ranges, the controllers, the scenario
and its duration, the seed, the chunk size and the redraw bound. It is what the output
directory's manifest keeps, and what a restart must repeat. How the study is executed (the
number of workers, a scheduler's address, a progress bar) is not part of it.

The ``scara-pin robustness`` options are :mod:`scara_pin.cli.robustness`'s, which builds a
:class:`Settings` from them.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass

from ...control import registry
from ...exceptions import InvalidInputError

#: The command line's lower-case controller names → the catalogue's (:func:`scara_pin.control.catalogue`);
#: any other registered name or alias is accepted too (:func:`scara_pin.control.registry.resolve`).
CONTROLLER_NAMES: Mapping[str, str] = {
    "ctc": "CTC",
    "tsm": "TSM",
    "itsm": "ITSM",
    "implicit": "ITSM",
    "itsm-tuned": "ITSM-tuned",
    "atsm": "ATSM",
    "adaptive": "ATSM",
}
#: The setups a study can run: the paper's main reading of each (3 s circle, 3 s corner, 1 s hold with a kick).
SCENARIOS = ("circle", "polyline", "disturbance")
#: Most runs one study takes (a bound, so that a typo is an error, not a study that never ends).
MAX_RUNS = 1_000_000
#: Most runs one chunk (one Dask task) takes.
MAX_CHUNK = 100_000
#: Most draws per run before the spread is refused.
MAX_REDRAWS = 10_000
#: Largest payload mass [kg] (ten times the SCARA's own moving mass is no plausible payload).
MAX_PAYLOAD = 100.0
#: Longest simulated duration [s].
MAX_DURATION = 60.0
#: How the runs are simulated: the batched simulator's compiled engine (the extra ``fast``), its
#: numpy engine, or ``simulate`` (Pinocchio) run by run. The batched engines agree with
#: ``simulate`` to rounding (docs/batched.md), not bit for bit, so the engine is a setting.
ENGINES = ("numba", "numpy", "simulate")
#: Runs per chunk by engine, when ``chunk_size`` is not given.
DEFAULT_CHUNK = {"numba": 250, "numpy": 250, "simulate": 25}
#: Largest friction scale (a multiple of the real SCARA's friction, REAL_VISCOUS and REAL_COULOMB).
MAX_FRICTION = 10.0


def _integer(name: str, value: object, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not low <= value <= high:
        raise InvalidInputError(name, value, f"an integer in [{low}, {high}]")
    return int(value)


def _real(name: str, value: object, expected: str, low: float, high: float, *, open_high: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise InvalidInputError(name, value, expected)
    if not (low <= value < high if open_high else low <= value <= high):
        raise InvalidInputError(name, value, expected)
    return float(value)


@dataclass(frozen=True, kw_only=True)
class Settings:
    """A robustness study's settings, checked on construction.

    Attributes:
        runs: number of plants, 1 … :data:`MAX_RUNS`.
        spread: each base parameter of Table 1 is drawn uniformly in nominal · (1 ± spread),
            a fraction in [0, 1).
        payload: (low, high) point mass at the tool [kg], 0 ≤ low ≤ high ≤ :data:`MAX_PAYLOAD`
            (a mass of 0 is no payload).
        noise: (q_std, v_std) of the measurement noise on q [rad | m] and q̇ [rad/s | m/s], ≥ 0.
        controllers: scenario names of the controllers (``"CTC"``, ``"TSM"``, ``"ITSM"``,
            ``"ITSM-tuned"``, ``"ATSM"``), no repeats.
        scenario: one of :data:`SCENARIOS`.
        duration: simulated time [s], ≤ :data:`MAX_DURATION`; None: the scenario's (3 s, or
            1 s for the disturbance).
        seed: the study's seed, an integer ≥ 0; run i's draws come from (seed, i) alone.
        chunk_size: runs per chunk (one Dask task, one Parquet file), 1 … :data:`MAX_CHUNK`;
            None: :data:`DEFAULT_CHUNK` of the engine (a batched chunk is one batch: large
            enough that a tick's fixed cost is spread over its plants, small enough for its
            torque record, 250 × 2,500 ticks × 4 joints × 8 bytes = 20 MB a law).
        max_redraws: draws allowed per run before the spread is refused, 1 … :data:`MAX_REDRAWS`.
        friction: (low, high): each run's joint friction is the real SCARA's
            (:data:`~scara_pin.model.friction.REAL_VISCOUS`, :data:`~scara_pin.model.friction.REAL_COULOMB`)
            times a scale drawn uniformly in [low, high], 0 ≤ low ≤ high ≤ :data:`MAX_FRICTION`
            ((0, 0): frictionless, the paper's).
        saturate: clip the torque to the drives' effort limits (the URDF's ``<limit effort>``,
            300, 100, 20 N·m and 200 N: :attr:`~scara_pin.sim.actuators.TorqueLimit.MODEL`).
        engine: one of :data:`ENGINES`; the batched ones run no ``disturbance`` scenario (no kicks).

    Raises:
        InvalidInputError: a field out of range; the message names it.
    """

    runs: int
    spread: float = 0.35
    payload: tuple[float, float] = (0.0, 0.0)
    noise: tuple[float, float] = (0.0, 0.0)
    controllers: tuple[str, ...] = ("CTC", "TSM", "ITSM", "ATSM")
    scenario: str = "circle"
    duration: float | None = None
    seed: int = 0
    chunk_size: int | None = None
    max_redraws: int = 100
    friction: tuple[float, float] = (0.0, 0.0)
    saturate: bool = False
    engine: str = "numba"

    def __post_init__(self) -> None:
        _integer("runs", self.runs, 1, MAX_RUNS)
        _real("spread", self.spread, "a fraction in [0, 1)", 0.0, 1.0, open_high=True)
        self._range("payload", "mass range in kg", f"masses in [0, {MAX_PAYLOAD:g}] kg", MAX_PAYLOAD)
        noise = _pair("noise", self.noise, "(q_std, v_std), each ≥ 0")
        for x in noise:
            _real("noise", x, "standard deviations ≥ 0 and ≤ 1 [rad | rad/s]", 0.0, 1.0)
        object.__setattr__(self, "noise", tuple(float(x) for x in noise))
        known = list(registry.catalogue())
        if isinstance(self.controllers, str) or not isinstance(self.controllers, Sequence) or not self.controllers:
            raise InvalidInputError("controllers", self.controllers, f"a non-empty sequence of {known}")
        for c in self.controllers:
            if not isinstance(c, str) or c not in known:
                raise InvalidInputError("controllers", c, f"one of the registered laws {known}")
        if len(set(self.controllers)) != len(self.controllers):
            raise InvalidInputError("controllers", self.controllers, "no controller twice")
        object.__setattr__(self, "controllers", tuple(self.controllers))
        if self.scenario not in SCENARIOS:
            raise InvalidInputError("scenario", self.scenario, f"one of {list(SCENARIOS)}")
        if self.duration is not None:
            object.__setattr__(
                self,
                "duration",
                _real("duration", self.duration, f"a time in (0, {MAX_DURATION:g}] s", 1e-3, MAX_DURATION),
            )
        _integer("seed", self.seed, 0, 2**63 - 1)
        if self.chunk_size is None:
            object.__setattr__(self, "chunk_size", DEFAULT_CHUNK.get(self.engine, 25))
        _integer("chunk_size", self.chunk_size, 1, MAX_CHUNK)
        _integer("max_redraws", self.max_redraws, 1, MAX_REDRAWS)
        self._range("friction", "range of friction scales", f"friction scales in [0, {MAX_FRICTION:g}]", MAX_FRICTION)
        if not isinstance(self.saturate, bool):
            raise InvalidInputError("saturate", self.saturate, "True or False")
        if self.engine not in ENGINES:
            raise InvalidInputError("engine", self.engine, f"one of {list(ENGINES)}")
        if self.engine != "simulate" and self.scenario == "disturbance":
            raise InvalidInputError(
                "engine", self.engine, "'simulate' for the disturbance scenario", "the batched simulator has no kicks"
            )

    def _range(self, name: str, what: str, bounds: str, high: float) -> None:
        """Check and store the (low, high) field ``name``, 0 ≤ low ≤ high ≤ ``high``."""
        value = getattr(self, name)
        pair = _pair(name, value, f"a (low, high) {what}, 0 ≤ low ≤ high")
        for x in pair:
            _real(name, x, bounds, 0.0, high)
        if pair[0] > pair[1]:
            raise InvalidInputError(name, value, f"a (low, high) {what} with low ≤ high")
        object.__setattr__(self, name, tuple(float(x) for x in pair))

    @property
    def chunks(self) -> list[range]:
        """The run indices of each chunk, in order."""
        return [range(k, min(k + self.chunk_size, self.runs)) for k in range(0, self.runs, self.chunk_size)]

    def as_dict(self) -> dict[str, object]:
        """The settings as plain data (what the manifest keeps), tuples as lists."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


def _pair(name: str, value: object, expected: str) -> tuple[object, object]:
    if isinstance(value, str) or not isinstance(value, Sequence) or len(value) != 2:
        raise InvalidInputError(name, value, expected)
    return value[0], value[1]


def _parse_range(text: str, flag: str, expected: str) -> tuple[float, float]:
    parts = text.split(":")
    try:
        if len(parts) not in (1, 2):
            raise ValueError(text)
        values = [float(p) for p in parts]
    except ValueError:
        raise InvalidInputError(flag, text, expected) from None
    return (values[0], values[-1])


def parse_payload(text: str) -> tuple[float, float]:
    """``"LO:HI"`` (or one mass ``"M"``) [kg] → (low, high); InvalidInputError naming ``--payload``."""
    return _parse_range(text, "--payload", "a mass range LO:HI in kg, e.g. 0:0.5")


def parse_friction(text: str) -> tuple[float, float]:
    """``"LO:HI"`` (or one scale ``"S"``) of the real SCARA's friction → (low, high); errors name ``--friction``."""
    return _parse_range(text, "--friction", "a scale range LO:HI of the real SCARA's friction, e.g. 0:1")


def parse_controllers(text: str) -> tuple[str, ...]:
    """``"ctc,tsm,itsm,atsm"`` → catalogue names (any registered name or alias, any case).

    Raises:
        InvalidInputError: an unknown name, naming ``--controllers`` and listing the registered laws.
    """
    out = []
    for n in (n.strip() for n in text.split(",")):
        try:
            out.append(registry.resolve(n))
        except InvalidInputError:
            expected = f"comma-separated names among {list(registry.catalogue())}"
            raise InvalidInputError("--controllers", n, expected) from None
    return tuple(out)


__all__ = [
    "CONTROLLER_NAMES",
    "DEFAULT_CHUNK",
    "ENGINES",
    "MAX_CHUNK",
    "MAX_FRICTION",
    "MAX_DURATION",
    "MAX_PAYLOAD",
    "MAX_REDRAWS",
    "MAX_RUNS",
    "SCENARIOS",
    "Settings",
    "parse_controllers",
    "parse_friction",
    "parse_payload",
]
