"""Sampled-data simulation: a controller at a fixed period with zero-order hold on a plant.

The plant and the controller hold *separate* :class:`~scara_pin.model.robot.Robot` objects: the
plant may carry other parameters or a payload, the controller only ever sees its nominal model
and the (possibly noisy) measurement. Every ``dt`` (default 1 ms, the paper's) the controller
computes τ_k from (t_k, q_k, q̇_k, reference(t_k)); τ_k is held constant while the plant

    M(q) q̈ + C(q, q̇) q̇ + G(q) + τ_d(t) = τ                          (the paper's Eq. 1)

(plus the plant's joint friction τ_f(q̇), :mod:`scara_pin.model.friction`, when it has any)

is integrated over [t_k, t_k + dt] by ``substeps`` classical RK4 steps on Pinocchio's ABA
(configurations advanced with ``pin.integrate``, so free-flyer robots work too). The default
number of substeps is chosen by measurement (docs/controllers.md, ``benchmarks/bench_integrator.py``).

Divergence stops the run: a non-finite state or torque, or a joint error |q − q_d| beyond
``max_error``, raises :class:`~scara_pin.exceptions.SimulationDivergedError` with the time and
the joint. Floating-point overflow inside the loop raises no numpy warning: it shows up as a
non-finite state or torque, and that is the error.

Joint limits
------------
The plant's position limits are checked at the end of every RK4 substep and after every kick,
under a policy chosen by ``joint_limits`` (:mod:`scara_pin.sim.limits`: stop with an error by
default, a hard stop, or ignore them).

Resource bounds
---------------
Every knob that sets how much a run computes or keeps is bounded, and a run beyond a bound is
refused before anything is allocated or integrated, with a
:class:`~scara_pin.exceptions.RunLimitError` naming the argument and the bound:

- ticks: duration/dt ≤ :data:`MAX_TICKS`;
- ``substeps`` ≤ :data:`MAX_SUBSTEPS` (a substep of dt/1000; 10⁷ substeps on a one-tick run
  took over a minute);
- work: ticks × substeps × nv ≤ :data:`MAX_WORK` (one unit is about 15 µs on the SCARA: the
  largest run takes about an hour and a quarter);
- output memory: the records the run keeps (the ticks, and with ``output_rate`` the fine record
  and the RK4 nodes it is interpolated from; :func:`output_bytes`) ≤ :data:`MAX_OUTPUT_BYTES`,
  what :meth:`~scara_pin.sim.results.SimulationResult.load` reads by default (the run's peak is
  about twice its records, measured); ``output_rate="auto"`` records the ticks only rather than
  exceed it (the reason in ``meta["fine"]``), an explicit rate is refused;
- ``delay_ticks`` ≤ the run's ticks (a torque delayed beyond the run never acts; 10⁹ raised
  SystemError from ``deque``);
- ``meta``: :func:`~scara_pin.sim.results.check_meta` (a mapping of plain data strict JSON
  holds, bounded in depth and size), refused at once rather than when the result is saved.

:func:`check_run` is the same check for the other simulators
(:func:`~scara_pin.sim.elastic.simulate_elastic`).

Cost
----
Arguments are validated once, on entry; the loop then runs on the fast core: Pinocchio's ABA
(:mod:`scara_pin.model.dynamics`), RK4 on the stacked state x = (q, q̇) (for nq = nv, where
``pin.integrate`` is plain addition, one numpy operation per RK4 stage instead of two; the same
operations element by element, so the same bits), and per-tick checks that cost one finite sum
or a loop over a few floats; the joint at fault is looked for only after a check failed. A
:class:`~scara_pin.control.references.TabulatedReference` on the simulator's grid is validated
once and read by index; any other reference is called every tick and its output checked with
three finite sums. The controller's ``compute`` gets float64 arrays it need not re-check (the
:class:`~scara_pin.control.controller.Controller` contract). ``benchmarks/bench_core.py``
measures a tick against the Pinocchio calls it cannot avoid (1 RNEA + 4·substeps ABA).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from operator import le

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import as_array, as_vector, integer_at_least, is_finite_vector, real_array, real_scalar
from ..control.controller import Controller, ReferencePoint
from ..control.references import TabulatedReference, as_reference_point, reference_function
from ..exceptions import InvalidInputError, RunLimitError, ShapeError, SimulationDivergedError
from ..model.dynamics import aba
from ..model.friction import friction_meta, friction_torque, plant_friction
from ..model.robot import Robot, as_robot
from . import actuators
from .actuators import TorqueLimit
from .dense import fine_nodes, fine_steps, tool_positions, with_fine
from .disturbances import MeasurementNoise, PositionKick, checked_disturbance, checked_kicks
from .limits import JointLimits, check_start, position_limits
from .results import MAX_LOAD_BYTES, SimulationResult, check_meta
from .sensors import Encoder, measurement

log = logging.getLogger(__name__)

#: Plant RK4 steps per controller period (chosen by measurement, see docs/controllers.md).
DEFAULT_SUBSTEPS = 2

#: Most controller ticks one run may record: each costs (3 nq + 6 nv + 7) float64 (≈ 350 bytes
#: for the SCARA), so 1e7 ticks (2.8 hours at 1 ms) take ≈ 3.5 GB.
MAX_TICKS = 10_000_000

#: Most RK4 substeps a controller period (a substep of dt/1000; the reference runs of
#: docs/controllers.md use 32, and RK4 at 1 ms is at rounding well before 1000).
MAX_SUBSTEPS = 1000

#: Most work one run may do: ticks × substeps × nv (about 15 µs a unit on the SCARA, measured:
#: 3e8 units is about 75 minutes; the default 2 substeps allow the SCARA MAX_TICKS ticks).
MAX_WORK = 300_000_000

#: Most bytes the records of one run may take (:func:`output_bytes`): what
#: :meth:`~scara_pin.sim.results.SimulationResult.load` reads by default. The run's peak is
#: about twice this (measured with tracemalloc: 1.5 to 2.6 times).
MAX_OUTPUT_BYTES = MAX_LOAD_BYTES

#: Relative tolerance on ``duration`` being a whole number of periods ``dt``.
GRID_TOLERANCE = 1e-9


def simulate(
    plant: Robot,
    controller: Controller,
    reference: object,
    *,
    duration: float,
    q0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    dt: float = 1e-3,
    substeps: int = DEFAULT_SUBSTEPS,
    torque_disturbance: Callable[[float], np.ndarray] | None = None,
    kicks: Sequence[PositionKick] = (),
    noise: MeasurementNoise | None = None,
    torque_limit: TorqueLimit | Sequence[float] | np.ndarray | None = None,
    encoder: Encoder | None = None,
    delay_ticks: int = 0,
    max_error: float | Sequence[float] = 1.0,
    joint_limits: JointLimits = JointLimits.RAISE,
    meta: dict | None = None,
    output_rate: float | str | None = "auto",
) -> SimulationResult:
    """Run ``controller`` on ``plant`` along ``reference`` for ``duration`` seconds.

    Args:
        plant: the simulated robot (true parameters, payload).
        controller: a :class:`~scara_pin.control.Controller`; it is reset first.
        reference: t [s] → ReferencePoint or (q_d, q̇_d, q̈_d), or an object with ``evaluate(t)``.
        duration: simulated time [s], a whole number ≥ 1 of periods ``dt`` (within 1e-9
            relative), at most :data:`MAX_TICKS` of them; N = duration/dt + 1 samples. With
            ``substeps`` and the plant's nv it is bounded by :data:`MAX_WORK` and
            :data:`MAX_OUTPUT_BYTES` (module docstring).
        q0: initial plant configuration, shape (nq,) [rad | m]; default the reference's q_d(0)
            (a perfect start).
        v0: initial plant velocity, shape (nv,) [rad/s | m/s]; default the reference's q̇_d(0).
        dt: controller sampling period [s] (zero-order hold).
        substeps: RK4 steps of the plant per period, 1 … :data:`MAX_SUBSTEPS`.
        torque_disturbance: τ_d(t) [N·m | N] of Eq. (1), shape (nv,), subtracted from τ; called
            at every RK4 stage, its output checked (shape, finiteness) each time.
        kicks: position disturbances of the plant (:class:`~scara_pin.sim.disturbances.PositionKick`).
        noise: measurement noise (:class:`~scara_pin.sim.disturbances.MeasurementNoise`), seeded.
        torque_limit: None (no limit), :attr:`TorqueLimit.MODEL` (the URDF effort limits) or
            (nv,) [N·m | N]; τ is clipped to ±limit. Strings are not accepted (the former
            ``"model"`` is :attr:`TorqueLimit.MODEL`).
        encoder: quantised positions and the velocity estimated from them
            (:class:`~scara_pin.sim.sensors.Encoder`), or None (the exact state).
        delay_ticks: periods d ≥ 0 between a measurement and its torque: τ_k acts over
            [t_{k+d}, t_{k+d+1}) (:mod:`scara_pin.sim.actuators`); ``tau`` records the applied one.
            At most the run's ticks (duration/dt).
        max_error: bound on |q_i − q_d,i| [rad | m], scalar or (nv,), each > 0 (inf: no
            bound); beyond it the run stops.
        joint_limits: what to do at a joint beyond its URDF position limit (:class:`JointLimits`,
            module docstring); recorded in the result's ``meta``.
        meta: plain data stored in the result: a mapping that strict JSON holds, at most
            :data:`~scara_pin.sim.results.MAX_META_DEPTH` deep and
            :data:`~scara_pin.sim.results.MAX_META_BYTES` long
            (:func:`~scara_pin.sim.results.check_meta`), or None.
        output_rate: the plant between the ticks, in the result's ``fine``
            (:mod:`scara_pin.sim.dense`): ``"auto"`` (default) 10 points a tick (10 kHz at
            dt = 1 ms; the ticks only, with the reason in ``meta["fine"]``, for a robot with
            nq ≠ nv or beyond 1e7 fine samples), a rate [Hz] that is a whole multiple m of 1/dt,
            or None (the ticks only: the cheapest). The ticks are the same bits either way. The
            records are bounded by :data:`MAX_OUTPUT_BYTES`: ``"auto"`` records the ticks only
            beyond it, a rate is refused.

    Returns:
        A :class:`~scara_pin.sim.results.SimulationResult`.

    Raises:
        InvalidInputError: bad arguments (shapes, NaN, non-positive dt, a duration off the grid,
            unknown joint, an initial state beyond the joint limits, a meta strict JSON cannot
            hold), each naming the argument.
        RunLimitError: a run beyond a resource bound (module docstring), before it starts.
        SimulationDivergedError: non-finite state or torque, or an error beyond ``max_error``.
        JointLimitError: under :attr:`JointLimits.RAISE`, a joint beyond its position limit.
    """
    as_robot("plant", plant, "the simulated plant")
    if not (callable(getattr(controller, "compute", None)) and callable(getattr(controller, "reset", None))):
        raise InvalidInputError("controller", controller, "a Controller (reset() and compute(t, q, v, reference))")
    model, data = plant.model, plant.data
    nq, nv = model.nq, model.nv
    dt = _positive("dt", dt, "a finite number > 0 [s]")
    n_steps = _ticks(duration, dt)
    substeps = integer_at_least("substeps", substeps, 1)
    user_meta = {} if meta is None else check_meta(meta)
    if not isinstance(joint_limits, JointLimits):
        raise InvalidInputError("joint_limits", joint_limits, "a JointLimits (RAISE, HARD_STOP or IGNORE)")
    if torque_disturbance is not None and not callable(torque_disturbance):
        raise InvalidInputError("torque_disturbance", torque_disturbance, "None or a callable t [s] → τ_d, (nv,)")
    ref_fn = reference_function(reference)
    ref0 = as_reference_point(ref_fn(0.0), nq, nv, 0.0)
    q = ref0.q.copy() if q0 is None else as_vector("q0", real_array("q0", q0, f"a real array ({nq},)"), nq)
    v = ref0.v.copy() if v0 is None else as_vector("v0", real_array("v0", v0, f"a real array ({nv},)"), nv)
    bound = _max_error(max_error, nv)
    m, fine_note = fine_steps(output_rate, dt, n_steps, nq, nv)
    has_sliding = getattr(controller, "sliding_variable", None) is not None
    auto = isinstance(output_rate, str)  # fine_steps accepted "auto" only
    if m is not None and auto and output_bytes(n_steps, nq, nv, substeps, m) > MAX_OUTPUT_BYTES:
        m, fine_note = None, f"output_rate='auto' records the ticks only beyond {MAX_OUTPUT_BYTES} bytes of records"
    check_run(n_steps, substeps, nq, nv, m, duration=duration, fine_argument="output_rate", fine_value=output_rate)
    limit = actuators.torque_limit(plant, torque_limit)
    delay = actuators.delay_ticks(delay_ticks)
    if delay > n_steps:
        raise RunLimitError(
            "delay_ticks", delay_ticks, "delay ticks", delay, n_steps, "a torque delayed beyond the run never acts"
        )
    line = actuators.DelayLine(delay) if delay else None
    stops = None if joint_limits is JointLimits.IGNORE else position_limits(model)
    if stops is not None:
        check_start("q0" if q0 is not None else "reference(0).q", q, model, stops)
    kicks = checked_kicks(kicks, nv)
    pending = sorted(kicks, key=lambda k: k.time)
    measure = measurement(model, noise, encoder, dt, q, v)
    if torque_disturbance is not None:
        disturbance = checked_disturbance(torque_disturbance, nv)
        disturbance(0.0)  # the shape and finiteness once, before the run

    n = n_steps + 1
    ts = dt * np.arange(n)
    table = _tabulated(reference, dt, n, nq, nv)
    rec_x, rec_tau = np.empty((n, nq + nv)), np.empty((n, nv))
    if table is None:
        rec_qr, rec_vr, rec_ar = np.empty((n, nq)), np.empty((n, nv)), np.empty((n, nv))
    else:
        rec_qr, rec_vr, rec_ar = (arr.copy() for arr in table)
    rec_s = np.empty((n, nv)) if has_sliding else None
    nodes_x, nodes_f = fine_nodes(m, n_steps, substeps, nq + nv)  # the RK4 nodes, for output_rate
    h = dt / substeps
    half_h, sixth_h = 0.5 * h, h / 6.0
    bounds = bound.tolist()
    # one bound for every joint (the default): the largest error decides; q and the reference are
    # finite here (checked the tick before and on entry), so max() sees no NaN
    uniform = bounds[0] if len(set(bounds)) == 1 else None
    neg_limit = None if limit is None else -limit
    vector_space = nq == nv  # every joint's configuration is a vector: q ⊕ dq = q + dq
    concatenate = np.concatenate

    friction = plant_friction(plant)  # None (frictionless): deriv is the same operations as before

    def deriv(x: np.ndarray, t: float) -> np.ndarray:
        """ẋ = (q̇, q̈) at x = (q, q̇), with the held torque (and τ_d(t), friction τ_f(q̇))."""
        vv = x[nq:]
        applied = tau if torque_disturbance is None else tau - disturbance(t)
        if friction is not None:
            applied = applied - friction_torque(vv, *friction)
        return concatenate((vv, aba(model, data, x[:nq], vv, applied)))

    def on_manifold(x: np.ndarray, dx: np.ndarray) -> np.ndarray:
        """The sum x ⊕ dx: q ⊕ dq on the configuration manifold, q̇ + dq̇."""
        return np.concatenate((pin.integrate(model, x[:nq], dx[:nv]), x[nq:] + dx[nv:]))

    plus = np.add if vector_space else on_manifold  # np.add(x, dx) is x + dx, without a Python call

    if stops is not None:
        lower, upper = stops.lower, stops.upper
        at_limit = stops.hard_stop if joint_limits is JointLimits.HARD_STOP else stops.raise_at

    x = np.concatenate((q, v))
    tau = np.zeros(nv)
    controller.reset()
    # overflow in the loop is reported by the checks (a non-finite state or torque), not as a warning
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        for k in range(n):
            t = float(ts[k])
            if pending and pending[0].time <= t + 1e-12:
                while pending and pending[0].time <= t + 1e-12:
                    kick = pending.pop(0)
                    dq = np.zeros(nv)
                    dq[kick.joint] = kick.delta
                    x = np.concatenate((pin.integrate(model, x[:nq], dq), x[nq:]))
                    log.debug("position kick %s applied at t = %.6g s", kick, t)
                if stops is not None:
                    x = at_limit(x, t)
            q, v = x[:nq], x[nq:]
            if table is not None:
                ref = ReferencePoint(q=rec_qr[k], v=rec_vr[k], a=rec_ar[k])
            else:
                ref = ref0 if k == 0 else as_reference_point(ref_fn(t), nq, nv, t)
                rec_qr[k], rec_vr[k], rec_ar[k] = ref.q, ref.v, ref.a
            err = pin.difference(model, ref.q, q).tolist()
            if not (max(map(abs, err)) <= uniform if uniform else all(map(_within, err, bounds))):
                j = next(i for i, (e, b) in enumerate(zip(err, bounds)) if not abs(e) <= b)  # NaN fails too
                raise SimulationDivergedError(t, j, err[j], f"joint error beyond the bound {bounds[j]:g}")
            q_meas, v_meas = (q, v) if measure is None else measure(q, v)
            tau = controller.compute(t, q_meas, v_meas, ref)
            if type(tau) is not np.ndarray or tau.dtype != np.float64:
                tau = _torque_array(tau, controller, t)
            if tau.shape != (nv,) or not is_finite_vector(tau):
                j = int(np.flatnonzero(~np.isfinite(tau))[0]) if tau.shape == (nv,) else None
                raise SimulationDivergedError(
                    t, j, tau, f"controller {controller.name} returned a non-finite or mis-shaped torque"
                )
            if limit is not None:
                tau = np.minimum(np.maximum(tau, neg_limit), limit)
            if line is not None:
                tau = line.push(tau)  # the torque computed d ticks ago
            rec_x[k], rec_tau[k] = x, tau
            if rec_s is not None:
                rec_s[k] = controller.sliding_variable
            if k == n - 1:
                break
            xl = None
            for i in range(substeps):
                ti = t + i * h
                k1 = deriv(x, ti)
                if nodes_x is not None:
                    nodes_x[k, i], nodes_f[k, i] = x, k1
                k2 = deriv(plus(x, half_h * k1), ti + half_h)
                k3 = deriv(plus(x, half_h * k2), ti + half_h)
                k4 = deriv(plus(x, h * k3), ti + h)
                x = plus(x, sixth_h * (k1 + k4 + 2.0 * (k2 + k3)))  # (h/6)(k1 + 2 k2 + 2 k3 + k4)
                if stops is not None:  # the limits: two comparisons a joint on the state as floats
                    xl = x.tolist()
                    if not (all(map(le, lower, xl)) and all(map(le, xl, upper))):  # NaN fails too
                        x = at_limit(x, t + (i + 1) * h)  # raises, or projects onto the stop
            # finite state: one sum (of the floats the limit check made, if it ran; a projection
            # onto a stop keeps a finite state finite)
            finite = math.isfinite(sum(xl)) if xl is not None else False
            if not finite and not is_finite_vector(x):
                q, v = x[:nq], x[nq:]
                bad = ~np.isfinite(v)
                if vector_space:  # joint-wise configuration: a non-finite q_i names joint i too
                    bad |= ~np.isfinite(q)
                j = int(np.flatnonzero(bad)[0]) if bad.any() else None
                raise SimulationDivergedError(t + dt, j, x.copy(), "non-finite plant state")
            if nodes_x is not None:  # the tick's end, and ẋ there under the held (old) torque
                nodes_x[k, substeps], nodes_f[k, substeps] = x, deriv(x, t + dt)

    rec_q, rec_v = np.ascontiguousarray(rec_x[:, :nq]), np.ascontiguousarray(rec_x[:, nq:])
    info = {
        "controller": controller.name,
        "plant": plant.name,
        "dt": dt,
        "substeps": substeps,
        "torque_limit": None if limit is None else limit.tolist(),
        "joint_limits": joint_limits.value,
        "friction": friction_meta(plant),
        "kicks": [dict(time=k.time, joint=k.joint, delta=k.delta) for k in kicks],
        "noise": None
        if noise is None
        else dict(q_std=np.asarray(noise.q_std).tolist(), v_std=np.asarray(noise.v_std).tolist(), seed=noise.seed),
        "encoder": None if encoder is None else encoder.as_meta(),
        "delay_ticks": delay,
    }
    if m is None:  # why there is no record between the ticks (results.SimulationResult.fine)
        info.update(output_rate=None, fine=fine_note)
    info.update(user_meta)
    result = SimulationResult(
        t=ts,
        q=rec_q,
        v=rec_v,
        tau=rec_tau,
        q_ref=rec_qr,
        v_ref=rec_vr,
        a_ref=rec_ar,
        x=tool_positions(plant, rec_q),
        x_ref=tool_positions(plant, rec_qr),
        sliding=rec_s,
        dt=dt,
        substeps=substeps,
        meta=info,
    )
    return result if m is None else with_fine(result, plant, reference, (nodes_x, nodes_f), m, output_rate)


def output_bytes(n_steps: int, nq: int, nv: int, substeps: int, m: int | None) -> int:
    """The bytes of the records a run keeps: the ticks, and the fine record and its RK4 nodes.

    Per tick: t, the state twice (the stacked record and q, q̇ apart), τ, the reference
    (q_d, q̇_d, q̈_d), s, x and x_ref; with m fine points a tick, per fine sample the same but s
    plus the interpolated state, and per tick the RK4 nodes (substeps + 1 states and
    derivatives). float64 throughout.

    Args:
        n_steps: the run's periods (N − 1).
        nq: the plant's configuration size.
        nv: the plant's velocity size.
        substeps: RK4 steps a period.
        m: fine points a tick, or None (the ticks only).

    Returns:
        The number of bytes.
    """
    nx = nq + nv
    tick_row = 1 + 2 * nx + nv + (nq + 2 * nv) + nv + 6
    total = (n_steps + 1) * tick_row
    if m is not None:
        fine_row = 1 + 2 * nx + nv + (nq + 2 * nv) + 6
        total += (n_steps * m + 1) * fine_row + 2 * n_steps * (substeps + 1) * nx
    return 8 * total


def check_run(
    n_steps: int,
    substeps: int,
    nq: int,
    nv: int,
    m: int | None,
    *,
    duration: object,
    substeps_argument: str = "substeps",
    fine_argument: str | None = None,
    fine_value: object = None,
) -> None:
    """Refuse a run beyond :data:`MAX_SUBSTEPS`, :data:`MAX_WORK` or :data:`MAX_OUTPUT_BYTES`.

    The ticks (:data:`MAX_TICKS`) are checked with ``duration`` before this.

    Args:
        n_steps: the run's periods.
        substeps: RK4 steps a period.
        nq: the plant's configuration size.
        nv: the plant's velocity size.
        m: fine points a tick, or None.
        duration: the caller's ``duration`` [s], for the messages.
        substeps_argument: the caller's name for ``substeps`` (``"fine"`` in simulate_elastic).
        fine_argument: the caller's name for ``m``'s argument (``"output_rate"``), to name it
            when the fine record is what exceeds the memory bound.
        fine_value: that argument's value, for the message.

    Raises:
        RunLimitError: naming the argument, the bound and how much the run asks for.
    """
    if substeps > MAX_SUBSTEPS:
        raise RunLimitError(
            substeps_argument, substeps, "substeps", substeps, MAX_SUBSTEPS, "RK4 steps a controller period"
        )
    work = n_steps * substeps * nv
    if work > MAX_WORK:
        raise RunLimitError(
            f"duration, {substeps_argument}",
            (duration, substeps),
            "work",
            work,
            MAX_WORK,
            f"ticks × substeps × nv = {n_steps} × {substeps} × {nv} (about 15 µs a unit on the SCARA)",
        )
    ticks_only = output_bytes(n_steps, nq, nv, substeps, None)
    total = output_bytes(n_steps, nq, nv, substeps, m)
    if total > MAX_OUTPUT_BYTES:
        fine = m is not None and ticks_only <= MAX_OUTPUT_BYTES and fine_argument is not None
        raise RunLimitError(
            fine_argument if fine else "duration",
            fine_value if fine else duration,
            "output bytes",
            total,
            MAX_OUTPUT_BYTES,
            f"the run's records ({n_steps + 1} ticks of nq = {nq}, nv = {nv}"
            + (f", {n_steps * m + 1} fine samples and their RK4 nodes" if m is not None else "")
            + "; the run's peak is about twice)",
        )


def _positive(name: str, value: object, expected: str) -> float:
    """A finite real > 0 (strings, bools, complex and arrays refused), or InvalidInputError."""
    x = real_scalar(name, value, expected)
    if not (math.isfinite(x) and x > 0):
        raise InvalidInputError(name, value, expected)
    return x


def _ticks(duration: object, dt: float) -> int:
    """The number of periods in ``duration``: a whole number ≥ 1 of ``dt``, at most :data:`MAX_TICKS`.

    Args:
        duration: the caller's ``duration`` [s].
        dt: the checked period [s].

    Returns:
        duration/dt, rounded (within :data:`GRID_TOLERANCE` relative).

    Raises:
        InvalidInputError: ``duration`` is not a finite number > 0 or off the grid.
        RunLimitError: more than :data:`MAX_TICKS` periods.
    """
    duration = _positive("duration", duration, "a finite number > 0 [s]")
    periods = duration / dt
    if periods > MAX_TICKS:
        raise RunLimitError(
            "duration",
            duration,
            "ticks",
            periods,
            MAX_TICKS,
            f"periods of dt = {dt:g} s; every tick is recorded (≈ 350 bytes for the SCARA), 1e7 ticks ≈ 3.5 GB",
        )
    n = round(periods)
    if n < 1 or abs(n * dt - duration) > GRID_TOLERANCE * duration:
        raise InvalidInputError(
            "duration",
            duration,
            f"a whole number ≥ 1 of periods dt = {dt:g} s (within {GRID_TOLERANCE:g} relative)",
            f"duration/dt = {periods:.12g}",
        )
    return n


def _max_error(max_error: object, nv: int) -> np.ndarray:
    """``max_error`` as (nv,) bounds > 0 (inf allowed), from a scalar or an (nv,) array."""
    expected = f"positive bounds [rad | m], a scalar or ({nv},)"
    arr = real_array("max_error", max_error, expected)
    if arr.shape not in ((), (nv,)):
        raise ShapeError("max_error", max_error, expected, f"shape {arr.shape}")
    if not np.all(arr > 0):  # NaN fails too
        raise InvalidInputError("max_error", max_error, expected)
    return np.broadcast_to(arr, (nv,)).copy()


def _torque_array(tau: object, controller: object, t: float) -> np.ndarray:
    """A controller's output that is not a float64 ndarray, as one (real entries), or the error."""
    try:
        return real_array("tau", tau, "real torques")
    except InvalidInputError:
        name = getattr(controller, "name", type(controller).__name__)
        raise SimulationDivergedError(t, None, tau, f"controller {name} returned no real torque array") from None


def _within(error: float, bound: float) -> bool:
    return abs(error) <= bound


def _tabulated(reference: object, dt: float, n: int, nq: int, nv: int) -> tuple[np.ndarray, ...] | None:
    """The (q_d, q̇_d, q̈_d) tables of the first n ticks, checked once, or None.

    The tables when ``reference`` is a :class:`~scara_pin.control.references.TabulatedReference`
    on this grid (same dt, at least n samples); else None (the reference is then called every
    tick, which also raises for ticks off its grid).
    """
    if not isinstance(reference, TabulatedReference) or len(reference.t) < n:
        return None
    if abs(reference.dt - dt) > 1e-12 * dt:
        return None
    return (
        as_array("reference.q", reference.q[:n], (n, nq)),
        as_array("reference.v", reference.v[:n], (n, nv)),
        as_array("reference.a", reference.a[:n], (n, nv)),
    )
