"""B SCARA plants under one control law, advanced together: the batched simulator.

:func:`simulate_batch` is :func:`~scara_pin.sim.simulator.simulate` for B plants at once, on
the closed-form dynamics (:mod:`scara_pin.batch.dynamics`, one source with the
controllers' regressor) instead of Pinocchio, on one of two engines: numpy over B (the default,
joint-major (4, B) arrays, every batched law, no compilation and no extra dependency) or numba,
plant by plant over the cores (``engine="numba"``, :mod:`scara_pin.batch.numba_engine`, about 5×
faster: ``benchmarks/bench_batched.py``, docs/batched.md). The same sampled-data loop:
every ``dt`` the law (:mod:`scara_pin.batch.control`) computes τ_k from the tick's state,
τ_k is held while ``substeps`` classical RK4 steps advance every plant's M q̈ + C q̇ + G +
τ_f(q̇) = τ, each plant with its own base parameters θ and friction (:class:`BatchPlants`; a
payload enters through θ, :meth:`BatchPlants.from_robots` of a
:func:`~scara_pin.sim.plants.scara_plant`).

Nothing is stored per tick: the metrics are accumulated on the fly (:mod:`scara_pin.batch.metrics`):
the largest Cartesian error over each window, at the ticks (``signal="ticks"``) and between
them (``"continuous"``: 10 points a tick, the cubic Hermite dense output of
:mod:`scara_pin.sim.dense` on the same RK4 nodes, one extra derivative a tick), as
:func:`~scara_pin.sim.metrics.stationary_error` and friends compute them on a ``simulate``
result, and the largest |q_j − q_d,j| over the run.

Divergence is per plant: a joint error beyond ``max_error`` at a tick, a non-finite torque or
state, or a joint beyond its position limit at a substep's end is recorded for that plant (time,
joint, reason), its metrics become NaN, and its state is parked on the reference; the others go
on.

Modelled as ``simulate`` models them: measurement noise, one seeded generator a plant
(:class:`BatchNoise`), and torque saturation (``torque_limit``).
Optional outputs: each plant's settling time (``settle_tolerance``) and the tick torques from a
time on (``torque_from``, for the chattering metrics). Not modelled (use ``simulate``): kicks,
torque disturbances, encoders, delays, hard stops.

The inputs and the output: :class:`BatchPlants` holds the B plants joint-major (base parameters
θ and friction), :class:`BatchNoise` the measurement noise of each plant (one seeded generator a
plant, drawn as ``simulate`` draws it, so that plant b under ``BatchNoise`` sees the noise a
``simulate`` run with ``MeasurementNoise(q_std, v_std, seeds[b])`` sees), :class:`BatchResult`
the metrics and divergences of a run.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from .._validation import integer_at_least, real_array, real_scalar
from ..control.references import TabulatedReference, as_reference_point, reference_function
from ..exceptions import InvalidInputError, RunLimitError
from ..model.friction import VELOCITY_SCALE, friction_parameters
from ..model.robot import Robot, as_robot
from ..model.scara_ik import ScaraKinematics
from ..model.scara_regressor import COLUMNS
from ..sim.actuators import torque_limit as checked_torque_limit
from ..sim.dense import DEFAULT_FINE_POINTS, fine_reference
from ..sim.disturbances import _std, noise_std
from ..sim.limits import position_limits
from ..sim.metrics import SETTLED_HOLD
from ..sim.simulator import DEFAULT_SUBSTEPS, MAX_OUTPUT_BYTES, MAX_SUBSTEPS, _max_error, _positive, _ticks
from . import numba_engine
from .control import batched_controller, nominal_theta
from .dynamics import forward_dynamics
from .metrics import MetricAccumulator, fine_schedule

#: The default metric windows [s]: the paper's transient and stationary windows (sim.metrics).
DEFAULT_WINDOWS = {"transient": (0.0, 0.25), "stationary": (0.5, 3.0)}

#: Most plants one batch may hold (a bound on the working arrays, which grow with B).
MAX_BATCH = 1_000_000

#: Most fine (between-the-ticks) points a period (the default is 10; ``simulate``'s output
#: rate is bounded by its output memory instead).
MAX_FINE_POINTS = 1000

#: Most work one batch may do: plants × ticks × substeps (the compiled engine does about 2·10⁶
#: plant-ticks a second at the default 2 substeps on 2 cores, docs/batched.md: 10¹⁰ is about 40
#: minutes there, and ten times that on the numpy engine). A study splits its plants into
#: chunks, each one batch, so the bound is on a chunk.
MAX_BATCH_WORK = 10_000_000_000

#: Most bytes of the arrays one batch allocates in proportion to its ticks (the reference, the
#: fine grid, the noise, the torque and tick records; :func:`batch_bytes`): simulate's bound.
MAX_BATCH_BYTES = MAX_OUTPUT_BYTES


@dataclass(frozen=True, slots=True)
class BatchPlants:
    """B SCARA plants: base parameters and joint friction, joint-major.

    Attributes:
        theta: base parameters θ, (11, B), :data:`~scara_pin.model.scara_regressor.COLUMNS`
            [kg·m² (ZZ*, Ia2, Ia3), kg·m (MX*, MY*), kg (Ia4, M4)].
        viscous: F_v (4, B) [N·m·s/rad ×3, N·s/m].
        coulomb: F_c (4, B) [N·m ×3, N] (the law τ_f = F_v q̇ + F_c tanh(q̇/v_s), :mod:`scara_pin.model.friction`).
    """

    theta: np.ndarray
    viscous: np.ndarray
    coulomb: np.ndarray

    @property
    def size(self) -> int:
        """B, the number of plants."""
        return self.theta.shape[1]

    @classmethod
    def from_arrays(
        cls, theta: ArrayLike, viscous: ArrayLike | None = None, coulomb: ArrayLike | None = None
    ) -> BatchPlants:
        """Plants from per-plant rows: θ (B, 11), F_v and F_c (B, 4) or None (no friction).

        Units as the attributes. Raises InvalidInputError naming the argument for a wrong shape,
        a non-finite entry, B outside 1 … :data:`MAX_BATCH`, or a negative friction coefficient.
        """
        th = _rows("theta", theta, len(COLUMNS))
        b = th.shape[0]
        fv = np.zeros((b, 4)) if viscous is None else _rows("viscous", viscous, 4, b)
        fc = np.zeros((b, 4)) if coulomb is None else _rows("coulomb", coulomb, 4, b)
        for name, arr in (("viscous", fv), ("coulomb", fc)):
            if np.any(arr < 0):
                raise InvalidInputError(name, arr, "friction coefficients ≥ 0")
        return cls(np.ascontiguousarray(th.T), np.ascontiguousarray(fv.T), np.ascontiguousarray(fc.T))

    @classmethod
    def from_robots(cls, robots: Sequence[Robot]) -> BatchPlants:
        """Plants from SCARA Robots (e.g. :func:`~scara_pin.sim.plants.scara_plant`, payload included).

        θ from each robot's ``parameters``, friction from its ``model.damping`` / ``model.friction``.
        Raises InvalidInputError naming ``robots`` for something that is not a closed-form SCARA.
        """
        if isinstance(robots, Robot) or not isinstance(robots, Sequence) or not robots:
            raise InvalidInputError("robots", robots, "a non-empty sequence of SCARA Robots")
        rows, frictions = [], []
        for i, robot in enumerate(robots):
            if not isinstance(robot, Robot):
                raise InvalidInputError(f"robots[{i}]", robot, "a SCARA Robot")
            rows.append(nominal_theta(robot, f"robots[{i}]")[:, 0])
            frictions.append(friction_parameters(robot))
        f = np.array(frictions)
        return cls.from_arrays(np.array(rows), f[:, :4], f[:, 4:])


@dataclass(frozen=True, slots=True)
class BatchNoise:
    """White Gaussian noise on what the law measures, one generator per plant (module docstring).

    Attributes:
        q_std: standard deviation on q, (4,) [rad | m], finite ≥ 0.
        v_std: standard deviation on q̇, (4,) [rad/s | m/s], finite ≥ 0.
        seeds: each plant's generator seed, (B,) integers ≥ 0 (``numpy.random.default_rng``).

    Plant b's tick k adds ``q_std * z[k, :4]`` to q and ``v_std * z[k, 4:]`` to q̇, z =
    ``default_rng(seeds[b]).standard_normal((N, 8))``: q's four draws, then q̇'s, tick after
    tick, the order of :func:`~scara_pin.sim.sensors.measurement`.
    """

    q_std: np.ndarray
    v_std: np.ndarray
    seeds: tuple[int, ...]

    @classmethod
    def from_std(
        cls, q_std: float | Sequence[float], v_std: float | Sequence[float], seeds: Sequence[int]
    ) -> BatchNoise:
        """Noise of standard deviations ``q_std``, ``v_std`` (scalars or (4,)) and one seed a plant.

        Raises InvalidInputError naming the argument for a negative or non-finite deviation, a
        wrong shape, or a seed that is not an integer ≥ 0.
        """
        q = noise_std("q_std", _std("q_std", q_std), 4)
        v = noise_std("v_std", _std("v_std", v_std), 4)
        if isinstance(seeds, str | bytes) or not isinstance(seeds, Sequence | np.ndarray) or len(seeds) == 0:
            raise InvalidInputError("seeds", seeds, "a non-empty sequence of generator seeds, integers ≥ 0")
        for i, s in enumerate(seeds):
            if isinstance(s, bool) or not isinstance(s, numbers.Integral) or s < 0:
                raise InvalidInputError(f"seeds[{i}]", s, "a generator seed, an integer ≥ 0")
        return cls(np.array(q, float), np.array(v, float), tuple(int(s) for s in seeds))

    @property
    def size(self) -> int:
        """B, the number of plants."""
        return len(self.seeds)

    def samples(self, ticks: int) -> np.ndarray:
        """The noise of ``ticks`` ticks, (B, ticks, 8): q's [rad | m] then q̇'s [rad/s | m/s]."""
        out = np.empty((self.size, ticks, 8))
        for b, seed in enumerate(self.seeds):
            z = np.random.default_rng(seed).standard_normal((ticks, 8))
            out[b, :, :4] = self.q_std * z[:, :4]
            out[b, :, 4:] = self.v_std * z[:, 4:]
        return out


def _rows(name: str, value: object, width: int, count: int | None = None) -> np.ndarray:
    expected = f"a finite ({'B' if count is None else count}, {width}) array"
    arr = real_array(name, value, expected)
    if arr.ndim != 2 or arr.shape[1] != width or (count is not None and arr.shape[0] != count):
        raise InvalidInputError(name, f"shape {arr.shape}", expected)
    if not 1 <= arr.shape[0] <= MAX_BATCH:
        raise InvalidInputError(name, f"{arr.shape[0]} plants", f"1 … {MAX_BATCH} plants")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(name, arr, expected, "non-finite entries")
    return arr


@dataclass(frozen=True, slots=True)
class BatchResult:
    """What :func:`simulate_batch` keeps of B runs: metrics and divergences, per plant.

    Attributes:
        controller: the law's name.
        windows: the metric windows by name, (start, stop) [s].
        continuous: by window name, the largest ‖x − x_ref‖ between the ticks, (B,) [m] (NaN: diverged).
        ticks: the same at the ticks, (B,) [m].
        max_joint_error: the largest |q_j − q_d,j| over the run between the ticks, (B, 4) [rad | m].
        diverged: (B,) bool.
        divergence_time: (B,) [s], NaN where none.
        divergence_joint: (B,) joint index, −1 where none (or unknown).
        divergence_reason: (B,) str, "" where none.
        q_final, v_final: the last tick's state, (B, 4) [rad | m], [rad/s | m/s].
        q_ticks: with ``record=True`` every tick's configuration, (N, B, 4) [rad | m]; else None.
        settling_time: with ``settle_tolerance``, each plant's
            :func:`~scara_pin.sim.metrics.settling_time` of the continuous signal, (B,) [s]
            (inf: never; NaN: diverged); else None.
        tau_ticks: with ``torque_from``, the torque held over each tick from that time on,
            (N', B, 4) [N·m | N] (the tick record the chattering metrics of
            :mod:`scara_pin.sim.chatter` read; NaN after a plant diverged); else None.
        theta_hat: an adaptive law's final estimate θ̂ (after the last tick's update), (B, 11)
            [units of θ], NaN for a diverged plant; None for the other laws.
    """

    controller: str
    windows: dict[str, tuple[float, float]]
    continuous: dict[str, np.ndarray]
    ticks: dict[str, np.ndarray]
    max_joint_error: np.ndarray
    diverged: np.ndarray
    divergence_time: np.ndarray
    divergence_joint: np.ndarray
    divergence_reason: np.ndarray
    q_final: np.ndarray
    v_final: np.ndarray
    q_ticks: np.ndarray | None = None
    settling_time: np.ndarray | None = None
    tau_ticks: np.ndarray | None = None
    theta_hat: np.ndarray | None = None


def _reference_ticks(reference: object, dt: float, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q_d, q̇_d, q̈_d) at the n ticks, each (n, 4), as ``simulate`` reads them."""
    if isinstance(reference, TabulatedReference) and len(reference.t) >= n and abs(reference.dt - dt) <= 1e-12 * dt:
        return (np.array(reference.q[:n], float), np.array(reference.v[:n], float), np.array(reference.a[:n], float))
    fn = reference_function(reference)
    points = [as_reference_point(fn(float(t)), 4, 4, float(t)) for t in dt * np.arange(n)]
    return tuple(np.array([getattr(p, f) for p in points]) for f in "qva")


