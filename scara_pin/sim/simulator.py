"""Sampled-data simulation: a controller at a fixed period with zero-order hold on a plant.

The plant and the controller hold *separate* :class:`~scara_pin.model.robot.Robot` objects: the
plant may carry other parameters or a payload, the controller only ever sees its nominal model
and the (possibly noisy) measurement. Every ``dt`` (default 1 ms, the paper's) the controller
computes τ_k from (t_k, q_k, q̇_k, reference(t_k)); τ_k is held constant while the plant

    M(q) q̈ + C(q, q̇) q̇ + G(q) + τ_d(t) = τ                          (the paper's Eq. 1)

is integrated over [t_k, t_k + dt] by ``substeps`` classical RK4 steps on Pinocchio's ABA
(configurations advanced with ``pin.integrate``, so free-flyer robots work too). The default
number of substeps is chosen by measurement (docs/controllers.md, ``benchmarks/bench_integrator.py``).

Divergence stops the run: a non-finite state or torque, or a joint error |q − q_d| beyond
``max_error``, raises :class:`~scara_pin.exceptions.SimulationDivergedError` with the time and
the joint.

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

import enum
import logging
from collections.abc import Callable, Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .._validation import as_array, as_vector, is_finite_vector, positive_scalar
from ..control.controller import Controller, ReferencePoint
from ..control.references import TabulatedReference, as_reference_point, reference_function
from ..exceptions import InvalidInputError, SimulationDivergedError
from ..model.dynamics import aba
from ..model.robot import Robot
from .disturbances import MeasurementNoise, PositionKick
from .results import SimulationResult

log = logging.getLogger(__name__)

#: Plant RK4 steps per controller period (chosen by measurement, see docs/controllers.md).
DEFAULT_SUBSTEPS = 2


class TorqueLimit(enum.Enum):
    """Named torque limits of :func:`simulate` (besides None and an (nv,) array)."""

    #: The plant's effort limits (``model.effortLimit``, from the URDF).
    MODEL = "model"


def _tool_positions(robot: Robot, qs: np.ndarray) -> np.ndarray:
    out = np.empty((len(qs), 3))
    model, data, fid = robot.model, robot.data, robot.tool_frame_id
    for i, q in enumerate(qs):
        pin.forwardKinematics(model, data, q)
        out[i] = pin.updateFramePlacement(model, data, fid).translation
    return out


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
    max_error: float | Sequence[float] = 1.0,
    meta: dict | None = None,
) -> SimulationResult:
    """Run ``controller`` on ``plant`` along ``reference`` for ``duration`` seconds.

    Args:
        plant: the simulated robot (true parameters, payload).
        controller: a :class:`~scara_pin.control.Controller`; it is reset first.
        reference: t [s] → ReferencePoint or (q_d, q̇_d, q̈_d), or an object with ``evaluate(t)``.
        duration: simulated time [s]; N = round(duration/dt) + 1 samples.
        q0: initial plant configuration, shape (nq,) [rad | m]; default the reference's q_d(0)
            (a perfect start).
        v0: initial plant velocity, shape (nv,) [rad/s | m/s]; default the reference's q̇_d(0).
        dt: controller sampling period [s] (zero-order hold).
        substeps: RK4 steps of the plant per period (≥ 1).
        torque_disturbance: τ_d(t) [N·m | N] of Eq. (1), shape (nv,), subtracted from τ.
        kicks: position disturbances of the plant (:class:`~scara_pin.sim.disturbances.PositionKick`).
        noise: measurement noise (:class:`~scara_pin.sim.disturbances.MeasurementNoise`), seeded.
        torque_limit: None (no limit), :attr:`TorqueLimit.MODEL` (the URDF effort limits) or
            (nv,) [N·m | N]; τ is clipped to ±limit. Strings are not accepted (the former
            ``"model"`` is :attr:`TorqueLimit.MODEL`).
        max_error: bound on |q_i − q_d,i| [rad | m], scalar or (nv,); beyond it the run stops.
        meta: plain data stored in the result.

    Returns:
        A :class:`~scara_pin.sim.results.SimulationResult`.

    Raises:
        InvalidInputError: bad arguments (shapes, NaN, non-positive dt, unknown joint).
        SimulationDivergedError: non-finite state or torque, or an error beyond ``max_error``.
    """
    model, data = plant.model, plant.data
    nq, nv = model.nq, model.nv
    dt = positive_scalar("dt", dt)
    duration = positive_scalar("duration", duration, allow_zero=True)
    if not (isinstance(substeps, int | np.integer) and substeps >= 1):
        raise InvalidInputError("substeps", substeps, "an integer ≥ 1")
    ref_fn = reference_function(reference)
    n_steps = int(round(duration / dt))
    ref0 = as_reference_point(ref_fn(0.0), nq, nv, 0.0)
    q = ref0.q.copy() if q0 is None else as_vector("q0", q0, nq).copy()
    v = ref0.v.copy() if v0 is None else as_vector("v0", v0, nv).copy()
    bound = np.broadcast_to(np.asarray(max_error, dtype=float), (nv,)).copy()
    if not np.all(bound > 0):
        raise InvalidInputError("max_error", max_error, "positive bounds [rad | m]")
    limit = _torque_limit(plant, torque_limit)
    for kick in kicks:
        if not 0 <= kick.joint < nv:
            raise InvalidInputError("kicks", kick, f"a joint index in [0, {nv})")
    pending = sorted(kicks, key=lambda k: k.time)
    gen, q_std, v_std = None, None, None
    if noise is not None:
        gen = np.random.default_rng(noise.seed)
        q_std = np.broadcast_to(np.asarray(noise.q_std, float), (nv,))
        v_std = np.broadcast_to(np.asarray(noise.v_std, float), (nv,))

    n = n_steps + 1
    ts = dt * np.arange(n)
    table = _tabulated(reference, dt, n, nq, nv)
    rec_x, rec_tau = np.empty((n, nq + nv)), np.empty((n, nv))
    if table is None:
        rec_qr, rec_vr, rec_ar = np.empty((n, nq)), np.empty((n, nv)), np.empty((n, nv))
    else:
        rec_qr, rec_vr, rec_ar = (arr.copy() for arr in table)
    has_sliding = getattr(controller, "sliding_variable", None) is not None
    rec_s = np.empty((n, nv)) if has_sliding else None
    h = dt / substeps
    half_h, sixth_h = 0.5 * h, h / 6.0
    bounds = bound.tolist()
    # one bound for every joint (the default): the largest error decides; q and the reference are
    # finite here (checked the tick before and on entry), so max() sees no NaN
    uniform = bounds[0] if len(set(bounds)) == 1 else None
    neg_limit = None if limit is None else -limit
    vector_space = nq == nv  # every joint's configuration is a vector: q ⊕ dq = q + dq
    concatenate = np.concatenate

    def deriv(x: np.ndarray, t: float) -> np.ndarray:
        """ẋ = (q̇, q̈) at x = (q, q̇), with the held torque (and τ_d(t))."""
        vv = x[nq:]
        if torque_disturbance is None:
            return concatenate((vv, aba(model, data, x[:nq], vv, tau)))
        u = tau - np.asarray(torque_disturbance(t), dtype=float)
        return concatenate((vv, aba(model, data, x[:nq], vv, u)))

    def on_manifold(x: np.ndarray, dx: np.ndarray) -> np.ndarray:
        """The sum x ⊕ dx: q ⊕ dq on the configuration manifold, q̇ + dq̇."""
        return np.concatenate((pin.integrate(model, x[:nq], dx[:nv]), x[nq:] + dx[nv:]))

    plus = np.add if vector_space else on_manifold  # np.add(x, dx) is x + dx, without a Python call

    x = np.concatenate((q, v))
    tau = np.zeros(nv)
    controller.reset()
    for k in range(n):
        t = float(ts[k])
        while pending and pending[0].time <= t + 1e-12:
            kick = pending.pop(0)
            dq = np.zeros(nv)
            dq[kick.joint] = kick.delta
            x = np.concatenate((pin.integrate(model, x[:nq], dq), x[nq:]))
            log.debug("position kick %s applied at t = %.6g s", kick, t)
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
        q_meas, v_meas = q, v
        if gen is not None:
            q_meas = pin.integrate(model, q, q_std * gen.standard_normal(nv))
            v_meas = v + v_std * gen.standard_normal(nv)
        tau = controller.compute(t, q_meas, v_meas, ref)
        if type(tau) is not np.ndarray or tau.dtype != np.float64:
            tau = np.asarray(tau, dtype=float)
        if tau.shape != (nv,) or not is_finite_vector(tau):
            j = int(np.flatnonzero(~np.isfinite(tau))[0]) if tau.shape == (nv,) else None
            raise SimulationDivergedError(
                t, j, tau, f"controller {controller.name} returned a non-finite or mis-shaped torque"
            )
        if limit is not None:
            tau = np.minimum(np.maximum(tau, neg_limit), limit)
        rec_x[k], rec_tau[k] = x, tau
        if rec_s is not None:
            rec_s[k] = controller.sliding_variable
        if k == n - 1:
            break
        for i in range(substeps):
            ti = t + i * h
            k1 = deriv(x, ti)
            k2 = deriv(plus(x, half_h * k1), ti + half_h)
            k3 = deriv(plus(x, half_h * k2), ti + half_h)
            k4 = deriv(plus(x, h * k3), ti + h)
            x = plus(x, sixth_h * (k1 + k4 + 2.0 * (k2 + k3)))  # (h/6)(k1 + 2 k2 + 2 k3 + k4)
        if not is_finite_vector(x):
            q, v = x[:nq], x[nq:]
            bad = ~np.isfinite(v)
            if vector_space:  # joint-wise configuration: a non-finite q_i names joint i too
                bad |= ~np.isfinite(q)
            j = int(np.flatnonzero(bad)[0]) if bad.any() else None
            raise SimulationDivergedError(t + dt, j, x.copy(), "non-finite plant state")

    rec_q, rec_v = np.ascontiguousarray(rec_x[:, :nq]), np.ascontiguousarray(rec_x[:, nq:])
    info = {
        "controller": controller.name,
        "plant": plant.name,
        "dt": dt,
        "substeps": substeps,
        "torque_limit": None if limit is None else limit.tolist(),
        "kicks": [dict(time=k.time, joint=k.joint, delta=k.delta) for k in kicks],
        "noise": None
        if noise is None
        else dict(q_std=np.asarray(noise.q_std).tolist(), v_std=np.asarray(noise.v_std).tolist(), seed=noise.seed),
    }
    info.update(meta or {})
    return SimulationResult(
        t=ts,
        q=rec_q,
        v=rec_v,
        tau=rec_tau,
        q_ref=rec_qr,
        v_ref=rec_vr,
        a_ref=rec_ar,
        x=_tool_positions(plant, rec_q),
        x_ref=_tool_positions(plant, rec_qr),
        sliding=rec_s,
        dt=dt,
        substeps=substeps,
        meta=info,
    )


def _within(error: float, bound: float) -> bool:
    return abs(error) <= bound


def _torque_limit(plant: Robot, torque_limit: object) -> np.ndarray | None:
    if torque_limit is None:
        return None
    if torque_limit is TorqueLimit.MODEL:
        limit = np.asarray(plant.model.effortLimit, dtype=float).copy()
    elif isinstance(torque_limit, str | TorqueLimit):
        raise InvalidInputError(
            "torque_limit",
            torque_limit,
            "None, TorqueLimit.MODEL or an (nv,) array [N·m | N]",
            "strings are not accepted: the URDF limits are TorqueLimit.MODEL",
        )
    else:
        limit = as_vector("torque_limit", torque_limit, plant.nv).copy()
    if not np.all(limit > 0):
        raise InvalidInputError("torque_limit", limit, "positive limits [N·m | N]")
    return limit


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
