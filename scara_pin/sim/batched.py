"""B SCARA plants under one control law, advanced together: the batched simulator.

:func:`simulate_batch` is :func:`~scara_pin.sim.simulator.simulate` for B plants at once, on
the closed-form dynamics (:mod:`scara_pin.sim.batched_dynamics`, one source with the
controllers' regressor) instead of Pinocchio, on one of two engines: numpy over B (the default,
joint-major (4, B) arrays, every batched law, no compilation and no extra dependency) or numba,
plant by plant over the cores (``engine="numba"``, :mod:`scara_pin.sim.batched_numba`, about 5×
faster: ``benchmarks/bench_batched.py``, docs/batched.md). The same sampled-data loop:
every ``dt`` the law (:mod:`scara_pin.sim.batched_control`) computes τ_k from the tick's state,
τ_k is held while ``substeps`` classical RK4 steps advance every plant's M q̈ + C q̇ + G +
τ_f(q̇) = τ, each plant with its own base parameters θ and friction (:class:`BatchPlants`; a
payload enters through θ, :meth:`BatchPlants.from_robots` of a
:func:`~scara_pin.sim.plants.scara_plant`).

Nothing is stored per tick: the metrics are accumulated on the fly (:mod:`scara_pin.sim.batched_metrics`):
the largest Cartesian error over each window, at the ticks (``signal="ticks"``) and between
them (``"continuous"``: 10 points a tick, the cubic Hermite dense output of
:mod:`scara_pin.sim.dense` on the same RK4 nodes, one extra derivative a tick), as
:func:`~scara_pin.sim.metrics.stationary_error` and friends compute them on a ``simulate``
result, and the largest |q_j − q_d,j| over the run.

Divergence is per plant: a joint error beyond ``max_error`` at a tick, a non-finite torque or
state, or a joint beyond its position limit at a substep's end is recorded for that plant (time,
joint, reason), its metrics become NaN, and its state is parked on the reference; the others go
on. Not modelled (use ``simulate``): kicks, torque disturbances, noise, encoders, delays, torque
limits, hard stops.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .._validation import real_array
from ..control.references import TabulatedReference, as_reference_point, reference_function
from ..exceptions import InvalidInputError
from ..model.friction import VELOCITY_SCALE, friction_parameters
from ..model.robot import Robot
from ..model.scara_ik import ScaraKinematics
from ..model.scara_regressor import COLUMNS
from . import batched_numba
from .batched_control import BatchedComputedTorque, BatchedTerminalSliding, batched_controller, nominal_theta
from .batched_dynamics import forward_dynamics
from .batched_metrics import MetricAccumulator, fine_schedule
from .dense import DEFAULT_FINE_POINTS, fine_reference
from .limits import position_limits
from .simulator import DEFAULT_SUBSTEPS, _max_error, _positive, _ticks

#: Most plants one batch may hold (a bound on the working arrays, which grow with B).
MAX_BATCH = 1_000_000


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
    theta_hat: np.ndarray | None = None


#: The default metric windows [s]: the paper's transient and stationary windows (sim.metrics).
DEFAULT_WINDOWS = {"transient": (0.0, 0.25), "stationary": (0.5, 3.0)}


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
    record: bool = False,
    engine: str = "numpy",
) -> BatchResult:
    """Run one control law on B plants along ``reference`` for ``duration`` seconds (module docstring).

    Args:
        plants: the B plants (:class:`BatchPlants`).
        controller: a single-run CTC, explicit TSM or adaptive TSM (its batched form,
            :func:`~scara_pin.sim.batched_control.batched_controller`).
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
        record: also keep every tick's configuration (``q_ticks``, N·B·4 floats: for checks).
        engine: ``"numpy"`` (every law) or ``"numba"`` (CTC with diagonal gains and K_i = 0,
            TSM and ATSM with diagonal K and K_l: :mod:`scara_pin.sim.batched_numba`, the extra
            ``fast``); the two agree to rounding.

    Returns:
        A :class:`BatchResult`.

    Raises:
        InvalidInputError: a bad argument, named (as ``simulate``'s checks, plus ``plants``,
            ``nominal``, ``windows``, ``fine_points``).
    """
    if not isinstance(plants, BatchPlants):
        raise InvalidInputError("plants", plants, "a BatchPlants (BatchPlants.from_robots or from_arrays)")
    law = batched_controller(controller)
    if not isinstance(nominal, Robot):
        raise InvalidInputError("nominal", nominal, "the nominal SCARA Robot (kinematics, joint limits)")
    nominal_theta(nominal, "nominal")
    kin = ScaraKinematics.from_robot(nominal)
    dt = _positive("dt", dt, "a finite number > 0 [s]")
    n_steps = _ticks(duration, dt)
    if not (isinstance(substeps, int | np.integer) and not isinstance(substeps, bool) and substeps >= 1):
        raise InvalidInputError("substeps", substeps, "an integer ≥ 1")
    if not (isinstance(fine_points, int | np.integer) and not isinstance(fine_points, bool) and fine_points >= 1):
        raise InvalidInputError("fine_points", fine_points, "an integer ≥ 1")
    m = int(fine_points)
    bound = _max_error(max_error, 4)[:, None]
    n = n_steps + 1
    b = plants.size
    qr, vr, ar = _reference_ticks(reference, dt, n)
    ts, t_fine = fine_schedule(dt, n, m)
    fq, _, _ = fine_reference(reference, t_fine, 4, 4)
    fq[::m] = qr
    acc = MetricAccumulator(kin, windows, ts, t_fine, fq, b, m, substeps, dt)
    x = np.concatenate((_state0("q0", q0, qr[0], b), _state0("v0", v0, vr[0], b)))
    stops = position_limits(nominal.model)
    lower = None if stops is None else np.array(stops.lower)[:, None]
    upper = None if stops is None else np.array(stops.upper)[:, None]
    if engine == "numba":
        batched_numba.check_law(law, record)
        return _run_numba(plants, law, x, (qr, vr, ar), acc, kin, bound, (lower, upper), (substeps, m), dt)
    if engine != "numpy":
        raise InvalidInputError("engine", engine, "'numpy' or 'numba'")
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
            tau = law.torque(x[:4], x[4:], qd, vd, ad)
            bad_tau = ~np.isfinite(tau)
            if bad_tau.any():
                fail(bad_tau.any(axis=0), t, bad_tau, "non-finite torque", k)
                tau[:, ~alive] = 0.0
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
    cont, tick, joint = acc.results(alive)
    law_hat = getattr(law, "theta_hat", None)  # (11, B) of an adaptive law
    return BatchResult(
        controller=law.name,
        windows=dict(acc.windows),
        continuous=cont,
        ticks=tick,
        max_joint_error=joint,
        diverged=~alive,
        divergence_time=div_t,
        divergence_joint=div_j,
        divergence_reason=div_why.astype(str),
        q_final=np.where(alive[:, None], x[:4].T, np.nan),
        v_final=np.where(alive[:, None], x[4:].T, np.nan),
        q_ticks=rec,
        theta_hat=None if law_hat is None else np.where(alive[:, None], law_hat.T, np.nan),
    )


def _run_numba(
    plants: BatchPlants,
    law: BatchedComputedTorque | BatchedTerminalSliding,
    x: np.ndarray,
    refs: tuple[np.ndarray, ...],
    acc: MetricAccumulator,
    kin: ScaraKinematics,
    bound: np.ndarray,
    limits: tuple[np.ndarray | None, np.ndarray | None],
    steps: tuple[int, int],
    dt: float,
) -> BatchResult:
    """:func:`simulate_batch` on the compiled engine (:mod:`scara_pin.sim.batched_numba`)."""
    c = np.ascontiguousarray
    out = batched_numba.run(plants, law, x, refs, acc, kin, bound, limits, steps, dt)
    cont, tick, joint, final, when, codes, theta_hat = out
    names = list(acc.windows)
    return BatchResult(
        controller=law.name,
        windows=dict(acc.windows),
        continuous={k: cont[i] for i, k in enumerate(names)},
        ticks={k: tick[i] for i, k in enumerate(names)},
        max_joint_error=c(joint.T),
        diverged=codes[0] > 0,
        divergence_time=when,
        divergence_joint=codes[1],
        divergence_reason=np.array(batched_numba.REASONS, dtype=str)[codes[0]],
        q_final=c(final[:4].T),
        v_final=c(final[4:].T),
        theta_hat=None if theta_hat is None else c(theta_hat.T),
    )


__all__ = ["BatchPlants", "BatchResult", "simulate_batch"]