def _state0(name: str, value: ArrayLike | None, default: np.ndarray, b: int) -> np.ndarray:
    """An initial q or q̇ as (4, B): None (the reference's), (4,) for every plant, or (B, 4)."""
    if value is None:
        return np.repeat(default[:, None], b, axis=1)
    arr = real_array(name, value, f"a finite (4,) or ({b}, 4) array")
    if arr.shape == (4,):
        arr = np.repeat(arr[None], b, axis=0)
    if arr.shape != (b, 4) or not np.all(np.isfinite(arr)):
        raise InvalidInputError(name, f"shape {arr.shape}", f"a finite (4,) or ({b}, 4) array")
    return np.ascontiguousarray(arr.T)


def _extras(
    b: int, n: int, ts: np.ndarray, nominal: Robot, options: tuple[object, object, object, object]
) -> tuple[np.ndarray | None, int | None, float | None, np.ndarray | None]:
    """The optional paths, checked.

    Returns (noise (B, n, 8) or None, first recorded tick or None, settling tolerance [m] or
    None, torque limits (4,) [N·m | N] or None).
    """
    noise, torque_from, settle_tolerance, torque_limit = options
    samples = None
    if noise is not None:
        if not isinstance(noise, BatchNoise):
            raise InvalidInputError("noise", noise, "None or a BatchNoise (BatchNoise.from_std)")
        if noise.size != b:
            raise InvalidInputError("noise", f"{noise.size} seeds", f"one seed per plant, {b}")
        samples = noise.samples(n)
    first = None
    if torque_from is not None:
        start = real_scalar("torque_from", torque_from, "a time within the run [s]")
        inside = np.flatnonzero(ts >= start - 1e-12)
        if not (math.isfinite(start) and inside.size):
            raise InvalidInputError("torque_from", torque_from, f"a time within the run [0, {ts[-1]:g}] s")
        first = int(inside[0])
    tol = None
    if settle_tolerance is not None:
        tol = real_scalar("settle_tolerance", settle_tolerance, "a tolerance > 0 [m]")
        if not (math.isfinite(tol) and tol > 0):
            raise InvalidInputError("settle_tolerance", settle_tolerance, "a finite tolerance > 0 [m]")
    limit = None if torque_limit is None else checked_torque_limit(nominal, torque_limit)
    return samples, first, tol, limit


