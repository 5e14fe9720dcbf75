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
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence

import numpy as np
import pinocchio as pin

from .._validation import as_vector, positive_scalar
from ..control.controller import Controller
from ..control.references import as_reference_point, reference_function
from ..exceptions import InvalidInputError, SimulationDivergedError
from ..model.robot import Robot
from .disturbances import MeasurementNoise, PositionKick
from .results import SimulationResult

log = logging.getLogger(__name__)

#: Plant RK4 steps per controller period (chosen by measurement, see docs/controllers.md).
DEFAULT_SUBSTEPS = 2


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
    reference,
    *,
    duration: float,
    q0=None,
    v0=None,
    dt: float = 1e-3,
    substeps: int = DEFAULT_SUBSTEPS,
    torque_disturbance: Callable[[float], np.ndarray] | None = None,
    kicks: Sequence[PositionKick] = (),
    noise: MeasurementNoise | None = None,
    torque_limit: str | Sequence[float] | np.ndarray | None = None,
    max_error: float | Sequence[float] = 1.0,
    meta: dict | None = None,
) -> SimulationResult:
    """Run ``controller`` on ``plant`` along ``reference`` for ``duration`` seconds.

    Args:
        plant: the simulated robot (true parameters, payload).
        controller: a :class:`~scara_pin.control.Controller`; it is reset first.
        reference: t [s] → ReferencePoint or (q_d, q̇_d, q̈_d), or an object with ``evaluate(t)``.
        duration: simulated time [s]; N = round(duration/dt) + 1 samples.
        q0, v0: initial plant state, (nq,) [rad | m] and (nv,) [rad/s | m/s]; default the
            reference at t = 0 (a perfect start).
        dt: controller sampling period [s] (zero-order hold).
        substeps: RK4 steps of the plant per period (≥ 1).
        torque_disturbance: τ_d(t) [N·m | N] of Eq. (1), shape (nv,), subtracted from τ.
        kicks: position disturbances of the plant (:class:`PositionKick`).
        noise: measurement noise (:class:`MeasurementNoise`), seeded.
        torque_limit: None (no limit), ``"model"`` (the URDF effort limits) or (nv,) [N·m | N];
            τ is clipped to ±limit.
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
    rec_q, rec_v, rec_tau = np.empty((n, nq)), np.empty((n, nv)), np.empty((n, nv))
    rec_qr, rec_vr, rec_ar = np.empty((n, nq)), np.empty((n, nv)), np.empty((n, nv))
    has_sliding = getattr(controller, "sliding_variable", None) is not None
    rec_s = np.empty((n, nv)) if has_sliding else None
    h = dt / substeps

    def accel(qq, vv, tau, t):
        u = tau if torque_disturbance is None else tau - np.asarray(torque_disturbance(t), dtype=float)
        return pin.aba(model, data, qq, vv, u)

    controller.reset()
    for k in range(n):
        t = float(ts[k])
        while pending and pending[0].time <= t + 1e-12:
            kick = pending.pop(0)
            dq = np.zeros(nv)
            dq[kick.joint] = kick.delta
            q = pin.integrate(model, q, dq)
            log.debug("position kick %s applied at t = %.6g s", kick, t)
        ref = ref0 if k == 0 else as_reference_point(ref_fn(t), nq, nv, t)
        err = pin.difference(model, ref.q, q)
        bad = np.flatnonzero(~np.isfinite(err) | (np.abs(err) > bound))
        if bad.size:
            j = int(bad[0])
            raise SimulationDivergedError(t, j, float(err[j]), f"joint error beyond the bound {bound[j]:g}")
        q_meas, v_meas = q, v
        if gen is not None:
            q_meas = pin.integrate(model, q, q_std * gen.standard_normal(nv))
            v_meas = v + v_std * gen.standard_normal(nv)
        tau = np.asarray(controller.compute(t, q_meas, v_meas, ref), dtype=float)
        if tau.shape != (nv,) or not np.all(np.isfinite(tau)):
            j = int(np.flatnonzero(~np.isfinite(tau))[0]) if tau.shape == (nv,) else None
            raise SimulationDivergedError(
                t, j, tau, f"controller {controller.name} returned a non-finite or mis-shaped torque"
            )
        if limit is not None:
            tau = np.clip(tau, -limit, limit)
        rec_q[k], rec_v[k], rec_tau[k] = q, v, tau
        rec_qr[k], rec_vr[k], rec_ar[k] = ref.q, ref.v, ref.a
        if rec_s is not None:
            rec_s[k] = controller.sliding_variable
        if k == n - 1:
            break
        for i in range(substeps):
            ti = t + i * h
            k1v, k1a = v, accel(q, v, tau, ti)
            q2, v2 = pin.integrate(model, q, 0.5 * h * k1v), v + 0.5 * h * k1a
            k2v, k2a = v2, accel(q2, v2, tau, ti + 0.5 * h)
            q3, v3 = pin.integrate(model, q, 0.5 * h * k2v), v + 0.5 * h * k2a
            k3v, k3a = v3, accel(q3, v3, tau, ti + 0.5 * h)
            q4, v4 = pin.integrate(model, q, h * k3v), v + h * k3a
            k4v, k4a = v4, accel(q4, v4, tau, ti + h)
            q = pin.integrate(model, q, (h / 6.0) * (k1v + 2 * k2v + 2 * k3v + k4v))
            v = v + (h / 6.0) * (k1a + 2 * k2a + 2 * k3a + k4a)
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            bad = ~np.isfinite(v)
            if nq == nv:  # joint-wise configuration: a non-finite q_i names joint i too
                bad |= ~np.isfinite(q)
            j = int(np.flatnonzero(bad)[0]) if bad.any() else None
            raise SimulationDivergedError(t + dt, j, np.concatenate([q, v]), "non-finite plant state")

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


def _torque_limit(plant: Robot, torque_limit) -> np.ndarray | None:
    if torque_limit is None:
        return None
    if isinstance(torque_limit, str):
        if torque_limit != "model":
            raise InvalidInputError("torque_limit", torque_limit, "None, 'model' or an (nv,) array [N·m | N]")
        limit = np.asarray(plant.model.effortLimit, dtype=float).copy()
    else:
        limit = as_vector("torque_limit", torque_limit, plant.nv).copy()
    if not np.all(limit > 0):
        raise InvalidInputError("torque_limit", limit, "positive limits [N·m | N]")
    return limit
