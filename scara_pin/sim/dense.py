"""The plant between the controller's ticks: dense output of the simulator's RK4 (``output_rate``).

:func:`~scara_pin.sim.simulator.simulate` with ``output_rate`` = m / dt [Hz] (m a whole number
≥ 1) also records the plant at the fine times

    t_{k,j} = t_k + j·dt/m,   j = 0 … m−1,   and the last tick t_{N−1},

that is (N − 1)·m + 1 samples, the ticks among them (j = 0). The integration is not changed: the
tick values are the same bits as without ``output_rate``.

Method: cubic Hermite interpolation of the RK4 solution on each substep [t_i, t_i + h] (h =
dt / substeps), from the state x = (q, q̇) and its derivative f = (q̇, q̈) at both ends, with
the torque held over the tick::

    x(t_i + θh) = h00(θ) x_i + h h10(θ) f_i + h01(θ) x_{i+1} + h h11(θ) f_{i+1},
    h00 = (1 + 2θ)(1 − θ)²,  h10 = θ(1 − θ)²,  h01 = θ²(3 − 2θ),  h11 = θ²(θ − 1).

f_i is the substep's first RK4 stage (k1, already computed); f at the tick's end is one extra
ABA a tick with the *old* torque (q̈ jumps at the tick when τ does, so the next tick's k1 is not
it). The interpolant's error is h⁴/384 · max‖x⁽⁴⁾‖ on top of RK4's own O(h⁴) error; within a
tick the torque is constant and the motion smooth, so the bound holds (docs/controllers.md,
"Between the ticks", gives the measured error against a 32-substep run). At θ = 0 the formula
returns x_i exactly, so the fine record holds the tick values to the last bit. The other option,
extra RK4 mini-steps to each fine time, costs 4 ABA a fine point (40 a tick at 10 kHz) against
Hermite's 1 a tick, for an accuracy the measurement showed is not needed.

Limits of the method: robots with nq = nv only (the interpolation is on the vector q; a
free-flyer is refused, naming ``output_rate``); under ``JointLimits.HARD_STOP`` a substep that
ends on a stop is interpolated towards the projected state (a joint resting on its stop is
exact, the substep that hits it is approximate).

The reference at the fine times: a :class:`~scara_pin.control.references.TabulatedReference`
is a table of the ticks only, so its ``source`` (the vectorised reference it was built from) is
evaluated on the fine times; a :class:`~scara_pin.control.references.JointReference` or
:class:`~scara_pin.control.references.JointSine` is called once on the array of fine times;
any other reference (``hold``, a plain callable) is called at every fine time. At the ticks the
fine reference is the tick record itself. A reference that cannot be evaluated between the
ticks raises :class:`~scara_pin.exceptions.InvalidInputError` naming ``reference``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin

from .._validation import as_array, real_scalar
from ..control.references import JointReference, JointSine, TabulatedReference, as_reference_point, reference_function
from ..exceptions import InvalidInputError, RunLimitError, ScaraPinError
from ..model.robot import Robot, as_robot
from ..model.scara_ik import ScaraKinematics
from .results import SimulationResult

#: Most fine samples one run may record (each ≈ 250 bytes for the SCARA: 2.5 GB).
MAX_FINE_SAMPLES = 10_000_000


def tool_positions(robot: Robot, qs: np.ndarray) -> np.ndarray:
    """The tool frame's position at each configuration of ``qs`` (N, nq), shape (N, 3) [m].

    For a SCARA chain (:class:`~scara_pin.model.scara_ik.ScaraKinematics` reads it from the
    model) the closed form, vectorised; for any other robot Pinocchio's forward kinematics,
    one configuration at a time. The two agree to rounding (tests/test_kinematics.py).
    """
    as_robot("robot", robot)
    try:
        return ScaraKinematics.from_robot(robot).positions(qs)
    except ScaraPinError:  # not a SCARA: the general route
        pass
    out = np.empty((len(qs), 3))
    model, data, fid = robot.model, robot.data, robot.tool_frame_id
    for i, q in enumerate(qs):
        pin.forwardKinematics(model, data, q)
        out[i] = pin.updateFramePlacement(model, data, fid).translation
    return out


#: Fine points a tick of the default ``output_rate="auto"``: 10 kHz at the paper's 1 ms.
DEFAULT_FINE_POINTS = 10


def fine_steps(output_rate: object, dt: float, n_steps: int, nq: int, nv: int) -> tuple[int | None, str | None]:
    """(m, note): the fine points a tick m = output_rate·dt (None: ticks only), and why not.

    ``"auto"`` (the simulator's default) is :data:`DEFAULT_FINE_POINTS` a tick, or the ticks
    only, with the reason as ``note`` (kept in the result's ``meta["fine"]``), for a robot
    with nq ≠ nv or a run beyond :data:`MAX_FINE_SAMPLES`.

    Raises:
        InvalidInputError: ``output_rate`` is not "auto", None or a positive whole multiple of
            1/dt (within 1e-9 relative), or the robot has nq ≠ nv.
        RunLimitError: it gives more than :data:`MAX_FINE_SAMPLES` samples (a resource bound,
            as the simulator's others).
    """
    if output_rate is None:
        return None, "output_rate=None: recorded at the ticks only"
    if isinstance(output_rate, str) and output_rate == "auto":
        if nq != nv:
            return None, "output_rate='auto' records the ticks only for a robot with nq ≠ nv (a free-flyer)"
        if n_steps * DEFAULT_FINE_POINTS + 1 > MAX_FINE_SAMPLES:
            return None, f"output_rate='auto' records the ticks only beyond {MAX_FINE_SAMPLES:.0e} fine samples"
        return DEFAULT_FINE_POINTS, None
    expected = f"'auto', None or a rate [Hz] that is a whole multiple ≥ 1 of 1/dt = {1 / dt:g} Hz"
    rate = real_scalar("output_rate", output_rate, expected)
    m = round(rate * dt) if math.isfinite(rate) else 0
    if m < 1 or abs(m - rate * dt) > 1e-9 * m:
        raise InvalidInputError("output_rate", output_rate, expected, f"output_rate·dt = {rate * dt:.12g}")
    if n_steps * m + 1 > MAX_FINE_SAMPLES:
        detail = f"{n_steps} ticks × {m} fine points a tick, + 1"
        raise RunLimitError("output_rate", output_rate, "fine samples", n_steps * m + 1, MAX_FINE_SAMPLES, detail)
    if nq != nv:
        raise InvalidInputError("output_rate", output_rate, "None for a robot with nq ≠ nv (a free-flyer)")
    return m, None


def fine_nodes(m: int | None, n_steps: int, substeps: int, nx: int) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Empty (n_steps, substeps + 1, nx) arrays for the substeps' states and derivatives, or Nones."""
    if m is None:
        return None, None
    return np.empty((n_steps, substeps + 1, nx)), np.empty((n_steps, substeps + 1, nx))


def hermite(nodes_x: np.ndarray, nodes_f: np.ndarray, m: int, h: float) -> np.ndarray:
    """The states at the fine times of every tick but the last, (n_steps·m, nx) (module docstring).

    Args:
        nodes_x: the state at each substep's start and at the tick's end, (n_steps, substeps + 1, nx).
        nodes_f: the derivative ẋ there (the tick's held torque), same shape.
        m: fine points a tick.
        h: the substep [s].
    """
    substeps = nodes_x.shape[1] - 1
    j = np.arange(m)
    i = (j * substeps) // m  # the substep holding t_k + j·dt/m, in exact integer arithmetic
    th = ((j * substeps - i * m) / m)[None, :, None]
    x0, x1, f0, f1 = nodes_x[:, i], nodes_x[:, i + 1], nodes_f[:, i], nodes_f[:, i + 1]
    one = 1.0 - th
    out = (1.0 + 2.0 * th) * one * one * x0 + (th * th * (3.0 - 2.0 * th)) * x1
    out += h * (th * one * one) * f0 - h * (th * th * one) * f1
    return out.reshape(-1, nodes_x.shape[2])


def fine_reference(reference: object, t: np.ndarray, nq: int, nv: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q_d, q̇_d, q̈_d) at the fine times ``t`` (N,), each (N, n) (module docstring).

    Raises:
        InvalidInputError: ``reference`` cannot be evaluated between the ticks.
    """
    n = len(t)
    source = reference.source if isinstance(reference, TabulatedReference) else reference
    try:
        if isinstance(reference, TabulatedReference) or isinstance(source, JointReference | JointSine):
            q, v, a = reference_function(source)(t)
        else:
            fn = reference_function(source)
            points = [as_reference_point(fn(float(ti)), nq, nv, float(ti)) for ti in t]
            q, v, a = (np.array([getattr(p, name) for p in points]) for name in "qva")
        return as_array("q", q, (n, nq)), as_array("v", v, (n, nv)), as_array("a", a, (n, nv))
    except (ScaraPinError, TypeError, ValueError) as exc:
        raise InvalidInputError(
            "reference",
            reference,
            "a reference that can be evaluated between the ticks (or simulate with output_rate=None)",
            str(exc),
        ) from None


def with_fine(
    result: SimulationResult,
    plant: Robot,
    reference: object,
    nodes: tuple[np.ndarray, np.ndarray],
    m: int,
    output_rate: float,
) -> SimulationResult:
    """``result`` with its ``fine`` record (and ``output_rate`` = m/dt in its meta), from the RK4 nodes."""
    as_robot("plant", plant)
    nq = result.q.shape[1]
    dt = result.dt
    t = np.append((result.t[:-1, None] + (dt / m) * np.arange(m)).ravel(), result.t[-1])
    x = np.vstack((hermite(*nodes, m, dt / result.substeps), np.concatenate((result.q[-1], result.v[-1]))))
    q, v = np.ascontiguousarray(x[:, :nq]), np.ascontiguousarray(x[:, nq:])
    q_ref, v_ref, a_ref = fine_reference(reference, t, nq, result.v.shape[1])
    for fine, tick in ((q_ref, result.q_ref), (v_ref, result.v_ref), (a_ref, result.a_ref)):
        fine[::m] = tick  # at the ticks, the reference the controller saw
    tau = np.vstack((np.repeat(result.tau[:-1], m, axis=0), result.tau[-1:]))
    meta = dict(result.meta, output_rate=m / dt if output_rate == "auto" else float(output_rate))
    fine = SimulationResult(
        t=t,
        q=q,
        v=v,
        tau=tau,
        q_ref=q_ref,
        v_ref=v_ref,
        a_ref=a_ref,
        x=tool_positions(plant, q),
        x_ref=tool_positions(plant, q_ref),
        dt=dt,
        substeps=result.substeps,
        meta=dict(meta, record="fine"),
    )
    return dataclasses.replace(result, meta=meta, fine=fine)