def simulate_batch(
    plants: BatchPlants,
    controller: object,
    reference: object,
    *,
    duration: float,
    nominal: Robot,
    q0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    dt: float = 1e-3,
    substeps: int = DEFAULT_SUBSTEPS,
    max_error: float | Sequence[float] = 1.0,
    windows: Mapping[str, tuple[float, float]] = DEFAULT_WINDOWS,
    fine_points: int = DEFAULT_FINE_POINTS,
    noise: BatchNoise | None = None,
    torque_limit: object = None,
    settle_tolerance: float | None = None,
    torque_from: float | None = None,
    record: bool = False,
    engine: str = "numpy",
) -> BatchResult:
    """Run one control law on B plants along ``reference`` for ``duration`` seconds (module docstring).

    Args:
        plants: the B plants (:class:`BatchPlants`).
        controller: a single-run CTC, explicit, implicit or adaptive TSM with a batched form
            (:func:`~scara_pin.batch.control.batched_controller`).
        reference: as ``simulate``'s (t [s] → (q_d, q̇_d, q̈_d)), evaluable between the ticks.
        duration: simulated time [s], a whole number ≥ 1 of ``dt``.
        nominal: the SCARA whose kinematics (tool positions) and joint limits the plants share.
        q0: initial configuration (4,) or (B, 4) [rad | m]; default the reference's q_d(0).
        v0: initial velocity (4,) or (B, 4) [rad/s | m/s]; default q̇_d(0).
        dt: the controller's period [s] (zero-order hold).
        substeps: RK4 steps a period (≥ 1).
        max_error: bound on |q_i − q_d,i| [rad | m], scalar or (4,), > 0.
        windows: the metric windows by name, (start, stop) [s], each overlapping the run.
        fine_points: points a tick of the continuous signal (≥ 1; ``simulate``'s 10).
        noise: measurement noise on what the law reads, one seed a plant (:class:`BatchNoise`;
            plant b's equals ``simulate``'s with ``MeasurementNoise(q_std, v_std, seeds[b])``).
        torque_limit: None, an (4,) array of limits > 0 [N·m | N], or
            :attr:`~scara_pin.sim.actuators.TorqueLimit.MODEL` (the nominal's effort limits):
            the law's torque clipped to ±limit, as ``simulate``'s ``torque_limit``.
        settle_tolerance: also give each plant's settling time to this tolerance [m]
            (``settling_time``, :func:`~scara_pin.sim.metrics.settling_time` of the continuous signal).
        torque_from: also keep the torque of every tick from this time on [s] (``tau_ticks``,
            N'·B·4 floats: what the chattering metrics read).
        record: also keep every tick's configuration (``q_ticks``, N·B·4 floats: for checks).
        engine: ``"numpy"`` (every law) or ``"numba"`` (:mod:`scara_pin.batch.numba_engine`,
            the extra ``fast``, the laws :func:`~scara_pin.batch.numba_engine.check_law`
            accepts); the two agree to rounding.

    Returns:
        A :class:`BatchResult`.

    Raises:
        InvalidInputError: a bad argument, named (as ``simulate``'s checks, plus ``plants``,
            ``nominal``, ``windows``, ``fine_points``, ``noise``, ``settle_tolerance``, ``torque_from``).
        RunLimitError: the batch is beyond a bound on its substeps, fine points, work or memory
            (:func:`check_batch`), refused before it starts.
    """
    as_robot("nominal", nominal, "the nominal SCARA (kinematics, joint limits)")
    if not isinstance(plants, BatchPlants):
        raise InvalidInputError("plants", plants, "a BatchPlants (BatchPlants.from_robots or from_arrays)")
    law = batched_controller(controller)
    nominal_theta(nominal, "nominal")
    kin = ScaraKinematics.from_robot(nominal)
    dt = _positive("dt", dt, "a finite number > 0 [s]")
    n_steps = _ticks(duration, dt)
    substeps = integer_at_least("substeps", substeps, 1)
    m = integer_at_least("fine_points", fine_points, 1)
    if engine not in ("numpy", "numba"):
        raise InvalidInputError("engine", engine, "'numpy' or 'numba'")
    check_batch(plants.size, n_steps, substeps, m, duration, (noise is not None, torque_from is not None, record))
    bound = _max_error(max_error, 4)[:, None]
    n = n_steps + 1
    b = plants.size
    qr, vr, ar = _reference_ticks(reference, dt, n)
    ts, t_fine = fine_schedule(dt, n, m)
    fq, _, _ = fine_reference(reference, t_fine, 4, 4)
    fq[::m] = qr
    samples, first, tol, limit = _extras(b, n, ts, nominal, (noise, torque_from, settle_tolerance, torque_limit))
    acc = MetricAccumulator(kin, windows, ts, t_fine, fq, b, m, substeps, dt, tol)
    x = np.concatenate((_state0("q0", q0, qr[0], b), _state0("v0", v0, vr[0], b)))
    stops = position_limits(nominal.model)
    lower = None if stops is None else np.array(stops.lower)[:, None]
    upper = None if stops is None else np.array(stops.upper)[:, None]
    run = _Run(plants, law, (qr, vr, ar), acc, bound, (lower, upper), (substeps, m), dt, samples, first, limit)
    if engine == "numba":
        numba_engine.check_law(law, record)
        return _run_numba(run, x, kin)
    return _run_numpy(run, x, record)


