"""Elastic joints: a series spring between each motor and its link (issue 14, item 3, optional).

The rigid plant of :mod:`scara_pin.sim.simulator` has the motor and the link as one body. Here
each joint j has a motor of reflected inertia B_j [kg·m² | kg] driven by the torque τ_j, and a
spring of stiffness K_j [N·m/rad | N/m] and damping D_j [N·m·s/rad | N·s/m] to its link
(Spong's flexible-joint model, with the motor's kinetic energy of its own rotation only):

    M(q) q̈ + C(q, q̇) q̇ + G(q) = K (θ − q) + D (θ̇ − q̇)        the links (the plant's model)
    B θ̈ + K (θ − q) + D (θ̇ − q̇) = τ                           the motors

On a rigid plant chattering costs little; a flexible mode is where it does harm, so this is
where the explicit TSM's period-2 torque and the implicit law can be compared on that count.

The controller measures the *link* (q, q̇), as the rigid laws assume. The state (q, θ, q̇, θ̇)
is integrated with fixed-step RK4, the torque held over each tick; the record is taken at the
ticks and at ``fine`` points a tick (each substep's end: no interpolation), so the metrics of
:mod:`scara_pin.sim.metrics` apply to ``result.fine``. Robots with nq = nv only; no joint limits,
kicks, noise or friction (use :func:`~scara_pin.sim.simulator.simulate` for those).

Defaults (:data:`DEFAULT_STIFFNESS`, :data:`DEFAULT_MOTOR_INERTIA`, :data:`DEFAULT_DAMPING`) are
a choice, not a measured robot: K = 1e5 N·m/rad (N/m on the slide), of the order of a
harmonic drive's; B = 1e-3 kg·m² (kg), 1 % or less of each joint's link inertia, so that the rigid
limit K → ∞ is the paper's model (its armature Ia2 = Ia3 = 0 leaves no room for a heavier motor
without a model error; a motor 10 times heavier makes every controller a model-error case,
docs/real_plant.md); D = 0.5, 2.5 % of critical. The two-mass modes are then near 1.6 kHz, above
the 1 kHz sampling; ``benchmarks/elastic_chatter.py`` sweeps K down to 500 Hz modes.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._validation import real_array
from ..control.controller import Controller
from ..control.references import TabulatedReference, as_reference_point, reference_function
from ..exceptions import InvalidInputError, SimulationDivergedError
from ..model.robot import Robot, as_robot
from .dense import tool_positions
from .results import SimulationResult
from .simulator import _ticks, check_run

#: Spring stiffness K per joint [N·m/rad ×3, N/m] (a choice: module docstring).
DEFAULT_STIFFNESS = (1.0e5, 1.0e5, 1.0e5, 1.0e5)
#: Motor inertia reflected to the joint B [kg·m² ×3, kg] (a choice: module docstring).
DEFAULT_MOTOR_INERTIA = (1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3)
#: Spring damping D [N·m·s/rad ×3, N·s/m]: 2.5 % of critical (2√(K B) = 20) at the default K and B.
DEFAULT_DAMPING = (0.5, 0.5, 0.5, 0.5)


@dataclass(frozen=True)
class ElasticResult:
    """An elastic-joint run.

    Attributes:
        link: the links' record (a :class:`~scara_pin.sim.results.SimulationResult`, its
            ``fine`` at ``fine`` points a tick): what the metrics read.
        motor: motor positions θ at the ticks (N, nv) [rad | m]; ``motor_fine`` at the fine times.
        spring_fine: the spring torque K (θ − q) + D (θ̇ − q̇) at the fine times (·, nv) [N·m | N].
    """

    link: SimulationResult
    motor: np.ndarray
    motor_fine: np.ndarray
    spring_fine: np.ndarray


def _gain(name: str, value: object, n: int, allow_zero: bool = False) -> np.ndarray:
    expected = f"{'≥ 0' if allow_zero else '> 0'}, finite, a scalar or ({n},)"
    arr = real_array(name, value, expected)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,) or not np.all(np.isfinite(arr)) or np.any(arr < 0 if allow_zero else arr <= 0):
        raise InvalidInputError(name, value, expected)
    return arr.astype(float)


def simulate_elastic(
    plant: Robot,
    controller: Controller,
    reference: object,
    *,
    duration: float,
    q0: np.ndarray,
    v0: np.ndarray | None = None,
    dt: float = 1e-3,
    fine: int = 20,
    stiffness: object = DEFAULT_STIFFNESS,
    motor_inertia: object = DEFAULT_MOTOR_INERTIA,
    damping: object = DEFAULT_DAMPING,
    max_error: float = 1.0,
) -> ElasticResult:
    """Run ``controller`` on ``plant`` with elastic joints (module docstring).

    The motors start where the springs hold the links still against gravity: θ0 = q0 + K⁻¹ G(q0),
    with θ̇0 = q̇0.

    Args:
        plant: the links (a Robot with nq = nv).
        controller: the law (it measures the links); reset first.
        reference: t [s] → ReferencePoint or (q_d, q̇_d, q̈_d), or an object with ``evaluate``.
        duration: simulated time [s], a whole number of ``dt`` (at most
            :data:`~scara_pin.sim.simulator.MAX_TICKS`).
        q0: the links' initial configuration (nv,) [rad | m].
        v0: the links' (and motors') initial velocity (nv,) [rad/s | m/s]; default 0.
        dt: the controller period [s].
        fine: RK4 substeps a tick, each one a fine record point (1 …
            :data:`~scara_pin.sim.simulator.MAX_SUBSTEPS`); the run is bounded as
            :func:`~scara_pin.sim.simulator.simulate`'s (:func:`~scara_pin.sim.simulator.check_run`).
        stiffness: K > 0, a scalar or (nv,) [N·m/rad | N/m].
        motor_inertia: B > 0, a scalar or (nv,) [kg·m² | kg].
        damping: D ≥ 0, a scalar or (nv,) [N·m·s/rad | N·s/m].
        max_error: bound on |q_i − q_d,i| [rad | m]; beyond it the run stops.

    Returns:
        An :class:`ElasticResult`.

    Raises:
        InvalidInputError: a bad argument, named.
        RunLimitError: a run beyond simulate's resource bounds, before it starts.
        SimulationDivergedError: a non-finite state or torque, or an error beyond ``max_error``.
    """
    as_robot("plant", plant)
    model, data = plant.model, plant.data
    n = model.nv
    if model.nq != n:
        raise InvalidInputError("plant", plant.name, "a robot with nq = nv (no free-flyer)")
    k, b = _gain("stiffness", stiffness, n), _gain("motor_inertia", motor_inertia, n)
    d = _gain("damping", damping, n, allow_zero=True)
    if not (isinstance(fine, int) and not isinstance(fine, bool) and fine >= 1):
        raise InvalidInputError("fine", fine, "an integer ≥ 1 (RK4 substeps a tick)")
    if not (math.isfinite(dt) and dt > 0):
        raise InvalidInputError("dt", dt, "a finite period > 0 [s]")
    steps = _ticks(duration, dt)
    check_run(steps, fine, n, n, fine, duration=duration, substeps_argument="fine")  # simulate's bounds
    ref_fn = reference_function(reference)
    # a table of the ticks is evaluated between them through its source (as scara_pin.sim.dense does)
    fine_fn = reference_function(reference.source) if isinstance(reference, TabulatedReference) else ref_fn
    q = np.array(q0, dtype=float)
    v = np.zeros(n) if v0 is None else np.array(v0, dtype=float)
    if q.shape != (n,) or v.shape != (n,) or not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        raise InvalidInputError("q0" if q.shape != (n,) else "v0", q0, f"finite ({n},) arrays")
    theta = q + pin.computeGeneralizedGravity(model, data, q) / k
    x = np.concatenate((q, theta, v, v))  # (q, θ, q̇, θ̇)

    def deriv(x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        qq, th, vv, om = x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]
        spring = k * (th - qq) + d * (om - vv)
        return np.concatenate((vv, om, pin.aba(model, data, qq, vv, spring), (tau - spring) / b))

    h = dt / fine
    rows = steps * fine + 1
    rec = {name: np.empty((rows, n)) for name in ("q", "v", "tau", "q_ref", "v_ref", "a_ref", "theta", "spring")}
    controller.reset()
    for kk in range(steps + 1):
        t = kk * dt
        ref = as_reference_point(ref_fn(t), n, n, t)
        q, v = x[:n], x[2 * n : 3 * n]
        err = np.abs(q - ref.q)
        if not np.all(err <= max_error):
            j = int(np.argmax(~(err <= max_error)))
            raise SimulationDivergedError(t, j, float(q[j] - ref.q[j]), f"joint error beyond the bound {max_error:g}")
        tau = np.asarray(controller.compute(t, q.copy(), v.copy(), ref), dtype=float)
        if tau.shape != (n,) or not np.all(np.isfinite(tau)):
            raise SimulationDivergedError(t, None, tau, f"controller {controller.name} returned a non-finite torque")
        for j in range(fine if kk < steps else 1):
            i = kk * fine + j
            tt = t + j * h
            r = ref if j == 0 else as_reference_point(fine_fn(tt), n, n, tt)
            rec["q"][i], rec["v"][i], rec["tau"][i], rec["theta"][i] = x[:n], x[2 * n : 3 * n], tau, x[n : 2 * n]
            rec["spring"][i] = k * (x[n : 2 * n] - x[:n]) + d * (x[3 * n :] - x[2 * n : 3 * n])
            rec["q_ref"][i], rec["v_ref"][i], rec["a_ref"][i] = r.q, r.v, r.a
            if kk == steps:
                break
            k1 = deriv(x, tau)
            k2 = deriv(x + 0.5 * h * k1, tau)
            k3 = deriv(x + 0.5 * h * k2, tau)
            k4 = deriv(x + h * k3, tau)
            x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            if not np.all(np.isfinite(x)):
                raise SimulationDivergedError(tt + h, None, x, "non-finite elastic-joint state")
    t_fine = np.arange(rows) * h
    meta = {
        "controller": controller.name,
        "plant": plant.name,
        "dt": dt,
        "elastic": {"stiffness": k.tolist(), "motor_inertia": b.tolist(), "damping": d.tolist()},
    }

    def record(sl: slice, extra: dict) -> SimulationResult:
        qs, qr = rec["q"][sl], rec["q_ref"][sl]
        return SimulationResult(
            t=t_fine[sl], q=qs, v=rec["v"][sl], tau=rec["tau"][sl], q_ref=qr, v_ref=rec["v_ref"][sl],
            a_ref=rec["a_ref"][sl], x=tool_positions(plant, qs), x_ref=tool_positions(plant, qr), dt=dt,
            substeps=fine, meta=dict(meta, **extra),
        )  # fmt: skip

    fine_rec = record(slice(None), {"record": "fine", "output_rate": fine / dt})
    ticks = record(slice(None, None, fine), {"output_rate": fine / dt})
    link = dataclasses.replace(ticks, fine=fine_rec)
    return ElasticResult(link=link, motor=rec["theta"][::fine], motor_fine=rec["theta"], spring_fine=rec["spring"])


def locked_link_frequency(stiffness: float, motor_inertia: float, link_inertia: float) -> float:
    """The two-mass mode of one joint, ω = √(K (1/B + 1/M)) [rad/s] (K [N·m/rad], B, M [kg·m²])."""
    return math.sqrt(stiffness * (1.0 / motor_inertia + 1.0 / link_inertia))


__all__ = [
    "DEFAULT_DAMPING",
    "DEFAULT_MOTOR_INERTIA",
    "DEFAULT_STIFFNESS",
    "ElasticResult",
    "locked_link_frequency",
    "simulate_elastic",
]