def batch_bytes(b: int, n_steps: int, m: int, kept: tuple[bool, bool, bool]) -> int:
    """The bytes of the arrays a batch allocates in proportion to its ticks (:data:`MAX_BATCH_BYTES`).

    Args:
        b: plants.
        n_steps: periods.
        m: fine points a period.
        kept: (measurement noise, a torque record, a record of the ticks' configurations).

    Returns:
        The reference at the ticks (3 × 4 floats a tick) and on the fine grid (q_d and x_d, 7
        floats a fine point, with the grid's times and Hermite weights, 6 more), then per plant
        and tick the noise (8 floats), the torque record (4) and the tick record (4) when kept.
    """
    n = n_steps + 1
    per_tick_and_plant = 8 * kept[0] + 4 * kept[1] + 4 * kept[2]
    return 8 * (12 * n + 13 * n_steps * m + n + per_tick_and_plant * n * b)


def check_batch(b: int, n_steps: int, substeps: int, m: int, duration: object, kept: tuple[bool, bool, bool]) -> None:
    """RunLimitError unless a batch is within its bounds, before anything is allocated or run.

    The bounds: ``sim.simulator.MAX_SUBSTEPS``, :data:`MAX_FINE_POINTS`, :data:`MAX_BATCH_WORK`
    and :data:`MAX_BATCH_BYTES`; :func:`simulate_batch` calls it. B ≤ :data:`MAX_BATCH` and the
    ticks ≤ ``sim.simulator.MAX_TICKS`` are checked where they are read.

    Args:
        b: plants.
        n_steps: periods.
        substeps: RK4 steps a period.
        m: fine points a period.
        duration: the caller's ``duration`` [s], for the messages.
        kept: as :func:`batch_bytes`.

    Raises:
        RunLimitError: naming the argument, the bound and how much the batch asks for.
    """
    if substeps > MAX_SUBSTEPS:
        raise RunLimitError("substeps", substeps, "substeps", substeps, MAX_SUBSTEPS, "RK4 steps a controller period")
    if m > MAX_FINE_POINTS:
        raise RunLimitError("fine_points", m, "fine points", m, MAX_FINE_POINTS, "points between two ticks")
    work = b * n_steps * substeps
    if work > MAX_BATCH_WORK:
        detail = f"plants × ticks × substeps = {b} × {n_steps} × {substeps}; split the plants into batches"
        raise RunLimitError("plants, duration, substeps", (b, duration, substeps), "work", work, MAX_BATCH_WORK, detail)
    total = batch_bytes(b, n_steps, m, kept)
    if total > MAX_BATCH_BYTES:
        what = ", ".join(name for name, on in zip(("noise", "torque_from", "record"), kept, strict=True) if on)
        detail = f"{b} plants, {n_steps + 1} ticks, {m} fine points a tick" + (
            f"; kept per plant: {what}" if what else ""
        )
        raise RunLimitError("plants, duration", (b, duration), "bytes", total, MAX_BATCH_BYTES, detail)


class _Run(NamedTuple):
    """What both engines take: the checked arguments of :func:`simulate_batch`."""

    plants: BatchPlants
    law: object
    refs: tuple[np.ndarray, np.ndarray, np.ndarray]
    acc: MetricAccumulator
    bound: np.ndarray
    limits: tuple[np.ndarray | None, np.ndarray | None]
    steps: tuple[int, int]
    dt: float
    noise: np.ndarray | None
    first: int | None
    torque_limit: np.ndarray | None


def _result(run: _Run, alive: np.ndarray, divergence: tuple, x: np.ndarray, **extra: object) -> BatchResult:
    """The :class:`BatchResult` of either engine; settling times from the accumulator."""
    acc = run.acc
    cont, tick, joint = acc.results(alive)
    when, joint_index, why = divergence
    return BatchResult(
        controller=run.law.name,
        windows=dict(acc.windows),
        continuous=cont,
        ticks=tick,
        max_joint_error=joint,
        diverged=~alive,
        divergence_time=when,
        divergence_joint=joint_index,
        divergence_reason=why,
        q_final=np.where(alive[:, None], x[:4].T, np.nan),
        v_final=np.where(alive[:, None], x[4:].T, np.nan),
        settling_time=None if acc.tolerance is None else acc.settling(alive, SETTLED_HOLD),
        **extra,
    )


def _run_numpy(run: _Run, x: np.ndarray, record: bool) -> BatchResult:
    """:func:`simulate_batch` on the numpy engine: every plant's arithmetic as one array operation."""
    plants, law, acc, bound, dt = run.plants, run.law, run.acc, run.bound, run.dt
    qr, vr, ar = run.refs
    lower, upper = run.limits
    substeps, _ = run.steps
    n, b = len(qr), plants.size
    ts = acc.ts
    th, fv, fc = plants.theta, plants.viscous, plants.coulomb
    frictionless = not (fv.any() or fc.any())
    inv_vs = 1.0 / VELOCITY_SCALE

    def deriv(x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        v = x[4:]
        applied = tau if frictionless else tau - (fv * v + fc * np.tanh(v * inv_vs))
        return np.concatenate((v, forward_dynamics(x[:4], v, applied, th)))

    h = dt / substeps
    half_h, sixth_h = 0.5 * h, h / 6.0
    div_t = np.full(b, math.nan)
    div_j = np.full(b, -1)
    div_why = np.full(b, "", dtype=object)
    alive = np.ones(b, bool)
    nodes_x = np.empty((substeps + 1, 8, b))
    nodes_f = np.empty((substeps + 1, 8, b))

    def fail(bad: np.ndarray, t: float, joints: np.ndarray | None, why: str, k: int) -> None:
        """Record the newly failed plants ``bad`` (B,) at t; park them on the reference of tick k."""
        new = bad & alive
        if not new.any():
            return
        div_t[new] = t
        if joints is not None:
            div_j[new] = np.argmax(joints[:, new], axis=0)
        div_why[new] = why
        alive[new] = False
        x[:4, new] = qr[k][:, None]
        x[4:, new] = vr[k][:, None]

    rec = np.empty((n, b, 4)) if record else None
    taus = None if run.first is None else np.full((n - run.first, b, 4), np.nan)
    lim = None if run.torque_limit is None else run.torque_limit[:, None]
    noise = None if run.noise is None else np.ascontiguousarray(np.moveaxis(run.noise, 0, 2))  # (n, 8, B)
    law.reset(b)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        for k in range(n):
            t = float(ts[k])
            qd, vd, ad = qr[k][:, None], vr[k][:, None], ar[k][:, None]
            beyond = ~(np.abs(x[:4] - qd) <= bound)  # NaN is beyond too
            if beyond.any():
                fail(beyond.any(axis=0), t, beyond, "joint error beyond max_error", k)
            if rec is not None:
                rec[k] = x[:4].T
            if noise is None:
                tau = law.torque(x[:4], x[4:], qd, vd, ad)
            else:
                tau = law.torque(x[:4] + noise[k, :4], x[4:] + noise[k, 4:], qd, vd, ad)
            if lim is not None:
                tau = np.minimum(np.maximum(tau, -lim), lim)  # as simulate: NaN stays NaN
            stuck = getattr(law, "unconverged", None)  # the implicit law's per-plant solver failures
            if stuck is not None and stuck.any():
                fail(stuck, t, None, "implicit step did not converge", k)
            bad_tau = ~np.isfinite(tau)
            if bad_tau.any():
                fail(bad_tau.any(axis=0), t, bad_tau, "non-finite torque", k)
                tau[:, ~alive] = 0.0
            if taus is not None and k >= run.first:
                taus[k - run.first] = np.where(alive, tau, np.nan).T
            if k == n - 1:
                acc.last(x[:4])
                break
            for i in range(substeps):
                k1 = deriv(x, tau)
                nodes_x[i], nodes_f[i] = x, k1
                k2 = deriv(x + half_h * k1, tau)
                k3 = deriv(x + half_h * k2, tau)
                k4 = deriv(x + h * k3, tau)
                x = x + sixth_h * (k1 + k4 + 2.0 * (k2 + k3))
                if lower is not None:
                    out = (x[:4] < lower) | (x[:4] > upper)
                    if out.any():  # a non-finite state is reported as such, after the tick
                        out &= np.isfinite(x).all(axis=0)
                        fail(out.any(axis=0), t + (i + 1) * h, out, "joint beyond its position limit", k)
            bad_x = ~np.isfinite(x)
            if bad_x.any():
                fail(bad_x.any(axis=0), t + dt, bad_x[:4] | bad_x[4:], "non-finite plant state", k)
            nodes_x[substeps], nodes_f[substeps] = x, deriv(x, tau)
            acc.tick(k, nodes_x, nodes_f)
    if taus is not None:
        taus[:, ~alive] = np.nan
    law_hat = getattr(law, "theta_hat", None)  # (11, B) of an adaptive law
    theta_hat = None if law_hat is None else np.where(alive[:, None], law_hat.T, np.nan)
    return _result(run, alive, (div_t, div_j, div_why.astype(str)), x, q_ticks=rec, tau_ticks=taus, theta_hat=theta_hat)


def _run_numba(run: _Run, x: np.ndarray, kin: ScaraKinematics) -> BatchResult:
    """:func:`simulate_batch` on the compiled engine (:mod:`scara_pin.batch.numba_engine`)."""
    extras = (run.noise, run.first, run.acc.tolerance, run.torque_limit)
    outputs = numba_engine.run(
        run.plants, run.law, x, run.refs, run.acc, kin, run.bound, run.limits, run.steps, run.dt, extras
    )
    cont, tick, joint, final, when, codes, theta_hat, taus, last_above = outputs
    acc = run.acc
    for i, name in enumerate(acc.windows):
        acc.cont[name], acc.tick_max[name] = cont[i], tick[i]
    acc.joint = joint
    acc.last_above = last_above
    alive = codes[0] == 0
    why = np.array(numba_engine.REASONS, dtype=str)[codes[0]]
    extra = {} if taus is None else {"tau_ticks": np.moveaxis(taus, 1, 0)}
    if theta_hat is not None:
        extra["theta_hat"] = np.ascontiguousarray(theta_hat.T)
    return _result(run, alive, (when, codes[1], why), final, **extra)


__all__ = [
    "MAX_BATCH",
    "MAX_BATCH_BYTES",
    "MAX_BATCH_WORK",
    "MAX_FINE_POINTS",
    "BatchNoise",
    "BatchPlants",
    "BatchResult",
    "batch_bytes",
    "check_batch",
    "simulate_batch",
]
